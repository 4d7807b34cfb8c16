# The sunshift library (one static library, by pipeline stage) and the thin CLI.
find_package(Git QUIET)
set(SUNSHIFT_GIT_REVISION "")
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
    execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
                    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                    OUTPUT_VARIABLE SUNSHIFT_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                    ERROR_QUIET)
endif()
configure_file("${PROJECT_SOURCE_DIR}/include/sunshift/version.h.in"
               "${PROJECT_BINARY_DIR}/include/sunshift/version.h" @ONLY)

add_library(sunshift_lib STATIC
    analysis/analyze.cpp
    analysis/bundle.cpp
    analysis/cells.cpp
    analysis/clouds.cpp
    analysis/cloud_texture.cpp
    analysis/cloud_shade.cpp
    analysis/depth.cpp
    analysis/evaluate.cpp
    analysis/flare_ghosts.cpp
    analysis/display.cpp
    analysis/horizon.cpp
    analysis/sky_border.cpp
    analysis/sky_extend.cpp
    analysis/sky_path.cpp
    analysis/haze_band.cpp
    analysis/land_band.cpp
    analysis/sky_mask.cpp
    analysis/sun.cpp
    analysis/sun_radiance.cpp
    atmosphere/cache.cpp
    atmosphere/luts.cpp
    atmosphere/model.cpp
    atmosphere/reference.cpp
    atmosphere/render.cpp
    atmosphere/settings.cpp
    atmosphere/sky.cpp
    atmosphere/spectral_data.cpp
    atmosphere/spectrum.cpp
    clouds/march.cpp
    clouds/noise.cpp
    clouds/noise_cache.cpp
    clouds/volume.cpp
    core/allocator.cpp
    core/camera.cpp
    core/color.cpp
    core/exec.cpp
    core/image.cpp
    core/quadratic_fit.cpp
    core/stats.cpp
    core/status.cpp
    core/timer.cpp
    edit/renderer.cpp
    edit/session.cpp
    edit/upsample.cpp
    imaging/filters.cpp
    imaging/pyramid.cpp
    lighting/cloud_shadow.cpp
    lighting/flare.cpp
    lighting/settings.cpp
    lighting/shadow_map.cpp
    io/atomic_file.cpp
    io/cache_fill.cpp
    io/file_lock.cpp
    io/image_info.cpp
    io/image_read.cpp
    io/image_write.cpp
    io/stream_check.cpp
    io/video.cpp
    io/settings.cpp
    post/convert.cpp
    post/exposure.cpp
    post/tonemap.cpp
    sequence/frame_writer.cpp
    sequence/frames.cpp
    sequence/path.cpp
    sun/heading.cpp
    sun/spa.cpp
    # The relit frame: the per-photo plan, then the passes in the order relight() runs them.
    render/plan/clouds.cpp
    render/plan/lighting.cpp
    render/plan/plan.cpp
    render/plan/sun_guess.cpp
    render/plan/transfer.cpp
    render/relight.cpp
    render/passes/sun_placement.cpp
    render/passes/sky_render.cpp
    render/passes/transfer.cpp
    render/passes/clouds.cpp
    render/passes/shadows.cpp
    render/passes/sun_disc.cpp
    render/passes/sky_layer.cpp
    render/passes/shafts.cpp
    render/passes/aerial.cpp
    render/passes/foreground.cpp
    render/passes/blend.cpp
    render/passes/composite.cpp
    render/passes/tone_map.cpp
    render/passes/glare.cpp
    render/passes/flare.cpp
    render/passes/monochrome.cpp
)
add_library(sunshift::sunshift ALIAS sunshift_lib)
set_target_properties(sunshift_lib PROPERTIES OUTPUT_NAME sunshift EXPORT_NAME sunshift
                                              POSITION_INDEPENDENT_CODE ON)
target_include_directories(sunshift_lib
    PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
           "$<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>"
           "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
    PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(sunshift_lib PUBLIC cxx_std_20)
target_link_libraries(sunshift_lib
    PUBLIC TBB::tbb glm::glm
    PRIVATE OpenImageIO::OpenImageIO OpenEXR::OpenEXR opencv_core opencv_imgproc opencv_dnn opencv_videoio nlohmann_json::nlohmann_json)
sunshift_target_flags(sunshift_lib)

add_executable(sunshift
    cli/args.cpp
    cli/cmd_analyze.cpp
    cli/analysis_options.cpp
    cli/atmosphere_options.cpp
    cli/cloud_options.cpp
    cli/lighting_options.cpp
    cli/cmd_precompute.cpp
    cli/cmd_render.cpp
    cli/cmd_sky.cpp
    cli/cmd_sun.cpp
    cli/cmd_sequence.cpp
    cli/cmd_convert.cpp
    cli/cmd_edit.cpp
    cli/cmd_evaluate.cpp
    cli/cmd_info.cpp
    cli/cmd_passes.cpp
    cli/main.cpp
)
# highgui (Debian's is built with Qt 5: trackbars, status bar) only for `sunshift edit`.
target_link_libraries(sunshift PRIVATE sunshift::sunshift CLI11::CLI11 opencv_core opencv_highgui
                                       nlohmann_json::nlohmann_json)
sunshift_target_flags(sunshift)
