// `rtsim run` on two-level scenes: the chip with its transformation unit simulates the objects'
// trees under the top-level tree, bit-exact against the two-level golden model on every frame
// of the animated scenes, under the default configuration and each preset; `--flatten` keeps the
// single-tree chip; the counters of the level change add up.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

const std::string kAnimated = std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf";
/// The hard cases of transforms: mirrored, 1e-5-flat, sheared, turned and squeezed, 1e-6-thin
/// instances 10^5 from the origin, with a light (shadow rays through the instances).
const std::string kHard = std::string(RTSIM_TEST_DATA) + "/gltf/hard_instances.gltf";

uint64_t u(const nlohmann::json& j) { return j.get<uint64_t>(); }

/// The per-pipeline counters of one frame's stats.json add up: every node fetched is stepped
/// once over both levels, every instance visit is one transform job and its lanes one
/// transform each, and the transformation unit's cycles split into busy, stalls and idle.
void expectLevelCountersAddUp(const nlohmann::json& stats) {
    const nlohmann::json& tu = stats["stats"]["pipeline0"]["tu"];
    const nlohmann::json& xu = stats["stats"]["pipeline0"]["xu"];
    EXPECT_EQ(u(tu["node_requests"]),
              u(tu["traversal_steps"]) + u(tu["leaves_visited"]) + u(tu["empty_leaves_visited"]) +
                  u(tu["top_level_steps"]) + u(tu["top_level_leaves"]) +
                  u(tu["top_level_empty_leaves"]));
    EXPECT_GT(u(tu["instance_visits"]), 0u);
    EXPECT_EQ(u(tu["instance_visits"]), u(xu["jobs"]));
    EXPECT_EQ(u(xu["jobs"]), u(xu["results"]));
    EXPECT_EQ(u(tu["lane_instance_visits"]), u(xu["transforms"]));
    EXPECT_EQ(u(xu["cycles"]), u(xu["busy_cycles"]) + u(xu["stall_memory_cycles"]) +
                                   u(xu["stall_output_cycles"]) + u(xu["idle_cycles"]));
    EXPECT_EQ(u(xu["cycles"]), u(stats["frame"]["cycles"]));
}

class TwoLevelChip : public ::testing::TestWithParam<std::string> {};

// Every frame of both animated scenes (the test glTF and the built-in orbit), in two-level
// form, bit-exact; the counters add up.
TEST_P(TwoLevelChip, IsBitExactOnEveryFrameOfTheAnimatedScenes) {
    const std::string preset = GetParam();
    const std::string config = preset == "default" ? "" : " --config " + preset;
    for (const std::string& scene : {kAnimated, std::string("orbit:6")}) {
        const std::string out = test::makeTempDir("cli_two_level_chip_" + preset);
        const test::RunResult r =
            test::runRtsim("run " + scene + " --frames 3 --frame-time 0.6 --width 32 --height 24" +
                           config + " --out " + out);
        ASSERT_EQ(r.status, 0) << r.output;
        const nlohmann::json seq = test::readJsonFile(out + "/sequence.json");
        ASSERT_EQ(seq["sequence"]["per_frame"].size(), 3u);
        for (const auto& f : seq["sequence"]["per_frame"]) {
            EXPECT_TRUE(f["image_exact"].get<bool>()) << scene << " " << f.dump();
            EXPECT_EQ(f["form"], "two-level") << f.dump();
            const nlohmann::json stats =
                test::readJsonFile(out + "/" + f["dir"].get<std::string>() + "/stats.json");
            EXPECT_EQ(stats["scene"]["form"], "two-level");
            expectLevelCountersAddUp(stats);
            const bool shared = preset == "saarcor-fpga";  // the preset shares the unit (GH 2004)
            EXPECT_EQ(stats["config"]["transformation"]["shared"].get<bool>(), shared);
            EXPECT_EQ(stats["stats"]["pipeline0"]["iu"].contains("shared_cycles"), shared);
            EXPECT_TRUE(stats["units"].contains("xu"));
        }
        if (preset != "default") continue;
        // The sequence's page: charts and a row per frame.
        const test::RunResult rep = test::runRtsim("report " + out);
        ASSERT_EQ(rep.status, 0) << rep.output;
        const std::string html = test::readText(out + "/report.html");
        EXPECT_NE(html.find("cycles per frame"), std::string::npos);
        EXPECT_NE(html.find("bit-exact"), std::string::npos);
        EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
    }
}

// The hard cases of transforms on the chip: bit-exact, shadow packets included.
TEST_P(TwoLevelChip, IsBitExactOnTheHardCasesOfTransforms) {
    const std::string preset = GetParam();
    const std::string config = preset == "default" ? "" : " --config " + preset;
    const std::string out = test::makeTempDir("cli_two_level_hard_" + preset);
    const test::RunResult r =
        test::runRtsim("run " + kHard + " --width 48 --height 36" + config + " --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/stats.json");
    EXPECT_EQ(j["scene"]["form"], "two-level");
    EXPECT_EQ(j["two_level"]["instances"], 6);
    EXPECT_EQ(j["two_level"]["mirrored_instances"], 1);
    EXPECT_GT(j["rays"]["shadow"].get<uint64_t>(), 0u);
    expectLevelCountersAddUp(j);
}

INSTANTIATE_TEST_SUITE_P(Presets, TwoLevelChip,
                         ::testing::Values("default", "saarcor", "saarcor-fpga", "rpu"),
                         [](const auto& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

// The built-in dynamic scene, with shared caches over two pipelines and the shared unit; and
// `--flatten`: the same frame on the single-tree chip (no transformation unit), also exact.
TEST(CliTwoLevelChip, OrbitTwoLevelAndFlattened) {
    const std::string out = test::makeTempDir("cli_two_level_orbit");
    const std::string frame = "run orbit:12 --time 0.9 --width 32 --height 24 ";
    const test::RunResult two = test::runRtsim(
        frame + "--set pipelines=2 --set caches.sharing=shared --set transformation.shared=true "
                "--out " + out + "/two");
    ASSERT_EQ(two.status, 0) << two.output;
    const nlohmann::json t = test::readJsonFile(out + "/two/stats.json");
    EXPECT_EQ(t["scene"]["form"], "two-level");
    EXPECT_EQ(t["two_level"]["instances"], 14);
    EXPECT_GT(u(t["stats"]["pipeline1"]["xu"]["transforms"]), 0u);
    EXPECT_GT(u(t["stats"]["units"]["xu"]["busy_cycles"]), 0u);
    EXPECT_NE(two.output.find("transformation unit per pipeline"), std::string::npos);

    const test::RunResult flat = test::runRtsim(frame + "--flatten --out " + out + "/flat");
    ASSERT_EQ(flat.status, 0) << flat.output;
    const nlohmann::json f = test::readJsonFile(out + "/flat/stats.json");
    EXPECT_EQ(f["scene"]["form"], "flattened");
    EXPECT_FALSE(f.contains("two_level"));
    EXPECT_FALSE(f["stats"]["pipeline0"].contains("xu"));
    EXPECT_FALSE(f["stats"]["pipeline0"]["tu"].contains("instance_visits"));
    // The two forms trace the same scene: the same rays leave the shading units.
    EXPECT_EQ(t["rays"]["primary"], f["rays"]["primary"]);
}

// More than 32 pipelines sharing their caches: the node cache's requesters stay one per
// pipeline (each pipeline merges its TU's and XU's node ports first), so the shared cache's
// arbiter takes them (the random-configuration soak found 2 x 50 refused).
TEST(CliTwoLevelChip, FortyPipelinesShareTheirCaches) {
    const std::string out = test::makeTempDir("cli_two_level_p40");
    const test::RunResult r = test::runRtsim(
        "run orbit:4 --time 0.2 --width 16 --height 16 --set pipelines=40 --set "
        "caches.sharing=shared --set packet.rays=1 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/stats.json");
    EXPECT_EQ(j["scene"]["form"], "two-level");
    EXPECT_TRUE(j["stats"]["pipeline39"].contains("xu"));
}

// A scene of one identity instance needs no transformation unit: none is built.
TEST(CliTwoLevelChip, OneIdentityInstanceBuildsNoTransformationUnit) {
    const std::string out = test::makeTempDir("cli_two_level_cornell");
    const test::RunResult r =
        test::runRtsim("run cornell --width 16 --height 16 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/stats.json");
    EXPECT_FALSE(j["scene"].contains("form"));
    EXPECT_FALSE(j["stats"]["pipeline0"].contains("xu"));
}

}  // namespace
}  // namespace rtsim
