# A separate project that uses an installed sunshift through find_package, as another tool
# would. Build it with -DCMAKE_PREFIX_PATH=<sunshift install prefix>.
cmake_minimum_required(VERSION 3.25)
project(sunshift_consumer LANGUAGES CXX)
find_package(sunshift 0.1 CONFIG REQUIRED)
add_executable(sunshift_consumer main.cpp)
target_link_libraries(sunshift_consumer PRIVATE sunshift::sunshift)
