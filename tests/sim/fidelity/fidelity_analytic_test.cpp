// The analytic fidelity mode: its packet model's counters equal the cycle model's (the chip
// run in a child process by the rtsim binary), every lane's hit equals the golden model's,
// the cache model's hits and misses on hand-made streams, the bounds and the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "golden/tracer.h"
#include "memory/cache_model.h"
#include "rtl_model/stats.h"
#include "sim/config/chip_config.h"
#include "sim/fidelity/analytic/analytic_model.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/stats_json.h"
#include "sim/run/scene_setup.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

/// A statistic of a stats.json "stats" section by its dotted name (null if absent).
nlohmann::json statAt(const nlohmann::json& stats, const std::string& name) {
    const nlohmann::json* j = &stats;
    std::istringstream in(name);
    std::string part;
    while (std::getline(in, part, '.')) {
        if (!j->is_object() || !j->contains(part)) return nullptr;
        j = &(*j)[part];
    }
    return *j;
}

struct CounterCase {
    std::string name;                ///< test name
    std::string scene;               ///< scene argument of rtsim run
    int width = 32, height = 32;     ///< resolution
    std::vector<std::string> sets;   ///< --set key=value
};

std::ostream& operator<<(std::ostream& os, const CounterCase& c) {
    return os << c.name;
}

class AnalyticCounters : public ::testing::TestWithParam<CounterCase> {};

// Every work counter the packet model registers equals the chip's, per pipeline, and so do
// the rays and packets by kind, the pixels and every cache's accesses; every lane's hit
// equals the golden model's.
TEST_P(AnalyticCounters, EqualTheCycleModel) {
    const CounterCase& c = GetParam();
    const std::string dir = test::makeTempDir("analytic_counters_" + c.name);
    // The packet model traces the flattened scene: so does the chip it is compared with (a
    // glTF scene with instances would otherwise run two-level).
    std::string args = "run " + c.scene + " --width " + std::to_string(c.width) + " --height " +
                       std::to_string(c.height) + " --out " + dir + " --sample-every 0 --flatten";
    for (const std::string& s : c.sets) args += " --set " + s;
    const test::RunResult run = test::runRtsim(args);
    ASSERT_EQ(run.status, 0) << run.output;
    const nlohmann::json chip = test::readJsonFile(dir + "/stats.json");

    SceneArgs sa;
    sa.scene = c.scene;
    sa.width = c.width;
    sa.height = c.height;
    PreparedFrame mf;
    prepareFrame(mf, sa, "", c.sets, 5);
    const ChipConfig& cfg = mf.cc.chip;
    const std::vector<CacheKind>& kinds = mf.kinds;
    fidelity::PacketModel model(cfg, mf.setup.image, mf.frame);
    const GoldenTracer tracer(mf.setup.prepared.scene, mf.setup.tree, cfg.intersection.test,
                              DatapathFormats::chip(cfg.traversal.format, cfg.intersection.format));
    HitCheck check;
    checkHitsAgainstGolden(model, tracer, check);
    analytic::AnalyticTotals totals = analytic::runAnalytic(cfg, kinds, model);
    rtl::StatsRegistry reg;
    analytic::registerAnalyticStats(reg, cfg, kinds, totals);
    EXPECT_GT(check.lanes, 0u);
    EXPECT_EQ(check.differing, 0u) << "lanes whose hit differs from the golden model's";

    const nlohmann::json& stats = chip["stats"];
    int compared = 0;
    for (const rtl::StatInfo& info : reg.stats()) {
        const std::string& n = info.name;
        const bool work = n.rfind("pipeline", 0) == 0 && n.find(".caches.") == std::string::npos;
        const bool kinds_total = n.rfind("rays.", 0) == 0 || n.rfind("packets.", 0) == 0 ||
                                 n == "chip.pixels";
        const bool cache_accesses = n.rfind("caches.", 0) == 0 &&
                                    n.size() > 9 && n.substr(n.size() - 9) == ".accesses";
        if (!work && !kinds_total && !cache_accesses) continue;
        const nlohmann::json v = statAt(stats, n);
        if (!info.measured) {
            // Declared for the schema (a clocked statistic): null here, a number in the chip.
            EXPECT_TRUE(info.clocked) << n;
            EXPECT_TRUE(std::isnan(reg.value(n))) << n;
            continue;
        }
        ASSERT_FALSE(v.is_null()) << n << " is not a statistic of the chip";
        EXPECT_EQ(uint64_t(reg.value(n)), v.get<uint64_t>()) << n;
        ++compared;
    }
    EXPECT_GT(compared, 40);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, AnalyticCounters,
    ::testing::Values(
        CounterCase{"cornell_default", "cornell", 64, 64, {}},
        CounterCase{"textured_p16_two_pipelines",
                    test::sharedScene("gltf/BoxTextured.gltf"),
                    40,
                    36,
                    {"packet.rays=16", "pipelines=2", "packet.tile_order=morton"}},
        CounterCase{"balls_p4_shared_moller",
                    test::sharedScene("nff/balls.nff"),
                    28,
                    20,
                    {"packet.rays=4", "caches.sharing=shared", "pipelines=2",
                     "traversal.threads=4", "intersection.test=moller-trumbore"}},
        CounterCase{"teapot_single_ray", test::sharedScene("nff/teapot.nff"), 24, 20,
                    {"packet.rays=1", "intersection.test=unit-triangle"}},
        CounterCase{"cornell_fp16_datapaths", "cornell", 24, 24,
                    {"traversal.format=fp16", "intersection.format=fp16"}},
        CounterCase{"cornell_bf16_traversal", "cornell", 24, 24, {"traversal.format=bf16"}}),
    [](const ::testing::TestParamInfo<CounterCase>& i) { return i.param.name; });

// ---- the cache model --------------------------------------------------------------------

/// One set of 4 ways of 256-byte lines (1 KiB).
mem::CacheConfig oneSet(mem::ReplacementKind policy) {
    mem::CacheConfig c;
    c.size_kib = 1;
    c.line_bytes = 256;
    c.ways = 4;
    c.replacement = policy;
    return c;
}

/// Read lines A..E (0..4) in the order of `lines`; returns the hit pattern ("h"/"m").
std::string pattern(mem::CacheModel& c, const std::string& lines) {
    std::string out;
    for (char l : lines) out += c.read(uint64_t(l - 'A') * 256 + 8) ? 'h' : 'm';
    return out;
}

TEST(AnalyticCacheModel, LruKeepsTheRecentlyUsedLine) {
    mem::CacheModel c(oneSet(mem::ReplacementKind::Lru));
    // A is used again before E arrives: E replaces B, the least recently used.
    EXPECT_EQ(pattern(c, "ABCDAEAB"), "mmmmhmhm");
    EXPECT_EQ(c.stats().accesses, 8u);
    EXPECT_EQ(c.stats().hits, 2u);
    EXPECT_EQ(c.stats().misses, 6u);
    EXPECT_EQ(c.stats().evictions, 2u);
    EXPECT_EQ(c.stats().bytes_read_below, 6u * 256);
    EXPECT_EQ(c.stats().hits + c.stats().misses + c.stats().merged, c.stats().accesses);
}

// The error band: from the tightest bound (the busiest unit hides the rest) to that plus the
// largest bound of another unit (the two busiest do not overlap).
TEST(AnalyticBand, FromFullOverlapToNoneOfTheTwoBusiestUnits) {
    const nlohmann::json b = {{"dram_bandwidth", 10.0}, {"dram_row_misses", 10.0},
                              {"tu_latency", 12.0}, {"tu_step_starts", 11.0}, {"iu_issue", 5.0}};
    EXPECT_EQ(analytic::analyticBand(b), std::make_pair(12.0, 22.0));
    const nlohmann::json one = {{"tu_latency", 12.0}, {"traversal_steps", 3.0}};
    EXPECT_EQ(analytic::analyticBand(one), std::make_pair(12.0, 12.0));
}

// Functional warming: a warmed line is present and most recently used, as a read leaves it,
// but nothing is counted.
TEST(AnalyticCacheModel, WarmingIsAnUncountedRead) {
    mem::CacheModel c(oneSet(mem::ReplacementKind::Lru));
    for (char l : std::string("ABCD")) c.warm(uint64_t(l - 'A') * 256);
    EXPECT_EQ(c.stats().accesses, 0u);
    EXPECT_EQ(c.stats().fills, 0u);
    c.warm(0);  // A becomes the most recent: E replaces B
    EXPECT_EQ(pattern(c, "EAB"), "mhm");
    EXPECT_EQ(c.stats().accesses, 3u);
}

TEST(AnalyticCacheModel, FifoReplacesTheOldestFill) {
    mem::CacheModel c(oneSet(mem::ReplacementKind::Fifo));
    // The hit on A does not save it: E replaces A, the first filled; then A misses.
    EXPECT_EQ(pattern(c, "ABCDAEAB"), "mmmmhmmm");
    EXPECT_EQ(c.stats().hits, 1u);
    EXPECT_EQ(c.stats().misses, 7u);
}

TEST(AnalyticCacheModel, SetsAreIndependentAndWritesDoNotAllocate) {
    mem::CacheConfig cfg;
    cfg.size_kib = 1;
    cfg.line_bytes = 64;
    cfg.ways = 1;  // direct mapped, 16 sets
    mem::CacheModel c(cfg);
    c.write(0, 16);
    EXPECT_FALSE(c.read(0));      // the write did not allocate
    EXPECT_TRUE(c.read(60));      // same line
    EXPECT_FALSE(c.read(64));     // set 1
    EXPECT_TRUE(c.read(0));       // set 0 untouched by set 1
    EXPECT_FALSE(c.read(1024));   // set 0 again: replaces line 0
    EXPECT_FALSE(c.read(0));
    c.write(0, 16);
    EXPECT_EQ(c.stats().writes, 2u);
    EXPECT_EQ(c.stats().write_hits, 1u);
    EXPECT_EQ(c.stats().bytes_written_below, 32u);
}

// ---- the bounds ---------------------------------------------------------------------------

TEST(AnalyticBounds, EveryBoundFromTheTotalsAndTheTightestNamed) {
    ConfiguredChip cc;
    configureChip(cc, "", {"pipelines=2", "intersection.lanes=4", "list.ids_per_cycle=2",
                           "traversal.threads=8", "shading.rays_per_cycle=4"});
    const ChipConfig& cfg = cc.chip;
    analytic::AnalyticTotals t;
    t.pipelines.resize(2);
    t.pipelines[0].tu.traversal_steps = 1000;
    t.pipelines[0].tu.node_requests = 1500;
    t.pipelines[1].tu.traversal_steps = 3000;
    t.pipelines[1].tu.node_requests = 4000;
    t.pipelines[0].iu.lane_tests = 8000;
    t.pipelines[0].iu_issue_cycles = 2500;
    t.pipelines[1].lu.ids = 1000;
    t.latency.resize(2);
    t.latency[0].unloaded = 8000;
    t.latency[1].unloaded = 80000;
    t.latency[1].tree_lifetimes = 16000 * cfg.shading.packets_in_flight;
    t.frame.dram_bytes_read = 64000;
    t.frame.rays_by_kind[size_t(rtl::RayKind::Primary)] = 800;
    t.frame.frame_cycles = 1;
    for (const auto& p : t.pipelines) t.chip += p;
    rtl::StatsRegistry reg;
    const std::vector<CacheKind> kinds = {CacheKind::Node};
    t.cache_instances[int(CacheKind::Node)] = {mem::CacheStats{}, mem::CacheStats{}};
    t.cache_instances[int(CacheKind::Node)][1].accesses = 6000;
    analytic::registerAnalyticStats(reg, cfg, kinds, t);
    const nlohmann::json b = analytic::analyticBounds(reg, cfg, t);
    const double peak_per_cycle = dramPeakBytesPerSecond(cfg.dram) / (cfg.clock_mhz * 1e6);
    EXPECT_DOUBLE_EQ(b["dram_bandwidth"].get<double>(), 64000 / peak_per_cycle);
    EXPECT_DOUBLE_EQ(b["traversal_steps"].get<double>(), 2000.0);  // average of the pipelines
    EXPECT_DOUBLE_EQ(b["intersection_tests"].get<double>(), 8000.0 / (2 * 4));
    EXPECT_DOUBLE_EQ(b["ray_generation"].get<double>(), 800.0 / (2 * 4));
    EXPECT_DOUBLE_EQ(b["tu_step_starts"].get<double>(), 4000.0);  // the busiest pipeline
    EXPECT_DOUBLE_EQ(b["iu_issue"].get<double>(), 2500.0);
    EXPECT_DOUBLE_EQ(b["lu_emission"].get<double>(), 500.0);
    EXPECT_DOUBLE_EQ(b["cache_ports_node"].get<double>(), 6000.0 / cfg.cache(CacheKind::Node).ports);
    EXPECT_DOUBLE_EQ(b["tu_latency_unloaded"].get<double>(), 80000.0 / 8);
    EXPECT_DOUBLE_EQ(b["tu_latency"].get<double>(), 80000.0 / 8);  // nothing to queue for
    EXPECT_DOUBLE_EQ(b["rgs_trees"].get<double>(), 16000.0);
    const auto [name, cycles] = tightestBound(b);
    EXPECT_EQ(name, "rgs_trees");
    EXPECT_DOUBLE_EQ(cycles, 16000.0);
    EXPECT_EQ(analytic::boundingUnit(name), "rgs");
    EXPECT_EQ(analytic::boundingUnit("tu_latency"), "tu");

    // Queueing at a shared datapath: C solves C = (unloaded + visits * wait(C)) / threads
    // with wait = rho / (2 (1 - rho)) * service, rho = demand / C.
    t.latency[1].demand[size_t(fidelity::Resource::Intersection)] = 6000;
    t.latency[1].visits[size_t(fidelity::Resource::Intersection)] = 600;
    const double c = analytic::analyticBounds(reg, cfg, t)["tu_latency"].get<double>();
    const double rho = 6000 / c;
    EXPECT_GT(c, 10000.0);
    EXPECT_NEAR(c, (80000 + 600 * rho / (2 * (1 - rho)) * 10) / 8, 1e-6 * c);
    EXPECT_EQ(analytic::boundingUnit("dram_bandwidth"), "dram");
    EXPECT_EQ(analytic::boundingUnit("iu_issue"), "iu");
    EXPECT_EQ(analytic::boundingUnit("ray_generation"), "rgs");
    EXPECT_EQ(analytic::boundingUnit("cache_ports_list"), "cache.list");
}

// ---- the CLI ------------------------------------------------------------------------------

TEST(AnalyticCli, RunWritesTheSharedSchemaWithTheEstimate) {
    const std::string dir = test::makeTempDir("analytic_cli");
    const test::RunResult r = test::runRtsim("run cornell --width 32 --height 32 --fidelity "
                                             "analytic --out " + dir);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(dir + "/stats.json");
    EXPECT_EQ(j["fidelity"]["mode"], "analytic");
    EXPECT_TRUE(j["fidelity"]["bounding_unit"].is_string());
    EXPECT_GE(j["fidelity"]["wall_seconds"].get<double>(), 0.0);
    EXPECT_EQ(j["bounds"]["bounding_unit"], j["fidelity"]["bounding_unit"]);
    // The estimate is the tightest bound.
    EXPECT_EQ(j["frame"]["cycles"].get<uint64_t>(),
              uint64_t(std::ceil(j["bounds"]["tightest_cycles"].get<double>())));
    EXPECT_GT(j["frame"]["fps"].get<double>(), 0.0);
    // The units' activity needs a clock: the keys are there, their figures null.
    EXPECT_TRUE(j["units"]["tu"]["busy"].is_null()) << j["units"].dump();
    for (const char* k : {"node", "list", "triangle", "shading"})
        EXPECT_GT(j["caches"][k]["accesses"].get<uint64_t>(), 0u) << k;
    EXPECT_EQ(j["dram"]["bytes_written"].get<uint64_t>(), 32u * 32u * 16u);
    EXPECT_TRUE(j["rays_match_golden"].get<bool>());
    EXPECT_TRUE(j["comparison"]["hits_match_golden"].get<bool>());
    EXPECT_GT(j["comparison"]["lanes_checked"].get<uint64_t>(), 0u);
    EXPECT_FALSE(test::readText(dir + "/golden.png").empty());
    EXPECT_NE(r.output.find("estimate"), std::string::npos);
}

TEST(AnalyticCli, CycleIsTheDefaultAndOtherModesAreRefused) {
    const std::string dir = test::makeTempDir("analytic_cli_cycle");
    const test::RunResult r =
        test::runRtsim("run cornell --width 16 --height 16 --sample-every 0 --out " + dir);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(test::readJsonFile(dir + "/stats.json")["fidelity"]["mode"], "cycle");
    const test::RunResult bad =
        test::runRtsim("run cornell --width 16 --height 16 --fidelity guess --out " + dir);
    EXPECT_EQ(bad.status, 2) << bad.output;
    const test::RunResult traced = test::runRtsim(
        "run cornell --width 16 --height 16 --fidelity analytic --vcd " + dir + "/w.vcd --out " +
        dir);
    EXPECT_EQ(traced.status, 2) << traced.output;
    EXPECT_NE(traced.output.find("--fidelity cycle"), std::string::npos) << traced.output;
}

}  // namespace
}  // namespace rtsim
