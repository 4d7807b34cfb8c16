# Example programs built in-tree. examples/consumer is a separate project built against an
# installed sunshift (tests/install/consumer_test.cmake).
add_executable(sunshift_example_meter consumer/main.cpp)
target_link_libraries(sunshift_example_meter PRIVATE sunshift::sunshift)
sunshift_target_flags(sunshift_example_meter)
