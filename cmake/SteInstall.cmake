# Installs the static library, headers and a CMake package so that
#   find_package(ste) + target_link_libraries(x ste::ste)   # and ste::plots for the PNG plots
# (ste::services and ste::cli: the tools' runs and their command lines)
# works from another project.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS ste ${STE_COMPONENTS} ste_plots ste_services ste_cli EXPORT steTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ste DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/data/aircraft.csv ${PROJECT_SOURCE_DIR}/data/engines.csv
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ste)
install(EXPORT steTargets NAMESPACE ste:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ste)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/steConfig.cmake.in
  ${PROJECT_BINARY_DIR}/steConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ste)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/steConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/steConfig.cmake ${PROJECT_BINARY_DIR}/steConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ste)
