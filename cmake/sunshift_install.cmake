# Installation: the CLI, the public headers and an exported CMake package, so that other
# tools can use find_package(sunshift) and link sunshift::sunshift.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SUNSHIFT_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/sunshift")

install(TARGETS sunshift_lib EXPORT sunshiftTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS sunshift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/sunshift"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_BINARY_DIR}/include/sunshift/version.h"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sunshift)
install(EXPORT sunshiftTargets NAMESPACE sunshift:: DESTINATION ${SUNSHIFT_CMAKE_DIR})

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/sunshiftConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/sunshiftConfig.cmake" INSTALL_DESTINATION ${SUNSHIFT_CMAKE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/sunshiftConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/sunshiftConfig.cmake"
              "${PROJECT_BINARY_DIR}/sunshiftConfigVersion.cmake"
        DESTINATION ${SUNSHIFT_CMAKE_DIR})
