# sunshift_tests: one Catch2 binary, each TEST_CASE registered as a ctest test (labels from
# its tags). Tests mirror src/: tests/<stage>/<unit>_test.cpp.
find_package(Catch2 2 CONFIG REQUIRED)
include(Catch)

add_executable(sunshift_tests
    main.cpp
    support/bad_files.cpp
    support/image_compare.cpp
    support/test_env.cpp
    analysis/analysis_fixture.cpp
    analysis/bundle_test.cpp
    analysis/clouds_test.cpp
    analysis/depth_model_test.cpp
    analysis/evaluate_test.cpp
    analysis/flare_ghosts_test.cpp
    analysis/horizon_test.cpp
    analysis/photos_test.cpp
    analysis/sky_border_test.cpp
    analysis/sky_extend_test.cpp
    analysis/sky_path_test.cpp
    analysis/haze_band_test.cpp
    analysis/land_band_test.cpp
    analysis/sun_test.cpp
    analysis/sun_radiance_test.cpp
    atmosphere/atmosphere_fixture.cpp
    atmosphere/bruneton_test.cpp
    atmosphere/cache_test.cpp
    atmosphere/luts_test.cpp
    atmosphere/reference_test.cpp
    atmosphere/sky_golden_test.cpp
    atmosphere/sky_view_test.cpp
    atmosphere/spectrum_test.cpp
    cli/cli_test.cpp
    clouds/march_test.cpp
    clouds/noise_test.cpp
    cli/sky_cli_test.cpp
    core/camera_test.cpp
    core/color_test.cpp
    core/exec_test.cpp
    core/fast_math_test.cpp
    core/image_test.cpp
    core/quadratic_fit_test.cpp
    core/rng_test.cpp
    core/stats_test.cpp
    edit/renderer_test.cpp
    edit/session_test.cpp
    io/bad_input_test.cpp
    io/cache_fill_test.cpp
    io/info_test.cpp
    io/read_test.cpp
    io/write_test.cpp
    lighting/flare_test.cpp
    lighting/lighting_fixture.cpp
    lighting/shadow_map_test.cpp
    post/convert_test.cpp
    render/clouds_test.cpp
    render/lighting_test.cpp
    render/passes_test.cpp
    render/relight_test.cpp
    render/render_fixture.cpp
    sequence/frame_writer_test.cpp
    sequence/frames_test.cpp
    sequence/sequence_cli_test.cpp
    sun/heading_test.cpp
    sun/spa_test.cpp
)
# src/ too: white-box tests of private mappings (atmosphere/lut_coords.h).
target_include_directories(sunshift_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}"
                                                  "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(sunshift_tests PRIVATE sunshift::sunshift Catch2::Catch2
                                             OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json
                                             opencv_core opencv_imgcodecs opencv_videoio)
target_compile_definitions(sunshift_tests PRIVATE
    SUNSHIFT_TEST_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
    SUNSHIFT_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    SUNSHIFT_TEST_PHOTOS_DIR="${SUNSHIFT_PHOTOS_DIR}"
    SUNSHIFT_TEST_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
    SUNSHIFT_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/test-output"
    SUNSHIFT_TEST_CLI="$<TARGET_FILE:sunshift>")
sunshift_target_flags(sunshift_tests)
add_dependencies(sunshift_tests sunshift)
# Catch2 v2 is one large header: compile it once. main.cpp defines CATCH_CONFIG_RUNNER before
# including it, so it must not see the precompiled copy.
target_precompile_headers(sunshift_tests PRIVATE <catch2/catch.hpp>)
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

# Tests tagged [collection] are about the project's whole shared photo collection (every
# photo reads, analyses...): registered only when it is there. Every other test uses the
# photos shipped in tests/data/photos and runs on a clone of the repository alone.
set(_sunshift_test_spec)
if(NOT IS_DIRECTORY "${SUNSHIFT_PHOTOS_DIR}")
    message(NOTICE "sunshift: tests of the shared photo collection left out "
                   "(no folder ${SUNSHIFT_PHOTOS_DIR}; set SUNSHIFT_PHOTOS_DIR to include them)")
    set(_sunshift_test_spec TEST_SPEC "~[collection]")
endif()
# A ';' in a TEST_CASE name cuts it in two ctest tests that both fail (below): refused here,
# at configure time, with the file that holds it.
get_target_property(_sunshift_test_files sunshift_tests SOURCES)
foreach(_file IN LISTS _sunshift_test_files)
    file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/${_file}" _bad REGEX "TEST_CASE\\(\"[^\"]*[;]")
    if(_bad)
        message(FATAL_ERROR "tests/${_file}: a TEST_CASE name holds a ';' (ctest would cut it): ${_bad}")
    endif()
endforeach()
# The timeout only guards against hangs: under the sanitizers on a busy 2-core machine the
# default-size LUT comparison took over 600 s (438 s in Release with the machine shared).
# --warn NoTests: a ctest test whose name Catch does not match (a ';' in a TEST_CASE name cuts
# it) fails instead of passing with no test run.
catch_discover_tests(sunshift_tests
    ${_sunshift_test_spec}
    EXTRA_ARGS --warn NoTests
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    PROPERTIES TIMEOUT 1500)

# Regenerate the golden references (review the images, then commit them).
add_custom_target(update-golden
    COMMAND sunshift_tests "[golden]" --update-golden
    DEPENDS sunshift_tests
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    COMMENT "Rewriting tests/golden/*/ref from this build")

# `sunshift edit` in a real window under Xvfb, driven by xdotool (click the sun, drag it,
# save, rerun the saved command: bit for bit); skipped (77) without Xvfb/xdotool, which
# scripts/setup installs. Not under the sanitizers (Qt's own allocations at exit).
if(NOT SUNSHIFT_SANITIZE)
    add_test(NAME edit.editor_under_xvfb
             COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/edit/editor_xvfb_test.sh" "$<TARGET_FILE:sunshift>"
                     "${PROJECT_SOURCE_DIR}/examples/photos/sunset_sun_low_mountains.jpg"
                     "${PROJECT_BINARY_DIR}/test-output/editor" "${PROJECT_BINARY_DIR}/test-output/atmosphere-cache")
    set_tests_properties(edit.editor_under_xvfb PROPERTIES LABELS "edit;editor" TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# `sunshift sequence` as a Slurm job array on a private cluster started by the test itself
# (tests/farm/slurm-local.sh: munged, slurmctld, slurmd by hand), with one node and with two
# emulated ones; every frame compared with a local render bit for bit, and the shared cache
# filled by one task while the others wait on its lock. Own ports each, so
# ctest -j runs them side by side. Skipped (77) without slurm-wlm/munge (scripts/setup).
if(NOT SUNSHIFT_SANITIZE)
    foreach(_nodes 1 2)
        math(EXPR _port "16817 + 10 * ${_nodes}")
        add_test(NAME farm.slurm_array_${_nodes}_node
                 COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_sequence_test.sh" "$<TARGET_FILE:sunshift>"
                         "${CMAKE_CURRENT_SOURCE_DIR}/data/photos/cumulus_sea_palm_island_01.png" ${_nodes} ${_port})
        set_tests_properties(farm.slurm_array_${_nodes}_node PROPERTIES LABELS "farm;sequence" TIMEOUT 600
                                                                   SKIP_RETURN_CODE 77)
    endforeach()
endif()

# find_package(sunshift) from an installed copy: install to a scratch prefix, then configure,
# build and run examples/consumer against it. Not under sanitizers (the consumer is not
# instrumented).
if(NOT SUNSHIFT_SANITIZE)
    add_test(NAME install.find_package_consumer
             COMMAND "${CMAKE_COMMAND}"
                     -DBUILD_DIR=${PROJECT_BINARY_DIR}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DPHOTO=${PROJECT_SOURCE_DIR}/examples/photos/sunset_sun_low_mountains.jpg
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.cmake")
    set_tests_properties(install.find_package_consumer PROPERTIES LABELS install TIMEOUT 900)
endif()
