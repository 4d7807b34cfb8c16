# Build options of sunshift. Every option has a default that suits a release build on a
# render-farm node; none of them changes results except SUNSHIFT_ARCH (see below).
option(SUNSHIFT_BUILD_TESTS "Build the Catch2 test suite" ON)
option(SUNSHIFT_BUILD_BENCH "Build the Google Benchmark suite (sunshift_bench)" ON)
option(SUNSHIFT_BUILD_EXAMPLES "Build the example programs" ON)
set(SUNSHIFT_SANITIZE "" CACHE STRING
    "Sanitizers for our code, e.g. 'address,undefined' (empty = none)")

# SIMD policy. A build targets one fixed instruction set so that a given binary computes the
# same bits on every machine it runs on. The default, x86-64-v2 (SSE4.2, POPCNT), runs on any
# x86-64 CPU made since about 2009; x86-64-v3 (AVX2, FMA) suits recent farms. 'native' ties the
# build to the build machine and is never the default. Because we also compile with
# -ffp-contract=off and without -ffast-math, the choice changes speed, not results (except
# where glibc's libm picks a CPU-specific variant of exp/pow at run time; see README).
set(SUNSHIFT_ARCH "x86-64-v2" CACHE STRING
    "Target ISA passed to -march on x86-64: x86-64, x86-64-v2, x86-64-v3, x86-64-v4 or native")

# Where the shared test photographs live (the project's sibling folder 'shared/photos').
get_filename_component(_sunshift_parent "${CMAKE_CURRENT_SOURCE_DIR}" DIRECTORY)
set(SUNSHIFT_PHOTOS_DIR "${_sunshift_parent}/shared/photos" CACHE PATH
    "Folder of real test photographs (SOURCES.md beside them)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
