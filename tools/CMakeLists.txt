# The pcube command-line program. Everything but main() is a static library so that the
# command-line fuzzer (tests/fuzz) parses exactly what the program parses.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# cpp-httplib (Debian's libcpp-httplib-dev: a compiled library, found by pkg-config) serves
# `pcube view`'s page and frames.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
# The viewer's page, compiled in (tools/view/embed_page.cmake).
set(page_files ${CMAKE_CURRENT_SOURCE_DIR}/view/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/view/page/viewer.js
               ${CMAKE_CURRENT_SOURCE_DIR}/view/page/viewer.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view_page.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/view_page.cc -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/view/page -P
          ${CMAKE_CURRENT_SOURCE_DIR}/view/embed_page.cmake
  DEPENDS ${page_files} ${CMAKE_CURRENT_SOURCE_DIR}/view/embed_page.cmake
  COMMENT "Embedding the viewer's page")
add_library(pcube_cli_lib STATIC
  pcube/command_line.cc pcube/cli_common.cc pcube/cmd_render.cc pcube/cmd_info.cc pcube/cmd_verify.cc pcube/option_list.cc
  view/cmd_view.cc view/frame_request.cc view/view_server.cc ${CMAKE_CURRENT_BINARY_DIR}/view_page.cc)
target_include_directories(pcube_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pcube ${CMAKE_CURRENT_SOURCE_DIR}/view)
target_link_libraries(pcube_cli_lib PUBLIC pcube::pcube CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
add_executable(pcube_cli pcube/main.cc)
set_target_properties(pcube_cli PROPERTIES OUTPUT_NAME pcube)
target_link_libraries(pcube_cli PRIVATE pcube_cli_lib)

# pcube_mpi: distributed frames over MPI (parallel/mpi), when MPI is found.
if(PCUBE_HAVE_MPI)
  add_executable(pcube_mpi pcube_mpi/main.cc)
  target_link_libraries(pcube_mpi PRIVATE pcube_cli_lib pcube_bricks pcube_mpi_frame nlohmann_json::nlohmann_json)
endif()

option(PCUBE_PYTHON "Build the Python module (when pybind11 is found)" ON)
if(PCUBE_PYTHON)
  add_subdirectory(python)
endif()
