// Sampled simulation (sim/fidelity/sampling/sampling.h, rtsim run --sample) and rtsim fidelity: the plan draws
// one chunk per stratum with its warm-up before it; the estimator is exact when every tile is
// measured or every chunk costs the same per unit of work, and its intervals shrink to the
// value then; a sampled chip run renders its tiles bit-exact, and sampling every tile
// reproduces the full frame's cycles, DRAM bytes and hit rates; bad input is an error.
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "sim/study/fidelity_table.h"
#include "sim/fidelity/sampling/sampling.h"

namespace rtsim {
namespace {

TEST(SampleSpec, ParsesFractionsAndCountsAndRejectsTheRest) {
    EXPECT_DOUBLE_EQ(parseSampleSpec("1/16").fraction, 1.0 / 16.0);
    EXPECT_DOUBLE_EQ(parseSampleSpec("0.25").fraction, 0.25);
    EXPECT_EQ(parseSampleSpec("256").tiles, 256u);
    EXPECT_EQ(parseSampleSpec("256").fraction, 0.0);
    for (const char* bad : {"0", "2/1", "1/0", "abc", "-3", "1.5", "", "1/", "3.5e9x"})
        EXPECT_THROW(parseSampleSpec(bad), std::invalid_argument) << bad;
}

TEST(SamplePlan, OneChunkPerStratumWithItsWarmupBeforeIt) {
    SampleSpec spec = parseSampleSpec("1/16");
    spec.seed = 7;
    const SamplePlan p = planSample(4096, spec, 16);
    EXPECT_EQ(p.chunk, 64u);
    EXPECT_EQ(p.warmup, 32u);
    ASSERT_EQ(p.chunks.size(), 4u);
    EXPECT_EQ(p.measuredTiles(), 256u);
    std::set<uint32_t> rendered(p.positions.begin(), p.positions.end());
    EXPECT_EQ(rendered.size(), p.positions.size());
    EXPECT_TRUE(std::is_sorted(p.positions.begin(), p.positions.end()));
    for (const SampleChunk& c : p.chunks) {
        EXPECT_GE(c.first, c.stratum_first);
        EXPECT_LE(c.first + c.tiles, c.stratum_first + c.stratum_tiles);
        EXPECT_EQ(p.positions[c.start_index], c.first);
        EXPECT_EQ(p.positions[c.end_index - 1], c.first + c.tiles - 1);
        EXPECT_EQ(c.end_index - c.start_index, c.tiles);
        for (uint32_t t = c.first >= p.warmup ? c.first - p.warmup : 0; t < c.first; ++t)
            EXPECT_TRUE(rendered.count(t)) << "warm-up tile " << t << " of chunk " << c.first;
    }
    // The strata cover the frame.
    EXPECT_EQ(p.chunks.front().stratum_first, 0u);
    EXPECT_EQ(p.chunks.back().stratum_first + p.chunks.back().stratum_tiles, 4096u);
    // Seeded: the same seed draws the same plan, another seed another one.
    EXPECT_EQ(planSample(4096, spec, 16).positions, p.positions);
    spec.seed = 8;
    EXPECT_NE(planSample(4096, spec, 16).positions, p.positions);
    // A phase start for every chunk start and end, ascending.
    const std::vector<uint32_t> starts = p.phaseStarts();
    EXPECT_TRUE(std::is_sorted(starts.begin(), starts.end()));
    EXPECT_EQ(starts.back(), p.positions.size());
}

TEST(SamplePlan, SmallSamplesAndErrors) {
    const SamplePlan one = planSample(100, parseSampleSpec("1"), 16);
    EXPECT_EQ(one.chunks.size(), 1u);
    EXPECT_EQ(one.measuredTiles(), 1u);
    // Small samples still get two strata, so that an interval can be given.
    EXPECT_EQ(planSample(100, parseSampleSpec("8"), 16).chunks.size(), 2u);
    EXPECT_THROW(planSample(100, parseSampleSpec("101"), 16), std::invalid_argument);
    EXPECT_THROW(planSample(0, parseSampleSpec("1/2"), 16), std::invalid_argument);
}

/// Snapshots of a run in which chunk h's window costs cost(h) cycles (spread evenly over its
/// tiles), reads as many node cache lines of which half hit, and moves 2 DRAM bytes per cycle;
/// a warm-up tile costs 5 cycles and nothing else; the drain adds 10 cycles.
/// With `pixels` (per walk position), a tile also writes 16 bytes per pixel to the DRAM.
std::vector<traces::SeriesSnapshot> fakeRun(const SamplePlan& p,
                                            const std::function<double(size_t)>& cost,
                                            traces::SeriesSnapshot& fin,
                                            const std::vector<double>& pixels = {}) {
    std::vector<double> per_index(p.positions.size(), -1.0);
    for (size_t h = 0; h < p.chunks.size(); ++h)
        for (uint32_t i = p.chunks[h].start_index; i < p.chunks[h].end_index; ++i)
            per_index[i] = cost(h) / p.chunks[h].tiles;
    const std::vector<uint32_t> starts = p.phaseStarts();
    std::vector<traces::SeriesSnapshot> snaps;
    traces::SeriesSnapshot s;
    s.cache_reads = {0};
    s.cache_hits = {0};
    double cycles = 0, reads = 0, written = 0;
    size_t next = 0;
    for (uint32_t i = 0; i <= p.positions.size(); ++i) {
        s.cycle = uint64_t(std::llround(cycles));
        s.dram_bytes_read = uint64_t(std::llround(2 * reads));
        s.dram_bytes_written = uint64_t(std::llround(written));
        s.cache_reads[0] = uint64_t(std::llround(reads));
        s.cache_hits[0] = uint64_t(std::llround(reads / 2));
        if (next < starts.size() && starts[next] == i) {
            snaps.push_back(s);
            ++next;
        }
        if (i == p.positions.size()) break;
        if (!pixels.empty()) written += 16.0 * pixels[p.positions[i]];
        if (per_index[i] < 0) {
            cycles += 5;
        } else {
            cycles += per_index[i];
            reads += per_index[i];
        }
    }
    fin = s;
    fin.cycle += 10;
    return snaps;
}

TEST(SampleEstimate, ExactWhenEveryChunkCostsTheSame) {
    SampleSpec spec = parseSampleSpec("64");
    spec.chunk = 8;
    spec.warmup = 0;  // disjoint chunks: one phase start each for start and end
    const SamplePlan p = planSample(512, spec, 16);
    ASSERT_EQ(p.chunks.size(), 8u);
    traces::SeriesSnapshot fin;
    const auto snaps = fakeRun(p, [](size_t) { return 800.0; }, fin);
    const SampleEstimate e = estimateFrame(p, snaps, fin, 100.0, {"node"});
    // 512 tiles at 100 cycles each, plus the drain.
    EXPECT_NEAR(e.cycles.value, 512 * 100 + 10, 1e-6);
    EXPECT_TRUE(e.cycles.has_interval);
    EXPECT_NEAR(e.cycles.low, e.cycles.value, 1e-6);
    EXPECT_NEAR(e.cycles.high, e.cycles.value, 1e-6);
    EXPECT_NEAR(e.hit_rate[0].value, 0.5, 1e-9);
    EXPECT_NEAR(e.dram_read_gbps.value, 2.0 * 100e6 / 1e9, 1e-3);
    EXPECT_NEAR(e.fps.value, 100e6 / e.cycles.value, 1e-6);
}

TEST(SampleEstimate, RatioToWorkRemovesTheVarianceWorkExplains) {
    SampleSpec spec = parseSampleSpec("64");
    spec.chunk = 8;
    spec.warmup = 0;
    const SamplePlan p = planSample(512, spec, 16);
    // Tiles cost 3 cycles per unit of work, and work varies wildly from tile to tile.
    std::vector<double> work(512);
    for (size_t t = 0; t < work.size(); ++t) work[t] = double(1 + (t * 37) % 101);
    double frame_work = 0;
    for (double w : work) frame_work += w;
    traces::SeriesSnapshot fin;
    const auto snaps = fakeRun(
        p,
        [&](size_t h) {
            double w = 0;
            for (uint32_t t = p.chunks[h].first; t < p.chunks[h].first + p.chunks[h].tiles; ++t)
                w += work[t];
            return 3.0 * w;  // whole cycles: the fake run's counters are integers
        },
        fin);
    const SampleEstimate with = estimateFrame(p, snaps, fin, 100.0, {"node"}, work);
    EXPECT_NEAR(with.cycles.value, 3.0 * frame_work + 10, 1.0);
    EXPECT_NEAR(with.cycles.high - with.cycles.low, 0.0, 1.0);
    const SampleEstimate without = estimateFrame(p, snaps, fin, 100.0, {"node"});
    EXPECT_GT(without.cycles.high - without.cycles.low, 100.0);
    EXPECT_LE(without.cycles.low, with.cycles.value);
    EXPECT_GE(without.cycles.high, with.cycles.value);
    EXPECT_THROW(estimateFrame(p, snaps, fin, 100.0, {"node"}, std::vector<double>(3, 1.0)),
                 std::logic_error);
    EXPECT_THROW(estimateFrame(p, {}, fin, 100.0, {"node"}), std::logic_error);
}

// The framebuffer writes follow the pixels, not the work: against the tiles' pixels they are
// estimated exactly even where work and pixels disagree (full tiles of little work, partial
// tiles of much).
TEST(SampleEstimate, WritesAreEstimatedAgainstThePixels) {
    SampleSpec spec = parseSampleSpec("64");
    spec.chunk = 8;
    spec.warmup = 0;
    const SamplePlan p = planSample(512, spec, 16);
    std::vector<double> work(512), pixels(512);
    for (size_t t = 0; t < 512; ++t) {
        work[t] = double(1 + (t * 37) % 101);
        pixels[t] = t % 64 == 63 ? 16.0 : 64.0;  // the last tile of each row is partial
    }
    double frame_pixels = 0;
    for (double px : pixels) frame_pixels += px;
    traces::SeriesSnapshot fin;
    const auto snaps = fakeRun(p, [](size_t) { return 800.0; }, fin, pixels);
    const SampleEstimate by_pixels = estimateFrame(p, snaps, fin, 100.0, {"node"}, work, pixels);
    // Only the measured chunks' writes fall in windows; the estimate scales them by pixels.
    double chunk_px = 0, chunk_w = 0, frame_w = 0;
    for (const SampleChunk& c : p.chunks)
        for (uint32_t t = c.first; t < c.first + c.tiles; ++t) chunk_px += pixels[t], chunk_w += work[t];
    for (double w : work) frame_w += w;
    double windows = 0;
    for (const SampleChunk& c : p.chunks)
        for (uint32_t t = c.first; t < c.first + c.tiles; ++t) windows += 16.0 * pixels[t];
    EXPECT_NEAR(by_pixels.dram_bytes_written.value, windows / chunk_px * frame_pixels, 1e-6);
    EXPECT_NEAR(by_pixels.dram_bytes_written.value, 16.0 * frame_pixels, 1e-6);
    const SampleEstimate by_work = estimateFrame(p, snaps, fin, 100.0, {"node"}, work);
    EXPECT_NEAR(by_work.dram_bytes_written.value, windows / chunk_w * frame_w, 1e-6);
    EXPECT_GT(std::fabs(by_work.dram_bytes_written.value - 16.0 * frame_pixels), 1.0);
    // Write GB/s: the bytes over the cycles' estimate; read + write: the sum.
    EXPECT_NEAR(by_pixels.dram_write_gbps.value,
                by_pixels.dram_bytes_written.value / by_pixels.cycles.value * 100e6 / 1e9, 1e-9);
    EXPECT_NEAR(by_pixels.dram_gbps.value,
                by_pixels.dram_read_gbps.value + by_pixels.dram_write_gbps.value, 1e-12);
    EXPECT_THROW(estimateFrame(p, snaps, fin, 100.0, {"node"}, work, std::vector<double>(3, 1.0)),
                 std::logic_error);
}

TEST(SampleEstimate, StudentT) {
    EXPECT_DOUBLE_EQ(studentT95(1), 12.706);
    EXPECT_DOUBLE_EQ(studentT95(30), 2.042);
    EXPECT_NEAR(studentT95(100000), 1.96, 1e-3);
    EXPECT_THROW(studentT95(0), std::invalid_argument);
}

/// `rtsim run` of cornell at 64x48 with `extra` arguments; its stats.json.
nlohmann::json runCornell(const std::string& tag, const std::string& extra, int expect = 0) {
    const std::string out = test::makeTempDir(tag);
    const test::RunResult r = test::runRtsim(
        "run cornell --tessellation 0 --width 64 --height 48 --max-depth 3 --sample-every 0 "
        "--set shading.packets_in_flight=4 " + extra + " --out " + out);
    EXPECT_EQ(r.status, expect) << r.output;
    return r.status == 0 ? test::readJsonFile(out + "/stats.json") : nlohmann::json();
}

TEST(SampledRun, EveryTileSampledReproducesTheFullFrame) {
    for (const std::string pipes : {"1", "3"}) {
        const std::string set = " --set pipelines=" + pipes;
        const nlohmann::json full = runCornell("sampled_full" + pipes, set);
        const nlohmann::json all =
            runCornell("sampled_all" + pipes, set + " --sample 1/1 --sample-chunk 8");
        ASSERT_TRUE(full.is_object() && all.is_object());
        EXPECT_EQ(all["sampling"]["measured_tiles"], all["sampling"]["frame_tiles"]);
        EXPECT_EQ(all["frame"]["cycles"], full["frame"]["cycles"]) << pipes << " pipelines";
        EXPECT_EQ(all["dram"]["bytes_read"], full["dram"]["bytes_read"]);
        EXPECT_EQ(all["dram"]["bytes_written"], full["dram"]["bytes_written"]);
        for (const char* c : {"node", "list", "triangle", "shading"})
            EXPECT_DOUBLE_EQ(all["caches"][c]["hit_rate"].get<double>(),
                             full["caches"][c]["hit_rate"].get<double>()) << c;
        // Every tile measured: nothing is left to extrapolate, the interval is the value.
        const auto& est = all["sampling"]["estimates"]["cycles"];
        EXPECT_DOUBLE_EQ(est["ci95_low"].get<double>(), est["value"].get<double>());
        EXPECT_DOUBLE_EQ(est["ci95_high"].get<double>(), est["value"].get<double>());
    }
}

TEST(SampledRun, RendersItsTilesExactlyAndGivesIntervals) {
    const nlohmann::json full = runCornell("sampled_ref", "");
    const nlohmann::json s = runCornell("sampled_quarter", "--sample 1/4 --seed 3");
    ASSERT_TRUE(full.is_object() && s.is_object());
    EXPECT_TRUE(s["comparison"]["bit_exact"].get<bool>());
    const auto& sm = s["sampling"];
    EXPECT_GE(sm["chunks"].get<int>(), 2);
    EXPECT_LT(sm["simulated_cycles"].get<uint64_t>(), full["frame"]["cycles"].get<uint64_t>());
    EXPECT_LT(sm["rendered_tiles"].get<uint64_t>(), sm["frame_tiles"].get<uint64_t>());
    const auto& c = sm["estimates"]["cycles"];
    EXPECT_LE(c["ci95_low"].get<double>(), c["value"].get<double>());
    EXPECT_GE(c["ci95_high"].get<double>(), c["value"].get<double>());
    EXPECT_EQ(s["frame"]["cycles"].get<double>(), std::llround(c["value"].get<double>()));
    // The estimate is of the frame, not of the tiles simulated.
    const double ratio = s["frame"]["cycles"].get<double>() / full["frame"]["cycles"].get<double>();
    EXPECT_GT(ratio, 0.5);
    EXPECT_LT(ratio, 2.0);
    EXPECT_EQ(s["fidelity"]["mode"], "cycle-sampled");
}

TEST(SampledRun, BadSampleArgumentsAreErrors) {
    for (const char* bad : {"--sample 0", "--sample 3/2", "--sample-chunk 4",
                            "--sample 100000"}) {
        const std::string out = test::makeTempDir("sampled_bad");
        const test::RunResult r = test::runRtsim(
            std::string("run cornell --width 16 --height 16 ") + bad + " --out " + out);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
        EXPECT_NE(r.output.find("--sample"), std::string::npos) << r.output;
        EXPECT_FALSE(std::filesystem::exists(out + "/stats.json")) << bad;
    }
}

TEST(FidelityCommand, TabulatesEveryModeAgainstCycle) {
    const std::string out = test::makeTempDir("fidelity_cmd");
    const test::RunResult r = test::runRtsim(
        "fidelity cornell --tessellation 0 --width 48 --height 32 --max-depth 2 "
        "--modes cycle,cycle-sampled --sample 1/2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* f : {"fidelity.txt", "fidelity.json", "fidelity.csv", "fidelity.png",
                          "cycle/stats.json", "cycle-sampled/stats.json"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f << "\n" << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/fidelity.json");
    ASSERT_EQ(j["modes"].size(), 2u);
    EXPECT_EQ(j["modes"][0]["mode"], "cycle");
    EXPECT_DOUBLE_EQ(j["modes"][0]["speedup"].get<double>(), 1.0);
    EXPECT_TRUE(j["modes"][0]["fps"]["error"].is_null());
    const auto& s = j["modes"][1];
    EXPECT_EQ(s["mode"], "cycle-sampled");
    EXPECT_TRUE(s["ok"].get<bool>());
    EXPECT_TRUE(s["fps"]["ci95"].is_array());
    const nlohmann::json cyc = test::readJsonFile(out + "/cycle/stats.json");
    const nlohmann::json smp = test::readJsonFile(out + "/cycle-sampled/stats.json");
    EXPECT_NEAR(s["fps"]["error"].get<double>(),
                smp["frame"]["fps"].get<double>() / cyc["frame"]["fps"].get<double>() - 1.0, 1e-9);
    const test::Csv csv = test::readCsv(out + "/fidelity.csv");
    ASSERT_EQ(csv.rows.size(), 2u);
    for (const char* col : {"mode", "wall_seconds", "speedup", "fps_error", "fps_ci_low",
                            "dram_error", "hit_node", "hit_node_error", "image_exact"})
        EXPECT_TRUE(csv.has(col)) << col;
    EXPECT_NE(r.output.find("cycle-sampled"), std::string::npos);
}

TEST(FidelityCommand, BadModesAreErrors) {
    for (const char* bad : {"--modes cycle,warp", "--modes cycle-sampled", "--sample 7/2"}) {
        const std::string out = test::makeTempDir("fidelity_bad");
        const test::RunResult r =
            test::runRtsim(std::string("fidelity cornell --width 16 --height 16 ") + bad +
                           " --out " + out);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
        EXPECT_FALSE(std::filesystem::exists(out + "/fidelity.json")) << bad;
    }
}

TEST(FidelityTable, FailedModesAreShownNotHidden) {
    nlohmann::json cyc = {{"outcome", {{"completed", true}}},
                          {"frame", {{"fps", 100.0}}},
                          {"dram", {{"read_gbps", 1.0}, {"write_gbps", 1.0}}},
                          {"caches", {{"node", {{"hit_rate", 0.5}}}}},
                          {"comparison", {{"bit_exact", true}}},
                          {"fidelity", {{"wall_seconds", 10.0}}}};
    const FidelityRow ref = fidelityRow("cycle", cyc, 0, 11.0, nullptr);
    nlohmann::json fast = cyc;
    fast["frame"]["fps"] = 110.0;
    fast["caches"]["node"]["hit_rate"] = 0.45;
    fast["fidelity"]["wall_seconds"] = 0.5;
    const FidelityRow r = fidelityRow("cycle-sampled", fast, 0, 1.0, &ref);
    EXPECT_NEAR(r.speedup, 20.0, 1e-9);
    EXPECT_NEAR(r.fps.error, 0.1, 1e-9);
    EXPECT_NEAR(r.hit_rates[0].second.error, -0.05, 1e-9);
    const FidelityRow failed = fidelityRow("analytic", nlohmann::json(), 3, 0.1, &ref);
    EXPECT_FALSE(failed.ok);
    const std::string text = fidelityText({ref, r, failed}, "t");
    EXPECT_NE(text.find("FAILED"), std::string::npos) << text;
    EXPECT_NE(text.find("+10.00%"), std::string::npos) << text;
}

}  // namespace
}  // namespace rtsim
