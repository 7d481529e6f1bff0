// The memory interface between the caches (chip clock) and the DRAM (DRAM clock): arbitration
// order (round robin, fixed priority), routing of responses by source, byte counters per
// direction and DRAM channel, the clock-crossing latency, and a randomised back-pressure test
// against the DDR model with a scoreboard on every returned byte. One design per test.
#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <systemc>

#include "memory/dram.h"
#include "memory/dram_address_map.h"
#include "memory/dram_ddr.h"
#include "memory/memory_interface.h"
#include "rtl_model/clock.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "support/rtl_test_util.h"

namespace {

using rtsim::mem::DramConfig;
using rtsim::mem::MemoryInterface;
using rtsim::mem::MemoryInterfaceConfig;
using rtsim::rtl::Channel;
using rtsim::rtl::MemRequest;
using rtsim::rtl::MemResponse;

MemRequest request(uint64_t addr, uint32_t size, uint32_t tag, bool write = false) {
    MemRequest r;
    r.addr = addr;
    r.size = size;
    r.tag = tag;
    r.write = write;
    return r;
}

/// The chip side of a test: N requester channel pairs and the interface, on a chip clock, with
/// DramPorts towards a DRAM (real or a testbench) on a DRAM clock.
struct MemIfBench {
    rtsim::rtl::ClockDomain chip;
    rtsim::rtl::ClockDomain dram_clk;
    std::vector<std::unique_ptr<Channel<MemRequest>>> req;
    std::vector<std::unique_ptr<Channel<MemResponse>>> resp;
    std::unique_ptr<rtsim::mem::DramPorts> ports;
    std::unique_ptr<MemoryInterface> memif;

    MemIfBench(uint32_t requesters, const DramConfig& dcfg, const MemoryInterfaceConfig& mcfg,
               double chip_mhz, size_t requester_depth = 2)
        : chip("chip_clk", chip_mhz), dram_clk("dram_clk", dcfg.clock_mhz) {
        std::vector<Channel<MemRequest>*> rq;
        std::vector<Channel<MemResponse>*> rs;
        for (uint32_t r = 0; r < requesters; ++r) {
            req.push_back(std::make_unique<Channel<MemRequest>>(
                ("miss" + std::to_string(r)).c_str(), requester_depth));
            resp.push_back(std::make_unique<Channel<MemResponse>>(
                ("fill" + std::to_string(r)).c_str(), requester_depth));
            rq.push_back(req.back().get());
            rs.push_back(resp.back().get());
        }
        ports = std::make_unique<rtsim::mem::DramPorts>("dram", dcfg.channels, mcfg.cdc_depth,
                                                        mcfg.cdc_depth);
        memif = std::make_unique<MemoryInterface>("memif", mcfg, dcfg, rq, rs, *ports);
        memif->clk(chip.clock());
    }
    /// Run until `done()` or `max_ns` elapsed; returns whether done.
    template <class F>
    bool runUntil(F done, double max_ns) {
        double t = 0;
        while (!done() && t < max_ns) {
            sc_core::sc_start(sc_core::sc_time(100, sc_core::SC_NS));
            t += 100;
        }
        return done();
    }
};

DramConfig twoChannels(double mhz = 800.0) {
    DramConfig c;
    c.channels = 2;
    c.clock_mhz = mhz;
    return c;
}

/// Pushes each requester's list as fast as its channel takes it; records nothing else.
std::unique_ptr<rtsim::test::EdgeProcess> greedySources(MemIfBench& b,
                                                        std::vector<std::deque<MemRequest>>& q) {
    auto p = std::make_unique<rtsim::test::EdgeProcess>("sources", [&b, &q](uint64_t) {
        for (size_t r = 0; r < q.size(); ++r)
            if (!q[r].empty() && b.req[r]->canPush()) {
                b.req[r]->push(q[r].front());
                q[r].pop_front();
            }
    });
    p->clk(b.chip.clock());
    return p;
}

/// Runs the arbitration-order design: 3 requesters, 30 reads each, all to DRAM channel 0;
/// a DRAM-side testbench pops one request per DRAM cycle and records the sources in order.
std::vector<uint16_t> arbitrationOrder(rtsim::rtl::ArbiterPolicy policy,
                                       std::vector<uint64_t>* grants) {
    DramConfig dcfg = twoChannels();
    MemoryInterfaceConfig mcfg;
    mcfg.arbitration = policy;
    MemIfBench b(3, dcfg, mcfg, 1000.0);
    std::vector<std::deque<MemRequest>> q(3);
    for (uint32_t r = 0; r < 3; ++r)
        for (uint32_t i = 0; i < 30; ++i) q[r].push_back(request(128 * (r * 30 + i), 64, i));
    auto src = greedySources(b, q);
    std::vector<uint16_t> order;
    rtsim::test::EdgeProcess sink("sink", [&](uint64_t) {
        if (b.ports->requests[0]->canPop()) order.push_back(b.ports->requests[0]->pop().source);
        EXPECT_FALSE(b.ports->requests[1]->canPop());
    });
    sink.clk(b.dram_clk.clock());
    EXPECT_TRUE(b.runUntil([&] { return order.size() == 90; }, 100000));
    for (uint32_t r = 0; r < 3; ++r) grants->push_back(b.memif->requesterStats(r).requests);
    return order;
}

TEST(MemInterface, RoundRobinGrantsInTurn) {
    std::vector<uint64_t> grants;
    std::vector<uint16_t> order = arbitrationOrder(rtsim::rtl::ArbiterPolicy::RoundRobin, &grants);
    ASSERT_EQ(order.size(), 90u);
    for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(order[i], i % 3) << "grant " << i;
    EXPECT_EQ(grants, (std::vector<uint64_t>{30, 30, 30}));
}

TEST(MemInterface, FixedPriorityServesLowestIndexFirst) {
    std::vector<uint64_t> grants;
    std::vector<uint16_t> order =
        arbitrationOrder(rtsim::rtl::ArbiterPolicy::FixedPriority, &grants);
    ASSERT_EQ(order.size(), 90u);
    for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(order[i], i / 30) << "grant " << i;
}

TEST(MemInterface, RoutesResponsesBySourceAndCountsBytes) {
    // 4 requesters, reads and writes on both DRAM channels; the DRAM-side testbench answers
    // in a random order after random delays. Every response must reach the requester that
    // sent it, once, unchanged.
    DramConfig dcfg = twoChannels(533.0);
    MemoryInterfaceConfig mcfg;
    MemIfBench b(4, dcfg, mcfg, 1000.0);
    rtsim::mem::DramAddressMap map(dcfg);
    std::mt19937 rng(12345);
    std::vector<std::deque<MemRequest>> q(4);
    std::map<uint32_t, MemRequest> expected;  // by tag
    uint64_t to_dram[2] = {0, 0}, from_dram[2] = {0, 0};
    for (uint32_t r = 0; r < 4; ++r)
        for (uint32_t i = 0; i < 60; ++i) {
            uint64_t line = rng() % 4096;
            uint32_t off = rng() % 64, size = 1 + rng() % (64 - off);
            bool write = rng() % 3 == 0;
            MemRequest m = request(line * 64 + off, size, r << 16 | i, write);
            for (uint32_t k = 0; k < size; ++k) m.data[k] = uint8_t(rng());
            (write ? to_dram : from_dram)[map.channelOf(m.addr)] += size;
            expected[m.tag] = m;
            q[r].push_back(m);
        }
    auto src = greedySources(b, q);
    std::vector<std::vector<MemResponse>> pending(2);
    std::vector<std::string> errors;
    rtsim::test::EdgeProcess fake_dram("fake_dram", [&](uint64_t) {
        for (uint32_t c = 0; c < 2; ++c) {
            if (b.ports->requests[c]->canPop() && rng() % 2) {
                MemRequest m = b.ports->requests[c]->pop();
                if (m.source != m.tag >> 16) errors.push_back("source not stamped");
                if (map.channelOf(m.addr) != c) errors.push_back("request on wrong channel");
                MemResponse p;
                p.addr = m.addr;
                p.size = m.size;
                p.tag = m.tag;
                p.source = m.source;
                p.write = m.write;
                for (uint32_t k = 0; k < m.size; ++k) p.data[k] = uint8_t(m.addr + k);
                pending[c].push_back(p);
            }
            if (!pending[c].empty() && rng() % 3 == 0 && b.ports->responses[c]->canPush()) {
                size_t k = rng() % pending[c].size();
                b.ports->responses[c]->push(pending[c][k]);
                pending[c].erase(pending[c].begin() + std::ptrdiff_t(k));
            }
        }
    });
    fake_dram.clk(b.dram_clk.clock());
    size_t received = 0;
    rtsim::test::EdgeProcess sinks("sinks", [&](uint64_t) {
        for (uint32_t r = 0; r < 4; ++r) {
            if (!b.resp[r]->canPop() || rng() % 4 == 0) continue;  // random stalls
            MemResponse p = b.resp[r]->pop();
            auto it = expected.find(p.tag);
            if (it == expected.end()) {
                errors.push_back("unknown or duplicate tag " + std::to_string(p.tag));
                continue;
            }
            if (p.tag >> 16 != r || p.source != r) errors.push_back("routed to wrong requester");
            if (p.addr != it->second.addr || p.size != it->second.size ||
                p.write != it->second.write)
                errors.push_back("response fields changed");
            for (uint32_t k = 0; k < p.size; ++k)
                if (p.data[k] != uint8_t(p.addr + k)) errors.push_back("data changed");
            expected.erase(it);
            ++received;
        }
    });
    sinks.clk(b.chip.clock());
    EXPECT_TRUE(b.runUntil([&] { return received == 240; }, 200000)) << received;
    for (const std::string& e : errors) ADD_FAILURE() << e;
    EXPECT_TRUE(expected.empty());
    rtsim::rtl::StatsRegistry stats;
    b.memif->registerStats(stats, "memif");
    for (uint32_t c = 0; c < 2; ++c) {
        EXPECT_EQ(b.memif->channelStats(c).bytes_to_dram, to_dram[c]) << c;
        EXPECT_EQ(b.memif->channelStats(c).bytes_from_dram, from_dram[c]) << c;
        EXPECT_EQ(stats.value("memif.channel" + std::to_string(c) + ".bytes_from_dram"),
                  double(from_dram[c]));
    }
    for (uint32_t r = 0; r < 4; ++r) {
        EXPECT_EQ(b.memif->requesterStats(r).requests, 60u);
        EXPECT_EQ(b.memif->requesterStats(r).responses, 60u);
    }
}

TEST(MemInterface, ClockCrossingLatencyExact) {
    // Chip 1000 MHz, simple DRAM at 800 MHz (edges every 1.25 ns), 40 ns + 64 B / 16 GB/s.
    // Push at chip cycle 0; interface forwards at chip cycle 1 (t = 1 ns); the DRAM sees it at
    // its edge 1 (1.25 ns), responds at ceil(1 + 3.2 + 32) = DRAM cycle 37 (46.25 ns); the
    // interface takes it at chip cycle 47 and the requester sees it at chip cycle 48.
    DramConfig dcfg = twoChannels(800.0);
    dcfg.model = rtsim::mem::DramModel::Simple;
    dcfg.latency_ns = 40.0;
    dcfg.bandwidth_gbps = 16.0;
    MemoryInterfaceConfig mcfg;
    MemIfBench b(1, dcfg, mcfg, 1000.0);
    std::vector<uint8_t> image(1 << 16, 0x5a);
    rtsim::mem::MemoryBackdoor memory(image);
    auto dram = rtsim::mem::makeDram("dram", dcfg, memory, *b.ports);
    dram->dram_clk(b.dram_clk.clock());
    std::vector<uint64_t> seen;
    rtsim::test::EdgeProcess requester("requester", [&](uint64_t cycle) {
        if (cycle == 0) b.req[0]->push(request(0x40, 64, 7));
        if (b.resp[0]->canPop()) {
            b.resp[0]->pop();
            seen.push_back(cycle);
        }
    });
    requester.clk(b.chip.clock());
    rtsim::test::runCycles(100, 1.0);
    EXPECT_EQ(seen, (std::vector<uint64_t>{48}));
    EXPECT_EQ(dram->cycles(), 80u);  // 100 ns at 1.25 ns per DRAM cycle
}

// 4 requesters (chip 1 GHz) on a 2-channel DRAM (800 MHz); random stalls on every requester's
// push and pop; reads and writes of 1..64 bytes. Each requester writes only its own 64 KiB
// region and reads it and a shared read-only region, so every read's expected bytes are known
// when it is sent (same-address order is kept end to end). Checks: no loss, no duplication, no
// misrouting, exact bytes, no deadlock, final memory contents, byte counters.
void randomScoreboard(const DramConfig& dcfg, const MemoryInterfaceConfig& mcfg, uint32_t seed) {
    constexpr uint32_t kReq = 4, kPerReq = 300, kRegion = 1 << 16;
    constexpr uint64_t kShared = 4 * kRegion;
    MemIfBench b(kReq, dcfg, mcfg, 1000.0);
    std::vector<uint8_t> image(kShared + 4 * kRegion);
    std::mt19937 rng(seed);
    for (uint8_t& x : image) x = uint8_t(rng());
    const std::vector<uint8_t> initial = image;
    rtsim::mem::MemoryBackdoor memory(image);
    auto dram = rtsim::mem::makeDram("dram", dcfg, memory, *b.ports);
    dram->dram_clk(b.dram_clk.clock());

    struct Expect {
        MemRequest req;
        std::vector<uint8_t> data;  // reads: the bytes that must come back
    };
    std::vector<std::vector<uint8_t>> ref(kReq);  // each requester's view of its region
    for (uint32_t r = 0; r < kReq; ++r)
        ref[r].assign(initial.begin() + r * kRegion, initial.begin() + (r + 1) * kRegion);
    std::map<uint32_t, Expect> outstanding;
    std::vector<uint32_t> sent(kReq, 0), received(kReq, 0);
    uint64_t bytes_read = 0, bytes_written = 0;
    std::vector<std::string> errors;

    auto make = [&](uint32_t r, uint32_t i) {
        uint32_t kind = rng() % 10;
        bool shared = kind >= 7, write = kind < 3;
        uint64_t base = shared ? kShared : uint64_t(r) * kRegion;
        uint64_t line = rng() % ((shared ? 4 * kRegion : kRegion) / 64);
        uint32_t off = rng() % 4 == 0 ? 0 : rng() % 64;
        uint32_t size = off == 0 && rng() % 2 ? 64 : 1 + rng() % (64 - off);
        MemRequest m = request(base + line * 64 + off, size, r << 16 | i, write);
        Expect e;
        if (write) {
            for (uint32_t k = 0; k < size; ++k) m.data[k] = uint8_t(rng());
            std::copy(m.data.begin(), m.data.begin() + size,
                      ref[r].begin() + std::ptrdiff_t(m.addr - base));
        } else if (shared) {
            e.data.assign(initial.begin() + std::ptrdiff_t(m.addr),
                          initial.begin() + std::ptrdiff_t(m.addr + size));
        } else {
            e.data.assign(ref[r].begin() + std::ptrdiff_t(m.addr - base),
                          ref[r].begin() + std::ptrdiff_t(m.addr - base + size));
        }
        e.req = m;
        outstanding[m.tag] = e;
        (write ? bytes_written : bytes_read) += size;
        return m;
    };
    rtsim::test::EdgeProcess requesters("requesters", [&](uint64_t) {
        for (uint32_t r = 0; r < kReq; ++r) {
            if (sent[r] < kPerReq && b.req[r]->canPush() && rng() % 10 < 6) {
                b.req[r]->push(make(r, sent[r]));
                ++sent[r];
            }
            if (b.resp[r]->canPop() && rng() % 2) {
                MemResponse p = b.resp[r]->pop();
                auto it = outstanding.find(p.tag);
                if (it == outstanding.end()) {
                    errors.push_back("unknown or duplicate response, tag " + std::to_string(p.tag));
                    continue;
                }
                const Expect& e = it->second;
                if (p.tag >> 16 != r || p.source != r) errors.push_back("misrouted response");
                if (p.addr != e.req.addr || p.size != e.req.size || p.write != e.req.write)
                    errors.push_back("response fields differ, tag " + std::to_string(p.tag));
                if (!p.write)
                    for (uint32_t k = 0; k < p.size; ++k)
                        if (p.data[k] != e.data[k]) {
                            errors.push_back("wrong read data, tag " + std::to_string(p.tag));
                            break;
                        }
                outstanding.erase(it);
                ++received[r];
            }
        }
    });
    requesters.clk(b.chip.clock());
    auto all_done = [&] {
        for (uint32_t r = 0; r < kReq; ++r)
            if (received[r] < kPerReq) return false;
        return true;
    };
    ASSERT_TRUE(b.runUntil(all_done, 2.0e6))
        << "deadlock or loss: " << outstanding.size() << " outstanding";
    for (const std::string& e : errors) ADD_FAILURE() << e;
    EXPECT_TRUE(outstanding.empty());
    // The memory ends up as each requester's reference, the shared region untouched.
    for (uint32_t r = 0; r < kReq; ++r)
        EXPECT_TRUE(std::equal(ref[r].begin(), ref[r].end(), image.begin() + r * kRegion)) << r;
    EXPECT_TRUE(std::equal(initial.begin() + kShared, initial.end(), image.begin() + kShared));
    rtsim::rtl::StatsRegistry stats;
    dram->registerStats(stats, "dram");
    uint64_t to = 0, from = 0;
    double dram_reads = 0, dram_writes = 0;
    for (uint32_t c = 0; c < 2; ++c) {
        to += b.memif->channelStats(c).bytes_to_dram;
        from += b.memif->channelStats(c).bytes_from_dram;
        std::string p = "dram.channel" + std::to_string(c) + ".";
        dram_reads += stats.value(p + "bytes_read");
        dram_writes += stats.value(p + "bytes_written");
        if (dcfg.model == rtsim::mem::DramModel::Ddr) {
            EXPECT_GT(stats.value(p + "row_hits"), 0.0);
            EXPECT_GT(stats.value(p + "row_conflicts"), 0.0);
        }
    }
    EXPECT_EQ(to, bytes_written);
    EXPECT_EQ(from, bytes_read);
    EXPECT_EQ(dram_reads, double(bytes_read));
    EXPECT_EQ(dram_writes, double(bytes_written));
}

TEST(MemInterface, RandomStallsScoreboardDdrFrFcfs) {
    DramConfig dcfg = twoChannels(800.0);
    dcfg.scheduler = rtsim::mem::DramScheduler::FrFcfs;
    dcfg.queue_depth = 8;
    MemoryInterfaceConfig mcfg;
    mcfg.cdc_depth = 2;
    randomScoreboard(dcfg, mcfg, 777);
}

TEST(MemInterface, RandomStallsScoreboardDdrFcfsClosedPageFixedPriority) {
    DramConfig dcfg = twoChannels(400.0);  // DRAM slower than the chip: back-pressure
    dcfg.row_policy = rtsim::mem::DramRowPolicy::Closed;
    dcfg.ranks = 2;
    dcfg.queue_depth = 4;
    MemoryInterfaceConfig mcfg;
    mcfg.arbitration = rtsim::rtl::ArbiterPolicy::FixedPriority;
    mcfg.cdc_depth = 1;
    randomScoreboard(dcfg, mcfg, 4242);
}

TEST(MemInterface, RandomStallsScoreboardSimple) {
    DramConfig dcfg = twoChannels(1200.0);  // DRAM faster than the chip
    dcfg.model = rtsim::mem::DramModel::Simple;
    dcfg.latency_ns = 30.0;
    dcfg.bandwidth_gbps = 3.0;
    dcfg.queue_depth = 6;
    MemoryInterfaceConfig mcfg;
    randomScoreboard(dcfg, mcfg, 99);
}

TEST(MemInterface, ParamsDeclared) {
    rtsim::rtl::ParamRegistry reg;
    MemoryInterfaceConfig c;
    MemoryInterfaceConfig::declareParams(reg, "memory_interface", c);
    EXPECT_TRUE(reg.has("memory_interface.arbitration"));
    EXPECT_TRUE(reg.has("memory_interface.cdc_depth"));
    reg.set("memory_interface.arbitration=fixed_priority");
    EXPECT_EQ(c.arbitration, rtsim::rtl::ArbiterPolicy::FixedPriority);
    EXPECT_THROW(reg.set("memory_interface.cdc_depth=0"), rtsim::rtl::ConfigError);
}

}  // namespace
