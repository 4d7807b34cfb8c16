# Install sunshift into a scratch prefix, then build examples/consumer with
# find_package(sunshift) against that prefix alone and run it on the example photo.
set(prefix "${BUILD_DIR}/install-test/prefix")
set(consumer_build "${BUILD_DIR}/install-test/consumer")
file(REMOVE_RECURSE "${BUILD_DIR}/install-test")

macro(run)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "failed (${rc}): ${ARGN}")
    endif()
endmacro()

run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/bin/sunshift" OR NOT EXISTS "${prefix}/include/sunshift/sunshift.h"
   OR NOT EXISTS "${prefix}/include/sunshift/version.h")
    message(FATAL_ERROR "install is missing the CLI or the headers")
endif()
run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/consumer" -B "${consumer_build}"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run("${CMAKE_COMMAND}" --build "${consumer_build}" -j 2)
run("${consumer_build}/sunshift_consumer" "${PHOTO}")
run("${prefix}/bin/sunshift" --version)
