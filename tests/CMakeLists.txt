# GoogleTest suite (ctest). Test executables land in build/<preset>/bin like every other.
find_package(GTest CONFIG REQUIRED)
find_package(PNG REQUIRED)  # the tests decode what pcube encodes (test_util.h DecodePng)
include(GoogleTest)

add_executable(pcube_tests
  test_util.cc filter_test.cc ray_polynomial_test.cc octree_test.cc render_test.cc io_test.cc data_test.cc
  simd_test.cc exact_roots_test.cc prefilter_test.cc numerics_test.cc allocation_test.cc leaf_block_test.cc camera_test.cc ray_march_test.cc
  brick_rays_test.cc
  scan_formats_test.cc bricks_test.cc leaf_verdicts_test.cc)
target_link_libraries(pcube_tests PRIVATE pcube::pcube pcube_bricks GTest::gtest_main ZLIB::ZLIB PNG::PNG)
# scan_formats_test.cc writes DICOM series with GDCM and NIfTI headers with nifti1.h.
target_include_directories(pcube_tests PRIVATE ${PCUBE_GDCM_INCLUDE} ${PCUBE_NIFTI_INCLUDE}/nifti)
target_link_libraries(pcube_tests PRIVATE ${PCUBE_GDCM_LIBRARIES})
# leaf_block_test.cc and brick_rays_test.cc test stages internal to the renderer (core/src).
target_include_directories(pcube_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(pcube_tests PRIVATE PCUBE_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                                               PCUBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(pcube_tests DISCOVERY_TIMEOUT 60)

# core alone: links without Highway (simd/) or oneTBB (parallel/).
add_executable(pcube_core_only_tests core_only_test.cc)
target_link_libraries(pcube_core_only_tests PRIVATE pcube_core GTest::gtest_main)
gtest_discover_tests(pcube_core_only_tests DISCOVERY_TIMEOUT 60)

# The command-line program, run as a user would.
find_package(nlohmann_json CONFIG REQUIRED)
add_executable(pcube_cli_tests cli_test.cc cli_adversarial_test.cc cli_parse_test.cc golden_frames_test.cc view_server_test.cc
  test_util.cc)
target_link_libraries(pcube_cli_tests PRIVATE pcube_cli_lib GTest::gtest_main nlohmann_json::nlohmann_json PNG::PNG PkgConfig::HTTPLIB)
target_compile_definitions(pcube_cli_tests PRIVATE PCUBE_CLI="$<TARGET_FILE:pcube_cli>")
add_dependencies(pcube_cli_tests pcube_cli)
gtest_discover_tests(pcube_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# find_package(pcube) from an installed tree works for an outside project.
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work "-DPYTHON=$<$<TARGET_EXISTS:pcube_python>:${PCUBE_PYTHON_EXECUTABLE}>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)

# Fuzz targets: the kept corpus and crashers replayed as tests (libFuzzer programs with PCUBE_FUZZ).
if(TARGET pcube_cli_lib)
  add_subdirectory(fuzz)
endif()

# tools/results_table.py (bench JSON → bench/RESULTS.md) against a bench file with known numbers.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME results_table_script COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/results_table_test.py)
  # bench/instruction_counts.py's reading of callgrind_annotate reports (no Valgrind needed).
  add_test(NAME instruction_counts_script COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/instruction_counts_test.py)
else()
  message(WARNING "python3 not found: the results_table_script test is left out (tools/setup.sh installs python3)")
endif()

# Every C++ file formatted as .clang-format says (Debian's clang-format 14; tools/setup.sh installs it).
find_program(PCUBE_CLANG_FORMAT NAMES clang-format clang-format-14)
add_test(NAME format
  COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${PCUBE_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)

# The Python module's pytest suite (tools/python/tests), on Debian's python3 with the module
# from this build, where the module was built.
if(TARGET pcube_python)
  add_test(NAME python_module COMMAND ${PCUBE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tools/python/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PCUBE_PYTHON_MODULE_DIR};PCUBE_BIN=$<TARGET_FILE:pcube_cli>;MPLBACKEND=Agg")
endif()

# The viewer's page in a real headless browser (tools/view/tests): Debian's chromium,
# chromium-driver and python3-selenium, which tools/setup.sh installs.
find_program(PCUBE_CHROMIUM NAMES chromium)
find_program(PCUBE_CHROMEDRIVER NAMES chromedriver)
set(view_python /usr/bin/python3)
execute_process(COMMAND ${view_python} -c "import selenium, pytest" RESULT_VARIABLE selenium_missing OUTPUT_QUIET ERROR_QUIET)
if(PCUBE_CHROMIUM AND PCUBE_CHROMEDRIVER AND selenium_missing EQUAL 0)
  add_test(NAME view_page COMMAND ${view_python} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tools/view/tests)
  set_tests_properties(view_page PROPERTIES TIMEOUT 300 PROCESSORS 2 ENVIRONMENT "PCUBE_BIN=$<TARGET_FILE:pcube_cli>")
else()
  message(WARNING "chromium, chromedriver or python3-selenium missing: the view_page browser test is left out "
                  "(tools/setup.sh installs them)")
endif()

# pcube_mpi (when MPI is found): its images and AOVs for 1, 2, 3, 4 and 8 ranks byte for byte
# pcube render's, views along and between the axes; and its refusals (tests/mpi/).
if(TARGET pcube_mpi)
  set(mpi_data ${PROJECT_SOURCE_DIR}/../shared/data)
  set(mpi_scenes
      "head|${mpi_data}/unc-cthead-paperlike/unc-cthead-paperlike.nrrd|--iso 40 --size 256|--dir 0,1,0 --up 0,0,-1|--dir 1,1,0.5 --up 0,0,-1"
      "brain|${mpi_data}/unc-mrbrain/unc-mrbrain.nrrd|--iso 1400 --size 256|--dir 1,0,0 --up 0,-1,0|--dir 1,-1,1 --up 0,-1,0"
      "head_raw|raw:${mpi_data}/unc-cthead-paperlike/unc-cthead-paperlike.nrrd|--iso 90 --size 192|--dir 0,1,0.2 --up 0,0,-1"
      "ml|ml:41|--size 192|--dir 0,0,1 --up 0,1,0|--dir 1,2,3|--dir 1,1,0 --walk rays --leaf 1"
      "blocks|blocks:48|--size 160 --precision double|--dir 0,1,0|--dir -1,1,-2 --camera perspective|--dir 1,1,1 --filter trilinear")
  foreach(scene IN LISTS mpi_scenes)
    string(REPLACE "|" ";" fields "${scene}")
    list(POP_FRONT fields name input common)
    separate_arguments(common_args UNIX_COMMAND "${common}")
    add_test(NAME mpi_same_image_${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/same_image.sh $<TARGET_FILE:pcube_cli> $<TARGET_FILE:pcube_mpi>
              ${CMAKE_CURRENT_BINARY_DIR}/mpi-${name} ${input} ${fields} -- ${common_args})
    set_tests_properties(mpi_same_image_${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 PROCESSORS 2 RUN_SERIAL ON)
  endforeach()
  add_test(NAME mpi_failures COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/failures.sh $<TARGET_FILE:pcube_mpi> ${CMAKE_CURRENT_BINARY_DIR}/mpi-failures)
  set_tests_properties(mpi_failures PROPERTIES TIMEOUT 300 RUN_SERIAL ON)
endif()
