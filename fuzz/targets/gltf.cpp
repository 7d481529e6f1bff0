// Fuzz target 'gltf': a .gltf file and the buffers and images it names, loaded, validated, given
// its kd-tree and memory image and traced in one tiny golden frame (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"

namespace rtsim::fuzz::gltf {

int fuzzOne(const uint8_t* data, size_t size) { return fuzzSceneInput(data, size, "scene.gltf", true); }

}  // namespace rtsim::fuzz::gltf
