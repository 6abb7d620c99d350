# The pcube command-line program.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
add_executable(pcube_cli pcube/main.cc pcube/cli_common.cc pcube/cmd_render.cc pcube/cmd_info.cc pcube/cmd_verify.cc)
set_target_properties(pcube_cli PROPERTIES OUTPUT_NAME pcube)
target_link_libraries(pcube_cli PRIVATE pcube::pcube CLI11::CLI11 nlohmann_json::nlohmann_json)
