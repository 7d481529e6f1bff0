// The memory hierarchy assembled as the chip does it: a node, a list and a triangle requester,
// each with its own Cache, sharing the MemoryInterface in front of a two-channel DRAM (the DDR
// model under FR-FCFS and FCFS, and the simple model, all built by makeDram), caches on the
// chip clock and DRAM on its own, over the memory image of the built-in Cornell box. Checks:
// every byte against the image with random stalls (no loss, duplication or deadlock), the
// counters' agreement across the levels, the node records decoding to the built tree, 32- and
// 128-byte lines beside 64-byte ones, framebuffer writes beside the reads, one exact end-to-end
// miss latency per DRAM model, determinism. One SystemC design per test.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <systemc>

#include "datapath/kd_node.h"
#include "support/mem_hierarchy_testbench.h"
#include "memory/dram_address_map.h"
#include "rtl_model/payloads.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"

namespace {

using rtsim::mem::CacheConfig;
using rtsim::mem::DramConfig;
using rtsim::mem::DramModel;
using rtsim::mem::DramScheduler;
using rtsim::mem::hierarchy::Access;
using rtsim::mem::hierarchy::Hierarchy;
using rtsim::mem::hierarchy::HierarchySpec;
using rtsim::mem::hierarchy::RequesterSpec;

/// Line size of the caches unless a test says otherwise: the DRAM's interleave block (a fill
/// must not cross one, see memory_interface.h: line_bytes <= interleave_bytes) and one DDR
/// burst (8 B bus x BL 8).
constexpr uint32_t kLineBytes = 64;

/// Line sizes of the node, list and triangle caches.
struct LineSizes {
    uint32_t node = kLineBytes, list = kLineBytes, triangle = kLineBytes;
};

/// The Cornell box with its spheres at the coarsest tessellation (21363 nodes, 2572 triangles:
/// each test stays well under 5 s) and a 64 x 32 framebuffer.
struct SceneImage {
    static rtsim::LoadOptions coarse() {
        rtsim::LoadOptions o;
        o.tessellation = 0;
        return o;
    }
    rtsim::Scene scene;
    rtsim::KdTree tree;
    rtsim::MemoryImage image;
    SceneImage()
        : scene(rtsim::loadScene("cornell", coarse())),
          tree(rtsim::buildKdTree(scene.triangles)),
          image(rtsim::buildMemoryImage(scene, tree, rtsim::TriangleRecordKind::Vertices, 64, 32)) {
    }
};

/// Reads of whole records of a section, split at line boundaries: first every record in order
/// (when `sweep`), then `random_reads` records drawn by `rng` from the first `random_range`
/// records (0 = all of them), split at `line_bytes` boundaries.
std::vector<Access> recordReads(const rtsim::MemorySection& s, bool sweep, size_t random_reads,
                                size_t random_range, uint32_t line_bytes, std::mt19937& rng) {
    const size_t records = s.size / s.record_bytes;
    const size_t range = random_range == 0 || random_range > records ? records : random_range;
    std::vector<size_t> order;
    if (sweep)
        for (size_t i = 0; i < records; ++i) order.push_back(i);
    for (size_t k = 0; k < random_reads; ++k) order.push_back(rng() % range);
    std::vector<Access> out;
    for (size_t i : order) {
        rtsim::rtl::LineAccess pieces[4];
        int n = rtsim::rtl::splitIntoLineAccesses(s.base + i * s.record_bytes, s.record_bytes,
                                                  line_bytes, pieces, 4);
        for (int p = 0; p < n; ++p) out.push_back({pieces[p].addr, pieces[p].size});
    }
    return out;
}

CacheConfig cacheConfig(uint32_t size_kib, uint32_t ways, uint32_t hit_latency, uint32_t mshrs,
                        uint32_t targets, uint32_t line_bytes = kLineBytes) {
    CacheConfig c;
    c.size_kib = size_kib;
    c.line_bytes = line_bytes;
    c.ways = ways;
    c.hit_latency = hit_latency;
    c.mshrs = mshrs;
    c.mshr_targets = targets;
    return c;
}

/// Random node reads after the sweep hit the top of the tree: its first kHotNodes nodes (4 KiB,
/// half the node cache), as a traversal revisits the upper levels.
constexpr size_t kHotNodes = 512;
constexpr size_t kHotNodeReads = 8000;

/// The three requesters and their caches:
///  - node: every node in order, then kHotNodeReads random ones among the kHotNodes first;
///    8 KiB, 4-way LRU, hit latency 2, 4 MSHRs of 4 targets, 2 ports;
///  - list: every entry, then twice as many random ones; 1 KiB direct-mapped, blocking,
///    hit latency 1;
///  - triangle: every 48-byte record, then twice as many random ones (records straddle lines);
///    2 KiB, 2-way FIFO, hit latency 3, 8 MSHRs of 4 targets: much smaller than the section.
/// Every byte of the three sections is read at least once.
HierarchySpec chipSpec(const SceneImage& s, const DramConfig& dram, double chip_mhz, uint32_t seed,
                       uint32_t push_permille, uint32_t pop_permille, LineSizes lines = {}) {
    std::mt19937 rng(seed);
    HierarchySpec spec;
    spec.chip_mhz = chip_mhz;
    spec.dram = dram;
    spec.seed = seed;
    const rtsim::MemorySection& nodes = s.image.section("nodes");
    const rtsim::MemorySection& lists = s.image.section("lists");
    const rtsim::MemorySection& tris = s.image.section("triangles");
    RequesterSpec node{"node", cacheConfig(8, 4, 2, 4, 4, lines.node),
                       recordReads(nodes, true, kHotNodeReads, kHotNodes, lines.node, rng),
                       push_permille, pop_permille};
    node.cache.ports = 2;
    RequesterSpec list{"list", cacheConfig(1, 1, 1, 0, 1, lines.list),
                       recordReads(lists, true, 2 * lists.size / 4, 0, lines.list, rng),
                       push_permille, pop_permille};
    RequesterSpec tri{"triangle", cacheConfig(2, 2, 3, 8, 4, lines.triangle),
                      recordReads(tris, true, 2 * tris.size / 48, 0, lines.triangle, rng),
                      push_permille, pop_permille};
    tri.cache.replacement = rtsim::mem::ReplacementKind::Fifo;
    spec.requesters = {node, list, tri};
    return spec;
}

/// Distinct lines of `line_bytes` a list of accesses touches.
size_t distinctLines(const std::vector<Access>& a, uint32_t line_bytes) {
    std::map<uint64_t, int> lines;
    for (const Access& x : a) lines[x.addr / line_bytes] = 1;
    return lines.size();
}

/// Runs one hierarchy to completion and checks the scoreboard, then the counters of every
/// level against each other; returns nothing, reports through gtest.
void runAndCheck(const DramConfig& dram, double chip_mhz, uint32_t seed, size_t depth,
                 const rtsim::mem::MemoryInterfaceConfig& memif, LineSizes lines = {}) {
    SceneImage s;
    std::vector<uint8_t> image = s.image.bytes;
    const std::vector<uint8_t> reference = image;
    HierarchySpec spec = chipSpec(s, dram, chip_mhz, seed, 600, 500, lines);
    spec.channel_depth = depth;
    spec.memif = memif;
    Hierarchy h("", spec, image, reference);
    ASSERT_TRUE(
        rtsim::mem::hierarchy::runUntil([&] { return h.done(); }, {&h.watchdog()}, 1000, 5.0e6))
        << "deadlock or loss\n"
        << h.describe() << h.watchdog().report().text;
    // A while longer: nothing more may arrive, and every level drains.
    sc_core::sc_start(200 * h.chip().period());
    for (const std::string& e : h.errors()) ADD_FAILURE() << e;
    EXPECT_TRUE(h.cachesIdle());
    EXPECT_TRUE(image == reference);  // read-only traffic leaves the image as it was

    rtsim::rtl::StatsRegistry reg;
    h.registerStats(reg);
    uint64_t miss_bytes = 0, misses = 0;
    for (size_t r = 0; r < h.requesters(); ++r) {
        const RequesterSpec& rs = spec.requesters[r];
        const rtsim::mem::CacheStats& c = h.cache(r).stats();
        ASSERT_EQ(h.received(r).size(), rs.accesses.size()) << rs.name;
        EXPECT_EQ(c.accesses, rs.accesses.size()) << rs.name;
        EXPECT_EQ(c.hits + c.misses + c.merged, c.accesses) << rs.name;
        const uint32_t line = rs.cache.line_bytes;
        EXPECT_EQ(c.bytes_read_below, c.misses * line) << rs.name;
        EXPECT_EQ(c.fills, c.misses) << rs.name;
        EXPECT_EQ(c.writes, 0u) << rs.name;
        uint64_t returned = 0;
        for (const Access& a : rs.accesses) returned += a.size;
        EXPECT_EQ(c.bytes_returned, returned) << rs.name;
        // Every line is missed at least once; a cache holding its whole working set misses
        // each line exactly once and never evicts.
        EXPECT_GE(c.misses, distinctLines(rs.accesses, line)) << rs.name;
        EXPECT_EQ(h.memif().requesterStats(uint32_t(r)).requests, c.misses) << rs.name;
        EXPECT_EQ(h.memif().requesterStats(uint32_t(r)).responses, c.misses) << rs.name;
        miss_bytes += c.misses * line;
        misses += c.misses;
        std::printf(
            "  %-8s accesses %6llu hits %6llu misses %5llu merged %5llu evictions %5llu "
            "hit rate %.4f\n",
            rs.name.c_str(), (unsigned long long)c.accesses, (unsigned long long)c.hits,
            (unsigned long long)c.misses, (unsigned long long)c.merged,
            (unsigned long long)c.evictions, c.hitRate());
    }
    // Node cache: the sweep misses each line of the section once (the other reads of a line
    // merge or hit) and leaves only the section's last lines in the 8 KiB array; the hot
    // reads then miss each of the 4 KiB of hot lines exactly once (half of each set's 4 ways,
    // never evicted again). Every fill after the array's first 8 KiB evicts.
    const rtsim::mem::CacheStats& node = h.cache(0).stats();
    const size_t node_records = s.image.section("nodes").size / 8;
    const std::vector<Access>& na = spec.requesters[0].accesses;
    const uint32_t nl = lines.node;
    const size_t sweep_lines = distinctLines({na.begin(), na.begin() + long(node_records)}, nl);
    const size_t hot_lines = distinctLines({na.begin() + long(node_records), na.end()}, nl);
    EXPECT_EQ(hot_lines, kHotNodes * 8 / nl);
    EXPECT_EQ(node.misses, sweep_lines + hot_lines);
    EXPECT_EQ(node.evictions, node.misses - 8 * 1024 / nl);
    EXPECT_GT(h.cache(2).stats().evictions, 0u);
    EXPECT_GT(node.merged, 0u);                // the sweep reads 8 nodes per line back to back
    EXPECT_EQ(h.cache(1).stats().merged, 0u);  // blocking: one miss at a time, nothing merges

    uint64_t memif_from = 0, memif_reads = 0, dram_read = 0, dram_reads = 0;
    for (uint32_t c = 0; c < dram.channels; ++c) {
        const std::string p = "dram.channel" + std::to_string(c) + ".";
        memif_from += h.memif().channelStats(c).bytes_from_dram;
        memif_reads += h.memif().channelStats(c).read_requests;
        EXPECT_EQ(h.memif().channelStats(c).bytes_to_dram, 0u);
        dram_read += uint64_t(reg.value(p + "bytes_read"));
        dram_reads += uint64_t(reg.value(p + "reads"));
        EXPECT_EQ(reg.value(p + "bytes_written"), 0.0);
        EXPECT_GT(reg.value(p + "reads"), 0.0) << "both channels carry traffic";
        if (dram.model == DramModel::Ddr) {  // each read is counted once by its first command
            EXPECT_EQ(reg.value(p + "row_hits") + reg.value(p + "row_misses") +
                          reg.value(p + "row_conflicts"),
                      reg.value(p + "reads"));
            EXPECT_GT(reg.value(p + "row_hits"), 0.0);
        }
    }
    EXPECT_EQ(dram_read, miss_bytes);
    EXPECT_EQ(memif_from, miss_bytes);
    EXPECT_EQ(dram_reads, misses);
    EXPECT_EQ(memif_reads, misses);

    // The node records as the node requester received them decode to the tree that was built.
    const rtsim::MemorySection& ns = s.image.section("nodes");
    const size_t node_count = s.tree.nodes.size();
    std::vector<uint8_t> nodes_read(ns.size, 0);
    std::vector<uint8_t> seen(node_count, 0);
    for (const rtsim::mem::hierarchy::Received& r : h.received(0)) {
        const uint64_t off = r.resp.addr - ns.base;
        std::memcpy(nodes_read.data() + off, r.resp.data.data(), r.resp.size);
        seen[off / 8] = 1;
    }
    for (size_t i = 0; i < node_count; ++i) {
        ASSERT_TRUE(seen[i]) << "node " << i << " never read";
        rtsim::KdNode n = rtsim::decodeKdNode(nodes_read.data() + 8 * i);
        ASSERT_EQ(n.word0, s.tree.nodes[i].word0) << "node " << i;
        ASSERT_EQ(n.word1, s.tree.nodes[i].word1) << "node " << i;
    }
    std::printf(
        "  image %zu B, %zu nodes, %zu list entries, %zu triangles; DRAM read %llu B in "
        "%llu line fills; last response at chip cycle %llu\n",
        image.size(), node_count, s.tree.tri_ids.size(), s.scene.triangles.size(),
        (unsigned long long)dram_read, (unsigned long long)misses,
        (unsigned long long)h.lastResponseCycle());
}

DramConfig twoChannelDram(DramModel model, double mhz) {
    DramConfig d;
    d.model = model;
    d.channels = 2;
    d.clock_mhz = mhz;
    d.interleave_bytes = kLineBytes;
    return d;
}

TEST(MemHierarchy, ScoreboardRandomStallsDdrFrFcfs) {
    // DRAM faster than the chip (800 vs 500 MHz), open rows, FR-FCFS, round robin.
    DramConfig d = twoChannelDram(DramModel::Ddr, 800.0);
    d.scheduler = DramScheduler::FrFcfs;
    d.queue_depth = 8;
    rtsim::mem::MemoryInterfaceConfig m;
    m.cdc_depth = 2;
    runAndCheck(d, 500.0, 11, 2, m);
}

TEST(MemHierarchy, ScoreboardRandomStallsDdrFcfsClosedRows) {
    // DRAM slower than the chip (400 vs 1000 MHz): back-pressure through one-deep crossings
    // and one-deep requester channels; fixed-priority arbitration, two ranks, closed rows.
    DramConfig d = twoChannelDram(DramModel::Ddr, 400.0);
    d.scheduler = DramScheduler::Fcfs;
    d.row_policy = rtsim::mem::DramRowPolicy::Closed;
    d.ranks = 2;
    d.queue_depth = 4;
    rtsim::mem::MemoryInterfaceConfig m;
    m.arbitration = rtsim::rtl::ArbiterPolicy::FixedPriority;
    m.cdc_depth = 1;
    runAndCheck(d, 1000.0, 23, 1, m);
}

TEST(MemHierarchy, ScoreboardRandomStallsSimpleDram) {
    DramConfig d = twoChannelDram(DramModel::Simple, 1200.0);
    d.latency_ns = 30.0;
    d.bandwidth_gbps = 3.2;
    d.queue_depth = 6;
    rtsim::mem::MemoryInterfaceConfig m;
    runAndCheck(d, 400.0, 37, 2, m);
}

TEST(MemHierarchy, ScoreboardMixedLineSizesDdr) {
    // 128-byte interleave: the triangle cache's 128-byte lines are two-burst DDR reads, the
    // node and list caches' 32-byte lines half a burst; every cache line still lies in one
    // interleave block, as the interface requires.
    DramConfig d = twoChannelDram(DramModel::Ddr, 933.0);  // an odd clock ratio to the chip's
    d.interleave_bytes = 128;
    d.scheduler = DramScheduler::FrFcfs;
    rtsim::mem::MemoryInterfaceConfig m;
    LineSizes lines;
    lines.node = 32;
    lines.list = 32;
    lines.triangle = 128;
    runAndCheck(d, 500.0, 41, 2, m, lines);
}

TEST(MemHierarchy, FramebufferWritesReachDramBesideReads) {
    // A fourth requester (the shading unit) writes every framebuffer pixel (16 B) once through
    // its own cache while the node, list and triangle requesters read: the writes are forwarded
    // (write-through, no allocation), acknowledged, and land in the image; reads are unchanged.
    SceneImage s;
    DramConfig d = twoChannelDram(DramModel::Ddr, 800.0);
    d.scheduler = DramScheduler::FrFcfs;
    HierarchySpec spec = chipSpec(s, d, 500.0, 53, 600, 500);
    const rtsim::MemorySection& fb = s.image.section("framebuffer");
    RequesterSpec shade{"shading", cacheConfig(1, 2, 2, 2, 2), {}, 700, 600};
    for (uint64_t a = fb.base; a < fb.base + fb.size; a += 16)
        shade.accesses.push_back({a, 16, true});
    spec.requesters.push_back(shade);
    std::vector<uint8_t> image = s.image.bytes;
    const std::vector<uint8_t> reference = image;
    Hierarchy h("", spec, image, reference);
    ASSERT_TRUE(
        rtsim::mem::hierarchy::runUntil([&] { return h.done(); }, {&h.watchdog()}, 1000, 5.0e6))
        << h.describe() << h.watchdog().report().text;
    sc_core::sc_start(200 * h.chip().period());
    for (const std::string& e : h.errors()) ADD_FAILURE() << e;
    EXPECT_TRUE(h.cachesIdle());
    std::vector<uint8_t> expected = reference;
    for (uint64_t a = fb.base; a < fb.base + fb.size; ++a)
        expected[a] = rtsim::mem::hierarchy::writeByte(a);
    EXPECT_TRUE(image == expected);
    const rtsim::mem::CacheStats& c = h.cache(3).stats();
    EXPECT_EQ(c.writes, shade.accesses.size());
    EXPECT_EQ(c.accesses, 0u);
    EXPECT_EQ(c.misses, 0u);  // no write allocation
    EXPECT_EQ(c.bytes_written_below, fb.size);
    rtsim::rtl::StatsRegistry reg;
    h.registerStats(reg);
    uint64_t to_dram = 0, written = 0, writes = 0, fills = 0, read_bytes = 0;
    for (uint32_t ch = 0; ch < d.channels; ++ch) {
        const std::string p = "dram.channel" + std::to_string(ch) + ".";
        to_dram += h.memif().channelStats(ch).bytes_to_dram;
        written += uint64_t(reg.value(p + "bytes_written"));
        writes += uint64_t(reg.value(p + "writes"));
        read_bytes += uint64_t(reg.value(p + "bytes_read"));
    }
    for (size_t r = 0; r < 3; ++r) fills += h.cache(r).stats().misses * kLineBytes;
    EXPECT_EQ(to_dram, fb.size);
    EXPECT_EQ(written, fb.size);
    EXPECT_EQ(writes, shade.accesses.size());
    EXPECT_EQ(read_bytes, fills);
    EXPECT_EQ(h.memif().requesterStats(3).responses, shade.accesses.size());  // acknowledgements
    std::printf("  framebuffer %llu B in %zu writes; last response at chip cycle %llu\n",
                (unsigned long long)fb.size, shade.accesses.size(),
                (unsigned long long)h.lastResponseCycle());
}

/// One read of node 0 from an idle hierarchy (chip 500 MHz: edges every 2 ns; DRAM 800 MHz:
/// every 1.25 ns); returns the chip cycles at which the requester saw responses.
std::vector<uint64_t> singleMiss(const DramConfig& d) {
    SceneImage s;
    std::vector<uint8_t> image = s.image.bytes;
    const std::vector<uint8_t> reference = image;
    HierarchySpec spec;
    spec.chip_mhz = 500.0;
    spec.dram = d;
    const rtsim::MemorySection& nodes = s.image.section("nodes");
    EXPECT_EQ(rtsim::mem::DramAddressMap(d).channelOf(nodes.base), 0u);
    spec.requesters = {{"node", cacheConfig(8, 4, 2, 4, 4), {{nodes.base, 8}}, 1000, 1000}};
    Hierarchy h("", spec, image, reference);
    rtsim::test::runCycles(100, 2.0);
    for (const std::string& e : h.errors()) ADD_FAILURE() << e;
    std::vector<uint64_t> cycles;
    for (const auto& r : h.received(0)) cycles.push_back(r.cycle);
    rtsim::rtl::StatsRegistry reg;
    h.registerStats(reg);
    EXPECT_EQ(h.cache(0).stats().misses, 1u);
    EXPECT_EQ(reg.value("dram.channel0.reads"), 1.0);
    if (d.model == DramModel::Ddr) {
        EXPECT_EQ(reg.value("dram.channel0.row_misses"), 1.0);
    }
    return cycles;
}

TEST(MemHierarchy, SingleMissLatencyExactDdr) {
    // Cycle numbers: chip c at t = 2c ns, DRAM k at t = 1.25k ns. Row miss on a precharged bank
    // (DDR defaults tRCD 11, tCL 11, BL 8):
    //   chip 0   requester pushes the read                      (channel latency 1)
    //   chip 1   cache accepts it (A), misses, pushes the fill to the interface   (cache.h)
    //   chip 2   interface sees and forwards it (t = 4 ns)       (channel latency 1)
    //   DRAM 4   the DRAM's first edge strictly after 4 ns (5 ns) sees it: ACT (crossing)
    //   DRAM 30  = 4 + tRCD 11 + tCL 11 + BL/2 4: response pushed (t = 37.5 ns) (dram_ddr.h)
    //   chip 19  the interface's first edge strictly after 37.5 ns (38 ns) takes it and
    //            pushes it to the cache's fill channel                   (crossing back)
    //   chip 20  the cache takes the fill (F)                      (channel latency 1)
    //   chip 22  = F + hit_latency 2: the response is visible to the requester (cache.h)
    // i.e. A + 1 + M + hit_latency with M = 18 chip cycles below the cache.
    DramConfig d = twoChannelDram(DramModel::Ddr, 800.0);
    EXPECT_EQ(singleMiss(d), (std::vector<uint64_t>{22}));
}

TEST(MemHierarchy, SingleMissLatencyExactSimpleDram) {
    // Simple model, 800 MHz, latency 50 ns = 40 DRAM cycles, 12.8 GB/s = 16 B per cycle:
    //   chip 0 push; chip 1 cache miss (A); chip 2 interface forwards (t = 4 ns);
    //   DRAM 4 (5 ns) takes it: transfer 64 / 16 = 4 cycles, then 40: pushed at DRAM 48
    //   (t = 60 ns, the same instant as chip edge 30, which still sees the channel empty);
    //   chip 31 the interface takes it; chip 32 the cache takes the fill (F); chip 34 = F + 2.
    DramConfig d = twoChannelDram(DramModel::Simple, 800.0);
    d.latency_ns = 50.0;
    d.bandwidth_gbps = 12.8;
    EXPECT_EQ(singleMiss(d), (std::vector<uint64_t>{34}));
}

TEST(MemHierarchy, DeterministicSameRunTwice) {
    // Two identical hierarchies (same image, configuration and seeds) in one design, built in
    // opposite orders so SystemC runs their processes in different orders: the same final cycle,
    // the same response sequence and the same counters.
    SceneImage s;
    DramConfig d = twoChannelDram(DramModel::Ddr, 800.0);
    d.scheduler = DramScheduler::FrFcfs;
    HierarchySpec spec = chipSpec(s, d, 500.0, 5, 700, 600);
    std::vector<uint8_t> image_a = s.image.bytes, image_b = s.image.bytes;
    const std::vector<uint8_t> reference = s.image.bytes;
    Hierarchy b("b_", spec, image_b, reference);
    Hierarchy a("a_", spec, image_a, reference);
    ASSERT_TRUE(rtsim::mem::hierarchy::runUntil([&] { return a.done() && b.done(); },
                                                {&a.watchdog(), &b.watchdog()}, 1000, 5.0e6));
    sc_core::sc_start(50 * a.chip().period());
    EXPECT_TRUE(a.errors().empty());
    EXPECT_TRUE(b.errors().empty());
    EXPECT_EQ(a.lastResponseCycle(), b.lastResponseCycle());
    EXPECT_GT(a.lastResponseCycle(), 0u);
    for (size_t r = 0; r < a.requesters(); ++r) {
        ASSERT_EQ(a.received(r).size(), b.received(r).size());
        for (size_t i = 0; i < a.received(r).size(); ++i) {
            ASSERT_EQ(a.received(r)[i].cycle, b.received(r)[i].cycle) << r << " " << i;
            ASSERT_EQ(a.received(r)[i].resp.tag, b.received(r)[i].resp.tag) << r << " " << i;
        }
    }
    rtsim::rtl::StatsRegistry ra, rb;
    a.registerStats(ra);
    b.registerStats(rb);
    EXPECT_EQ(ra.toJson(), rb.toJson());
    EXPECT_EQ(a.dram().cycles(), b.dram().cycles());
    std::printf("  last response at chip cycle %llu\n", (unsigned long long)a.lastResponseCycle());
}

}  // namespace
