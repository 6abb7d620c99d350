# ctest driver of the formatting check: every C++ file of the tree must be what clang-format
# makes of it with the repository's .clang-format (fix with: clang-format -i FILE).
# Inputs: -DCLANG_FORMAT=... -DSOURCE_DIR=...
if(NOT CLANG_FORMAT)
  message(FATAL_ERROR "clang-format not found: install it (tools/setup.sh does) to run the formatting check")
endif()
set(files "")
foreach(dir core simd parallel tools bench tests)
  file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/*.cc" "${SOURCE_DIR}/${dir}/*.h")
  list(APPEND files ${found})
endforeach()
list(FILTER files EXCLUDE REGEX "/tests/fuzz/(corpus|crashers)/")
execute_process(COMMAND "${CLANG_FORMAT}" --style=file --dry-run --Werror ${files}
                WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc ERROR_VARIABLE out)
if(rc)
  message(FATAL_ERROR "not formatted as .clang-format says (clang-format -i the files named):\n${out}")
endif()
list(LENGTH files count)
message(STATUS "${count} files formatted as .clang-format says")
