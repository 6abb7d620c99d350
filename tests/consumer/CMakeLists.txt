# A tiny outside project that uses the installed pcube package (see tests/consumer/run.cmake):
# the README's example, and one file that includes every installed header (each must compile on
# its own, with nothing from the build tree).
cmake_minimum_required(VERSION 3.25)
project(pcube_consumer LANGUAGES CXX)
find_package(pcube CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE pcube::pcube)
if(PCUBE_ALL_HEADERS)
  add_library(all_headers OBJECT ${PCUBE_ALL_HEADERS})
  target_link_libraries(all_headers PRIVATE pcube::pcube)
endif()
