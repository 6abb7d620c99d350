# The Python module `pcube` (pybind11, Debian's pybind11-dev and python3-dev), built into
# build/<preset>/python so that PYTHONPATH=build/<preset>/python imports it, and installed
# beside the library. Left out, with a message, when pybind11 or Python's headers are missing.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, whose python3-numpy the module uses (not a pyenv one on PATH)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python module is left out (tools/setup.sh installs pybind11-dev)")
  return()
endif()
pybind11_add_module(pcube_python pcube_module.cc)
set_target_properties(pcube_python PROPERTIES OUTPUT_NAME pcube LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(pcube_python PRIVATE pcube_cli_lib)
target_compile_definitions(pcube_python PRIVATE PCUBE_VERSION="${PROJECT_VERSION}")
# Where Debian's python3 looks below a prefix (not the multiarch library folder).
set(PCUBE_PYTHON_DIR lib/python3/dist-packages CACHE STRING "where cmake --install puts the Python module")
install(TARGETS pcube_python LIBRARY DESTINATION ${PCUBE_PYTHON_DIR})
set(PCUBE_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set(PCUBE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
