# pcube_parallel: oneTBB scheduling of image tiles.
add_library(pcube_parallel STATIC src/tbb_executor.cc)
add_library(pcube::parallel ALIAS pcube_parallel)
set_target_properties(pcube_parallel PROPERTIES EXPORT_NAME parallel)
target_include_directories(pcube_parallel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pcube_parallel PUBLIC pcube_core PRIVATE TBB::tbb)
