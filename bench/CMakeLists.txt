# pcube_bench: Google Benchmark programs (kernels per pair, whole frames).
find_package(benchmark CONFIG REQUIRED)
# simd_bench.cc: Highway code only the benchmark runs (the FMA peak loop, the losing K layout).
find_package(hwy CONFIG REQUIRED)
add_executable(pcube_bench pcube_bench.cc simd_bench.cc)
target_include_directories(pcube_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcube_bench PRIVATE pcube::pcube benchmark::benchmark hwy::hwy)
# Default location of the shared real volumes (overridable at run time with PCUBE_DATA).
target_compile_definitions(pcube_bench PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_sweep: run time against error (a plain program: one CSV line per setting, progress on stderr).
add_executable(pcube_sweep pcube_sweep.cc)
target_link_libraries(pcube_sweep PRIVATE pcube::pcube)
target_compile_definitions(pcube_sweep PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_numerics: float error of every stage against double (the tables of docs/numerics.md).
add_executable(pcube_numerics pcube_numerics.cc)
target_link_libraries(pcube_numerics PRIVATE pcube::pcube)
target_compile_definitions(pcube_numerics PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_resampled: the filters on every other voxel of the CT head against the full head's surface.
add_executable(pcube_resampled pcube_resampled.cc)
target_link_libraries(pcube_resampled PRIVATE pcube::pcube)
target_compile_definitions(pcube_resampled PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# The peers pcube is compared with (bench/peers/peers.py, bench/PEERS.md), built only where
# their Debian packages are installed (`tools/setup.sh --peers`): VolPack's shear-warp and
# Embree 3 ray tracing a Flying Edges mesh. Neither is linked into pcube.
find_library(PCUBE_VOLPACK_LIBRARY volpack)
find_path(PCUBE_VOLPACK_INCLUDE volpack.h)
if(PCUBE_VOLPACK_LIBRARY AND PCUBE_VOLPACK_INCLUDE)
  enable_language(C)
  add_executable(pcube_peer_volpack peers/volpack_frame.c)
  target_include_directories(pcube_peer_volpack PRIVATE ${PCUBE_VOLPACK_INCLUDE})
  target_link_libraries(pcube_peer_volpack PRIVATE ${PCUBE_VOLPACK_LIBRARY} m)
endif()
find_package(embree 3 CONFIG QUIET)
if(embree_FOUND)
  find_package(Threads REQUIRED)
  add_executable(pcube_peer_embree peers/embree_frame.cc)
  target_link_libraries(pcube_peer_embree PRIVATE embree Threads::Threads)
endif()

# pcube_frame_instructions: frames with core alone, for bench/instruction_counts.py (callgrind).
add_executable(pcube_frame_instructions frame_instructions.cc)
target_link_libraries(pcube_frame_instructions PRIVATE pcube::core)
