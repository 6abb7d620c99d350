# GoogleTest suite (ctest). Test executables land in build/<preset>/bin like every other.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

add_executable(pcube_tests
  test_util.cc filter_test.cc ray_polynomial_test.cc octree_test.cc render_test.cc io_test.cc)
target_link_libraries(pcube_tests PRIVATE pcube::pcube GTest::gtest_main ZLIB::ZLIB)
gtest_discover_tests(pcube_tests DISCOVERY_TIMEOUT 60)
