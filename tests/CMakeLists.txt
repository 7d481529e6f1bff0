# One GoogleTest binary with every *_test.cpp of the folders below (they mirror the source
# folders: tests/<folder>/; tests that run the rtsim program are in tests/cli/; testbenches
# and helpers in tests/support/). ctest runs each test case in its own process
# (gtest_discover_tests), which the SystemC tests need.
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(rtsim_tests ${_tests} support/test_support.cpp)
target_link_libraries(rtsim_tests PRIVATE rtsim_embree)
target_link_libraries(rtsim_tests PRIVATE ${RTSIM_LIBRARIES} GTest::gtest GTest::gtest_main)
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
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1;RTSIM_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
gtest_discover_tests(rtsim_tests TEST_FILTER "Long*:*/Long*" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 3600 LABELS long ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1;RTSIM_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")

# The layers (layers.json): the tree passes the include check, and the check refuses an
# upward include planted in a copy of the tree (tests/scripts/check_layers_test.py).
add_test(NAME Layers.TreePasses
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_layers.py
                 --root ${CMAKE_SOURCE_DIR})
add_test(NAME Layers.CheckRefusesUpwardIncludes
         COMMAND ${Python3_EXECUTABLE} -m unittest -v check_layers_test
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set_tests_properties(Layers.CheckRefusesUpwardIncludes PROPERTIES
                     ENVIRONMENT "RTSIM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# The sample design study (bench/sample_design) on a real frame of known tile costs.
add_test(NAME Bench.SampleDesign
         COMMAND ${Python3_EXECUTABLE} -m unittest -v sample_design_test
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set_tests_properties(Bench.SampleDesign PROPERTIES TIMEOUT 300 ENVIRONMENT
  "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1;RTSIM_BINARY=$<TARGET_FILE:rtsim>;SAMPLE_DESIGN_BINARY=$<TARGET_FILE:sample_design>;RTSIM_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")

# The regression corpus (tests/regression/): every recorded figure and image unchanged.
# The AVX2 packet kernel's object keeps AVX2 to its own functions (scripts/check_isa.py).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME Isa.Avx2KernelKeepsToItself
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_isa.py
                   --only tracer_packets_avx2 --allow Avx2Lanes --allow tracePacketAvx2
                   "$<TARGET_OBJECTS:rtsim_golden>")
endif()
add_test(NAME Regression.CorpusIdentical
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/regression.py check
                 ${CMAKE_CURRENT_SOURCE_DIR}/regression/corpus --rtsim $<TARGET_FILE:rtsim>)
set_tests_properties(Regression.CorpusIdentical PROPERTIES TIMEOUT 900)

# Fuzz regressions (fuzz/): every folder tests/data/fuzz/TARGET holds inputs for that fuzz
# target (each reproducer a fuzzing run found, and hand-made edge cases); the default tier
# feeds them to the same fuzzOne through rtsim_fuzz_replay. Fuzz.EveryTargetHasInputs holds
# the folders to the program's target list.
file(GLOB _fuzz_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz/*)
foreach(_dir ${_fuzz_dirs})
  if(IS_DIRECTORY ${_dir})
    get_filename_component(_target ${_dir} NAME)
    add_test(NAME Fuzz.Regression.${_target} COMMAND rtsim_fuzz_replay ${_target} ${_dir})
    set_tests_properties(Fuzz.Regression.${_target} PROPERTIES TIMEOUT 300
                         ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
  endif()
endforeach()
add_test(NAME Fuzz.EveryTargetHasInputs
         COMMAND bash -c "for t in $(\"$<TARGET_FILE:rtsim_fuzz_replay>\" --list | cut -f1); do test -d \"${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz/$t\" || { echo \"no tests/data/fuzz/$t\"; exit 1; }; done")
