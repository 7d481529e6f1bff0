# Fuzz targets (fuzz_target.h): one file per format in targets/, shared helpers, and two
# programs over them: rtsim_fuzz_replay (every build; the default tier feeds it the saved
# reproducers under tests/data/fuzz/) and rtsim_fuzz (libFuzzer; only with RTSIM_FUZZ=ON,
# preset `fuzz`, run by scripts/fuzz.sh).
file(GLOB _fuzz_targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/targets/*.cpp)
add_library(rtsim_fuzz_targets STATIC targets.cpp fuzz_support.cpp ${_fuzz_targets})
target_link_libraries(rtsim_fuzz_targets PUBLIC ${RTSIM_LIBRARIES})

add_executable(rtsim_fuzz_replay replay_main.cpp)
target_link_libraries(rtsim_fuzz_replay PRIVATE rtsim_fuzz_targets)

if(RTSIM_FUZZ)
  add_executable(rtsim_fuzz libfuzzer_main.cpp)
  target_link_libraries(rtsim_fuzz PRIVATE rtsim_fuzz_targets)
  target_link_options(rtsim_fuzz PRIVATE -fsanitize=fuzzer)
endif()
# Beside rtsim in the build folder (scripts/fuzz.sh looks there).
set_target_properties(rtsim_fuzz_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(RTSIM_FUZZ)
  set_target_properties(rtsim_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
