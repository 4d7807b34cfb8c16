# Tools for the project's developers (not installed): sunshift_truth makes hand-checked
# ground-truth masks from recipes (tests/data/groundtruth/clouds/recipes).
add_executable(sunshift_truth truth/main.cpp)
target_link_libraries(sunshift_truth PRIVATE OpenImageIO::OpenImageIO)
sunshift_target_flags(sunshift_truth)
