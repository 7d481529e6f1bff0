// Cache tests: configuration, statistics registration, replacement policies (plain C++), and
// cycle-boundary tests of one SystemC design each (run in their own process by ctest).
//
// Timing conventions (memory/cache.h): a request pushed by the source at cycle P is seen and
// accepted by the cache at A = P + 1 (if it does not stall); a hit is visible to the sink at
// A + h; a miss sends its fill at A, the TestMemory takes it at A + 1 and answers it visibly at
// A + 1 + M, the cache takes the fill there and the response is visible at A + 1 + M + h.
// The sink pops every response in the first cycle it is visible, so "answered at N" also says
// "not visible at N - 1".
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "memory/cache.h"
#include "memory/replacement.h"
#include "support/config_test_util.h"
#include "support/mem_cache_testbench.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"

namespace rtsim::mem {
namespace {

using testbench::CacheBench;
using testbench::patternImage;
using testbench::runUntil;

std::string configError(const CacheConfig& c) {
    try {
        c.validate("caches.node");
    } catch (const rtl::ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(CacheConfig, DefaultsAreValid) {
    CacheConfig c;
    EXPECT_EQ(configError(c), "");
    EXPECT_EQ(c.sets(), 16u * 1024 / 64 / 4);
}

TEST(CacheConfig, RejectsBadFieldsByName) {
    // One key's bad value: refused by the registry, naming the key.
    rtl::ParamRegistry reg;
    CacheConfig declared;
    CacheConfig::declareParams(reg, "caches.node", declared);
    test::expectEachRefusedNamingItsKey(
        reg, {"caches.node.line_bytes=48", "caches.node.line_bytes=512", "caches.node.ways=0",
              "caches.node.hit_latency=0", "caches.node.mshr_targets=0"});
    EXPECT_NE(reg.explain().find("16..256 (a power of two)"), std::string::npos);
    // Keys that are fine alone but not together: refused by validate().
    // 16 KiB / 64 B / 3 ways is not a whole number of sets; 12 KiB / 64 B / 4 ways = 48 sets.
    CacheConfig c;
    for (auto [kib, ways] : {std::pair<uint32_t, uint32_t>{16, 3}, {12, 4}}) {
        c = CacheConfig();
        c.size_kib = kib;
        c.ways = ways;
        const std::string msg = configError(c);
        EXPECT_NE(msg.find("size_kib"), std::string::npos) << msg;
        EXPECT_NE(msg.find("line_bytes"), std::string::npos) << msg;
        EXPECT_NE(msg.find("ways"), std::string::npos) << msg;
        EXPECT_NE(msg.find("power-of-two"), std::string::npos) << msg;
    }
}

TEST(CacheConfig, DeclaresEveryFieldToTheRegistry) {
    rtl::ParamRegistry reg;
    CacheConfig c;
    c.ways = 99;  // declareParams sets the defaults
    CacheConfig::declareParams(reg, "caches.node", c);
    EXPECT_EQ(c.ways, CacheConfig().ways);
    for (const char* k : {"size_kib", "line_bytes", "ways", "replacement", "random_seed",
                          "hit_latency", "mshrs", "mshr_targets", "ports", "write_policy"})
        EXPECT_TRUE(reg.has(std::string("caches.node.") + k)) << k;
    reg.set("caches.node.ways=8");
    reg.set("caches.node.replacement=fifo");
    reg.set("caches.node.mshrs=0");
    EXPECT_EQ(c.ways, 8u);
    EXPECT_EQ(c.replacement, ReplacementKind::Fifo);
    EXPECT_EQ(c.mshrs, 0u);
    EXPECT_THROW(reg.set("caches.node.replacement=plru"), rtl::ConfigError);
    EXPECT_THROW(reg.set("caches.node.ways=65"), rtl::ConfigError);
    EXPECT_NE(reg.explain().find("caches.node.hit_latency"), std::string::npos);
}

TEST(CacheStats, RegistersCountersAndHitRate) {
    CacheStats s;
    rtl::StatsRegistry reg;
    s.registerStats(reg, "caches.node");
    s.accesses = 8;
    s.hits = 6;
    s.misses = 1;
    s.merged = 1;
    EXPECT_DOUBLE_EQ(reg.value("caches.node.hit_rate"), 0.75);
    EXPECT_DOUBLE_EQ(reg.value("caches.node.misses"), 1.0);
    EXPECT_DOUBLE_EQ(reg.value("caches.node.stall_targets_full"), 0.0);
    CacheStats none;
    EXPECT_DOUBLE_EQ(none.hitRate(), 0.0);
}

// ---- replacement policies alone ----

TEST(CacheReplacement, LruPolicyOrder) {
    LruPolicy p(2, 4);
    for (uint32_t w = 0; w < 4; ++w) p.insert(1, w);
    EXPECT_EQ(p.victim(1), 0u);
    p.touch(1, 0);
    EXPECT_EQ(p.victim(1), 1u);
    p.touch(1, 1);
    p.touch(1, 2);
    EXPECT_EQ(p.victim(1), 3u);
    p.insert(1, 3);
    EXPECT_EQ(p.victim(1), 0u);
}

TEST(CacheReplacement, FifoPolicyIgnoresHits) {
    FifoPolicy p(1, 4);
    for (uint32_t w = 0; w < 4; ++w) p.insert(0, w);
    p.touch(0, 0);
    EXPECT_EQ(p.victim(0), 0u);
    p.insert(0, 0);
    EXPECT_EQ(p.victim(0), 1u);
}

TEST(CacheReplacement, RandomPolicyIsTheSeededGenerator) {
    RandomPolicy a(8, 42), b(8, 42);
    std::mt19937 ref(42);
    for (int i = 0; i < 100; ++i) {
        const uint32_t v = a.victim(0);
        EXPECT_EQ(v, b.victim(3));
        EXPECT_EQ(v, ref() % 8);
    }
}

// ---- cycle-boundary tests, one design each ----

struct Latencies {
    uint32_t hit;
    uint32_t memory;
};

void PrintTo(const Latencies& l, std::ostream* os) {
    *os << "hit " << l.hit << " memory " << l.memory;
}

class CacheTiming : public ::testing::TestWithParam<Latencies> {};

// A miss at cycle 0 and, once answered, a hit to the same line: the miss answers at exactly
// P + 1 + 1 + M + h, the hit at exactly P + 1 + h.
TEST_P(CacheTiming, HitAndMissLatencyAreExact) {
    const auto [h, m] = GetParam();
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheConfig cfg;
    cfg.hit_latency = h;
    CacheBench b("tb", cfg, image, m, clock);
    b.source.read(0, 0x1230, 8);    // miss
    b.source.read(200, 0x1238, 8);  // hit (same 64-byte line)
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    EXPECT_EQ(b.source.pushedAt(0), 0u);
    EXPECT_EQ(b.answeredAt(0), 0 + 1 + 1 + m + h) << "miss";
    EXPECT_EQ(b.source.pushedAt(1), 200u);
    EXPECT_EQ(b.answeredAt(1), 200 + 1 + h) << "hit";
    // One line fill, line-aligned and line-sized, taken by the memory at A + 1 = 2.
    ASSERT_EQ(b.memory.taken().size(), 1u);
    EXPECT_EQ(b.memory.taken()[0].cycle, 2u);
    EXPECT_EQ(b.memory.taken()[0].req.addr, 0x1200u);
    EXPECT_EQ(b.memory.taken()[0].req.size, 64u);
    EXPECT_FALSE(b.memory.taken()[0].req.write);
    for (const auto& g : b.sink.got()) {
        EXPECT_EQ(g.resp.size, 8u);
        EXPECT_EQ(std::memcmp(g.resp.data.data(), image.data() + g.resp.addr, 8), 0);
    }
    const CacheStats& s = b.cache.stats();
    EXPECT_EQ(s.accesses, 2u);
    EXPECT_EQ(s.hits, 1u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.bytes_read_below, 64u);
    EXPECT_EQ(s.bytes_returned, 16u);
    rtl::StatsRegistry reg;
    b.cache.registerStats(reg, "caches.node");
    EXPECT_DOUBLE_EQ(reg.value("caches.node.hit_rate"), 0.5);
    EXPECT_DOUBLE_EQ(reg.value("caches.node.bytes_read_below"), 64.0);
}

INSTANTIATE_TEST_SUITE_P(Latencies, CacheTiming,
                         ::testing::Values(Latencies{1, 1}, Latencies{1, 10}, Latencies{3, 10},
                                           Latencies{5, 4}),
                         [](const auto& info) {
                             return "hit" + std::to_string(info.param.hit) + "_mem" +
                                    std::to_string(info.param.memory);
                         });

constexpr uint32_t kH = 3;   // hit latency of the tests below
constexpr uint32_t kM = 10;  // memory latency of the tests below

CacheConfig timingConfig() {
    CacheConfig c;
    c.hit_latency = kH;
    return c;
}

// Hit under miss: a hit pushed one cycle after a miss answers at its own A + h, before the miss.
TEST(CacheTimingCases, HitUnderMiss) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheBench b("tb", timingConfig(), image, kM, clock);
    b.source.read(0, 0x400, 4);    // warm line 0x400
    b.source.read(30, 0x800, 4);   // miss, accepted 31
    b.source.read(31, 0x410, 4);   // hit, accepted 32
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    EXPECT_EQ(b.answeredAt(1), 31 + 1 + kM + kH);  // 45
    EXPECT_EQ(b.answeredAt(2), 32 + kH);            // 35
    EXPECT_EQ(b.sink.got()[1].resp.tag, 2u);        // the hit overtook the miss
    EXPECT_EQ(b.memory.taken().size(), 2u);
}

// Two reads of one line: one memory request; both answered after the one fill, in order, one
// response per cycle (ports = 1).
TEST(CacheTimingCases, TwoMissesToOneLineIssueOneMemoryRequest) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheBench b("tb", timingConfig(), image, kM, clock);
    b.source.read(0, 0x100, 8);
    b.source.read(1, 0x138, 8);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    ASSERT_EQ(b.memory.taken().size(), 1u);
    const uint64_t fill = 1 + 1 + kM;  // F = 12
    EXPECT_EQ(b.answeredAt(0), fill + kH);      // 15
    EXPECT_EQ(b.answeredAt(1), fill + kH + 1);  // 16: second response of the same fill
    const CacheStats& s = b.cache.stats();
    EXPECT_EQ(s.accesses, 2u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.merged, 1u);
    EXPECT_EQ(s.hits + s.misses + s.merged, s.accesses);
    EXPECT_EQ(s.bytes_read_below, s.misses * 64);
}

// Functional warming (sampled simulation): a warmed line answers the next read as a hit with
// the memory's bytes, with no request below; the warming itself counts nothing.
TEST(CacheTimingCases, AWarmedLineIsAHitWithoutARequest) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheBench b("tb", timingConfig(), image, kM, clock);
    b.cache.warm(0x1234);
    EXPECT_EQ(b.cache.stats().accesses, 0u);
    EXPECT_TRUE(b.cache.contains(0x1200));
    b.source.read(0, 0x1230, 8);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    EXPECT_EQ(b.answeredAt(0), 0 + 1 + kH);
    EXPECT_TRUE(b.memory.taken().empty());
    ASSERT_EQ(b.sink.got().size(), 1u);
    EXPECT_EQ(std::memcmp(b.sink.got()[0].resp.data.data(), image.data() + 0x1230, 8), 0);
    EXPECT_EQ(b.cache.stats().accesses, 1u);
    EXPECT_EQ(b.cache.stats().hits, 1u);
    EXPECT_EQ(b.cache.stats().fills, 0u);
}

// Blocking cache: nothing is accepted while the miss is outstanding, not even a hit.
TEST(CacheTimingCases, BlockingCacheSerialises) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheConfig cfg = timingConfig();
    cfg.mshrs = 0;
    CacheBench b("tb", cfg, image, kM, clock);
    b.source.read(0, 0x400, 4);   // warm W
    b.source.read(30, 0x800, 4);  // miss X: accepted 31, fill F = 42
    b.source.read(31, 0x404, 4);  // hit W: waits until F = 42
    b.source.read(32, 0xC00, 4);  // miss Y: accepted 43, fill 54
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    const uint64_t f = 31 + 1 + kM;             // 42
    EXPECT_EQ(b.answeredAt(1), f + kH);          // 45
    EXPECT_EQ(b.answeredAt(2), f + kH + 1);      // 46 (accepted at F, port taken by X at 45)
    EXPECT_EQ(b.answeredAt(3), f + 1 + 1 + kM + kH);  // 57
    ASSERT_EQ(b.memory.taken().size(), 3u);
    EXPECT_EQ(b.memory.taken()[1].cycle, 32u);
    EXPECT_EQ(b.memory.taken()[2].cycle, f + 2);  // 44
    EXPECT_GT(b.cache.stats().stall_mshr_full, 0u);
}

// MSHR exhaustion: with 2 MSHRs the third miss waits at the input until the first fill frees
// one (cycles 3 .. 11 stalled, accepted at F = 12).
TEST(CacheTimingCases, MshrExhaustionBackPressures) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheConfig cfg = timingConfig();
    cfg.mshrs = 2;
    CacheBench b("tb", cfg, image, kM, clock);
    b.source.read(0, 0x000, 4);
    b.source.read(1, 0x040, 4);
    b.source.read(2, 0x080, 4);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    ASSERT_EQ(b.memory.taken().size(), 3u);
    EXPECT_EQ(b.memory.taken()[0].cycle, 2u);
    EXPECT_EQ(b.memory.taken()[1].cycle, 3u);
    EXPECT_EQ(b.memory.taken()[2].cycle, 13u);
    EXPECT_EQ(b.answeredAt(2), 12 + 1 + kM + kH);  // 26
    EXPECT_EQ(b.cache.stats().stall_mshr_full, 9u);
    EXPECT_EQ(b.cache.stats().misses, 3u);
}

// Target exhaustion: with 2 targets per MSHR, the third read of a line stalls (cycles 3 .. 11)
// and becomes a hit when the fill lands at 12.
TEST(CacheTimingCases, TargetExhaustionBackPressures) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheConfig cfg = timingConfig();
    cfg.mshr_targets = 2;
    CacheBench b("tb", cfg, image, kM, clock);
    b.source.read(0, 0x100, 4);
    b.source.read(1, 0x104, 4);
    b.source.read(2, 0x108, 4);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    EXPECT_EQ(b.memory.taken().size(), 1u);
    EXPECT_EQ(b.answeredAt(0), 12 + kH);
    EXPECT_EQ(b.answeredAt(1), 12 + kH + 1);
    EXPECT_EQ(b.answeredAt(2), 12 + kH + 2);
    const CacheStats& s = b.cache.stats();
    EXPECT_EQ(s.stall_targets_full, 9u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.merged, 1u);
    EXPECT_EQ(s.hits, 1u);
}

// Upstream back-pressure: the sink refuses everything until cycle 60; the cache accepts hits
// only while its response buffer (ports * h + mshr_targets = 7 entries) has room, plus the 2
// the response channel holds, then stalls; afterwards every response arrives, in order.
TEST(CacheTimingCases, ResponseBackPressureStallsTheInput) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheBench b("tb", timingConfig(), image, kM, clock);
    b.sink.setBlocked([](uint64_t c) { return c >= 20 && c < 60; });
    b.source.read(0, 0x200, 4);  // warm the line; answered at 15
    for (int i = 1; i <= 20; ++i) b.source.read(20, 0x200 + 4 * (i % 16), 4);
    runUntil([&] { return b.finished() || b.cache.cycle() == 59; }, 1000);
    EXPECT_EQ(b.cache.stats().accesses, 1u + 7 + 2);
    EXPECT_GT(b.cache.stats().stall_output_full, 0u);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    for (size_t i = 0; i < b.sink.got().size(); ++i) EXPECT_EQ(b.sink.got()[i].resp.tag, i);
    EXPECT_EQ(b.sink.got()[1].cycle, 60u);
}

// ---- replacement in the cache: one set of 4 ways (1 KiB, 256-byte lines) ----

// Access sequence over lines L0..L5 = 0, 256, ..., 1280 (all in the one set), one at a time:
// L0 L1 L2 L3 (fill the set), L0 (hit), L4 (evict), L2 (hit), L5 (evict).
//   LRU : L4 evicts L1 (L0 was used again), L5 evicts L3        -> L0 L2 L4 L5
//   FIFO: L4 evicts L0 (oldest fill),       L5 evicts L1        -> L2 L3 L4 L5
std::vector<uint64_t> runOneSetSequence(ReplacementKind kind, uint32_t seed, CacheStats* stats) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 14);
    CacheConfig cfg;
    cfg.size_kib = 1;
    cfg.line_bytes = 256;
    cfg.ways = 4;
    cfg.replacement = kind;
    cfg.random_seed = seed;
    CacheBench b("tb", cfg, image, 5, clock);
    b.source.setSerial(true);
    for (int line : {0, 1, 2, 3, 0, 4, 2, 5}) b.source.read(0, uint64_t(line) * 256 + 16, 4);
    runUntil([&] { return b.finished(); }, 2000);
    EXPECT_TRUE(b.finished());
    std::vector<uint64_t> present;
    for (uint64_t line = 0; line < 6; ++line)
        if (b.cache.contains(line * 256)) present.push_back(line);
    *stats = b.cache.stats();
    return present;
}

TEST(CacheReplacementInCache, LruEvictsLeastRecentlyUsed) {
    CacheStats s;
    EXPECT_EQ(runOneSetSequence(ReplacementKind::Lru, 1, &s), (std::vector<uint64_t>{0, 2, 4, 5}));
    EXPECT_EQ(s.hits, 2u);
    EXPECT_EQ(s.misses, 6u);
    EXPECT_EQ(s.evictions, 2u);
}

TEST(CacheReplacementInCache, FifoEvictsOldestFill) {
    CacheStats s;
    EXPECT_EQ(runOneSetSequence(ReplacementKind::Fifo, 1, &s), (std::vector<uint64_t>{2, 3, 4, 5}));
    EXPECT_EQ(s.hits, 2u);
    EXPECT_EQ(s.evictions, 2u);
}

// Random: the victims are those of RandomPolicy with the same seed. Lines fill ways 0..3 in
// order; L4 replaces way v1, and L5 way v2 (so L2, if v1 did not take it, hits at step 7).
TEST(CacheReplacementInCache, RandomFollowsTheSeed) {
    const uint32_t seed = 7;
    RandomPolicy ref(4, seed);
    std::vector<int64_t> way_line = {0, 1, 2, 3};
    int expected_hits = 1;  // the L0 re-use at step 5
    way_line[ref.victim(0)] = 4;
    if (std::find(way_line.begin(), way_line.end(), 2) != way_line.end())
        ++expected_hits;
    else
        way_line[ref.victim(0)] = 2;  // L2 missed: it was filled over a victim
    way_line[ref.victim(0)] = 5;
    std::vector<uint64_t> expect;
    for (int64_t l : way_line) expect.push_back(uint64_t(l));
    std::sort(expect.begin(), expect.end());
    expect.erase(std::unique(expect.begin(), expect.end()), expect.end());
    CacheStats s;
    EXPECT_EQ(runOneSetSequence(ReplacementKind::Random, seed, &s), expect);
    EXPECT_EQ(s.hits, uint64_t(expected_hits));
}

// Conflicts: two lines 1 KiB apart share a set of a 1 KiB direct-mapped cache and evict each
// other on every access; with 2 ways (same size) they coexist. A 1 KiB fully associative LRU
// cache (16 ways of 64 bytes) holds a 16-line loop but misses every access of a 17-line loop.
TEST(CacheConflicts, AssociativityAndCapacity) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 14);
    CacheConfig dm;
    dm.size_kib = 1;
    dm.ways = 1;
    CacheConfig two = dm;
    two.ways = 2;
    CacheConfig full = dm;
    full.ways = 16;
    CacheBench b_dm("dm", dm, image, 3, clock);
    CacheBench b_two("two", two, image, 3, clock);
    CacheBench b_16("full16", full, image, 3, clock);
    CacheBench b_17("full17", full, image, 3, clock);
    for (CacheBench* b : {&b_dm, &b_two}) {
        b->source.setSerial(true);
        for (int i = 0; i < 4; ++i) b->source.read(0, (i % 2) * 1024 + 8, 4);
    }
    for (int pass = 0; pass < 2; ++pass) {
        for (int l = 0; l < 16; ++l) b_16.source.read(0, uint64_t(l) * 64, 4);
        for (int l = 0; l < 17; ++l) b_17.source.read(0, uint64_t(l) * 64, 4);
    }
    b_16.source.setSerial(true);
    b_17.source.setSerial(true);
    runUntil([&] { return b_dm.finished() && b_two.finished() && b_16.finished() &&
                          b_17.finished(); },
             5000);
    ASSERT_TRUE(b_17.finished());
    EXPECT_EQ(b_dm.cache.stats().misses, 4u);
    EXPECT_EQ(b_dm.cache.stats().evictions, 3u);
    EXPECT_EQ(b_two.cache.stats().misses, 2u);
    EXPECT_EQ(b_two.cache.stats().hits, 2u);
    EXPECT_EQ(b_16.cache.stats().misses, 16u);
    EXPECT_EQ(b_16.cache.stats().hits, 16u);
    EXPECT_EQ(b_17.cache.stats().misses, 34u);
    EXPECT_EQ(b_17.cache.stats().hits, 0u);
}

// ---- writes and the functional backdoor ----

// Write-through, no write allocation: a write miss goes below and allocates nothing; a write
// to a present line updates it; a write to a line being filled patches the fill, so the read
// after it sees the new bytes while the read before it sees the old ones. Acks come at A + h.
TEST(CacheWrites, WriteThroughNoAllocate) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    const std::vector<uint8_t> original = image;
    CacheBench b("tb", timingConfig(), image, kM, clock);
    const std::vector<uint8_t> w1 = {1, 2, 3, 4}, w2 = {9, 8, 7, 6}, w3 = {5, 5};
    b.source.write(0, 0x2000, w1);  // 0: write miss, no allocation
    b.source.read(40, 0x3000, 4);   // 1: miss on line 0x3000
    b.source.write(41, 0x3002, w2); // 2: write to the filling line
    b.source.read(42, 0x3000, 8);   // 3: merged read after the write
    b.source.read(80, 0x3004, 4);   // 4: hit
    b.source.write(81, 0x3005, w3); // 5: write hit
    b.source.read(82, 0x3004, 4);   // 6: hit sees it
    runUntil([&] { return b.finished(); }, 1000, 30);
    ASSERT_TRUE(b.finished());
    EXPECT_EQ(b.answeredAt(0), 0 + 1 + kH);
    EXPECT_EQ(b.answeredAt(2), 41 + 1 + kH);
    EXPECT_FALSE(b.cache.contains(0x2000));
    EXPECT_TRUE(b.cache.contains(0x3000));
    auto data = [&](uint32_t tag) {
        for (const auto& g : b.sink.got())
            if (g.resp.tag == tag)
                return std::vector<uint8_t>(g.resp.data.begin(), g.resp.data.begin() + g.resp.size);
        return std::vector<uint8_t>();
    };
    EXPECT_EQ(data(1), std::vector<uint8_t>(original.begin() + 0x3000, original.begin() + 0x3004));
    std::vector<uint8_t> after(original.begin() + 0x3000, original.begin() + 0x3008);
    std::copy(w2.begin(), w2.end(), after.begin() + 2);
    EXPECT_EQ(data(3), after);
    EXPECT_EQ(data(4), std::vector<uint8_t>(after.begin() + 4, after.begin() + 8));
    std::copy(w3.begin(), w3.end(), after.begin() + 5);
    EXPECT_EQ(data(6), std::vector<uint8_t>(after.begin() + 4, after.begin() + 8));
    EXPECT_TRUE(std::equal(w1.begin(), w1.end(), image.begin() + 0x2000));
    EXPECT_TRUE(std::equal(after.begin(), after.end(), image.begin() + 0x3000));
    const CacheStats& s = b.cache.stats();
    EXPECT_EQ(s.writes, 3u);
    EXPECT_EQ(s.write_hits, 2u);
    EXPECT_EQ(s.bytes_written_below, 10u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(b.memory.taken().size(), 4u);  // 3 writes, 1 fill
    EXPECT_EQ(b.cache.verifyAgainstBelow(), 0u);
}

// readBackdoor reads present lines from the cache and the rest below (across line boundaries);
// verifyAgainstBelow finds a line that differs from memory.
TEST(CacheBackdoor, ReadsThroughAndVerifies) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 16);
    CacheBench b("tb", timingConfig(), image, kM, clock);
    b.source.read(0, 0x1040, 4);
    b.source.read(0, 0x1080, 4);
    runUntil([&] { return b.finished(); }, 1000);
    ASSERT_TRUE(b.finished());
    ASSERT_TRUE(b.cache.contains(0x1040));
    ASSERT_FALSE(b.cache.contains(0x1000));
    std::vector<uint8_t> out(200);
    b.cache.readBackdoor(0x1010, 200, out.data());  // lines 0x1000 (below) .. 0x10C0
    EXPECT_TRUE(std::equal(out.begin(), out.end(), image.begin() + 0x1010));
    EXPECT_EQ(b.cache.verifyAgainstBelow(), 0u);
    // Change memory behind the cache's back: the cache's copy now differs, and the backdoor
    // shows the cache's (stale) copy of a present line but memory's bytes of an absent one.
    const uint8_t old = image[0x1045];
    image[0x1045] = uint8_t(old + 1);
    image[0x1005] = uint8_t(image[0x1005] + 1);
    std::string why;
    EXPECT_EQ(b.cache.verifyAgainstBelow(&why), 1u);
    EXPECT_NE(why.find("byte 5"), std::string::npos) << why;
    b.cache.readBackdoor(0x1000, 0x80, out.data());
    EXPECT_EQ(out[0x45], old);
    EXPECT_EQ(out[0x05], image[0x1005]);
}

TEST(CacheErrors, RejectsLineCrossingRequests) {
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    std::vector<uint8_t> image = patternImage(1 << 12);
    CacheBench b("tb", CacheConfig(), image, 2, clock);
    b.source.read(0, 60, 8);  // crosses the 64-byte line at 64
    std::string what;
    try {
        runUntil([&] { return b.finished(); }, 100);
    } catch (const std::exception& e) {
        what = e.what();
    }
    EXPECT_NE(what.find("crosses a 64-byte line boundary"), std::string::npos) << what;
}

}  // namespace
}  // namespace rtsim::mem
