# sunshift: move the sun in a landscape photograph and relight it (CPU, TBB).
# Options live in cmake/sunshift_options.cmake, warnings and the SIMD policy in
# cmake/sunshift_warnings.cmake; this file only wires the parts together.
cmake_minimum_required(VERSION 3.25)
project(sunshift VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Relight a landscape photograph by moving the sun")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(sunshift_options)
include(sunshift_warnings)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn highgui videoio)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

include(GNUInstallDirs)
add_subdirectory(src)

if(SUNSHIFT_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(SUNSHIFT_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(SUNSHIFT_BUILD_EXAMPLES)
    add_subdirectory(examples)
    add_subdirectory(tools)
endif()

include(sunshift_install)
