// The random-configuration soak (long tier): for each seed of a range, a random valid chip
// configuration (sim/config/random_config.h, `rtsim config --random SEED`) over one of the
// presets, run on every built-in and shared scene and two posed dynamic scenes at 16 x 12,
// each run bit-exact against the golden model. RTSIM_SOAK_SEEDS=A:B sets the seed range [A, B) (default 1:33); a failure prints
// the seed, the base and the command that replays it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "scene/loader.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

TEST(LongSoak, RandomConfigurationsAreBitExactOnEveryScene) {
    uint64_t first = 1, last = 33;
    if (const char* e = std::getenv("RTSIM_SOAK_SEEDS")) {
        ASSERT_EQ(std::sscanf(e, "%lu:%lu", &first, &last), 2) << "RTSIM_SOAK_SEEDS=A:B";
    }
    std::vector<std::string> scenes = {"cornell", "sphereflake:1", "terrain:32"};
    for (const std::string& s : test::allSharedScenes()) scenes.push_back(s);
    // The two-level chip (transformation unit) on posed dynamic scenes.
    scenes.push_back("orbit:5 --time 0.7");
    scenes.push_back(std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf --time 1.1");
    scenes.push_back(std::string(RTSIM_TEST_DATA) + "/gltf/hard_instances.gltf");
    const std::vector<std::string> bases = {"", "saarcor", "saarcor-fpga", "rpu"};
    const std::string dir = test::makeTempDir("soak");
    int runs = 0;
    for (uint64_t seed = first; seed < last; ++seed) {
        const std::string base = bases[seed % bases.size()];
        const std::string config = dir + "/config-" + std::to_string(seed) + ".toml";
        const std::string base_opt = base.empty() ? "" : " --config " + base;
        const auto gen = test::runShell(test::rtsimBinary() + " config --random " + std::to_string(seed) +
                                        base_opt + " > " + config);
        ASSERT_EQ(gen.status, 0) << "seed " << seed << ": " << gen.output;
        for (const std::string& scene : scenes) {
            const std::string cmd = "run " + scene + " --config " + config + " --width 16 --height 12 --out " +
                                    dir + "/run-" + std::to_string(seed) + "-" + std::to_string(runs);
            const auto r = test::runRtsim(cmd);
            ++runs;
            EXPECT_EQ(r.status, 0) << "soak seed " << seed << " (base '" << base << "'), scene " << scene
                                   << ": replay with\n  rtsim config --random " << seed << base_opt
                                   << " > c.toml && rtsim run " << scene
                                   << " --config c.toml --width 16 --height 12 --out out/soak\n"
                                   << r.output;
        }
        std::printf("soak seed %lu (base '%s'): %zu scenes run\n", (unsigned long)seed, base.c_str(), scenes.size());
        std::fflush(stdout);
    }
    EXPECT_GT(runs, 0);
}

}  // namespace
}  // namespace rtsim
