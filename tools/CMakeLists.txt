# The pcube command-line program. Everything but main() is a static library so that the
# command-line fuzzer (tests/fuzz) parses exactly what the program parses.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
add_library(pcube_cli_lib STATIC
  pcube/command_line.cc pcube/cli_common.cc pcube/cmd_render.cc pcube/cmd_info.cc pcube/cmd_verify.cc)
target_include_directories(pcube_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pcube)
target_link_libraries(pcube_cli_lib PUBLIC pcube::pcube CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
add_executable(pcube_cli pcube/main.cc)
set_target_properties(pcube_cli PROPERTIES OUTPUT_NAME pcube)
target_link_libraries(pcube_cli PRIVATE pcube_cli_lib)

option(PCUBE_PYTHON "Build the Python module (when pybind11 is found)" ON)
if(PCUBE_PYTHON)
  add_subdirectory(python)
endif()
