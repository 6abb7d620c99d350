# pcube_core: data types, filter math, scalar reference kernel, octree, camera, file formats.
add_library(pcube_core STATIC
  src/volume.cc src/filter.cc src/kernel_scalar.cc src/exact_roots.cc src/camera.cc src/octree.cc src/leaf_block.cc src/brick_net_ranges.cc
  src/quantization.cc src/shading.cc src/frame_walk.cc src/ray_march.cc src/pair_batching.cc src/crossing.cc src/hit_writing.cc src/ray_clipping.cc src/render.cc src/brick.cc src/prefilter.cc
  src/io_common.cc src/read_nrrd.cc src/read_metaimage.cc src/read_nifti.cc src/read_dicom.cc src/builtin.cc src/write.cc src/output_files.cc)
add_library(pcube::core ALIAS pcube_core)
set_target_properties(pcube_core PROPERTIES EXPORT_NAME core OUTPUT_NAME pcube_core)
# include/: the installed API. internal/ (pcube/internal/...): headers shared inside this build
# (simd, tools, tests, bench) and never installed.
target_include_directories(pcube_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pcube_core PUBLIC cxx_std_20)
# core builds without Highway: its renderer is handed its kernels (pcube/kernel.h, Kernels).
target_link_libraries(pcube_core PRIVATE ZLIB::ZLIB PNG::PNG)
# NIfTI (Debian's libnifti2-dev: nifticlib's nifti2_io reads NIfTI-1 and -2; its CMake package
# names files that Debian does not ship, so the library is found directly) and DICOM (GDCM,
# libgdcm-dev: gdcmMSFF decodes the compressed transfer syntaxes).
find_path(PCUBE_NIFTI_INCLUDE nifti/nifti2_io.h REQUIRED)
find_library(PCUBE_NIFTI2 nifti2 REQUIRED)
find_library(PCUBE_ZNZ znz REQUIRED)
find_path(PCUBE_GDCM_INCLUDE gdcmImageReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
find_library(PCUBE_GDCM_MSFF gdcmMSFF REQUIRED)
foreach(lib gdcmDSED gdcmCommon gdcmDICT gdcmIOD)
  find_library(PCUBE_${lib} ${lib} REQUIRED)
  list(APPEND pcube_gdcm_libs ${PCUBE_${lib}})
endforeach()
target_include_directories(pcube_core PRIVATE ${PCUBE_NIFTI_INCLUDE}/nifti ${PCUBE_GDCM_INCLUDE})  # nifti2_io.h includes <znzlib.h>
target_link_libraries(pcube_core PRIVATE ${PCUBE_NIFTI2} ${PCUBE_ZNZ} ${PCUBE_GDCM_MSFF} ${pcube_gdcm_libs})
set(PCUBE_GDCM_LIBRARIES ${PCUBE_GDCM_MSFF} ${pcube_gdcm_libs} CACHE INTERNAL "GDCM's libraries (the tests write DICOM with them)")
