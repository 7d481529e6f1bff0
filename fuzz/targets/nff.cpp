// Fuzz target 'nff': an .nff file, loaded, validated, given its kd-tree and memory image and
// traced in one tiny golden frame (fuzz/fuzz_support.h).
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"

namespace rtsim::fuzz::nff {

int fuzzOne(const uint8_t* data, size_t size) { return fuzzSceneInput(data, size, "scene.nff", false); }

}  // namespace rtsim::fuzz::nff
