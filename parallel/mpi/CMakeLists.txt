# Distributed frames. pcube_bricks: the k-d split, visibility order and composite (no MPI, so
# the tests check them in one process). pcube_mpi_frame: the MPI exchange, built when MPI is
# found (Debian's libopenmpi-dev; tools/setup.sh installs it), with the pcube_mpi program.
add_library(pcube_bricks STATIC src/bricks.cc)
target_include_directories(pcube_bricks PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pcube_bricks PUBLIC pcube_core)

if(PCUBE_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(PCUBE_MPI AND MPI_CXX_FOUND)
  add_library(pcube_mpi_frame STATIC src/mpi_frame.cc)
  target_include_directories(pcube_mpi_frame PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(pcube_mpi_frame PUBLIC pcube_core MPI::MPI_CXX)
  set(PCUBE_HAVE_MPI ON CACHE INTERNAL "pcube_mpi is built")
else()
  set(PCUBE_HAVE_MPI OFF CACHE INTERNAL "pcube_mpi is built")
  if(PCUBE_MPI)
    message(STATUS "MPI not found: pcube_mpi is not built (tools/setup.sh installs libopenmpi-dev)")
  endif()
endif()
