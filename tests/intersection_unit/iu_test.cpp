// Tests of the intersection unit (intersection_unit/intersection_unit.h): bit-exact results
// against the datapath for the three tests, the cycle of a single job's result, sustained
// throughput, and a randomised back-pressure run with a scoreboard. Triangle records come from
// the memory image of the "cornell" scene (tessellation 0) through a fixed- or random-latency
// test memory (tests/mem_cache_testbench.h).
#include <gtest/gtest.h>

#include "support/unit_test_scene.h"

#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <systemc>

#include "datapath/intersect_triangle.h"
#include "intersection_unit/intersection_unit.h"
#include "support/mem_cache_testbench.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "support/rtl_test_util.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"

namespace rtsim::iu {
namespace {

using rtl::IntersectionJob;
using rtl::IntersectionResult;

constexpr int kThreads = 4;
constexpr int kLanes = 32;

struct SceneImage : test::UnitTestScene {
    uint64_t triangles_base = 0;
};

SceneImage loadCornell(TriangleTestKind test) {
    SceneImage s;
    static_cast<test::UnitTestScene&>(s) = test::loadUnitTestScene(
        test == TriangleTestKind::UnitTriangle ? TriangleRecordKind::UnitTriangle
                                               : TriangleRecordKind::Vertices);
    s.triangles_base = s.image.section("triangles").base;
    return s;
}

/// Rays of every lane: most aim at the centroid of a random triangle, the same for each group
/// of four lanes (from a random origin around the scene, some with a shortened interval), the
/// rest go in random directions.
/// `targets[thread][lane]` is the aimed-at triangle (or a random one).
void fillRays(rtl::RayBuffer& rays, const Scene& scene, std::mt19937& rng,
              std::vector<std::vector<uint32_t>>& targets) {
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const Triangle& t : scene.triangles)
        for (const glm::vec3& p : t.p) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    glm::vec3 ext = hi - lo;
    const uint32_t n = uint32_t(scene.triangles.size());
    targets.assign(rays.threads(), std::vector<uint32_t>(rays.lanes()));
    for (int th = 0; th < rays.threads(); ++th)
        for (int l = 0; l < rays.lanes(); ++l) {
            // Lanes in groups of four aim at the same triangle (as a packet's rays would).
            uint32_t tri = l % 4 == 0 ? uint32_t(rng() % n) : targets[th][l - 1];
            targets[th][l] = tri;
            Ray r;
            r.org = lo - 0.25f * ext + 1.5f * ext * glm::vec3(u01(rng), u01(rng), u01(rng));
            if (rng() % 10 < 7) {
                const Triangle& t = scene.triangles[tri];
                glm::vec3 c = (t.p[0] + t.p[1] + t.p[2]) / 3.0f;
                r.dir = c - r.org;
                if (r.dir == glm::vec3(0.0f)) r.dir = glm::vec3(0.0f, 0.0f, 1.0f);
                int mode = int(rng() % 4);
                if (mode == 1) r.tmax = 0.5f + u01(rng);  // ends short of or just past it
                if (mode == 2) r.tmin = 0.9f + 0.2f * u01(rng);
            } else {
                r.dir = glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
                if (r.dir == glm::vec3(0.0f)) r.dir = glm::vec3(1.0f, 0.0f, 0.0f);
            }
            rays.write(th, l, r);
        }
}

/// The reference: the datapath's test on the image's record, lane by lane, empty Hit.
IntersectionResult reference(const IntersectionJob& job, const SceneImage& s,
                             const rtl::RayBuffer& rays, TriangleTestKind test) {
    IntersectionResult r;
    r.thread = job.thread;
    r.tri_id = job.tri_id;
    r.lane_mask = job.lane_mask;
    r.tag = job.tag;
    const uint8_t* bytes = s.image.bytes.data() + s.triangles_base +
                           uint64_t(kTriangleRecordBytes) * job.tri_id;
    TriangleRecord v = decodeRecord<TriangleRecord>(bytes);
    UnitTriangleRecord u = decodeRecord<UnitTriangleRecord>(bytes);
    for (int l = 0; l < rays.lanes(); ++l) {
        if (!(job.lane_mask >> l & 1)) continue;
        Hit h;
        if (intersectTriangle(test, rays.ray(job.thread, l), &v, &u, job.tri_id, h)) {
            r.hit_mask |= uint64_t(1) << l;
            r.candidates[l] = h;
        }
    }
    return r;
}

bool sameBits(const Hit& a, const Hit& b) {
    return std::memcmp(&a.t, &b.t, 4) == 0 && std::memcmp(&a.u, &b.u, 4) == 0 &&
           std::memcmp(&a.v, &b.v, 4) == 0 && a.prim == b.prim;
}

/// Compares everything a result carries; returns "" if equal, else what differs.
std::string compare(const IntersectionResult& got, const IntersectionResult& want) {
    if (got.thread != want.thread || got.tri_id != want.tri_id ||
        got.lane_mask != want.lane_mask || got.tag != want.tag)
        return "job fields differ (tag " + std::to_string(got.tag) + ")";
    if (got.hit_mask != want.hit_mask)
        return "hit_mask differs for tag " + std::to_string(got.tag);
    for (int l = 0; l < rtl::kMaxPacketLanes; ++l)
        if (!sameBits(got.candidates[l], want.candidates[l]))
            return "candidate of lane " + std::to_string(l) + " differs for tag " +
                   std::to_string(got.tag);
    return "";
}

struct BenchParams : test::StallProfile {
    IntersectionUnitConfig cfg;
};

struct Received {
    uint64_t cycle;  ///< cycle the sink popped it (= first visible when the sink never stalls)
    IntersectionResult result;
};

struct BenchOutcome {
    std::vector<uint64_t> push_cycles;
    std::vector<Received> received;
    std::vector<uint64_t> first_visible;  ///< per tag: first cycle the result was visible
    std::vector<mem::testbench::TestMemory::Taken> taken;
    IntersectionUnitStats stats;
    double lane_utilisation = 0.0;
    bool idle_at_end = false;
};

/// Builds one design (unit, test memory, job source, result sink), runs it until every job is
/// answered or max_cycles, and returns what happened. Sets every job's tag to its index.
BenchOutcome runBench(const BenchParams& p, SceneImage& s, const rtl::RayBuffer& rays,
                      std::vector<IntersectionJob>& jobs) {
    for (size_t i = 0; i < jobs.size(); ++i) jobs[i].tag = uint32_t(i);
    IntersectionUnitConfig cfg = p.cfg;
    cfg.triangles_base = s.triangles_base;
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<IntersectionJob> job_ch("jobs", 2);
    rtl::Channel<IntersectionResult> result_ch("results", 2);
    rtl::Channel<rtl::MemRequest> req_ch("req", 4);
    rtl::Channel<rtl::MemResponse> resp_ch("resp", 4);
    IntersectionUnit iu("iu", cfg, rays);
    iu.clk(clock);
    iu.bind(job_ch, result_ch, req_ch, resp_ch);
    mem::testbench::TestMemory memory("mem", s.image.bytes, p.mem_latency_min, p.mem_latency_max,
                                      p.seed, p.mem_accept_permille);
    memory.clk(clock);
    memory.req_in = &req_ch;
    memory.resp_out = &resp_ch;

    BenchOutcome out;
    out.first_visible.assign(jobs.size(), UINT64_MAX);
    std::mt19937 rng(p.seed * 7919u + 13u);
    size_t next = 0;
    test::EdgeProcess source("source", [&](uint64_t c) {
        if (next < jobs.size() && job_ch.canPush() &&
            (p.source_push_permille >= 1000 || rng() % 1000 < p.source_push_permille)) {
            job_ch.push(jobs[next++]);
            out.push_cycles.push_back(c);
        }
    });
    source.clk(clock);
    test::EdgeProcess sink("sink", [&](uint64_t c) {
        for (const IntersectionResult& r : result_ch.peekAll())
            if (r.tag < out.first_visible.size() && out.first_visible[r.tag] == UINT64_MAX)
                out.first_visible[r.tag] = c;
        if (result_ch.canPop() &&
            (p.sink_accept_permille >= 1000 || rng() % 1000 < p.sink_accept_permille)) {
            out.received.push_back({c, result_ch.pop()});
            if (out.received.size() == jobs.size()) sc_core::sc_stop();
        }
    });
    sink.clk(clock);
    rtl::StatsRegistry reg;
    iu.registerStats(reg, "iu");
    if (!jobs.empty()) test::runCycles(p.max_cycles, 1.0);
    // A few more edges are not run after sc_stop; the unit must be empty by now.
    out.taken = memory.taken();
    out.stats = iu.stats();
    out.lane_utilisation = reg.value("iu.lane_utilisation");
    out.idle_at_end = iu.idle();
    return out;
}

uint32_t ceilDiv(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

// ---- (1) bit-exactness ------------------------------------------------------------------

void checkBitExact(TriangleTestKind test) {
    SceneImage s = loadCornell(test);
    rtl::RayBuffer rays(kThreads, kLanes);
    std::mt19937 rng(2024u + uint32_t(test));
    std::vector<std::vector<uint32_t>> targets;
    fillRays(rays, s.scene, rng, targets);
    const uint32_t n = uint32_t(s.scene.triangles.size());
    std::vector<IntersectionJob> jobs;
    for (int th = 0; th < kThreads; ++th)
        for (int l = 0; l < kLanes; ++l) {
            IntersectionJob j;
            j.thread = uint16_t(th);
            j.tri_id = targets[th][l];
            uint64_t mask = (uint64_t(rng()) << 32 | rng()) & ((uint64_t(1) << kLanes) - 1);
            j.lane_mask = mask | (uint64_t(1) << l);  // always test the aiming lane
            jobs.push_back(j);
            j.lane_mask = uint64_t(0xF) << (l / 4 * 4);  // the lane's group of four
            jobs.push_back(j);
            j.tri_id = uint32_t(rng() % n);  // and a random triangle for every lane
            j.lane_mask = (l % 3 == 0) ? ((uint64_t(1) << kLanes) - 1) : (uint64_t(1) << l);
            jobs.push_back(j);
        }
    BenchParams p;
    p.cfg.test = test;
    p.cfg.lanes = 4;
    p.cfg.latency = 6;
    p.cfg.jobs_in_flight = 8;
    p.mem_latency_min = 3;
    p.mem_latency_max = 9;
    BenchOutcome o = runBench(p, s, rays, jobs);
    ASSERT_EQ(o.received.size(), jobs.size());
    std::vector<int> seen(jobs.size(), 0);
    uint64_t hits = 0, tests = 0;
    for (const Received& r : o.received) {
        ASSERT_LT(r.result.tag, jobs.size());
        ++seen[r.result.tag];
        std::string diff = compare(r.result, reference(jobs[r.result.tag], s, rays, test));
        EXPECT_EQ(diff, "");
        hits += __builtin_popcountll(r.result.hit_mask);
        tests += __builtin_popcountll(r.result.lane_mask);
    }
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << "job " << i;
    EXPECT_EQ(o.stats.lane_tests, tests);
    EXPECT_EQ(o.stats.hits, hits);
    EXPECT_EQ(o.stats.jobs, jobs.size());
    // The rays must make the comparison meaningful: many crossings, many misses.
    EXPECT_GT(hits, tests / 10) << "too few hits to test anything";
    EXPECT_LT(hits, tests) << "no misses";
    std::printf("[iu] %s: %zu jobs, %llu lane tests, %llu hits, %llu cycles\n",
                triangleTestName(test), jobs.size(), (unsigned long long)tests,
                (unsigned long long)hits, (unsigned long long)o.stats.cycles);
}

TEST(IuBitExact, Watertight) { checkBitExact(TriangleTestKind::Watertight); }
TEST(IuBitExact, MollerTrumbore) { checkBitExact(TriangleTestKind::MollerTrumbore); }
TEST(IuBitExact, UnitTriangle) { checkBitExact(TriangleTestKind::UnitTriangle); }

// ---- (2) cycle boundary -------------------------------------------------------------------

/// One job of `k` lanes for triangle `tri` pushed at cycle 0; memory latency M. The contract:
/// taken at 1 with its requests pushed at 1; the memory takes piece i at 2 + i and makes it
/// visible M cycles later, so D = 2 + M + (pieces - 1); result visible at
/// D + ceil(k / lanes) - 1 + latency, and not one cycle earlier.
void checkSingleJob(uint32_t tri, int k, uint32_t lanes, uint32_t latency, uint32_t M,
                    int expect_pieces, uint64_t expect_cycle) {
    SceneImage s = loadCornell(TriangleTestKind::Watertight);
    rtl::RayBuffer rays(1, kLanes);
    std::mt19937 rng(7);
    std::vector<std::vector<uint32_t>> targets;
    fillRays(rays, s.scene, rng, targets);
    IntersectionJob j;
    j.tri_id = tri;
    j.lane_mask = (uint64_t(1) << k) - 1;
    BenchParams p;
    p.cfg.lanes = lanes;
    p.cfg.latency = latency;
    p.mem_latency_min = p.mem_latency_max = M;
    p.max_cycles = 200;
    std::vector<IntersectionJob> jobs{j};
    BenchOutcome o = runBench(p, s, rays, jobs);
    ASSERT_EQ(o.push_cycles.size(), 1u);
    EXPECT_EQ(o.push_cycles[0], 0u);
    ASSERT_EQ(int(o.taken.size()), expect_pieces);
    for (int i = 0; i < expect_pieces; ++i) EXPECT_EQ(o.taken[i].cycle, uint64_t(2 + i));
    uint64_t D = 2 + M + uint64_t(expect_pieces - 1);
    EXPECT_EQ(expect_cycle, D + ceilDiv(uint32_t(k), lanes) - 1 + latency);  // the formula
    ASSERT_EQ(o.received.size(), 1u);
    EXPECT_EQ(o.first_visible[0], expect_cycle) << "visible one cycle early or late";
    EXPECT_EQ(o.received[0].cycle, expect_cycle);
    EXPECT_EQ(o.stats.busy_cycles, ceilDiv(uint32_t(k), lanes));
    EXPECT_EQ(o.stats.record_bytes_requested, 48u);
    EXPECT_TRUE(o.idle_at_end);
}

// Record 0 lies in one 64-byte line; record 1 (bytes 48..95) spans two.
TEST(IuCycle, OnePieceOneBeat) { checkSingleJob(0, 1, 4, 8, 5, 1, 15); }
TEST(IuCycle, TwoPiecesThreeBeats) { checkSingleJob(1, 10, 4, 8, 5, 2, 18); }
TEST(IuCycle, LatencyOneLaneOne) { checkSingleJob(3, 3, 1, 1, 5, 1, 10); }

// ---- (3) throughput -----------------------------------------------------------------------

/// A stream of `count` jobs of k lanes, pushed one per cycle; records in one line when
/// `one_piece` (the test memory takes one request per cycle). Every result after the first
/// must follow the previous one by exactly ceil(k / lanes) cycles, in job order.
void checkThroughput(uint32_t lanes, int k, bool one_piece, double expect_util) {
    SceneImage s = loadCornell(TriangleTestKind::MollerTrumbore);
    rtl::RayBuffer rays(kThreads, kLanes);
    std::mt19937 rng(11);
    std::vector<std::vector<uint32_t>> targets;
    fillRays(rays, s.scene, rng, targets);
    const uint32_t n = uint32_t(s.scene.triangles.size());
    std::vector<IntersectionJob> jobs;
    for (int i = 0; i < 300; ++i) {
        IntersectionJob j;
        j.thread = uint16_t(i % kThreads);
        uint32_t tri = uint32_t(rng() % n);
        if (one_piece) tri = tri / 4 * 4 + ((rng() & 1) ? 3 : 0);  // 48 * tri % 64 is 0 or 16
        j.tri_id = tri < n ? tri : 0;
        j.lane_mask = ((uint64_t(1) << k) - 1) << (rng() % (kLanes - k + 1));
        jobs.push_back(j);
    }
    BenchParams p;
    p.cfg.test = TriangleTestKind::MollerTrumbore;
    p.cfg.lanes = lanes;
    p.cfg.latency = 8;
    p.cfg.jobs_in_flight = 16;
    p.mem_latency_min = p.mem_latency_max = 10;
    BenchOutcome o = runBench(p, s, rays, jobs);
    ASSERT_EQ(o.received.size(), jobs.size());
    const uint64_t interval = ceilDiv(uint32_t(k), lanes);
    for (size_t i = 0; i < o.received.size(); ++i) {
        EXPECT_EQ(o.received[i].result.tag, i) << "out of order with in-order memory";
        if (i > 0) {
            EXPECT_EQ(o.received[i].cycle - o.received[i - 1].cycle, interval) << i;
        }
    }
    EXPECT_EQ(o.stats.busy_cycles, jobs.size() * interval);
    EXPECT_DOUBLE_EQ(o.lane_utilisation, expect_util);
    std::printf("[iu] lanes %u k %d: %zu jobs, results %llu .. %llu (%.3f cycles/job)\n", lanes,
                k, jobs.size(), (unsigned long long)o.received.front().cycle,
                (unsigned long long)o.received.back().cycle,
                double(o.received.back().cycle - o.received.front().cycle) /
                    double(jobs.size() - 1));
}

TEST(IuThroughput, FourLanesFourLaneJobs) { checkThroughput(4, 4, true, 1.0); }
TEST(IuThroughput, EightLanesFiveLaneJobs) { checkThroughput(8, 5, true, 5.0 / 8.0); }
TEST(IuThroughput, FourLanesTenLaneJobs) { checkThroughput(4, 10, false, 10.0 / 12.0); }

// ---- (4) randomised back-pressure -----------------------------------------------------------

/// Random stalls on the job input, the memory (acceptance and latency, so records return out of
/// order) and the result output; a scoreboard checks that every job is answered exactly once
/// with the reference result and that the unit ends empty (no deadlock, no loss).
void checkRandomBackpressure(uint32_t lanes, uint32_t latency, uint32_t slots, uint32_t seed) {
    SceneImage s = loadCornell(TriangleTestKind::Watertight);
    rtl::RayBuffer rays(kThreads, kLanes);
    std::mt19937 rng(99 + seed);
    std::vector<std::vector<uint32_t>> targets;
    fillRays(rays, s.scene, rng, targets);
    std::vector<IntersectionJob> jobs;
    for (int i = 0; i < 600; ++i) {
        IntersectionJob j;
        j.thread = uint16_t(rng() % kThreads);
        int lane = int(rng() % kLanes);
        j.tri_id = (rng() % 2) ? targets[j.thread][lane]
                               : uint32_t(rng() % s.scene.triangles.size());
        uint64_t mask = (uint64_t(rng()) << 32 | rng()) & ((uint64_t(1) << kLanes) - 1);
        if (i % 5 == 0) mask &= mask >> 3 & mask >> 7;  // sparse
        if (i % 50 == 7) {
            mask = 0;  // no lanes at all
        } else {
            mask |= uint64_t(1) << lane;
        }
        j.lane_mask = mask;
        jobs.push_back(j);
    }
    BenchParams p;
    p.cfg.lanes = lanes;
    p.cfg.latency = latency;
    p.cfg.jobs_in_flight = slots;
    p.mem_latency_min = 1;
    p.mem_latency_max = 24;
    p.mem_accept_permille = 600;
    p.sink_accept_permille = 350;
    p.source_push_permille = 700;
    p.seed = seed;
    BenchOutcome o = runBench(p, s, rays, jobs);
    ASSERT_EQ(o.received.size(), jobs.size()) << "deadlock or lost results";
    std::vector<int> seen(jobs.size(), 0);
    bool out_of_order = false;
    uint64_t tests = 0;
    for (size_t i = 0; i < o.received.size(); ++i) {
        const IntersectionResult& r = o.received[i].result;
        ASSERT_LT(r.tag, jobs.size());
        ++seen[r.tag];
        EXPECT_EQ(compare(r, reference(jobs[r.tag], s, rays, TriangleTestKind::Watertight)), "");
        if (i > 0 && r.tag < o.received[i - 1].result.tag) out_of_order = true;
        tests += __builtin_popcountll(jobs[i].lane_mask);
    }
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << "job " << i;
    EXPECT_TRUE(out_of_order) << "random memory latency should reorder some records";
    EXPECT_EQ(o.stats.jobs, jobs.size());
    EXPECT_EQ(o.stats.results, jobs.size());
    EXPECT_EQ(o.stats.lane_tests, tests);
    EXPECT_GT(o.stats.stall_output_cycles, 0u);
    EXPECT_GT(o.stats.stall_memory_cycles, 0u);
    EXPECT_EQ(o.stats.busy_cycles + o.stats.stall_memory_cycles + o.stats.stall_output_cycles +
                  o.stats.idle_cycles,
              o.stats.cycles);
    EXPECT_TRUE(o.idle_at_end);
    std::printf("[iu] backpressure lanes %u latency %u slots %u: %llu cycles, busy %llu, "
                "stall memory %llu, output %llu, idle %llu, utilisation %.3f\n",
                lanes, latency, slots, (unsigned long long)o.stats.cycles,
                (unsigned long long)o.stats.busy_cycles,
                (unsigned long long)o.stats.stall_memory_cycles,
                (unsigned long long)o.stats.stall_output_cycles,
                (unsigned long long)o.stats.idle_cycles, o.lane_utilisation);
}

TEST(IuBackpressure, RandomStallsScoreboard) { checkRandomBackpressure(3, 5, 6, 5); }
TEST(IuBackpressure, LatencyOneTwoSlots) { checkRandomBackpressure(2, 1, 2, 17); }
TEST(IuBackpressure, WideDeepManySlots) { checkRandomBackpressure(16, 20, 32, 23); }

TEST(IuConfig, RejectsOutOfRange) {
    // The field the builder copies: validate().
    IntersectionUnitConfig c;
    EXPECT_NO_THROW(c.validate("iu"));
    c.line_bytes = 48;
    EXPECT_THROW(c.validate("iu"), rtl::ConfigError);
    // The keys: the registry.
    rtl::ParamRegistry reg;
    IntersectionUnitConfig d;
    IntersectionUnitConfig::declareParams(reg, "iu", d);
    reg.set("iu.test=unit-triangle");
    reg.set("iu.lanes=16");
    EXPECT_EQ(d.test, TriangleTestKind::UnitTriangle);
    EXPECT_EQ(d.lanes, 16u);
    EXPECT_THROW(reg.set("iu.lanes=0"), rtl::ConfigError);
    EXPECT_THROW(reg.set("iu.lanes=65"), rtl::ConfigError);
    EXPECT_THROW(reg.set("iu.latency=0"), rtl::ConfigError);
    EXPECT_THROW(reg.set("iu.format=nope"), rtl::ConfigError);
    EXPECT_EQ(d.lanes, 16u);
}

}  // namespace
}  // namespace rtsim::iu
