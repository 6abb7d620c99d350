# pcube_bench: Google Benchmark programs (kernels per pair, whole frames).
find_package(benchmark CONFIG REQUIRED)
add_executable(pcube_bench pcube_bench.cc)
target_link_libraries(pcube_bench PRIVATE pcube::pcube benchmark::benchmark)
# Default location of the shared real volumes (overridable at run time with PCUBE_DATA).
target_compile_definitions(pcube_bench PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
