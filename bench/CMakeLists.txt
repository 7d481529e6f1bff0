# Benchmarks: built by default, never run by ctest.

# The Embree 3 reference tracer (bench/embree_tracer.h): used by the golden-vs-Embree benchmark
# and by tests/embree_compare_test.cpp.
add_library(rtsim_embree STATIC embree_tracer.cpp)
target_include_directories(rtsim_embree PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(rtsim_embree PRIVATE ${EMBREE_INCLUDE_DIRS})
target_link_libraries(rtsim_embree PUBLIC rtsim_scene ${EMBREE_LIBRARIES} TBB::tbb)

add_executable(golden_vs_embree golden_vs_embree.cpp)
target_link_libraries(golden_vs_embree PRIVATE rtsim_embree rtsim_golden rtsim_scene CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(golden_vs_embree PRIVATE
  RTSIM_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes")

add_executable(kdtree_build kdtree_build.cpp)
target_link_libraries(kdtree_build PRIVATE rtsim_scene CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(kdtree_build PRIVATE
  RTSIM_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes")

# The sample design's own error on frames of known tile costs (bench/sample_design.cpp).
add_executable(sample_design sample_design.cpp)
target_link_libraries(sample_design PRIVATE rtsim_fidelity CLI11::CLI11
                      nlohmann_json::nlohmann_json)
