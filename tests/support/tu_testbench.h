// Test bench of the traversal unit (tests/tu_test.cpp): a TraversalUnit with a real ListUnit
// and IntersectionUnit behind it, three test memories over one memory image (node, list and
// triangle sides; tests/mem_cache_testbench.h), a packet source and a result sink, with
// optional random stalls on the source, the sink and the memories. Cycle numbers are rising
// edges counted from 0 by every module alike.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <systemc>

#include "intersection_unit/intersection_unit.h"
#include "support/mem_cache_testbench.h"
#include "rtl_model/channel.h"
#include "rtl_model/payloads.h"
#include "rtl_model/ray_buffer.h"
#include "rtl_model/stats.h"
#include "support/rtl_test_util.h"
#include "scene/memory_image.h"
#include "traversal_unit/list_unit.h"
#include "traversal_unit/traversal_unit.h"

namespace rtsim::tu::testbench {

/// What to build and how to stress it. `stall` gives the list and triangle memories' latency
/// range and acceptance rate, the source's push rate, the sink's pop rate, the cycle budget
/// and the seed; the node memory has its own latency range (and the same acceptance rate).
struct TuBenchParams {
    TraversalUnitConfig tu;
    ListUnitConfig lu;
    iu::IntersectionUnitConfig iu;
    test::StallProfile stall;
    uint32_t node_latency_min = 4, node_latency_max = 4;
    size_t result_depth = 2;  ///< depth of the result channel
    /// If set, packet `next` is pushed only while may_push(next, results received so far).
    std::function<bool(size_t, size_t)> may_push;
};

/// A packet result with the cycle the sink popped it (= the first cycle it was visible when
/// the sink never stalls).
struct Received {
    uint64_t cycle;
    rtl::PacketResult result;
};

struct TuBenchOutcome {
    std::vector<uint64_t> push_cycles;  ///< cycle each packet was pushed to packet_in
    std::vector<Received> received;
    std::vector<mem::testbench::TestMemory::Taken> node_taken;  ///< node reads, taken cycle
    std::vector<uint64_t> hit_visible;   ///< cycles an IntersectionResult was visible to the TU
    std::vector<uint64_t> leaf_visible;  ///< cycles a LeafRequest was visible to the LU
    TraversalUnitStats stats;
    ListUnitStats lu_stats;
    iu::IntersectionUnitStats iu_stats;
    double packet_occupancy = 0.0;
    uint64_t result_full_cycles = 0;  ///< cycles the result channel was full (TU held back)
    uint64_t end_cycle = 0;           ///< cycle the last result was popped (or the budget)
    bool all_idle = false;            ///< TU, LU, IU and memories idle at the end
    std::string describe;             ///< TU describe() at the end
};

/// Builds one design over `image`, pushes `packets` in order (as fast as the source's stall
/// profile and packet_in allow), and runs until every packet is answered or the cycle budget
/// is spent. The unit's lanes, line size, nodes base and root cell are taken from the image
/// and `lanes`; the LU's and IU's bases from the image too.
inline TuBenchOutcome runTuBench(const TuBenchParams& p, MemoryImage& image,
                                 const std::vector<rtl::RayPacket>& packets) {
    TraversalUnitConfig tcfg = p.tu;
    tcfg.nodes_base = image.section("nodes").base;
    tcfg.root_bounds = image.kd_bounds;
    ListUnitConfig lcfg = p.lu;
    lcfg.lists_base = image.section("lists").base;
    iu::IntersectionUnitConfig icfg = p.iu;
    icfg.triangles_base = image.section("triangles").base;

    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<rtl::RayPacket> packet_ch("packets", 2);
    rtl::Channel<rtl::PacketResult> result_ch("results", p.result_depth);
    rtl::Channel<rtl::LeafRequest> leaf_ch("leaves", 2);
    rtl::Channel<rtl::IntersectionJob> job_ch("jobs", 2);
    rtl::Channel<rtl::IntersectionResult> hit_ch("hits", 2);
    rtl::Channel<rtl::MemRequest> node_req("node_req", 4), list_req("list_req", 4),
        tri_req("tri_req", 4);
    rtl::Channel<rtl::MemResponse> node_resp("node_resp", 4), list_resp("list_resp", 4),
        tri_resp("tri_resp", 4);
    rtl::RayBuffer rays(int(tcfg.threads), int(tcfg.lanes));

    TraversalUnit tu("tu", tcfg, rays);
    tu.clk(clock);
    tu.bind(packet_ch, result_ch, leaf_ch, hit_ch, node_req, node_resp);
    ListUnit lu("lu", lcfg);
    lu.clk(clock);
    lu.bind(leaf_ch, job_ch, list_req, list_resp);
    iu::IntersectionUnit iu("iu", icfg, rays);
    iu.clk(clock);
    iu.bind(job_ch, hit_ch, tri_req, tri_resp);

    const test::StallProfile& s = p.stall;
    mem::testbench::TestMemory node_mem("node_mem", image.bytes, p.node_latency_min,
                                        p.node_latency_max, s.seed * 3 + 1, s.mem_accept_permille);
    mem::testbench::TestMemory list_mem("list_mem", image.bytes, s.mem_latency_min,
                                        s.mem_latency_max, s.seed * 5 + 2, s.mem_accept_permille);
    mem::testbench::TestMemory tri_mem("tri_mem", image.bytes, s.mem_latency_min, s.mem_latency_max,
                                       s.seed * 7 + 3, s.mem_accept_permille);
    node_mem.clk(clock);
    node_mem.req_in = &node_req;
    node_mem.resp_out = &node_resp;
    list_mem.clk(clock);
    list_mem.req_in = &list_req;
    list_mem.resp_out = &list_resp;
    tri_mem.clk(clock);
    tri_mem.req_in = &tri_req;
    tri_mem.resp_out = &tri_resp;

    TuBenchOutcome out;
    std::mt19937 rng(s.seed * 7919u + 13u);
    size_t next = 0;
    test::EdgeProcess source("source", [&](uint64_t c) {
        if (next < packets.size() && packet_ch.canPush() &&
            (!p.may_push || p.may_push(next, out.received.size())) &&
            (s.source_push_permille >= 1000 || rng() % 1000 < s.source_push_permille)) {
            packet_ch.push(packets[next++]);
            out.push_cycles.push_back(c);
        }
    });
    source.clk(clock);
    test::EdgeProcess sink("sink", [&](uint64_t c) {
        // Committed items are what the units see this cycle, whoever ticks first.
        if (!hit_ch.peekAll().empty()) out.hit_visible.push_back(c);
        if (!leaf_ch.peekAll().empty()) out.leaf_visible.push_back(c);
        if (result_ch.size() == result_ch.depth()) ++out.result_full_cycles;
        while (result_ch.canPop()) {
            if (s.sink_accept_permille < 1000 && rng() % 1000 >= s.sink_accept_permille) break;
            out.received.push_back({c, result_ch.pop()});
        }
        out.end_cycle = c;
        if (out.received.size() >= packets.size()) sc_core::sc_stop();
    });
    sink.clk(clock);
    rtl::StatsRegistry reg;
    tu.registerStats(reg, "tu");
    if (!packets.empty()) test::runCycles(s.max_cycles, 1.0);
    out.node_taken = node_mem.taken();
    out.stats = tu.stats();
    out.lu_stats = lu.stats();
    out.iu_stats = iu.stats();
    out.packet_occupancy = reg.value("tu.packet_occupancy");
    out.all_idle =
        tu.idle() && lu.idle() && iu.idle() && node_mem.idle() && list_mem.idle() && tri_mem.idle();
    out.describe = tu.describe();
    return out;
}

}  // namespace rtsim::tu::testbench
