// The tlm fidelity mode: the occupancy calendars, the transaction-level DRAM against its
// closed-form timing, the event model's frame against the clocked chip's (run by the rtsim
// binary in a child process), its response to the parameters that set the frame time, and
// the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <random>
#include <vector>

#include "memory/dram_tlm.h"
#include "sim/config/chip_config.h"
#include "sim/fidelity/tlm/event_queue.h"
#include "sim/fidelity/tlm/tlm_model.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/scene_setup.h"
#include "rtl_model/occupancy.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

// ---- occupancy ----------------------------------------------------------------------------

TEST(TlmOccupancy, CalendarFillsGapsWhateverTheBookingOrder) {
    tlm::Calendar c;
    EXPECT_EQ(c.reserve(10, 2), 10);  // [10, 12)
    EXPECT_EQ(c.reserve(0, 3), 0);    // before it: the gap is free
    EXPECT_EQ(c.reserve(9, 2), 12);   // [9, 11) overlaps: the next gap of 2 is at 12
    EXPECT_EQ(c.reserve(3, 7), 3);    // [3, 10) fits exactly between
    EXPECT_EQ(c.reserve(0, 1), 14);   // everything up to 14 is now booked
    EXPECT_EQ(c.busy(), 2 + 3 + 2 + 7 + 1);
    EXPECT_EQ(c.earliest(0, 1), 15);
    EXPECT_EQ(c.reserve(5, 0), 5);  // nothing to book
    c.forget(14);                   // keeps [0, 15): it ends after 14
    EXPECT_EQ(c.reserve(14, 1), 15);
    c.forget(100);
    EXPECT_EQ(c.reserve(100, 1), 100);  // forgotten bookings no longer block
    EXPECT_EQ(c.busy(), 17);            // but still count as busy time
    c.occupy(99, 103);                  // a stall over [99, 103): only the new 3 units count
    EXPECT_EQ(c.busy(), 20);
    EXPECT_EQ(c.reserve(100, 1), 103);
}

// A calendar's bookings against a brute-force one: every unit of time booked or free, the
// first free run of d at or after t found by walking them. Bookings come near a moving
// present, some far behind it (the cases the search from the back does not cover).
TEST(TlmOccupancy, CalendarMatchesABruteForceCalendar) {
    std::mt19937 rng(7);
    tlm::Calendar c;
    std::vector<bool> booked(20000, false);
    int now = 0;
    for (int i = 0; i < 4000; ++i) {
        now += int(rng() % 3);
        const int back = rng() % 10 == 0 ? int(rng() % 400) : int(rng() % 6);
        const int t = std::max(0, now - back);
        const int d = 1 + int(rng() % 4);
        int s = t;
        while (true) {
            int k = 0;
            while (k < d && !booked[size_t(s + k)]) ++k;
            if (k == d) break;
            s += k + 1;
        }
        for (int k = 0; k < d; ++k) booked[size_t(s + k)] = true;
        ASSERT_EQ(c.reserve(t, d), s) << "booking " << i << " at " << t << " for " << d;
    }
}

// The calendar queue pops events in the order of a min-heap on (time, order), whatever mix of
// same-cycle, fractional, far-ahead and current-time events it is given.
TEST(TlmEventQueue, PopsInTheOrderOfAHeap) {
    struct E {
        double t;
        uint64_t order;
    };
    struct Later {
        bool operator()(const E& a, const E& b) const {
            return a.t != b.t ? a.t > b.t : a.order > b.order;
        }
    };
    std::mt19937 rng(11);
    tlm::EventQueue<E> q;
    std::priority_queue<E, std::vector<E>, Later> ref;
    uint64_t order = 0;
    double now = 0;
    size_t popped = 0;
    const auto schedule = [&](double t) {
        q.push({t, order});
        ref.push({t, order});
        ++order;
    };
    for (int i = 0; i < 50; ++i) schedule(double(rng() % 3000));
    while (!ref.empty()) {
        ASSERT_EQ(q.size(), ref.size());
        const E a = q.top(), b = ref.top();
        ASSERT_EQ(a.order, b.order) << "event " << popped;
        ASSERT_EQ(a.t, b.t);
        q.pop();
        ref.pop();
        ++popped;
        now = a.t;
        if (order < 200000) {
            const int n = rng() % 4 == 0 ? 2 : 1;
            for (int k = 0; k < n; ++k) {
                const uint32_t r = rng() % 100;
                if (r < 30) schedule(now);                                 // this cycle
                else if (r < 45) schedule(now + double(rng() % 8) / 8.0);  // fractional
                else if (r < 95) schedule(std::floor(now) + double(rng() % 300));
                else schedule(now + 1000 + double(rng() % 5000));  // beyond the ring
            }
        }
    }
    EXPECT_TRUE(q.empty());
    EXPECT_GT(popped, 100000u);
    EXPECT_THROW(q.push({now - 2, order}), std::logic_error);  // the past
}

TEST(TlmOccupancy, PoolTakesTheServerFreeEarliest) {
    tlm::Pool p(2);
    EXPECT_EQ(p.reserve(0, 4), 0);
    EXPECT_EQ(p.reserve(0, 4), 0);  // the second server
    EXPECT_EQ(p.reserve(1, 1), 4);  // both busy until 4
    EXPECT_EQ(p.servers(), 2u);
    EXPECT_EQ(p.busy(), 9);
}

TEST(TlmOccupancy, SlotsHandOutTheTokenFreeEarliest) {
    tlm::Slots s(2);
    EXPECT_EQ(s.acquire(5), 5);
    s.release(20);
    EXPECT_EQ(s.acquire(6), 6);
    s.release(9);
    EXPECT_EQ(s.acquire(7), 9);  // both held: the one free at 9
    s.release(30);
    EXPECT_EQ(s.acquire(0), 20);
    s.release(21);
}

// ---- the DRAM -----------------------------------------------------------------------------

mem::DramConfig ddr() {
    mem::DramConfig d;  // defaults: 800 MHz, 2 channels, 8 banks, 2 KiB rows, BL8 of 8 bytes
    d.validate();
    return d;
}

TEST(TlmDram, DdrRowMissHitAndConflictTakeTheirCommandTimes) {
    const mem::DramConfig d = ddr();
    mem::DramTlm m(d, d.clock_mhz);  // chip clock = DRAM clock: cycles are DRAM cycles
    const double bl2 = d.burstCycles();
    // Pushed at t, seen at the DRAM edge after (t + 1). A precharged bank: ACT, tRCD, RD, tCL,
    // the burst.
    EXPECT_EQ(m.access(0, 64, false, 0), 1 + d.tRCD + d.tCL + bl2);
    // The same row, long after: RD, tCL, the burst.
    EXPECT_EQ(m.access(0, 64, false, 1000), 1001 + d.tCL + bl2);
    // Another row of the same bank (row_bytes * banks * channels further): PRE, ACT, RD.
    const uint64_t other = uint64_t(d.row_bytes) * d.banks * d.channels;
    EXPECT_EQ(m.access(other, 64, false, 2000), 2001 + d.tRP + d.tRCD + d.tCL + bl2);
    EXPECT_EQ(m.stats().row_misses, 1u);
    EXPECT_EQ(m.stats().row_hits, 1u);
    EXPECT_EQ(m.stats().row_conflicts, 1u);
}

TEST(TlmDram, AStreamOfRowHitsRunsAtTheBusRate) {
    const mem::DramConfig d = ddr();
    mem::DramTlm m(d, d.clock_mhz);
    // 64 bursts to one row of channel 0 (every other 64-byte block), all at once: after the
    // first, one burst per max(tCCD, BL/2) cycles.
    double last = 0;
    for (int i = 0; i < 32; ++i) last = m.access(uint64_t(i) * 128, 64, false, 0);
    const double gap = std::max<double>(d.tCCD, d.burstCycles());
    EXPECT_EQ(last, 1 + d.tRCD + d.tCL + d.burstCycles() + 31 * gap);
    EXPECT_EQ(m.busBusyChipCycles()[0], 32 * d.burstCycles());
    EXPECT_EQ(m.busBusyChipCycles()[1], 0);
}

TEST(TlmDram, ActivatesOfOneRankAreTrrdApart) {
    const mem::DramConfig d = ddr();
    mem::DramTlm m(d, d.clock_mhz);
    // Bank 0 and bank 1 of channel 0 (one row of a channel further): two ACTs tRRD apart.
    const uint64_t bank1 = uint64_t(d.row_bytes) * d.channels;
    EXPECT_EQ(m.access(0, 64, false, 0), 1 + d.tRCD + d.tCL + d.burstCycles());
    EXPECT_EQ(m.access(bank1, 64, false, 0), 1 + d.tRRD + d.tRCD + d.tCL + d.burstCycles());
}

TEST(TlmDram, AFullQueueHoldsARequestUntilAnEntryFrees) {
    mem::DramConfig d = ddr();
    d.queue_depth = 2;
    d.validate();
    mem::DramTlm m(d, d.clock_mhz);
    // Banks 0, 1 and 2 of channel 0, all pushed at 0: the first two enter the queue at once,
    // the third when the first has answered (an entry is held to the response).
    const uint64_t bank = uint64_t(d.row_bytes) * d.channels;
    double w0 = -1, w1 = -1, w2 = -1;
    const double r0 = m.access(0, 64, false, 0, &w0);
    m.access(bank, 64, false, 0, &w1);
    const double r2 = m.access(2 * bank, 64, false, 0, &w2);
    EXPECT_EQ(w0, 0);
    EXPECT_EQ(w1, 0);
    EXPECT_EQ(w2, r0 - 1);  // seen at the edge after 0, entered at r0
    EXPECT_EQ(r2, r0 + d.tRCD + d.tCL + d.burstCycles());
    // With room for all three, the third is only tRRD behind the second.
    mem::DramConfig deep = ddr();
    mem::DramTlm n(deep, deep.clock_mhz);
    n.access(0, 64, false, 0);
    n.access(bank, 64, false, 0);
    EXPECT_EQ(n.access(2 * bank, 64, false, 0),
              1 + 2 * deep.tRRD + deep.tRCD + deep.tCL + deep.burstCycles());
}

TEST(TlmDram, SimpleModelIsLatencyPlusTransferInOrder) {
    mem::DramConfig d;
    d.model = mem::DramModel::Simple;
    d.channels = 1;
    d.validate();
    mem::DramTlm m(d, d.clock_mhz);
    const double per_byte = d.clock_mhz / (d.bandwidth_gbps * 1000.0);  // cycles per byte
    const double lat = d.latency_ns * d.clock_mhz / 1000.0;
    const double first = m.access(0, 64, false, 0);
    EXPECT_NEAR(first, 1 + std::ceil(64 * per_byte + lat - 1e-6), 1e-9);
    double last = first;
    for (int i = 1; i < 100; ++i) last = m.access(uint64_t(i) * 64, 64, false, 0);
    EXPECT_NEAR(last, 1 + std::ceil(100 * 64 * per_byte + lat - 1e-6), 1e-9);
}

// ---- the model against the chip -----------------------------------------------------------

struct TlmRun {
    double cycles = 0;
    tlm::TlmTotals totals;
};

/// The tlm model's frame of `scene` at w x h under `sets` (on the preset `config`, or the
/// built-in configuration).
TlmRun tlmFrame(const std::string& scene, int w, int h, const std::vector<std::string>& sets,
                const std::string& config = "") {
    SceneArgs sa;
    sa.scene = scene;
    sa.width = w;
    sa.height = h;
    PreparedFrame m;
    prepareFrame(m, sa, config, sets, 5);
    fidelity::PacketModel model(m.cc.chip, m.setup.image, m.frame);
    TlmRun r;
    r.totals = tlm::runTlm(m.cc.chip, m.kinds, model);
    r.cycles = r.totals.cycles;
    return r;
}

/// The clocked chip's stats.json (rtsim run in a child process; on the preset `config`, or
/// the built-in configuration).
nlohmann::json chipStats(const std::string& tag, const std::string& scene, int w, int h,
                         const std::vector<std::string>& sets, const std::string& config = "") {
    const std::string dir = test::makeTempDir("tlm_chip_" + tag);
    std::string args = "run " + scene + " --width " + std::to_string(w) + " --height " +
                       std::to_string(h) + " --out " + dir + " --sample-every 0";
    if (!config.empty()) args += " --config " + config;
    for (const std::string& s : sets) args += " --set " + s;
    const test::RunResult run = test::runRtsim(args);
    EXPECT_EQ(run.status, 0) << run.output;
    return test::readJsonFile(dir + "/stats.json");
}

/// The clocked chip's frame cycles.
double chipCycles(const std::string& tag, const std::string& scene, int w, int h,
                  const std::vector<std::string>& sets) {
    return chipStats(tag, scene, w, h, sets)["frame"]["cycles"].get<double>();
}

struct AccuracyCase {
    std::string name;
    std::string scene;
    int width = 64, height = 64;
    std::vector<std::string> sets;
};

std::ostream& operator<<(std::ostream& os, const AccuracyCase& c) {
    return os << c.name;
}

class TlmAccuracy : public ::testing::TestWithParam<AccuracyCase> {};

// The documented accuracy of the mode (README, "Fidelity modes"): the frame within 8% of the
// clocked chip's, on a compute-bound and a memory-bound configuration, one and two pipelines,
// and a DRAM queue of one entry.
TEST_P(TlmAccuracy, FrameWithinEightPercentOfTheCycleModel) {
    const AccuracyCase& c = GetParam();
    const double chip = chipCycles(c.name, c.scene, c.width, c.height, c.sets);
    const TlmRun t = tlmFrame(c.scene, c.width, c.height, c.sets);
    ASSERT_GT(chip, 0);
    EXPECT_NEAR(t.cycles / chip, 1.0, 0.08) << "tlm " << t.cycles << " vs cycle " << chip;
    EXPECT_GT(t.totals.events, t.totals.totals.chip.tu.packets);
}

INSTANTIATE_TEST_SUITE_P(
    Configs, TlmAccuracy,
    ::testing::Values(
        AccuracyCase{"cornell_default", "cornell", 64, 64, {}},
        AccuracyCase{"cornell_slow_dram", "cornell", 64, 64,
                     {"dram.model=simple", "dram.bandwidth_gbps=1.0", "dram.latency_ns=200"}},
        AccuracyCase{"balls_two_pipelines", test::sharedScene("nff/balls.nff"), 48, 32,
                     {"pipelines=2", "packet.rays=16"}},
        // A one-entry DRAM queue: every request waits for the one before to be answered
        // (without the queue's entries the model ran 45 % short of the chip here).
        AccuracyCase{"cornell_queue_depth_1", "cornell", 64, 64, {"dram.queue_depth=1"}},
        AccuracyCase{"cornell_simple_dram_queue_depth_1", "cornell", 64, 64,
                     {"dram.model=simple", "dram.queue_depth=1"}}),
    [](const ::testing::TestParamInfo<AccuracyCase>& i) { return i.param.name; });

// A frame bound by its framebuffer writes (cornell_box.obj under saarcor: 1 MiB written, 7 KiB
// read, the DRAM's queue full nearly all the frame): the pipelines' writers are held by the
// full queue and their rows reach the banks interleaved, as the chip's memory interface grants
// them, so the row hits and the frame follow the chip's. With each tile's writes booked
// together (before 2026-12-25) the row hits were 8,257 against the chip's 14,113 and the frame
// 11 % short.
TEST(TlmModel, AWriteBoundFrameInterleavesThePipelinesRows) {
    const std::string scene = test::sharedScene("obj/cornell_box.obj");
    const nlohmann::json chip = chipStats("write_bound", scene, 256, 256, {}, "saarcor");
    const double chip_cycles = chip["frame"]["cycles"].get<double>();
    const double chip_hits = chip["stats"]["dram"]["channel0"]["row_hits"].get<double>();
    const tlm::TlmTotals t = tlmFrame(scene, 256, 256, {}, "saarcor").totals;
    EXPECT_NEAR(t.cycles / chip_cycles, 1.0, 0.03) << "tlm " << t.cycles << " vs " << chip_cycles;
    EXPECT_NEAR(double(t.dram.row_hits) / chip_hits, 1.0, 0.1)
        << "tlm " << t.dram.row_hits << " vs " << chip_hits;
    EXPECT_EQ(t.dram.writes, 256u * 256u * 16u / 64u);
}

// The frame follows the parameters that limit it: a slower DRAM, fewer threads and a longer
// step each make it longer; the work counters do not move.
TEST(TlmModel, FrameFollowsTheLimitingParameters) {
    const TlmRun base = tlmFrame("cornell", 32, 32, {});
    const TlmRun slow_dram = tlmFrame(
        "cornell", 32, 32, {"dram.model=simple", "dram.bandwidth_gbps=0.5", "dram.latency_ns=400"});
    const TlmRun one_thread = tlmFrame("cornell", 32, 32, {"traversal.threads=1"});
    const TlmRun slow_step = tlmFrame("cornell", 32, 32, {"traversal.step_latency=8"});
    EXPECT_GT(slow_dram.cycles, 1.2 * base.cycles);
    EXPECT_GT(one_thread.cycles, 1.5 * base.cycles);
    EXPECT_GT(slow_step.cycles, 1.2 * base.cycles);
    EXPECT_EQ(one_thread.totals.totals.chip.tu.traversal_steps,
              base.totals.totals.chip.tu.traversal_steps);
    // Every resource's busy time fits in the frame.
    for (const tlm::Occupancy& o : base.totals.occupancy) {
        EXPECT_GE(o.busy, 0) << o.unit;
        EXPECT_LE(o.utilisation(base.cycles), 1.0 + 1e-9) << o.unit;
    }
    EXPECT_FALSE(tlm::busiestResource(base.totals).empty());
}

// Framebuffer writes are split as the chip splits them: at a DRAM interleave block smaller
// than a line, each write is one block (and lands on that block's channel).
TEST(TlmModel, FramebufferWritesFollowTheInterleaveBlock) {
    const TlmRun r = tlmFrame(
        "cornell", 16, 16,
        {"dram.bus_bytes=4", "dram.interleave_bytes=32", "caches.node.line_bytes=32",
         "caches.list.line_bytes=32", "caches.triangle.line_bytes=32",
         "caches.shading.line_bytes=32", "caches.texture.line_bytes=32"});
    EXPECT_EQ(r.totals.totals.frame.dram_bytes_written, 16u * 16u * 16u);
    EXPECT_EQ(r.totals.dram.writes, 16u * 16u * 16u / 32u);
    const TlmRun line = tlmFrame("cornell", 16, 16, {});
    EXPECT_EQ(line.totals.dram.writes, 16u * 16u * 16u / 64u);
}

// In reduced formats the packet model computes as the TU and IU do: every lane's hit equals the
// golden model's in the same formats, and the conservative fp16 traversal's extra steps make the
// frame longer than float's, as in the cycle model (chip_formats_test).
TEST(TlmModel, ReducedFormatsWalkAsTheChipDoes) {
    const std::string fl = test::makeTempDir("tlm_fmt_float");
    const std::string f16 = test::makeTempDir("tlm_fmt_fp16");
    const std::string base = "run cornell --width 32 --height 32 --fidelity tlm ";
    ASSERT_EQ(test::runRtsim(base + "--out " + fl).status, 0);
    const test::RunResult r = test::runRtsim(
        base + "--set traversal.format=fp16 --set intersection.format=fp16 --out " + f16);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json a = test::readJsonFile(fl + "/stats.json");
    const nlohmann::json b = test::readJsonFile(f16 + "/stats.json");
    EXPECT_TRUE(b["comparison"]["hits_match_golden"].get<bool>());
    EXPECT_GT(b["comparison"]["lanes_checked"].get<uint64_t>(), 0u);
    EXPECT_GT(b["traversal"]["steps_per_ray"].get<double>(),
              a["traversal"]["steps_per_ray"].get<double>());
    EXPECT_GT(b["frame"]["cycles"].get<uint64_t>(), a["frame"]["cycles"].get<uint64_t>());
}

// ---- the CLI ------------------------------------------------------------------------------

TEST(TlmCli, RunWritesTheSharedSchemaWithOccupancy) {
    const std::string dir = test::makeTempDir("tlm_cli");
    const test::RunResult r =
        test::runRtsim("run cornell --width 32 --height 32 --fidelity tlm --out " + dir);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(dir + "/stats.json");
    EXPECT_EQ(j["fidelity"]["mode"], "tlm");
    EXPECT_TRUE(j["fidelity"]["occupancy"].is_object());
    const std::string busiest = j["fidelity"]["bounding_unit"].get<std::string>();
    EXPECT_TRUE(j["fidelity"]["occupancy"].contains(busiest)) << busiest;
    EXPECT_GT(j["fidelity"]["events"].get<uint64_t>(), 0u);
    EXPECT_GT(j["fidelity"]["dram"]["reads"].get<uint64_t>(), 0u);
    EXPECT_GT(j["frame"]["cycles"].get<uint64_t>(), 0u);
    // The simulated frame is no faster than any bound.
    EXPECT_GE(double(j["frame"]["cycles"].get<uint64_t>()) + 1,
              j["bounds"]["tightest_cycles"].get<double>());
    EXPECT_EQ(j["dram"]["bytes_written"].get<uint64_t>(), 32u * 32u * 16u);
    EXPECT_TRUE(j["comparison"]["hits_match_golden"].get<bool>());
    EXPECT_TRUE(j["units"]["tu"]["busy"].is_null()) << j["units"].dump();
    EXPECT_NE(r.output.find("tlm event model"), std::string::npos) << r.output;
}

TEST(TlmCli, SampledAnalyticAndBadSampleOptionsAreRefusedWithTheReason) {
    const std::string dir = test::makeTempDir("tlm_cli_bad");
    const test::RunResult sampled = test::runRtsim(
        "run cornell --width 32 --height 32 --fidelity analytic --sample 1/4 --out " + dir);
    EXPECT_EQ(sampled.status, 2) << sampled.output;
    EXPECT_NE(sampled.output.find("--sample"), std::string::npos) << sampled.output;
    const test::RunResult chunk = test::runRtsim(
        "run cornell --width 32 --height 32 --fidelity tlm --sample-chunk 4 --out " + dir);
    EXPECT_EQ(chunk.status, 2) << chunk.output;
}

// Sampling the tlm mode: sampling every tile reproduces the full tlm frame exactly (cycles,
// DRAM bytes, hit rates), and a 1/4 sample estimates it with intervals, in the sampling
// schema of the cycle mode.
TEST(TlmSampled, EveryTileReproducesTheFrameAndAQuarterEstimatesIt) {
    const std::string full = test::makeTempDir("tlm_sampled_full");
    const std::string all = test::makeTempDir("tlm_sampled_all");
    const std::string quarter = test::makeTempDir("tlm_sampled_quarter");
    const std::string common =
        "run cornell --width 64 --height 64 --fidelity tlm --set shading.packets_in_flight=2 ";
    ASSERT_EQ(test::runRtsim(common + "--out " + full).status, 0);
    const test::RunResult r1 = test::runRtsim(common + "--sample 1/1 --out " + all);
    ASSERT_EQ(r1.status, 0) << r1.output;
    const test::RunResult r4 =
        test::runRtsim(common + "--sample 1/4 --seed 2 --out " + quarter);  // renders 30 of 64
    ASSERT_EQ(r4.status, 0) << r4.output;
    const nlohmann::json f = test::readJsonFile(full + "/stats.json");
    const nlohmann::json a = test::readJsonFile(all + "/stats.json");
    const nlohmann::json q = test::readJsonFile(quarter + "/stats.json");
    EXPECT_EQ(a["fidelity"]["mode"], "tlm-sampled");
    EXPECT_EQ(a["frame"]["cycles"], f["frame"]["cycles"]);
    EXPECT_EQ(a["dram"]["bytes_read"], f["dram"]["bytes_read"]);
    EXPECT_EQ(a["dram"]["bytes_written"], f["dram"]["bytes_written"]);
    for (const char* k : {"node", "list", "triangle", "shading"})
        EXPECT_NEAR(a["caches"][k]["hit_rate"].get<double>(),
                    f["caches"][k]["hit_rate"].get<double>(), 1e-12)
            << k;
    // The quarter: an estimate with an interval, the simulated run smaller than the frame.
    ASSERT_TRUE(q.contains("sampling")) << q.dump();
    const nlohmann::json& est = q["sampling"]["estimates"]["cycles"];
    EXPECT_LE(est["ci95_low"].get<double>(), est["value"].get<double>());
    EXPECT_GE(est["ci95_high"].get<double>(), est["value"].get<double>());
    EXPECT_LT(q["sampling"]["simulated"]["frame"]["cycles"].get<double>(),
              f["frame"]["cycles"].get<double>());
    EXPECT_NEAR(q["frame"]["cycles"].get<double>() / f["frame"]["cycles"].get<double>(), 1.0,
                0.5);
    EXPECT_TRUE(q["comparison"]["hits_match_golden"].get<bool>());
}

}  // namespace
}  // namespace rtsim
