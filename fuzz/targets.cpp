#include "fuzz/fuzz_target.h"

#include "fuzz/targets/targets.h"

namespace rtsim::fuzz {

const std::vector<Target>& targets() {
    static const std::vector<Target> all = {
        {"gltf", "a .gltf file and the buffers and images it names (#rtsim-fuzz-file sections)", &gltf::fuzzOne},
        {"glb", "a binary .glb file", &glb::fuzzOne},
        {"obj", "an .obj file and the .mtl files and textures it names (#rtsim-fuzz-file sections)", &obj::fuzzOne},
        {"nff", "an .nff file", &nff::fuzzOne},
        {"config_toml", "a chip configuration file (TOML, --config FILE)", &config_toml::fuzzOne},
        {"config_set", "--set KEY=VALUE strings, one a line", &config_set::fuzzOne},
        {"sweep", "a sweep file (TOML, rtsim sweep)", &sweep::fuzzOne},
        {"ray_trace", "a ray-trace file (rtsim trace rays)", &ray_trace::fuzzOne},
        {"mem_trace", "a memory-trace file (rtsim trace mem)", &mem_trace::fuzzOne},
        {"golden_packets", "triangles and packets of rays: the golden tracer's packet queries against its single-ray queries", &golden_packets::fuzzOne},
    };
    return all;
}

const Target* findTarget(const std::string& name) {
    for (const Target& t : targets())
        if (name == t.name) return &t;
    return nullptr;
}

}  // namespace rtsim::fuzz
