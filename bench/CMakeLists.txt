# sunshift_bench: Google Benchmark, one binary, <stage>_bench.cpp per stage.
find_package(benchmark CONFIG REQUIRED)
add_executable(sunshift_bench
    main.cpp
    analysis_bench.cpp
    atmosphere_bench.cpp
    clouds_bench.cpp
    core_bench.cpp
    io_bench.cpp
    lighting_bench.cpp
    render_bench.cpp
)
target_link_libraries(sunshift_bench PRIVATE sunshift::sunshift benchmark::benchmark)
target_compile_definitions(sunshift_bench PRIVATE
    SUNSHIFT_BENCH_PHOTO="${PROJECT_SOURCE_DIR}/examples/photos/sunset_sun_low_mountains.jpg"
    SUNSHIFT_BENCH_CLOUDY_PHOTO="${PROJECT_SOURCE_DIR}/tests/data/photos/cumulus_sea_palm_island_01.png")
sunshift_target_flags(sunshift_bench)
