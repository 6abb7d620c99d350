# A tiny outside project that uses the installed pcube package (see tests/consumer/run.cmake).
cmake_minimum_required(VERSION 3.25)
project(pcube_consumer LANGUAGES CXX)
find_package(pcube CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE pcube::pcube)
