# ctest driver: installs the build tree into a scratch prefix, then configures, builds and runs
# the consumer project against it with find_package(pcube CONFIG REQUIRED).
# Inputs: -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
# Only the API is installed: no internal header, no benchmark helper.
file(GLOB_RECURSE installed RELATIVE "${WORK_DIR}/prefix/include" "${WORK_DIR}/prefix/include/*")
set(expected pcube/aligned.h pcube/brick.h pcube/camera.h pcube/filter.h pcube/io.h pcube/kernel.h pcube/kernel_registry.h
    pcube/output_files.h pcube/parallel.h pcube/prefilter.h pcube/render.h pcube/shading.h pcube/status.h pcube/volume.h)
list(SORT installed)
if(NOT installed STREQUAL expected)
  message(FATAL_ERROR "installed headers: ${installed}\nexpected the API only: ${expected}")
endif()
# Every installed header on its own, in one translation unit each.
set(all_headers "")
foreach(header IN LISTS installed)
  string(MAKE_C_IDENTIFIER "${header}" stem)
  file(WRITE "${WORK_DIR}/headers/${stem}.cc" "#include \"${header}\"\n")
  list(APPEND all_headers "${WORK_DIR}/headers/${stem}.cc")
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G Ninja
                "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" -DCMAKE_BUILD_TYPE=Release "-DPCUBE_ALL_HEADERS=${all_headers}"
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
execute_process(COMMAND "${WORK_DIR}/build/consumer" WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer failed: ${rc}")
endif()
if(NOT EXISTS "${WORK_DIR}/isosurface.png")
  message(FATAL_ERROR "the consumer wrote no isosurface.png")
endif()
# The Python module, where it was built: installed beside the library and importable from there.
if(PYTHON)
  file(GLOB module "${WORK_DIR}/prefix/lib/python3/dist-packages/pcube*.so")
  if(NOT module)
    message(FATAL_ERROR "the Python module was not installed into lib/python3/dist-packages")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${WORK_DIR}/prefix/lib/python3/dist-packages" "${PYTHON}" -c
                          "import pcube; f = pcube.Renderer(pcube.read('ml:17')).render(0.5, size=32); assert f.stats['relevant_rays'] > 0"
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "the installed Python module failed: ${rc}")
  endif()
endif()
