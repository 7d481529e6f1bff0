// DRAM models: address mapping, cycle-exact DDR timing (row hit / miss / conflict, tRAS, bank
// parallelism, channel interleaving, data bus occupancy, FCFS vs FR-FCFS, closed page, writes)
// and the simple model's latency and bandwidth. Every SystemC test builds one design.
//
// Cycle convention of these tests: the driver pushes a request at DRAM cycle p; the DRAM sees
// it at A = p + 1 (channel latency) and pushes the response at A + L (L from dram_ddr.h); the
// driver first sees it at A + L + 1 = p + L + 2. Each test asserts that cycle and that nothing
// was visible one cycle earlier.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include <systemc>

#include "memory/dram.h"
#include "memory/dram_address_map.h"
#include "memory/dram_ddr.h"
#include "memory/dram_simple.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "support/config_test_util.h"
#include "support/rtl_test_util.h"

namespace {

using rtsim::mem::DramAddressMap;
using rtsim::mem::DramConfig;
using rtsim::rtl::MemRequest;
using rtsim::rtl::MemResponse;

constexpr uint64_t kHops = 2;  // request channel + response channel, one cycle each

/// A DDR configuration whose timings all differ, so that a mix-up shows.
DramConfig ddrConfig() {
    DramConfig c;
    c.channels = 2;
    c.banks = 8;
    c.row_bytes = 2048;
    c.bus_bytes = 8;
    c.burst_length = 8;  // 64-byte bursts, 4 clocks on the data bus
    c.interleave_bytes = 64;
    c.tRCD = 13;
    c.tCL = 11;
    c.tCWL = 9;
    c.tRP = 12;
    c.tRAS = 33;
    c.tCCD = 4;
    c.tRRD = 5;
    c.tRTP = 7;
    c.tWR = 10;
    return c;
}

/// Address of (channel, bank, row, column) under the mapping of dram_address_map.h (rank 0).
uint64_t addrOf(const DramConfig& c, uint32_t channel, uint32_t bank, uint64_t row,
                uint32_t column) {
    uint64_t local = (row * c.banks + bank) * c.row_bytes + column;
    uint64_t block = local / c.interleave_bytes;
    return (block * c.channels + channel) * c.interleave_bytes + local % c.interleave_bytes;
}

struct Push {
    uint64_t cycle;
    MemRequest req;
};
struct Seen {
    uint64_t cycle;
    uint32_t channel;
    MemResponse resp;
};

MemRequest readReq(uint64_t addr, uint32_t tag, uint32_t size = 64) {
    MemRequest r;
    r.addr = addr;
    r.size = size;
    r.tag = tag;
    return r;
}

/// One design: a DRAM model and a driver that pushes `script` (each request on the port of
/// its channel, at its cycle) and pops every response the moment it is visible.
struct DramBench {
    std::vector<uint8_t> image;
    std::unique_ptr<rtsim::mem::MemoryBackdoor> memory;
    std::unique_ptr<sc_core::sc_clock> clk;
    std::unique_ptr<rtsim::mem::DramPorts> ports;
    std::unique_ptr<rtsim::mem::Dram> dram;
    std::unique_ptr<rtsim::test::EdgeProcess> driver;
    std::vector<Seen> seen;
    std::vector<std::string> errors;

    DramBench(const DramConfig& cfg, std::vector<Push> script, double period_ns = 1.0) {
        image.resize(1 << 22);
        for (size_t i = 0; i < image.size(); ++i) image[i] = uint8_t(i * 131 + (i >> 8) * 7);
        memory = std::make_unique<rtsim::mem::MemoryBackdoor>(image);
        clk = std::make_unique<sc_core::sc_clock>("dram_clk",
                                                  sc_core::sc_time(period_ns, sc_core::SC_NS));
        ports = std::make_unique<rtsim::mem::DramPorts>("dram", cfg.channels, 2, 2);
        dram = rtsim::mem::makeDram("dram", cfg, *memory, *ports);
        dram->dram_clk(*clk);
        DramAddressMap map(cfg);
        driver = std::make_unique<rtsim::test::EdgeProcess>(
            "driver", [this, map, script = std::move(script)](uint64_t cycle) {
                for (const Push& p : script) {
                    if (p.cycle != cycle) continue;
                    auto& ch = *ports->requests[map.channelOf(p.req.addr)];
                    if (!ch.canPush())
                        errors.push_back("request channel full at cycle " + std::to_string(cycle));
                    else
                        ch.push(p.req);
                }
                for (uint32_t c = 0; c < ports->channels(); ++c)
                    while (ports->responses[c]->canPop())
                        seen.push_back({cycle, c, ports->responses[c]->pop()});
            });
        driver->clk(*clk);
    }
    void run(uint64_t cycles) {
        rtsim::test::runCycles(cycles, 1.0);
        for (const std::string& e : errors) ADD_FAILURE() << e;
    }
    /// Cycle the response with `tag` was first visible; fails if absent or duplicated.
    uint64_t cycleOf(uint32_t tag) const {
        int n = 0;
        uint64_t at = 0;
        for (const Seen& s : seen)
            if (s.resp.tag == tag) {
                ++n;
                at = s.cycle;
            }
        EXPECT_EQ(n, 1) << "responses with tag " << tag;
        return at;
    }
    /// True if any response was visible at `cycle`.
    bool anyAt(uint64_t cycle) const {
        for (const Seen& s : seen)
            if (s.cycle == cycle) return true;
        return false;
    }
    const MemResponse& respOf(uint32_t tag) const {
        for (const Seen& s : seen)
            if (s.resp.tag == tag) return s.resp;
        throw std::runtime_error("no response with tag " + std::to_string(tag));
    }
    const rtsim::mem::DdrChannelStats& ddr(uint32_t c) const {
        return static_cast<const rtsim::mem::DramDdr&>(*dram).channelStats(c);
    }
    void expectData(uint32_t tag) const {
        const MemResponse& r = respOf(tag);
        for (uint32_t i = 0; i < r.size; ++i)
            ASSERT_EQ(r.data[i], image[r.addr + i]) << "tag " << tag << " byte " << i;
    }
};

// ---- address mapping (no SystemC) ----

TEST(MemDramAddressMap, DecodesDocumentedLayout) {
    DramConfig c = ddrConfig();
    DramAddressMap m(c);
    // 64-byte blocks alternate over the two channels.
    EXPECT_EQ(m.decode(0x00).channel, 0u);
    EXPECT_EQ(m.decode(0x40).channel, 1u);
    EXPECT_EQ(m.decode(0x80).channel, 0u);
    EXPECT_EQ(m.decode(0x80).column, 64u);
    EXPECT_EQ(m.decode(0x7f).column, 63u);
    // 2 channels x 2048-byte rows: channel 0's second row's worth goes to bank 1.
    EXPECT_EQ(m.decode(4096).bank, 1u);
    EXPECT_EQ(m.decode(4096).row, 0u);
    EXPECT_EQ(m.decode(4096).column, 0u);
    // 2 x 8 banks x 2048 bytes = 32 KiB per row index.
    EXPECT_EQ(m.decode(32768).row, 1u);
    EXPECT_EQ(m.decode(32768).bank, 0u);
    for (uint32_t ch = 0; ch < 2; ++ch)
        for (uint32_t b = 0; b < 8; ++b)
            for (uint64_t row : {0ull, 1ull, 77ull})
                for (uint32_t col : {0u, 8u, 63u, 64u, 2047u}) {
                    auto l = m.decode(addrOf(c, ch, b, row, col));
                    ASSERT_EQ(l.channel, ch);
                    ASSERT_EQ(l.bank, b);
                    ASSERT_EQ(l.row, row);
                    ASSERT_EQ(l.column, col);
                }
    EXPECT_TRUE(m.withinBlock(0x40, 64));
    EXPECT_FALSE(m.withinBlock(0x20, 64));
}

TEST(MemDramConfig, ParamsDeclaredWithRangesAndValidated) {
    rtsim::rtl::ParamRegistry reg;
    DramConfig c;
    DramConfig::declareParams(reg, "dram", c);
    for (const char* k :
         {"dram.model", "dram.clock_mhz", "dram.channels", "dram.banks", "dram.row_bytes",
          "dram.bus_bytes", "dram.burst_length", "dram.tRCD", "dram.tCL", "dram.tRP", "dram.tRAS",
          "dram.latency_ns", "dram.bandwidth_gbps", "dram.scheduler", "dram.row_policy"})
        EXPECT_TRUE(reg.has(k)) << k;
    for (const auto& p : reg.params()) EXPECT_FALSE(p.description.empty()) << p.key;
    reg.set("dram.tRCD=20");
    reg.set("dram.model=simple");
    reg.set("dram.scheduler=\"fr-fcfs\"");
    EXPECT_EQ(c.tRCD, 20u);
    EXPECT_EQ(c.model, rtsim::mem::DramModel::Simple);
    EXPECT_EQ(c.scheduler, rtsim::mem::DramScheduler::FrFcfs);
    EXPECT_THROW(reg.set("dram.channels=0"), rtsim::rtl::ConfigError);
    EXPECT_THROW(reg.set("dram.model=sdram"), rtsim::rtl::ConfigError);
    c.validate();
    c.interleave_bytes = 32;  // smaller than a 64-byte burst
    try {
        c.validate();
        ADD_FAILURE() << "interleave below a burst accepted";
    } catch (const rtsim::rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("dram.interleave_bytes"), std::string::npos);
    }
    c.interleave_bytes = 128;
    c.row_bytes = 64;  // an interleave block larger than a row
    try {
        c.validate();
        ADD_FAILURE() << "interleave above a row accepted";
    } catch (const rtsim::rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("dram.row_bytes"), std::string::npos);
    }
    // A power-of-two key's other values: refused by the registry, naming the key.
    rtsim::test::forEachRefusal(
        reg,
        {"dram.bus_bytes=6", "dram.burst_length=6", "dram.row_bytes=3000",
         "dram.interleave_bytes=96"},
        [](const std::string& key, const std::string& what) {
            EXPECT_NE(what.find(key + ": expected an integer in"), std::string::npos) << what;
            EXPECT_NE(what.find("(a power of two)"), std::string::npos) << what;
        });
}

// ---- DDR timing ----

TEST(MemDramDdr, RowMissOnClosedBank) {
    DramConfig c = ddrConfig();
    DramBench b(c, {{0, readReq(addrOf(c, 0, 3, 5, 128), 1)}});
    b.run(100);
    const uint64_t t = kHops + c.tRCD + c.tCL + c.burstCycles();  // 2 + 13 + 11 + 4 = 30
    EXPECT_EQ(b.cycleOf(1), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    b.expectData(1);
    EXPECT_EQ(b.ddr(0).row_misses, 1u);
    EXPECT_EQ(b.ddr(0).activates, 1u);
    EXPECT_EQ(b.ddr(0).reads, 1u);
    EXPECT_EQ(b.ddr(0).bytes_read, 64u);
    EXPECT_EQ(b.ddr(0).data_bus_busy_cycles, 4u);
}

TEST(MemDramDdr, RowHitOnOpenRow) {
    DramConfig c = ddrConfig();
    DramBench b(
        c, {{0, readReq(addrOf(c, 0, 2, 9, 0), 1)}, {100, readReq(addrOf(c, 0, 2, 9, 512), 2)}});
    b.run(200);
    const uint64_t t = 100 + kHops + c.tCL + c.burstCycles();  // 117
    EXPECT_EQ(b.cycleOf(2), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    b.expectData(2);
    EXPECT_EQ(b.ddr(0).row_hits, 1u);
    EXPECT_EQ(b.ddr(0).row_misses, 1u);
    EXPECT_EQ(b.ddr(0).activates, 1u);
    EXPECT_EQ(b.ddr(0).precharges, 0u);

    rtsim::rtl::StatsRegistry stats;
    b.dram->registerStats(stats, "dram");
    EXPECT_EQ(stats.value("dram.channel0.row_hits"), 1.0);
    EXPECT_DOUBLE_EQ(stats.value("dram.channel0.row_hit_rate"), 0.5);
    EXPECT_EQ(stats.value("dram.channel0.bytes_read"), 128.0);
    EXPECT_EQ(stats.value("dram.channel1.reads"), 0.0);
    EXPECT_EQ(stats.value("dram.cycles"), 200.0);
}

TEST(MemDramDdr, RowConflictPrechargesFirst) {
    DramConfig c = ddrConfig();
    DramBench b(c,
                {{0, readReq(addrOf(c, 1, 4, 1, 0), 1)}, {100, readReq(addrOf(c, 1, 4, 2, 0), 2)}});
    b.run(200);
    const uint64_t t = 100 + kHops + c.tRP + c.tRCD + c.tCL + c.burstCycles();  // 142
    EXPECT_EQ(b.cycleOf(2), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    b.expectData(2);
    EXPECT_EQ(b.ddr(1).row_conflicts, 1u);
    EXPECT_EQ(b.ddr(1).precharges, 1u);
    EXPECT_EQ(b.ddr(1).activates, 2u);
}

TEST(MemDramDdr, PrechargeWaitsForTras) {
    DramConfig c = ddrConfig();
    // A opens row 1 (ACT at cycle 1); B (row 2, same bank) arrives at cycle 2: its PRE must
    // wait for ACT + tRAS = 34, well after A's RD + tRTP = 14 + 7 = 21.
    DramBench b(c,
                {{0, readReq(addrOf(c, 0, 0, 1, 0), 1)}, {1, readReq(addrOf(c, 0, 0, 2, 0), 2)}});
    b.run(200);
    EXPECT_EQ(b.cycleOf(1), kHops + c.tRCD + c.tCL + 4);
    const uint64_t pre = 1 + c.tRAS;
    const uint64_t t = pre + c.tRP + c.tRCD + c.tCL + c.burstCycles() + 1;  // 75
    EXPECT_EQ(b.cycleOf(2), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    b.expectData(2);
}

TEST(MemDramDdr, TwoBanksOverlap) {
    DramConfig c = ddrConfig();
    DramBench b(c,
                {{0, readReq(addrOf(c, 0, 0, 3, 0), 1)}, {1, readReq(addrOf(c, 0, 5, 8, 0), 2)}});
    b.run(200);
    const uint64_t ta = kHops + c.tRCD + c.tCL + 4;  // 30
    // B's ACT waits for tRRD after A's (cycle 1 + 5), not for A to finish.
    const uint64_t tb = 1 + c.tRRD + c.tRCD + c.tCL + 4 + 1;  // 35
    EXPECT_EQ(b.cycleOf(1), ta);
    EXPECT_EQ(b.cycleOf(2), tb);
    EXPECT_FALSE(b.anyAt(tb - 1));
    EXPECT_LT(tb, ta + c.tRCD + c.tCL);  // far sooner than serving B after A
    EXPECT_EQ(b.ddr(0).activates, 2u);
}

TEST(MemDramDdr, TrrdAppliesPerRank) {
    DramConfig c = ddrConfig();
    c.ranks = 2;
    // Bank 0 of rank 0, then bank 0 of rank 1: the second ACT need not wait for tRRD.
    auto rankAddr = [&c](uint32_t rank, uint64_t row) {
        uint64_t local = ((row * c.ranks + rank) * c.banks + 0) * c.row_bytes;
        return local / c.interleave_bytes * c.channels * c.interleave_bytes;
    };
    ASSERT_EQ(DramAddressMap(c).decode(rankAddr(1, 3)).rank, 1u);
    ASSERT_EQ(DramAddressMap(c).decode(rankAddr(1, 3)).row, 3u);
    DramBench b(c, {{0, readReq(rankAddr(0, 3), 1)}, {1, readReq(rankAddr(1, 3), 2)}});
    b.run(100);
    EXPECT_EQ(b.cycleOf(1), 30u);
    // ACT at 2, RD at max(2 + tRCD, 14 + tCCD) = 18, seen 18 + 11 + 4 + 1 = 34 (one rank: 35).
    EXPECT_EQ(b.cycleOf(2), 1 + c.tRCD + c.tCCD + c.tCL + 4 + 1);
    EXPECT_FALSE(b.anyAt(33));
    EXPECT_EQ(b.ddr(0).row_misses, 2u);
}

TEST(MemDramDdr, ChannelsInterleaveAndRunInParallel) {
    DramConfig c = ddrConfig();
    // Lines 0 and 1 go to channels 0 and 1 and are served at the same time; line 2 is channel
    // 0's next 64 bytes of the same row: a row hit queued behind line 0 (tCCD / data bus).
    DramBench b(c, {{0, readReq(0x00, 1)}, {0, readReq(0x40, 2)}, {1, readReq(0x80, 3)}});
    b.run(100);
    const uint64_t t = kHops + c.tRCD + c.tCL + 4;  // 30
    EXPECT_EQ(b.cycleOf(1), t);
    EXPECT_EQ(b.cycleOf(2), t);
    EXPECT_EQ(b.cycleOf(3), t + c.tCCD);  // RD at 14 + tCCD = 18, data 29..32, seen 34
    EXPECT_FALSE(b.anyAt(t - 1));
    for (uint32_t tag : {1u, 2u, 3u}) b.expectData(tag);
    EXPECT_EQ(b.ddr(0).reads, 2u);
    EXPECT_EQ(b.ddr(1).reads, 1u);
    EXPECT_EQ(b.ddr(0).row_hits, 1u);
    EXPECT_EQ(b.ddr(0).activates, 1u);
}

TEST(MemDramDdr, RowHitStreamEveryBurstLength) {
    DramConfig c = ddrConfig();
    std::vector<Push> s;
    for (uint32_t i = 0; i < 8; ++i) s.push_back({i, readReq(addrOf(c, 0, 1, 4, 64 * i), i)});
    DramBench b(c, s);
    b.run(200);
    const uint64_t t0 = kHops + c.tRCD + c.tCL + 4;
    for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(b.cycleOf(i), t0 + 4 * i) << i;
    EXPECT_EQ(b.ddr(0).data_bus_busy_cycles, 32u);
    EXPECT_EQ(b.ddr(0).row_hits, 7u);
}

TEST(MemDramDdr, SequentialStreamNearPeakBandwidth) {
    // 512 consecutive lines (per channel 8 rows' worth, one row in each bank), pushed as fast
    // as the ports take them. Peak: one 64-byte burst per 4 clocks per channel. The next bank's
    // first request enters the 32-deep queue long before its turn and its ACT is issued while
    // the current row streams, so only the first access's tRCD + tCL is exposed.
    DramConfig c = ddrConfig();
    DramBench b(c, {});
    std::vector<uint64_t> next(2, 0);  // per channel: next line index to push
    rtsim::test::EdgeProcess feeder("feeder", [&](uint64_t) {
        for (uint32_t ch = 0; ch < 2; ++ch)
            if (next[ch] < 256 && b.ports->requests[ch]->canPush()) {
                uint64_t line = next[ch]++ * 2 + ch;
                b.ports->requests[ch]->push(readReq(line * 64, uint32_t(line)));
            }
    });
    feeder.clk(*b.clk);
    b.run(2000);
    ASSERT_EQ(b.seen.size(), 512u);
    uint64_t last = 0;
    for (const Seen& s : b.seen) last = std::max(last, s.cycle);
    const uint64_t ideal = kHops + c.tRCD + c.tCL + 256 * c.burstCycles();  // 1050
    EXPECT_EQ(last, ideal);
    for (uint32_t ch = 0; ch < 2; ++ch) {
        EXPECT_EQ(b.ddr(ch).row_misses, 8u);  // one ACT per bank and row touched
        EXPECT_EQ(b.ddr(ch).row_hits, 248u);
        EXPECT_EQ(b.ddr(ch).data_bus_busy_cycles, 1024u);
    }
}

TEST(MemDramDdr, WriteThenReadSameLine) {
    DramConfig c = ddrConfig();
    MemRequest w = readReq(addrOf(c, 0, 6, 2, 256), 1);
    w.write = true;
    for (uint32_t i = 0; i < 64; ++i) w.data[i] = uint8_t(0xA0 + i);
    DramBench b(c, {{0, w}, {1, readReq(w.addr, 2)}});
    b.run(100);
    // ACT 1, WR 14, write data 23..26: write response pushed 27, seen 28.
    const uint64_t tw = kHops + c.tRCD + c.tCWL + 4;
    EXPECT_EQ(b.cycleOf(1), tw);
    EXPECT_FALSE(b.anyAt(tw - 1));
    EXPECT_TRUE(b.respOf(1).write);
    // RD after tCCD (18), data 29..32, seen 34.
    EXPECT_EQ(b.cycleOf(2), 1 + c.tRCD + c.tCCD + c.tCL + 4 + 1);
    for (uint32_t i = 0; i < 64; ++i) {
        ASSERT_EQ(b.respOf(2).data[i], uint8_t(0xA0 + i));
        ASSERT_EQ(b.image[w.addr + i], uint8_t(0xA0 + i));
    }
    EXPECT_EQ(b.ddr(0).writes, 1u);
    EXPECT_EQ(b.ddr(0).bytes_written, 64u);
}

TEST(MemDramDdr, FrFcfsKeepsSameAddressOrder) {
    // A read A keeps the data bus busy until cycle 29. At cycle 18 a write W (data at 18 + tCWL
    // = 27) does not fit yet but a younger read R of the same bytes (data at 18 + tCL = 29)
    // would: R must still wait for W and return W's bytes.
    DramConfig c = ddrConfig();
    c.scheduler = rtsim::mem::DramScheduler::FrFcfs;
    uint64_t addr = addrOf(c, 0, 0, 0, 512);
    MemRequest w = readReq(addr, 2);
    w.write = true;
    for (uint32_t i = 0; i < 64; ++i) w.data[i] = uint8_t(0x30 + i);
    DramBench b(c, {{0, readReq(addrOf(c, 0, 0, 0, 0), 1)}, {1, w}, {2, readReq(addr, 3)}});
    b.run(100);
    EXPECT_EQ(b.cycleOf(1), 30u);
    EXPECT_EQ(b.cycleOf(2), 20u + c.tCWL + 4 + 1);  // WR at 20, the first cycle it fits
    EXPECT_EQ(b.cycleOf(3), 24u + c.tCL + 4 + 1);   // RD at 20 + tCCD
    for (uint32_t i = 0; i < 64; ++i) ASSERT_EQ(b.respOf(3).data[i], uint8_t(0x30 + i)) << i;
}

// A opens row 0, B wants row 1, C row 0 again, all bank 0, arriving on cycles 1, 2, 3.
std::vector<Push> hitAfterConflictScript(const DramConfig& c) {
    return {{0, readReq(addrOf(c, 0, 0, 0, 0), 1)},
            {1, readReq(addrOf(c, 0, 0, 1, 0), 2)},
            {2, readReq(addrOf(c, 0, 0, 0, 64), 3)}};
}

TEST(MemDramDdr, FrFcfsServesRowHitFirst) {
    DramConfig c = ddrConfig();
    c.scheduler = rtsim::mem::DramScheduler::FrFcfs;
    DramBench b(c, hitAfterConflictScript(c));
    b.run(300);
    EXPECT_EQ(b.cycleOf(1), 30u);  // ACT 1, RD 14
    EXPECT_EQ(b.cycleOf(3), 34u);  // hit: RD 18 (tCCD), seen 18 + 15 + 1
    EXPECT_EQ(b.cycleOf(2), 75u);  // PRE 34 (tRAS), ACT 46, RD 59, seen 75
    EXPECT_FALSE(b.anyAt(74));
    EXPECT_EQ(b.ddr(0).row_hits, 1u);
    EXPECT_EQ(b.ddr(0).row_misses, 1u);
    EXPECT_EQ(b.ddr(0).row_conflicts, 1u);
}

TEST(MemDramDdr, FcfsServesBankInArrivalOrder) {
    DramConfig c = ddrConfig();
    DramBench b(c, hitAfterConflictScript(c));
    b.run(300);
    EXPECT_EQ(b.cycleOf(1), 30u);
    EXPECT_EQ(b.cycleOf(2), 75u);   // PRE 34, ACT 46, RD 59
    EXPECT_EQ(b.cycleOf(3), 120u);  // PRE max(46 + 33, 59 + 7) = 79, ACT 91, RD 104
    EXPECT_FALSE(b.anyAt(119));
    EXPECT_EQ(b.ddr(0).row_hits, 0u);
    EXPECT_EQ(b.ddr(0).row_conflicts, 2u);
    EXPECT_EQ(b.ddr(0).precharges, 2u);
}

TEST(MemDramDdr, ClosedPagePolicyPrechargesIdleRow) {
    DramConfig c = ddrConfig();
    c.row_policy = rtsim::mem::DramRowPolicy::Closed;
    DramBench b(
        c, {{0, readReq(addrOf(c, 0, 2, 9, 0), 1)}, {100, readReq(addrOf(c, 0, 2, 9, 512), 2)}});
    b.run(200);
    const uint64_t t = 100 + kHops + c.tRCD + c.tCL + 4;  // the row was closed: a miss
    EXPECT_EQ(b.cycleOf(2), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    EXPECT_EQ(b.ddr(0).row_misses, 2u);
    EXPECT_EQ(b.ddr(0).row_hits, 0u);
    EXPECT_EQ(b.ddr(0).precharges, 2u);
}

TEST(MemDramDdr, MultiBurstRequestAndSmallRequest) {
    DramConfig c = ddrConfig();
    c.interleave_bytes = 256;  // a 256-byte request = 4 bursts on one channel
    DramBench b(c, {{0, readReq(0, 1, 256)}, {100, readReq(256 + 200, 2, 8)}});
    b.run(200);
    // Bursts at RD 14, 18, 22, 26; the last one's data ends at 26 + 11 + 4 = 41, seen 42.
    EXPECT_EQ(b.cycleOf(1), 1 + c.tRCD + 3 * c.tCCD + c.tCL + 4 + 1);
    b.expectData(1);
    b.expectData(2);  // 8 bytes on channel 1 (block 1): one burst
    EXPECT_EQ(b.ddr(0).read_bursts, 4u);
    EXPECT_EQ(b.ddr(1).read_bursts, 1u);
    EXPECT_EQ(b.ddr(1).bytes_read, 8u);
}

// ---- simple model ----

DramConfig simpleConfig(double bandwidth_gbps) {
    DramConfig c;
    c.model = rtsim::mem::DramModel::Simple;
    c.clock_mhz = 1000.0;
    c.channels = 2;
    c.latency_ns = 40.0;
    c.bandwidth_gbps = bandwidth_gbps;
    return c;
}

TEST(MemDramSimple, LatencyExact) {
    DramConfig c = simpleConfig(16.0);  // 64 bytes = 4 ns
    DramBench b(c, {{0, readReq(0x40, 1)}});
    b.run(100);
    const uint64_t t = kHops + 4 + 40;
    EXPECT_EQ(b.cycleOf(1), t);
    EXPECT_FALSE(b.anyAt(t - 1));
    b.expectData(1);
}

TEST(MemDramSimple, BandwidthExactInOrder) {
    DramConfig c = simpleConfig(10.0);  // 64 bytes = 6.4 ns: fractions carry over
    std::vector<Push> s;
    for (uint32_t i = 0; i < 10; ++i) s.push_back({i, readReq(128 * i, i)});  // all channel 0
    DramBench b(c, s);
    b.run(200);
    for (uint32_t i = 0; i < 10; ++i) {
        // start = 1 + 6.4 i, response at ceil(1 + 6.4 (i + 1) + 40), seen one cycle later.
        uint64_t expect = uint64_t(std::ceil(1 + 6.4 * (i + 1) + 40 - 1e-9)) + 1;
        EXPECT_EQ(b.cycleOf(i), expect) << i;
        EXPECT_FALSE(b.anyAt(expect - 1)) << i;  // responses are 6 or 7 cycles apart
        b.expectData(i);
    }
    // 9 x 6.4 = 57.6 cycles: the first response rounds 47.4 up to 48, the last lands on 105.
    EXPECT_EQ(b.cycleOf(9) - b.cycleOf(0), 57u);
    rtsim::rtl::StatsRegistry stats;
    b.dram->registerStats(stats, "dram");
    EXPECT_EQ(stats.value("dram.channel0.bytes_read"), 640.0);
    EXPECT_EQ(stats.value("dram.channel0.bus_busy_ps"), 64000.0);
}

TEST(MemDramSimple, WritesUpdateImage) {
    DramConfig c = simpleConfig(16.0);
    MemRequest w = readReq(0x1000, 1, 16);
    w.write = true;
    for (uint32_t i = 0; i < 16; ++i) w.data[i] = uint8_t(i + 1);
    DramBench b(c, {{0, w}, {1, readReq(0x1000, 2, 16)}});
    b.run(100);
    EXPECT_EQ(b.cycleOf(1), kHops + 1 + 40);  // 16 bytes = 1 ns
    EXPECT_EQ(b.cycleOf(2), kHops + 1 + 1 + 40);
    for (uint32_t i = 0; i < 16; ++i) EXPECT_EQ(b.respOf(2).data[i], uint8_t(i + 1));
}

}  // namespace
