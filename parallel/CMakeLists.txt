# pcube_parallel: oneTBB scheduling of image tiles.
# PCUBE_PARALLEL_BACKEND=threads runs tiles on std::threads instead of oneTBB (the tsan preset:
# Debian's libtbb is not instrumented, so TSan could not see its synchronization).
set(PCUBE_PARALLEL_BACKEND "tbb" CACHE STRING "tile scheduler: tbb or threads")
add_library(pcube_parallel STATIC src/tbb_executor.cc src/thread_executor.cc)
if(PCUBE_PARALLEL_BACKEND STREQUAL "threads")
  target_compile_definitions(pcube_parallel PRIVATE PCUBE_THREADS_BACKEND)
  find_package(Threads REQUIRED)
  target_link_libraries(pcube_parallel PRIVATE Threads::Threads)
endif()
add_library(pcube::parallel ALIAS pcube_parallel)
set_target_properties(pcube_parallel PROPERTIES EXPORT_NAME parallel)
target_include_directories(pcube_parallel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pcube_parallel PUBLIC pcube_core PRIVATE TBB::tbb)
add_subdirectory(mpi)
