# `cmake --install build --prefix P`: the shoal command, the headers and a relocatable package,
# so that `find_package(shoal)` gives shoal::core (the model, the step, the trajectory file) and
# shoal::analysis (the analyses), with their dependencies found again (cmake/shoalConfig.cmake.in).
include(CMakePackageConfigHelpers)

set_target_properties(shoal_core PROPERTIES EXPORT_NAME core)
set_target_properties(shoal_analysis PROPERTIES EXPORT_NAME analysis)
set_target_properties(shoal_neighbours PROPERTIES EXPORT_NAME neighbours)
set_target_properties(shoal_io PROPERTIES EXPORT_NAME io)

set(SHOAL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
install(TARGETS shoal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS shoal_core shoal_analysis shoal_neighbours shoal_io EXPORT shoalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# One folder of shoal's own, so that its kernels/ never meets another project's.
install(DIRECTORY include/shoal kernels DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT shoalTargets NAMESPACE shoal:: DESTINATION ${SHOAL_INSTALL_CMAKEDIR})

# The package must find the very Kokkos the libraries were compiled against (a static library
# built for one Kokkos does not link with another): its version and backends go into the config.
set(SHOAL_KOKKOS_VERSION ${Kokkos_VERSION})
set(SHOAL_KOKKOS_BACKENDS ${SHOAL_REQUIRE_BACKENDS})
configure_package_config_file(cmake/shoalConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/package/shoalConfig.cmake
                              INSTALL_DESTINATION ${SHOAL_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/shoalConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/shoalConfig.cmake
              ${PROJECT_BINARY_DIR}/package/shoalConfigVersion.cmake
        DESTINATION ${SHOAL_INSTALL_CMAKEDIR})
