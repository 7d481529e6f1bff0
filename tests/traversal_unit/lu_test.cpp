// Tests of the list unit (traversal_unit/list_unit.h): the jobs of every leaf of a real tree
// against the tree's lists, the cycle of a single leaf's jobs, sustained throughput, and a
// randomised back-pressure run with a scoreboard. Lists come from the memory image of the
// "cornell" scene (tessellation 0) through a fixed- or random-latency test memory
// (tests/mem_cache_testbench.h).
#include <gtest/gtest.h>

#include "support/unit_test_scene.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include <systemc>

#include "support/mem_cache_testbench.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "support/rtl_test_util.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "traversal_unit/list_unit.h"

namespace rtsim::tu {
namespace {

using rtl::IntersectionJob;
using rtl::LeafRequest;

struct SceneImage : test::UnitTestScene {
    uint64_t lists_base = 0;
    std::vector<LeafRequest> leaves;  ///< every non-empty leaf of the tree (thread/mask/tag 0)
};

SceneImage loadCornell() {
    SceneImage s;
    static_cast<test::UnitTestScene&>(s) = test::loadUnitTestScene();
    s.lists_base = s.image.section("lists").base;
    for (const KdNode& n : s.tree.nodes)
        if (n.isLeaf() && n.triangleCount() > 0) {
            LeafRequest r;
            r.first = n.firstTriangle();
            r.count = n.triangleCount();
            s.leaves.push_back(r);
        }
    return s;
}

/// Lines of `line_bytes` touched by the list of `leaf`.
uint32_t linesTouched(const LeafRequest& leaf, uint64_t base, uint32_t line_bytes) {
    uint64_t a = base + 4 * uint64_t(leaf.first), b = a + 4 * uint64_t(leaf.count) - 1;
    return uint32_t(b / line_bytes - a / line_bytes + 1);
}

struct BenchParams : test::StallProfile {
    ListUnitConfig cfg;
    size_t job_depth = 2;  ///< depth of the job channel
};

struct Received {
    uint64_t cycle;  ///< cycle the sink popped it (= first visible when the sink never stalls)
    IntersectionJob job;
};

struct BenchOutcome {
    std::vector<uint64_t> push_cycles;
    std::vector<Received> received;
    std::vector<mem::testbench::TestMemory::Taken> taken;
    ListUnitStats stats;
    double ids_per_busy_cycle = 0.0;
    bool idle_at_end = false;
};

/// Builds one design (unit, test memory, leaf source, job sink), runs it until every job has
/// arrived or max_cycles, and returns what happened. Sets every leaf's tag to its index.
BenchOutcome runBench(const BenchParams& p, SceneImage& s, std::vector<LeafRequest>& leaves) {
    uint64_t total = 0;
    for (size_t i = 0; i < leaves.size(); ++i) {
        leaves[i].tag = uint32_t(i);
        total += leaves[i].count;
    }
    ListUnitConfig cfg = p.cfg;
    cfg.lists_base = s.lists_base;
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<LeafRequest> leaf_ch("leaves", 2);
    rtl::Channel<IntersectionJob> job_ch("jobs", p.job_depth);
    rtl::Channel<rtl::MemRequest> req_ch("req", 4);
    rtl::Channel<rtl::MemResponse> resp_ch("resp", 4);
    ListUnit lu("lu", cfg);
    lu.clk(clock);
    lu.bind(leaf_ch, job_ch, req_ch, resp_ch);
    mem::testbench::TestMemory memory("mem", s.image.bytes, p.mem_latency_min, p.mem_latency_max,
                                      p.seed, p.mem_accept_permille);
    memory.clk(clock);
    memory.req_in = &req_ch;
    memory.resp_out = &resp_ch;

    BenchOutcome out;
    std::mt19937 rng(p.seed * 7919u + 13u);
    size_t next = 0;
    test::EdgeProcess source("source", [&](uint64_t c) {
        if (next < leaves.size() && leaf_ch.canPush() &&
            (p.source_push_permille >= 1000 || rng() % 1000 < p.source_push_permille)) {
            leaf_ch.push(leaves[next++]);
            out.push_cycles.push_back(c);
        }
    });
    source.clk(clock);
    test::EdgeProcess sink("sink", [&](uint64_t c) {
        while (job_ch.canPop()) {
            if (p.sink_accept_permille < 1000 && rng() % 1000 >= p.sink_accept_permille) break;
            out.received.push_back({c, job_ch.pop()});
        }
        if (out.received.size() >= total) sc_core::sc_stop();
    });
    sink.clk(clock);
    rtl::StatsRegistry reg;
    lu.registerStats(reg, "lu");
    if (total > 0) test::runCycles(p.max_cycles, 1.0);
    out.taken = memory.taken();
    out.stats = lu.stats();
    out.ids_per_busy_cycle = reg.value("lu.ids_per_busy_cycle");
    out.idle_at_end = lu.idle();
    return out;
}

/// The scoreboard: every leaf's jobs are exactly its list entries, in list order, with its
/// thread, mask and tag; leaves follow each other in request order; each memory request lies
/// in one line; the counters agree. Returns the number of ids checked.
uint64_t checkAll(const BenchOutcome& o, const SceneImage& s,
                  const std::vector<LeafRequest>& leaves, uint32_t line_bytes) {
    uint64_t total = 0, lines = 0;
    for (const LeafRequest& l : leaves) {
        total += l.count;
        lines += linesTouched(l, s.lists_base, line_bytes);
    }
    EXPECT_EQ(o.received.size(), total) << "deadlock, loss or duplication";
    size_t i = 0;
    for (size_t li = 0; li < leaves.size() && i < o.received.size(); ++li) {
        const LeafRequest& l = leaves[li];
        for (uint32_t k = 0; k < l.count && i < o.received.size(); ++k, ++i) {
            const IntersectionJob& j = o.received[i].job;
            EXPECT_EQ(j.tag, l.tag) << "job " << i << ": leaves out of order";
            EXPECT_EQ(j.tri_id, s.tree.tri_ids[l.first + k]) << "leaf " << li << " entry " << k;
            EXPECT_EQ(j.thread, l.thread) << "leaf " << li;
            EXPECT_EQ(j.lane_mask, l.lane_mask) << "leaf " << li;
        }
    }
    EXPECT_EQ(o.stats.leaf_requests, leaves.size());
    EXPECT_EQ(o.stats.ids, total);
    EXPECT_EQ(o.stats.line_requests, lines);
    EXPECT_EQ(o.stats.list_bytes_requested, 4 * total);
    EXPECT_EQ(o.taken.size(), lines);
    for (const auto& t : o.taken) {
        EXPECT_FALSE(t.req.write);
        EXPECT_EQ(t.req.addr / line_bytes, (t.req.addr + t.req.size - 1) / line_bytes)
            << "request crosses a line";
    }
    EXPECT_EQ(o.stats.busy_cycles + o.stats.stall_memory_cycles + o.stats.stall_output_cycles +
                  o.stats.idle_cycles,
              o.stats.cycles);
    EXPECT_TRUE(o.idle_at_end);
    return total;
}

// ---- (1) content of every leaf ------------------------------------------------------------

void checkLeaves(uint32_t line_bytes, uint32_t ipc) {
    SceneImage s = loadCornell();
    ASSERT_GT(s.leaves.size(), 10u);
    std::mt19937 rng(2024u + line_bytes);
    std::vector<LeafRequest> leaves;
    for (int rep = 0; rep < 3; ++rep)
        for (LeafRequest l : s.leaves) {
            l.thread = uint16_t(rng() % 16);
            l.lane_mask = uint64_t(rng()) << 32 | rng();
            leaves.push_back(l);
        }
    std::shuffle(leaves.begin(), leaves.end(), rng);
    BenchParams p;
    p.cfg.line_bytes = line_bytes;
    p.cfg.ids_per_cycle = ipc;
    p.cfg.requests_in_flight = 8;
    p.job_depth = 2 * ipc;
    p.mem_latency_min = 3;
    p.mem_latency_max = 9;
    BenchOutcome o = runBench(p, s, leaves);
    uint64_t ids = checkAll(o, s, leaves, line_bytes);
    uint64_t spanning = 0;
    for (const LeafRequest& l : leaves) spanning += linesTouched(l, s.lists_base, line_bytes) > 1;
    EXPECT_GT(spanning, 0u) << "no leaf spans two lines: the test misses the split";
    std::printf("[lu] line %u ipc %u: %zu leaves (%llu spanning lines), %llu ids, %llu line "
                "requests, %llu cycles\n",
                line_bytes, ipc, leaves.size(), (unsigned long long)spanning,
                (unsigned long long)ids, (unsigned long long)o.stats.line_requests,
                (unsigned long long)o.stats.cycles);
}

TEST(LuContent, CornellLeavesLine64) { checkLeaves(64, 2); }
TEST(LuContent, CornellLeavesLine16) { checkLeaves(16, 1); }

// ---- (2) cycle boundary -------------------------------------------------------------------

/// One leaf of `count` entries starting `skip` entries after the first line-aligned entry of
/// the lists section, pushed at cycle 0; memory latency M. The contract: taken at 1, pieces
/// pushed at 1, the memory takes piece i at 2 + i and makes it visible (so it is taken) at
/// A_i = 2 + i + M; job k is pushed at e_k = max(A(piece of k), e_{k-1}, e_{k-ipc} + 1) and
/// visible at e_k + 1, not one cycle earlier. `expect` are those cycles, written out.
void checkSingleLeaf(uint32_t skip, uint32_t count, uint32_t ipc, uint32_t M,
                     uint32_t expect_pieces, const std::vector<uint64_t>& expect) {
    SceneImage s = loadCornell();
    const uint32_t line = 64;
    uint32_t aligned = uint32_t(((s.lists_base + line - 1) / line * line - s.lists_base) / 4);
    LeafRequest leaf;
    leaf.thread = 3;
    leaf.lane_mask = 0xF0F0;
    leaf.first = aligned + skip;
    leaf.count = count;
    ASSERT_LE(leaf.first + count, s.tree.tri_ids.size()) << "lists section too short";
    BenchParams p;
    p.cfg.line_bytes = line;
    p.cfg.ids_per_cycle = ipc;
    p.job_depth = 2 * ipc;
    p.mem_latency_min = p.mem_latency_max = M;
    p.max_cycles = 200;
    std::vector<LeafRequest> leaves{leaf};
    BenchOutcome o = runBench(p, s, leaves);
    checkAll(o, s, leaves, line);
    ASSERT_EQ(o.push_cycles.size(), 1u);
    EXPECT_EQ(o.push_cycles[0], 0u);
    ASSERT_EQ(o.taken.size(), expect_pieces);
    for (uint32_t i = 0; i < expect_pieces; ++i) EXPECT_EQ(o.taken[i].cycle, 2u + i);
    // The recurrence of the contract gives the written-out cycles.
    std::vector<uint64_t> e(count);
    for (uint32_t k = 0; k < count; ++k) {
        uint32_t piece = (skip * 4 + 4 * k) / line;
        e[k] = 2 + piece + M;
        if (k >= 1) e[k] = std::max(e[k], e[k - 1]);
        if (k >= ipc) e[k] = std::max(e[k], e[k - ipc] + 1);
        ASSERT_LT(k, expect.size());
        EXPECT_EQ(e[k] + 1, expect[k]) << "formula, job " << k;
    }
    ASSERT_EQ(o.received.size(), count);
    for (uint32_t k = 0; k < count; ++k)
        EXPECT_EQ(o.received[k].cycle, expect[k]) << "job " << k << " visible early or late";
}

// M = 5: one line visible at D = 7 -> jobs at D + 1 + floor(k / ipc).
TEST(LuCycle, OneLineOneIdPerCycle) { checkSingleLeaf(0, 3, 1, 5, 1, {8, 9, 10}); }
TEST(LuCycle, OneLineFourIdsPerCycle) { checkSingleLeaf(2, 6, 4, 5, 1, {8, 8, 8, 8, 9, 9}); }
// The last entry of line 0 and five of line 1: two requests; line 0 at 7, line 1 at 8.
TEST(LuCycle, TwoLinesFourIdsPerCycle) {
    checkSingleLeaf(15, 6, 4, 5, 2, {8, 9, 9, 9, 9, 10});
}
TEST(LuCycle, TwoLinesOneIdPerCycleLatencyOne) { checkSingleLeaf(14, 4, 1, 1, 2, {4, 5, 6, 7}); }

// ---- (3) throughput -----------------------------------------------------------------------

/// A stream of leaves, each of `count` entries inside one 64-byte line (or the tree's own
/// leaves when count is 0), memory latency 10. Once the first job is out, exactly
/// ids_per_cycle jobs must become visible every cycle until the last one.
void checkThroughput(uint32_t ipc, uint32_t count, size_t n_leaves) {
    SceneImage s = loadCornell();
    std::mt19937 rng(11 + ipc);
    std::vector<LeafRequest> leaves;
    const uint32_t entries = uint32_t(s.tree.tri_ids.size());
    const uint32_t per_line = 16;
    uint32_t aligned = uint32_t(((s.lists_base + 63) / 64 * 64 - s.lists_base) / 4);
    for (size_t i = 0; i < n_leaves; ++i) {
        LeafRequest l;
        if (count == 0) {
            l = s.leaves[rng() % s.leaves.size()];
        } else {
            uint32_t lines = (entries - aligned) / per_line;
            ASSERT_GT(lines, 0u);
            l.first = aligned + per_line * uint32_t(rng() % lines) +
                      uint32_t(rng() % (per_line - count + 1));
            l.count = count;
        }
        l.thread = uint16_t(i % 4);
        l.lane_mask = uint64_t(1) << (i % 64);
        leaves.push_back(l);
    }
    BenchParams p;
    p.cfg.ids_per_cycle = ipc;
    p.cfg.requests_in_flight = 16;
    p.job_depth = 2 * ipc;
    p.mem_latency_min = p.mem_latency_max = 10;
    BenchOutcome o = runBench(p, s, leaves);
    uint64_t total = checkAll(o, s, leaves, 64);
    ASSERT_EQ(o.received.size(), total);
    std::map<uint64_t, uint64_t> per_cycle;
    for (const Received& r : o.received) ++per_cycle[r.cycle];
    const uint64_t first = o.received.front().cycle, last = o.received.back().cycle;
    for (uint64_t c = first; c <= last; ++c) {
        uint64_t want = c < last ? ipc : (total - 1) % ipc + 1;
        EXPECT_EQ(per_cycle[c], want) << "cycle " << c;
    }
    EXPECT_EQ(o.stats.busy_cycles, (total + ipc - 1) / ipc);
    EXPECT_EQ(o.stats.stall_output_cycles, 0u);
    std::printf("[lu] ipc %u count %u: %zu leaves, %llu ids in cycles %llu .. %llu "
                "(%.3f ids/cycle), ids/busy cycle %.3f\n",
                ipc, count, leaves.size(), (unsigned long long)total, (unsigned long long)first,
                (unsigned long long)last, double(total) / double(last - first + 1),
                o.ids_per_busy_cycle);
}

TEST(LuThroughput, FourIdsPerCycleLeavesOfEight) { checkThroughput(4, 8, 200); }
TEST(LuThroughput, ThreeIdsPerCycleLeavesOfFive) { checkThroughput(3, 5, 200); }
TEST(LuThroughput, OneIdPerCycleTreeLeaves) { checkThroughput(1, 0, 300); }

// ---- (4) randomised back-pressure -----------------------------------------------------------

/// Random stalls on the leaf input, the memory (acceptance and latency, so pieces return out
/// of order) and the job output; the scoreboard checks every id exactly once, in order, and
/// that the unit ends empty (no deadlock).
void checkRandomBackpressure(uint32_t ipc, uint32_t slots, uint32_t line_bytes, uint32_t seed) {
    SceneImage s = loadCornell();
    std::mt19937 rng(99 + seed);
    std::vector<LeafRequest> leaves;
    for (int i = 0; i < 400; ++i) {
        LeafRequest l = s.leaves[rng() % s.leaves.size()];
        l.thread = uint16_t(rng() % 8);
        l.lane_mask = uint64_t(rng()) << 32 | rng();
        leaves.push_back(l);
    }
    BenchParams p;
    p.cfg.ids_per_cycle = ipc;
    p.cfg.requests_in_flight = slots;
    p.cfg.line_bytes = line_bytes;
    p.job_depth = ipc + 1;
    p.mem_latency_min = 1;
    p.mem_latency_max = 24;
    p.mem_accept_permille = 600;
    p.sink_accept_permille = 350;
    p.source_push_permille = 700;
    p.seed = seed;
    BenchOutcome o = runBench(p, s, leaves);
    checkAll(o, s, leaves, line_bytes);
    EXPECT_GT(o.stats.stall_output_cycles, 0u);
    EXPECT_GT(o.stats.stall_memory_cycles, 0u);
    std::printf("[lu] backpressure ipc %u slots %u line %u: %llu cycles, busy %llu, stall "
                "memory %llu, output %llu, idle %llu, slots full %llu, request full %llu\n",
                ipc, slots, line_bytes, (unsigned long long)o.stats.cycles,
                (unsigned long long)o.stats.busy_cycles,
                (unsigned long long)o.stats.stall_memory_cycles,
                (unsigned long long)o.stats.stall_output_cycles,
                (unsigned long long)o.stats.idle_cycles,
                (unsigned long long)o.stats.slots_full_cycles,
                (unsigned long long)o.stats.request_full_cycles);
}

TEST(LuBackpressure, RandomStallsScoreboard) { checkRandomBackpressure(3, 6, 64, 5); }
TEST(LuBackpressure, OneSlotLine16) { checkRandomBackpressure(1, 1, 16, 17); }
TEST(LuBackpressure, WideManySlots) { checkRandomBackpressure(16, 64, 32, 23); }

TEST(LuConfig, RejectsOutOfRange) {
    // The fields the builder copies: validate().
    ListUnitConfig c;
    EXPECT_NO_THROW(c.validate("lu"));
    c.line_bytes = 48;
    EXPECT_THROW(c.validate("lu"), rtl::ConfigError);
    c = {};
    c.lists_base = 2;
    EXPECT_THROW(c.validate("lu"), rtl::ConfigError);
    rtl::ParamRegistry reg;
    ListUnitConfig d;
    ListUnitConfig::declareParams(reg, "lu", d);
    reg.set("lu.ids_per_cycle=4");
    reg.set("lu.requests_in_flight=32");
    EXPECT_EQ(d.ids_per_cycle, 4u);
    EXPECT_EQ(d.requests_in_flight, 32u);
    // The keys: the registry.
    EXPECT_THROW(reg.set("lu.ids_per_cycle=0"), rtl::ConfigError);
    EXPECT_THROW(reg.set("lu.ids_per_cycle=17"), rtl::ConfigError);
    EXPECT_THROW(reg.set("lu.requests_in_flight=0"), rtl::ConfigError);
    EXPECT_THROW(reg.set("lu.requests_in_flight=65"), rtl::ConfigError);
    EXPECT_EQ(d.ids_per_cycle, 4u);
}

}  // namespace
}  // namespace rtsim::tu
