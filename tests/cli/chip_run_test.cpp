// End to end: `rtsim run` in a child process per simulation (SystemC elaborates one design per
// process). Every run must give the golden image bit for bit and the golden model's ray counts,
// and its statistics must satisfy the invariants the counters promise.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
using rtsim::test::sharedScene;

namespace {

struct RunCase {
    std::string name;  ///< test name suffix
    std::string args;  ///< scene and options for `rtsim run`
};

std::ostream& operator<<(std::ostream& os, const RunCase& c) { return os << c.name; }

/// Checks every invariant of one run's stats.json.
void checkInvariants(const nlohmann::json& j) {
    ASSERT_TRUE(j["outcome"]["completed"].get<bool>()) << j["outcome"].dump();
    EXPECT_TRUE(j["comparison"]["bit_exact"].get<bool>()) << j["comparison"].dump();
    EXPECT_EQ(j["comparison"]["differing_pixels"].get<uint64_t>(), 0u);
    EXPECT_TRUE(j["rays_match_golden"].get<bool>())
        << "chip " << j["rays"].dump() << " golden " << j["golden"]["rays"].dump();
    EXPECT_EQ(j["frame"]["pixels"].get<uint64_t>(),
              j["camera"]["width"].get<uint64_t>() * j["camera"]["height"].get<uint64_t>());
    // Caches: every read is a hit, a primary miss or a merged miss; fills are whole lines;
    // and every byte DRAM returned is a line some cache missed (no other reader of DRAM).
    uint64_t bytes_from_below = 0;
    const auto& cfg = j["config"];
    for (auto it = j["caches"].begin(); it != j["caches"].end(); ++it) {
        const auto& c = it.value();
        EXPECT_EQ(c["hits"].get<uint64_t>() + c["misses"].get<uint64_t>() +
                      c["merged"].get<uint64_t>(),
                  c["accesses"].get<uint64_t>())
            << it.key();
        const uint64_t line = cfg["caches"][it.key()]["line_bytes"].get<uint64_t>();
        EXPECT_EQ(c["bytes_from_below"].get<uint64_t>(), c["misses"].get<uint64_t>() * line)
            << it.key();
        bytes_from_below += c["bytes_from_below"].get<uint64_t>();
    }
    EXPECT_EQ(j["dram"]["bytes_read"].get<uint64_t>(), bytes_from_below);
    // The framebuffer is written exactly once: 16 bytes per pixel.
    EXPECT_EQ(j["dram"]["bytes_written"].get<uint64_t>(), 16 * j["frame"]["pixels"].get<uint64_t>());
    // No frame is faster than its tightest throughput bound.
    EXPECT_GE(j["frame"]["cycles"].get<double>(), j["bounds"]["tightest_cycles"].get<double>());
    // Units: every cycle is busy, stalled or idle.
    for (auto it = j["units"].begin(); it != j["units"].end(); ++it) {
        const auto& u = it.value();
        EXPECT_EQ(u["busy"].get<uint64_t>() + u["stall_memory"].get<uint64_t>() +
                      u["stall_output"].get<uint64_t>() + u["idle"].get<uint64_t>(),
                  u["cycles"].get<uint64_t>())
            << it.key();
    }
}

nlohmann::json runAndCheck(const std::string& args, const std::string& tag) {
    const std::string out = makeTempDir(tag);
    auto r = runRtsim("run " + args + " --out " + out);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(out + "/stats.json")) << r.output;
    if (!fs::exists(out + "/stats.json")) return {};
    nlohmann::json j = readJsonFile(out + "/stats.json");
    checkInvariants(j);
    for (const char* f : {"chip.png", "chip.exr", "golden.png", "golden.exr", "diff.png",
                          "config.toml", "summary.txt"})
        EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    return j;
}

class ChipRun : public ::testing::TestWithParam<RunCase> {};

TEST_P(ChipRun, BitExactAgainstGolden) { runAndCheck(GetParam().args, "run_" + GetParam().name); }

const std::string kSmall = " --width 24 --height 18";

/// The configurations of the issue, on the default scene (shadows, reflection, refraction).
std::vector<RunCase> configurationCases() {
    return {
        {"Default", "cornell" + kSmall},
        {"Packet1", "cornell" + kSmall + " --set packet.rays=1"},
        {"Packet4", "cornell" + kSmall + " --set packet.rays=4"},
        {"Packet16Morton", "cornell" + kSmall + " --set packet.rays=16 --set packet.tile_order=morton"},
        {"Packet64", "cornell" + kSmall + " --set packet.rays=64"},
        {"FourPipelines", "cornell" + kSmall + " --set pipelines=4"},
        {"FourPipelinesSharedCaches",
         "cornell" + kSmall + " --set pipelines=4 --set caches.sharing=shared"},
        {"OneThread", "cornell" + kSmall + " --set traversal.threads=1"},
        {"TinyThrashingCaches",
         "cornell" + kSmall +
             " --set caches.node.size_kib=1 --set caches.node.ways=1 --set caches.list.size_kib=1"
             " --set caches.triangle.size_kib=1 --set caches.triangle.ways=1"
             " --set caches.shading.size_kib=1 --set caches.node.replacement=random"},
        {"BlockingCaches", "cornell" + kSmall + " --set caches.node.mshrs=0 --set caches.triangle.mshrs=0"},
        // The shortest lines of every cache: a triangle record in three pieces (the soak found
        // the intersection unit fetching only two), a shading record in four.
        {"SixteenByteLines", "cornell" + kSmall + " --set caches.node.line_bytes=16 --set caches.list.line_bytes=16"
                             " --set caches.triangle.line_bytes=16 --set caches.shading.line_bytes=16"},
        {"SimpleDram", "cornell" + kSmall + " --set dram.model=simple"},
        {"DdrClosedRowFrFcfs",
         "cornell" + kSmall + " --set dram.row_policy=closed --set dram.scheduler=fr-fcfs"},
        {"MollerTrumbore", "cornell" + kSmall + " --set intersection.test=moller-trumbore"},
        {"UnitTriangle", "cornell" + kSmall + " --set intersection.test=unit-triangle"},
        {"WideIntersection", "cornell" + kSmall + " --set intersection.lanes=16 --set list.ids_per_cycle=4"},
        {"PresetSaarcor", "cornell" + kSmall + " --config saarcor"},
        {"PresetSaarcorFpga", "cornell" + kSmall + " --config saarcor-fpga"},
        {"PresetRpu", "cornell" + kSmall + " --config rpu"},
        {"PrimaryOnly", "cornell" + kSmall + " --max-depth 1"},
        {"OddSize", "cornell --width 13 --height 7 --set packet.rays=16"},
    };
}
INSTANTIATE_TEST_SUITE_P(Configurations, ChipRun, ::testing::ValuesIn(configurationCases()),
                         [](const auto& info) { return info.param.name; });

/// Built-in scenes and every shared scene, small and coarsely tessellated.
std::vector<RunCase> sceneCases() {
    std::vector<RunCase> c = {
        {"SphereflakeBuiltin", "sphereflake:1" + kSmall},
        {"TerrainBuiltin", "terrain:16" + kSmall},
    };
    const std::vector<std::pair<std::string, std::string>> shared = {
        {"Box", "gltf/Box.gltf"},
        {"BoxTextured", "gltf/BoxTextured.gltf"},
        {"OrientationTest", "gltf/OrientationTest.gltf"},
        {"SimpleMeshes", "gltf/SimpleMeshes.gltf"},
        {"SimpleSparseAccessor", "gltf/SimpleSparseAccessor.gltf"},
        {"CornellBoxObj", "obj/cornell_box.obj"},
        {"Balls", "nff/balls.nff"},
        {"Gears", "nff/gears.nff"},
        {"Mount", "nff/mount.nff"},
        {"Rings", "nff/rings.nff"},
        {"Teapot", "nff/teapot.nff"},
        {"Tetra", "nff/tetra.nff"},
        {"Tree", "nff/tree.nff"},
    };
    for (const auto& [name, file] : shared)
        c.push_back({name, sharedScene(file) + " --tessellation 0" + kSmall});
    return c;
}
INSTANTIATE_TEST_SUITE_P(Scenes, ChipRun, ::testing::ValuesIn(sceneCases()),
                         [](const auto& info) { return info.param.name; });

/// The long tier: every shared scene at its full tessellation, larger, under the presets.
std::vector<RunCase> longSceneCases() {
    std::vector<RunCase> c;
    const std::vector<std::pair<std::string, std::string>> shared = {
        {"BoxTextured", "gltf/BoxTextured.gltf"}, {"OrientationTest", "gltf/OrientationTest.gltf"},
        {"CornellBoxObj", "obj/cornell_box.obj"}, {"Balls", "nff/balls.nff"},
        {"Gears", "nff/gears.nff"},               {"Mount", "nff/mount.nff"},
        {"Rings", "nff/rings.nff"},               {"Teapot", "nff/teapot.nff"},
        {"Tetra", "nff/tetra.nff"},               {"Tree", "nff/tree.nff"},
    };
    for (const char* preset : {"saarcor", "rpu"})
        for (const auto& [name, file] : shared)
            c.push_back({name + "_" + std::string(preset == std::string("rpu") ? "Rpu" : "Saarcor"),
                         sharedScene(file) + " --width 96 --height 72 --config " + preset});
    c.push_back({"Sphereflake3_Saarcor", "sphereflake:3 --width 128 --height 96 --config saarcor"});
    c.push_back({"Terrain256_Saarcor", "terrain:256 --width 128 --height 96 --config saarcor"});
    return c;
}
INSTANTIATE_TEST_SUITE_P(LongScenes, ChipRun, ::testing::ValuesIn(longSceneCases()),
                         [](const auto& info) { return info.param.name; });

TEST(ChipRunDeterminism, TwoRunsGiveTheSameCycles) {
    const std::string args = "cornell" + kSmall + " --set pipelines=2 --set caches.node.replacement=random";
    nlohmann::json a = runAndCheck(args, "det_a");
    nlohmann::json b = runAndCheck(args, "det_b");
    ASSERT_FALSE(a.is_null());
    ASSERT_FALSE(b.is_null());
    EXPECT_EQ(a["frame"]["cycles"], b["frame"]["cycles"]);
    EXPECT_EQ(a["stats"], b["stats"]);
}

TEST(ChipRunErrors, UnknownKeyIsRejectedNamingIt) {
    auto r = runRtsim("run cornell" + kSmall + " --set caches.nodes.size_kib=8 --out " +
                      makeTempDir("err_key"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("caches.nodes.size_kib"), std::string::npos) << r.output;
}

TEST(ChipRunErrors, OutOfRangeValueNamesKeyAndRange) {
    auto r = runRtsim("run cornell" + kSmall + " --set traversal.threads=0 --out " +
                      makeTempDir("err_range"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("traversal.threads: expected an integer in 1..64, got 0"),
              std::string::npos)
        << r.output;
}

TEST(ChipRunErrors, PacketSizeMustBeASquareTile) {
    auto r = runRtsim("run cornell" + kSmall + " --set packet.rays=8 --out " +
                      makeTempDir("err_packet"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("packet.rays: expected an integer in 1..64 (1, 4, 16 or 64), got 8"),
              std::string::npos)
        << r.output;
}

TEST(ChipRunErrors, UnknownPresetIsAnError) {
    auto r = runRtsim("run cornell" + kSmall + " --config saarcor2 --out " + makeTempDir("err_preset"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("saarcor2"), std::string::npos) << r.output;
}

TEST(ChipRunErrors, StackOverflowIsReportedNotSilent) {
    const std::string out = makeTempDir("err_stack");
    auto r = runRtsim("run cornell" + kSmall + " --set traversal.stack_depth=1 --out " + out);
    EXPECT_EQ(r.status, 3) << r.output;
    EXPECT_NE(r.output.find("stack overflow"), std::string::npos) << r.output;
    // The failed run leaves no image that looks like a result.
    EXPECT_FALSE(fs::exists(out + "/chip.png"));
    nlohmann::json j = readJsonFile(out + "/stats.json");
    EXPECT_FALSE(j["outcome"]["completed"].get<bool>());
}

TEST(ChipRunErrors, WatchdogReportsAStallWithEveryUnitsState) {
    // A DRAM that answers after 100 us stalls every unit far longer than the watchdog allows.
    const std::string out = makeTempDir("err_watchdog");
    auto r = runRtsim("run cornell --width 8 --height 8 --set dram.model=simple"
                      " --set dram.latency_ns=100000 --set chip.watchdog_idle_cycles=1000 --out " +
                      out);
    EXPECT_EQ(r.status, 3) << r.output;
    EXPECT_NE(r.output.find("deadlock"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("pipeline0.tu"), std::string::npos) << r.output;
    nlohmann::json j = readJsonFile(out + "/stats.json");
    EXPECT_TRUE(j["outcome"]["deadlock"].get<bool>());
}

TEST(ChipConfigCommand, ExplainListsEveryKeyWithTypeDefaultUnit) {
    auto r = runRtsim("config --explain");
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* key : {"pipelines", "packet.rays", "packet.tile_order", "traversal.threads",
                            "traversal.stack_depth", "intersection.lanes", "intersection.test",
                            "caches.node.size_kib", "caches.sharing", "dram.tRCD", "dram.model",
                            "memory_interface.arbitration", "chip.clock_mhz"})
        EXPECT_NE(r.output.find(key), std::string::npos) << key;
}

TEST(ChipConfigCommand, PresetsResolve) {
    for (const char* preset : {"saarcor", "saarcor-fpga", "rpu"}) {
        auto r = runRtsim(std::string("config --config ") + preset);
        EXPECT_EQ(r.status, 0) << preset << "\n" << r.output;
    }
    auto r = runRtsim("config --config rpu");
    EXPECT_NE(r.output.find("clock_mhz = 66"), std::string::npos) << r.output;
}

TEST(ChipConfigCommand, StatsListsEveryStatistic) {
    auto r = runRtsim("config --stats");
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* stat : {"chip.fps", "dram.read_gbps", "caches.node.hit_rate",
                             "units.tu.utilisation", "traversal.packet_occupancy",
                             "pipeline0.tu.traversal_steps", "rays.shadow"})
        EXPECT_NE(r.output.find(stat), std::string::npos) << stat;
}

}  // namespace

namespace {

TEST(ChipRunCli, EachSetTakesOneValueSoTheSceneMayFollow) {
    const std::string out = makeTempDir("cli_set");
    auto r = runRtsim("run --set pipelines=2 --set packet.rays=4 cornell --width 8 --height 8 --out " +
                      out);
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json j = readJsonFile(out + "/stats.json");
    EXPECT_EQ(j["scene"]["name"], "cornell");
    EXPECT_EQ(j["config"]["pipelines"], 2);
    EXPECT_EQ(j["config"]["packet"]["rays"], 4);
}

}  // namespace
