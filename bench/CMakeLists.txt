# pcube_bench: Google Benchmark programs (kernels per pair, whole frames).
find_package(benchmark CONFIG REQUIRED)
add_executable(pcube_bench pcube_bench.cc)
target_link_libraries(pcube_bench PRIVATE pcube::pcube benchmark::benchmark)
# Default location of the shared real volumes (overridable at run time with PCUBE_DATA).
target_compile_definitions(pcube_bench PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_sweep: run time against error (a plain program: one CSV line per setting, progress on stderr).
add_executable(pcube_sweep pcube_sweep.cc)
target_link_libraries(pcube_sweep PRIVATE pcube::pcube)
target_compile_definitions(pcube_sweep PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_numerics: float error of every stage against double (the tables of core/NUMERICS.md).
add_executable(pcube_numerics pcube_numerics.cc)
target_link_libraries(pcube_numerics PRIVATE pcube::pcube)
target_compile_definitions(pcube_numerics PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# pcube_resampled: the filters on every other voxel of the CT head against the full head's surface.
add_executable(pcube_resampled pcube_resampled.cc)
target_link_libraries(pcube_resampled PRIVATE pcube::pcube)
target_compile_definitions(pcube_resampled PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
