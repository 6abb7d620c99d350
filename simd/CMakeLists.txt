# pcube_simd: Highway kernels behind core's kernel interface, every target (foreach_target.h)
# with run-time dispatch, and the registry that makes kernels by name (pcube/kernel_registry.h).
find_package(hwy CONFIG REQUIRED)
add_library(pcube_simd STATIC cube_kernel.cc pixel_shading.cc kernel_registry.cc)
# The shading's colours are the scalar reference's bit for bit only without fused multiply-adds
# (pixel_shading.cc); the option is kept per function through link-time optimization.
set_source_files_properties(pixel_shading.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(pcube::simd ALIAS pcube_simd)
set_target_properties(pcube_simd PROPERTIES EXPORT_NAME simd)
# include/: the installed API (kernel_registry.h); internal/: the per-target kernels, for the
# tests and benchmarks of this build only.
target_include_directories(pcube_simd
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pcube_simd PUBLIC cxx_std_20)
target_link_libraries(pcube_simd PUBLIC pcube_core PRIVATE hwy::hwy)
