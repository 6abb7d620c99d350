# Installs headers, the static libraries and a CMake package: find_package(pcube CONFIG REQUIRED)
# then target_link_libraries(app PRIVATE pcube::pcube).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY core/include/pcube parallel/include/pcube simd/include/pcube DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS pcube_simd pcube_core pcube_parallel pcube EXPORT pcubeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET pcube_cli)
  install(TARGETS pcube_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
set(PCUBE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pcube)
install(EXPORT pcubeTargets NAMESPACE pcube:: DESTINATION ${PCUBE_CMAKE_DIR})
configure_package_config_file(cmake/pcubeConfig.cmake.in ${PROJECT_BINARY_DIR}/pcubeConfig.cmake
  INSTALL_DESTINATION ${PCUBE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pcubeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pcubeConfig.cmake ${PROJECT_BINARY_DIR}/pcubeConfigVersion.cmake
  DESTINATION ${PCUBE_CMAKE_DIR})
