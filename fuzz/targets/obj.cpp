// Fuzz target 'obj': an .obj file and the .mtl files and textures it names, loaded, validated,
// given its kd-tree and memory image and traced in one tiny golden frame (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"

namespace rtsim::fuzz::obj {

int fuzzOne(const uint8_t* data, size_t size) { return fuzzSceneInput(data, size, "scene.obj", true); }

}  // namespace rtsim::fuzz::obj
