# The CMake package (find_package(sarbench)) and the Debian packages (cpack -G DEB).
include(CMakePackageConfigHelpers)
set(SARBENCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sarbench)

install(EXPORT sarbench-targets NAMESPACE sarbench:: DESTINATION ${SARBENCH_CMAKE_DIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sarbench-config.cmake.in
                              ${PROJECT_BINARY_DIR}/sarbench-config.cmake INSTALL_DESTINATION ${SARBENCH_CMAKE_DIR})
# 0.x: minor versions may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sarbench-config-version.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sarbench-config.cmake ${PROJECT_BINARY_DIR}/sarbench-config-version.cmake
        DESTINATION ${SARBENCH_CMAKE_DIR} COMPONENT development)

# Two packages, as Debian splits a tool from its headers:
#   sarbench      the executable and the plotting script; Depends computed from the binary (dpkg-shlibdeps)
#   sarbench-dev  the static libraries, headers and CMake package; Depends on the -dev packages it finds
set(CPACK_PACKAGE_NAME sarbench)
set(CPACK_PACKAGE_VENDOR "sarbench")
set(CPACK_PACKAGE_CONTACT "sarbench maintainers <sarbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME sarbench)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3-matplotlib, opencv-data")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "Benchmarks for the autonomy stack of a search-and-rescue UAV: planners, an EGO-style optimizer, missions, detector metrics")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME sarbench-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "libeigen3-dev, libopen3d-dev, libopencv-dev, nlohmann-json3-dev, libtbb-dev, libompl-dev, libsqlite3-dev, libpugixml-dev, libsimdjson-dev, libyaml-cpp-dev")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION "sarbench's libraries, headers and CMake package (find_package(sarbench))")
include(CPack)
