// The per-thread traversal stack memory (rtl_model/stack_memory.h) and the on-chip SRAM
// (rtl_model/sram.h).
#include "rtl_model/stack_memory.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "rtl_model/sram.h"
#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

using test::EdgeProcess;
using test::runCycles;

struct StackEntry {
    uint32_t node = 0;
    float t_near = 0, t_far = 0;
    uint64_t mask = 0;
};

TEST(RtlStack, PushPopTopPerThreadAgainstAReferenceModel) {
    StackMemory<StackEntry> stacks("tu.stack", 4, 8);
    std::vector<std::vector<StackEntry>> ref(4);
    std::mt19937 rng(11);
    for (int step = 0; step < 20000; ++step) {
        unsigned t = rng() % 4;
        bool push = ref[t].empty() || (ref[t].size() < 8 && rng() % 2 == 0);
        if (push) {
            StackEntry e{uint32_t(rng()), float(step), float(step + 1), rng()};
            stacks.push(t, e);
            ref[t].push_back(e);
        } else {
            StackEntry top = stacks.top(t);
            StackEntry e = stacks.pop(t);
            ASSERT_EQ(e.node, ref[t].back().node);
            ASSERT_EQ(e.mask, ref[t].back().mask);
            ASSERT_EQ(top.node, e.node);
            ref[t].pop_back();
        }
        for (unsigned u = 0; u < 4; ++u) ASSERT_EQ(stacks.size(u), ref[u].size());
    }
    EXPECT_EQ(stacks.counters().max_depth_used, 8u);
    EXPECT_EQ(stacks.counters().pushes - stacks.counters().pops,
              ref[0].size() + ref[1].size() + ref[2].size() + ref[3].size());
}

TEST(RtlStack, OverflowIsAnErrorNamingThreadAndDepth) {
    StackMemory<StackEntry> stacks("tu.stack", 3, 2);
    stacks.push(2, {});
    stacks.push(2, {});
    EXPECT_TRUE(stacks.full(2));
    try {
        stacks.push(2, {});
        FAIL() << "overflow not reported";
    } catch (const StackOverflow& e) {
        EXPECT_EQ(e.thread(), 2u);
        EXPECT_EQ(e.depth(), 2u);
        EXPECT_NE(std::string(e.what()).find("thread 2"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("depth 2"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("tu.stack"), std::string::npos) << e.what();
    }
    EXPECT_EQ(stacks.size(2), 2u);  // the failed push changed nothing
    EXPECT_THROW(stacks.pop(0), StackUnderflow);
    EXPECT_THROW(stacks.top(1), StackUnderflow);
    EXPECT_THROW(stacks.push(3, {}), std::out_of_range);
}

TEST(RtlStack, MaxDepthUsedPerThreadAndClear) {
    StackMemory<uint32_t> stacks("s", 2, 16);
    for (uint32_t i = 0; i < 5; ++i) stacks.push(0, i);
    for (uint32_t i = 0; i < 3; ++i) stacks.push(1, i);
    stacks.pop(0);
    stacks.clear(1);
    EXPECT_TRUE(stacks.empty(1));
    EXPECT_EQ(stacks.size(0), 4u);
    EXPECT_EQ(stacks.top(0), 3u);
    EXPECT_EQ(stacks.maxDepthUsed(0), 5u);
    EXPECT_EQ(stacks.maxDepthUsed(1), 3u);
    EXPECT_EQ(stacks.counters().max_depth_used, 5u);
}

TEST(RtlSram, ReadLatencyPortsAndReadBeforeWrite) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Sram<uint32_t> sram("sram", 64, 2, 3);
    sram.clk(clk);
    for (uint32_t a = 0; a < 64; ++a) sram.poke(a, 1000 + a);
    std::vector<std::pair<uint64_t, Sram<uint32_t>::ReadResult>> results;
    bool third_access_refused = false;
    EdgeProcess user("user", [&](uint64_t c) {
        if (c == 2) {
            sram.read(5, 1);
            sram.write(5, 55);  // same cycle: the read sees the old word
            third_access_refused = !sram.canAccess();
            EXPECT_THROW(sram.read(6, 9), std::logic_error);
        }
        if (c == 3) sram.read(5, 2);  // sees the write of cycle 2
        while (sram.readReady()) results.push_back({c, sram.readPop()});
    });
    user.clk(clk);
    runCycles(10);
    EXPECT_TRUE(third_access_refused);
    ASSERT_EQ(results.size(), 2u);
    EXPECT_EQ(results[0].first, 5u);  // issued in 2, latency 3
    EXPECT_EQ(results[0].second.tag, 1u);
    EXPECT_EQ(results[0].second.word, 1005u);
    EXPECT_EQ(results[1].first, 6u);
    EXPECT_EQ(results[1].second.tag, 2u);
    EXPECT_EQ(results[1].second.word, 55u);
    EXPECT_EQ(sram.peek(5), 55u);
    EXPECT_EQ(sram.counters().reads, 2u);
    EXPECT_EQ(sram.counters().writes, 1u);
    EXPECT_THROW(sram.peek(64), std::out_of_range);
}

TEST(RtlSram, FullBandwidthAndBackPressure) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Sram<uint64_t> sram("sram", 256, 2, 2);
    sram.clk(clk);
    for (uint32_t a = 0; a < 256; ++a) sram.poke(a, a * 3);
    uint32_t issued = 0, received = 0;
    uint64_t errors = 0;
    std::mt19937 rng(3);
    EdgeProcess user("user", [&](uint64_t c) {
        // The consumer side stalls at random; issue whenever the SRAM takes an access.
        if (rng() % 3 != 0)
            while (sram.readReady()) {
                auto r = sram.readPop();
                if (r.tag != received || r.word != (r.addr * 3) || r.addr != received % 256)
                    ++errors;
                ++received;
            }
        while (sram.canAccess()) {
            sram.read(issued % 256, issued);
            ++issued;
        }
    });
    user.clk(clk);
    runCycles(3000);
    EXPECT_EQ(errors, 0u);
    EXPECT_GT(received, 3000u);    // more than one word per cycle on average
    EXPECT_LE(issued, 2u * 3000);  // never more than the ports
    EXPECT_LE(issued - received, 2u * 2 + 2);
}

}  // namespace
}  // namespace rtsim::rtl
