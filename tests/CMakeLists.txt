# One GoogleTest binary with every *_test.cpp of this folder; ctest runs each test case in
# its own process (gtest_discover_tests), which the SystemC tests need.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(rtsim_tests ${_tests} test_support.cpp)
target_link_libraries(rtsim_tests PRIVATE rtsim_embree)
target_link_libraries(rtsim_tests PRIVATE rtsim_sim GTest::gtest GTest::gtest_main)
target_include_directories(rtsim_tests PRIVATE ${EMBREE_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rtsim_tests PRIVATE
  RTSIM_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes"
  RTSIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  RTSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RTSIM_BINARY="$<TARGET_FILE:rtsim>")
include(GoogleTest)
# Test suites whose name starts with "Long" (LongKdTree.*, or AllScenes/LongEmbreeCompare.*) get the label "long" and are
# left out of the default run; run them with: ctest --preset long
gtest_discover_tests(rtsim_tests TEST_FILTER "-Long*:*/Long*" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
gtest_discover_tests(rtsim_tests TEST_FILTER "Long*:*/Long*" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 3600 LABELS long ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
