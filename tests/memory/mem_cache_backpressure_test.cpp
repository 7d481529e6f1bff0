// Randomised back-pressure testbench of the cache (MatchLib style): random reads and writes
// over an address range, pushed with random gaps (up to `ports` per cycle); random stalls on
// the upstream response channel; a next-level memory with random acceptance stalls and random
// latency (so fills return out of order). A scoreboard holds the sequential reference image:
// every response must carry the bytes of the image as left by the requests before it (the
// cache accepts requests in order), each request is answered exactly once, reads of one line
// are answered in request order, and the run must finish within a cycle budget (no deadlock).
// At the end the memory must hold every write, the cache's lines must match memory and the
// statistics invariants must hold. One design per test case (config x seed).
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "memory/cache.h"
#include "support/mem_cache_testbench.h"

namespace rtsim::mem {
namespace {

using testbench::patternImage;
using testbench::ResponseSink;
using testbench::TestMemory;

struct BenchConfig {
    std::string name;
    CacheConfig cache;
    uint64_t address_range;     ///< bytes of the image the requests touch
    size_t req_depth, resp_depth, mem_req_depth, mem_resp_depth;
    uint32_t memory_latency_min, memory_latency_max;
    uint32_t write_permille;    ///< share of writes among requests
};

struct Scoreboard {
    explicit Scoreboard(std::vector<uint8_t> image) : reference(std::move(image)) {}

    /// Record a request in push order and compute its expected response.
    void issue(const rtl::MemRequest& q) {
        rtl::MemResponse e;
        e.addr = q.addr;
        e.size = q.size;
        e.tag = q.tag;
        e.write = q.write;
        if (q.write)
            std::memcpy(reference.data() + q.addr, q.data.data(), q.size);
        else
            std::memcpy(e.data.data(), reference.data() + q.addr, q.size);
        expected.push_back(e);
        answered.push_back(false);
    }

    void check(uint64_t cycle, const rtl::MemResponse& r, uint32_t line_bytes) {
        std::ostringstream why;
        if (r.tag >= expected.size()) {
            why << "response with unknown tag " << r.tag;
        } else if (answered[r.tag]) {
            why << "duplicate response for tag " << r.tag;
        } else {
            const rtl::MemResponse& e = expected[r.tag];
            answered[r.tag] = true;
            ++answered_count;
            if (r.addr != e.addr || r.size != e.size || r.write != e.write)
                why << "tag " << r.tag << ": got addr " << r.addr << " size " << r.size
                    << " write " << r.write << ", expected " << e.addr << " " << e.size << " "
                    << e.write;
            else if (!e.write && std::memcmp(r.data.data(), e.data.data(), e.size) != 0)
                why << "tag " << r.tag << " (addr " << r.addr << ", size " << r.size
                    << "): wrong bytes";
            if (!e.write) {
                const uint64_t line = e.addr / line_bytes;
                auto it = last_read_of_line.find(line);
                if (it != last_read_of_line.end() && it->second > r.tag)
                    why << "read tag " << r.tag << " of line " << line << " answered after tag "
                        << it->second;
                last_read_of_line[line] = r.tag;
                read_bytes += e.size;
            }
        }
        if (!why.str().empty()) {
            ++errors;
            if (messages.size() < 10)
                messages.push_back("cycle " + std::to_string(cycle) + ": " + why.str());
        }
    }

    std::vector<uint8_t> reference;
    std::vector<rtl::MemResponse> expected;
    std::vector<bool> answered;
    std::map<uint64_t, uint32_t> last_read_of_line;
    size_t answered_count = 0;
    uint64_t read_bytes = 0;
    size_t errors = 0;
    std::vector<std::string> messages;
};

/// Pushes `count` random requests, up to `ports` per cycle, each cycle with probability 60 %.
class RandomRequester : public sc_core::sc_module {
public:
    /// Clock.
    sc_core::sc_in<bool> clk;
    /// Requests to the cache.
    rtl::Channel<rtl::MemRequest>* out = nullptr;

    SC_HAS_PROCESS(RandomRequester);
    RandomRequester(sc_core::sc_module_name name, const BenchConfig& cfg, uint32_t seed,
                    size_t count, Scoreboard& sb)
        : sc_core::sc_module(name), clk("clk"), cfg_(cfg), rng_(seed), count_(count), sb_(sb) {
        SC_METHOD(tick);
        sensitive << clk.pos();
        dont_initialize();
    }

    size_t issued() const { return issued_; }
    uint64_t reads() const { return reads_; }
    uint64_t writes() const { return writes_; }

private:
    void tick() {
        if (rng_() % 100 >= 60) return;
        const uint32_t line = cfg_.cache.line_bytes;
        for (uint32_t p = 0; p < cfg_.cache.ports && issued_ < count_ && out->canPush(); ++p) {
            rtl::MemRequest q;
            // Bias towards a few hot lines so merges and hits happen, the rest uniform.
            uint64_t addr = rng_() % cfg_.address_range;
            if (rng_() % 4 == 0) addr = (rng_() % 8) * line + rng_() % line;
            const uint32_t sizes[] = {1, 2, 4, 8, 12, 16, 32, line};
            uint32_t size = sizes[rng_() % 8];
            const uint32_t room = line - uint32_t(addr % line);
            if (size > room) size = room;
            q.addr = addr;
            q.size = size;
            q.tag = uint32_t(issued_);
            q.write = rng_() % 1000 < cfg_.write_permille;
            if (q.write) {
                for (uint32_t i = 0; i < size; ++i) q.data[i] = uint8_t(rng_());
                ++writes_;
            } else {
                ++reads_;
            }
            out->push(q);
            sb_.issue(q);
            ++issued_;
        }
    }

    const BenchConfig& cfg_;
    std::mt19937 rng_;
    size_t count_;
    Scoreboard& sb_;
    size_t issued_ = 0;
    uint64_t reads_ = 0, writes_ = 0;
};

struct Case {
    BenchConfig bench;
    uint32_t seed;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.bench.name << " seed " << c.seed; }

class CacheBackpressure : public ::testing::TestWithParam<Case> {};

TEST_P(CacheBackpressure, ScoreboardNoLossNoDuplicationNoDeadlock) {
    const BenchConfig& bc = GetParam().bench;
    const uint32_t seed = GetParam().seed;
    constexpr size_t kRequests = 4000;
    constexpr uint64_t kCycleBudget = 400000;

    std::vector<uint8_t> image = patternImage(bc.address_range, seed);
    Scoreboard sb(image);
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<rtl::MemRequest> req("req", bc.req_depth);
    rtl::Channel<rtl::MemResponse> resp("resp", bc.resp_depth);
    rtl::Channel<rtl::MemRequest> mem_req("mem_req", bc.mem_req_depth);
    rtl::Channel<rtl::MemResponse> mem_resp("mem_resp", bc.mem_resp_depth);
    Cache cache("cache", bc.cache);
    TestMemory memory("memory", image, bc.memory_latency_min, bc.memory_latency_max, seed * 3 + 1,
                      700);
    ResponseSink sink("sink", 400, seed * 5 + 2);
    RandomRequester source("source", bc, seed, kRequests, sb);
    cache.clk(clock);
    memory.clk(clock);
    sink.clk(clock);
    source.clk(clock);
    cache.bind(req, resp, mem_req, mem_resp);
    cache.bindFunctional([&memory](uint64_t a, uint32_t s, uint8_t* o) { memory.read(a, s, o); });
    memory.req_in = &mem_req;
    memory.resp_out = &mem_resp;
    sink.in = &resp;
    source.out = &req;
    sink.setOnResponse([&](uint64_t cycle, const rtl::MemResponse& r) {
        sb.check(cycle, r, bc.cache.line_bytes);
    });

    uint64_t cycles = 0;
    while (cycles < kCycleBudget &&
           !(source.issued() == kRequests && sb.answered_count == kRequests)) {
        sc_core::sc_start(100, sc_core::SC_NS);
        cycles += 100;
    }
    sc_core::sc_start(200, sc_core::SC_NS);  // let the last write-throughs reach memory

    EXPECT_EQ(source.issued(), kRequests);
    EXPECT_EQ(sb.answered_count, kRequests) << "lost responses or deadlock after " << cycles
                                            << " cycles";
    EXPECT_EQ(sb.errors, 0u);
    for (const std::string& m : sb.messages) ADD_FAILURE() << m;
    EXPECT_TRUE(cache.idle());
    EXPECT_TRUE(memory.idle());
    EXPECT_TRUE(mem_req.empty());
    EXPECT_TRUE(image == sb.reference) << "memory does not hold every write";
    std::string why;
    EXPECT_EQ(cache.verifyAgainstBelow(&why), 0u) << why;

    const CacheStats& s = cache.stats();
    EXPECT_EQ(s.hits + s.misses + s.merged, s.accesses);
    EXPECT_EQ(s.accesses, source.reads());
    EXPECT_EQ(s.writes, source.writes());
    EXPECT_EQ(s.bytes_read_below, s.misses * bc.cache.line_bytes);
    EXPECT_EQ(s.fills, s.misses);
    EXPECT_EQ(s.bytes_returned, sb.read_bytes);
    uint64_t fills_taken = 0;
    for (const auto& t : memory.taken()) fills_taken += t.req.write ? 0 : 1;
    EXPECT_EQ(fills_taken, s.misses) << "one memory request per primary miss";
    // The stimulus is meant to exercise misses, merges (where allowed) and back-pressure.
    EXPECT_GT(s.misses, 0u);
    EXPECT_GT(s.hits, 0u);
    EXPECT_GT(s.stall_output_full + s.stall_mshr_full + s.stall_targets_full +
                  s.stall_downstream_full,
              0u);
    if (bc.cache.mshrs > 0 && bc.cache.mshr_targets > 1) {
        EXPECT_GT(s.merged, 0u);
    } else {
        EXPECT_EQ(s.merged, 0u);
    }
    RecordProperty("cycles", std::to_string(cycles));
    RecordProperty("hit_rate", std::to_string(s.hitRate()));
}

CacheConfig makeCache(uint32_t kib, uint32_t line, uint32_t ways, ReplacementKind r, uint32_t h,
                      uint32_t mshrs, uint32_t targets, uint32_t ports) {
    CacheConfig c;
    c.size_kib = kib;
    c.line_bytes = line;
    c.ways = ways;
    c.replacement = r;
    c.hit_latency = h;
    c.mshrs = mshrs;
    c.mshr_targets = targets;
    c.ports = ports;
    return c;
}

std::vector<Case> cases() {
    const std::vector<BenchConfig> benches = {
        // A tiny thrashing cache: 16 lines over 16 KiB.
        {"tiny_thrash", makeCache(1, 64, 2, ReplacementKind::Lru, 2, 4, 4, 1), 16384, 2, 2, 2, 2,
         1, 40, 150},
        // Direct mapped, 1-cycle hits, 2 targets per MSHR, response channel of depth 1.
        {"direct_mapped", makeCache(2, 32, 1, ReplacementKind::Lru, 1, 8, 2, 1), 8192, 2, 1, 2, 2,
         1, 30, 150},
        // 64 ways, random replacement, many MSHRs.
        {"many_ways", makeCache(16, 64, 64, ReplacementKind::Random, 3, 16, 8, 1), 32768, 4, 2, 4,
         4, 5, 60, 100},
        // Blocking cache, FIFO, 128-byte lines.
        {"blocking", makeCache(1, 128, 4, ReplacementKind::Fifo, 2, 0, 1, 1), 4096, 2, 2, 2, 2, 1,
         20, 150},
        // Two ports, 2 MSHRs without merging, 256-byte lines.
        {"two_ports", makeCache(4, 256, 2, ReplacementKind::Lru, 4, 2, 1, 2), 16384, 4, 2, 2, 2, 1,
         25, 150},
    };
    std::vector<Case> all;
    for (const BenchConfig& b : benches)
        for (uint32_t seed : {1u, 2u, 3u}) all.push_back({b, seed});
    return all;
}

INSTANTIATE_TEST_SUITE_P(Configs, CacheBackpressure, ::testing::ValuesIn(cases()),
                         [](const auto& info) {
                             return info.param.bench.name + "_seed" +
                                    std::to_string(info.param.seed);
                         });

}  // namespace
}  // namespace rtsim::mem
