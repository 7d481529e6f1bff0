// The deadlock watchdog (rtl_model/clock.h): fires exactly after N idle cycles, never before.
#include "rtl_model/clock.h"

#include <gtest/gtest.h>

#include <string>

#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

using test::EdgeProcess;

TEST(RtlWatchdog, FiresExactlyAfterIdleLimitCycles) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    uint64_t served = 0;
    EdgeProcess unit("unit", [&](uint64_t c) {
        if (c < 10) ++served;  // progress in cycles 0..9, then stuck
    });
    const uint64_t kLimit = 25;
    Watchdog dog("dog", kLimit);
    dog.addUnit(
        "cache", [&] { return served; },
        [] {
            return "mshr 0: waiting for line 0x40\n"
                   "mshr 1: free";
        });
    dog.addUnit(
        "idle_unit", [] { return uint64_t(3); }, nullptr);
    CycleCounter counter("counter");
    unit.clk(clk);
    dog.clk(clk);
    counter.clk(clk);
    sc_core::sc_start(sc_core::sc_time(10000, sc_core::SC_NS));
    const DeadlockReport& r = dog.report();
    ASSERT_TRUE(r.fired);
    // Idle cycles 10..34: the 25th ends in cycle 34; it stops at that cycle's falling edge.
    EXPECT_EQ(r.cycle, 9 + kLimit);
    EXPECT_EQ(r.idle_cycles, kLimit);
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_core::sc_time(34 * 10 + 5, sc_core::SC_NS));
    EXPECT_EQ(counter.cycles(), 35u);
    EXPECT_NE(r.text.find("no progress for 25 cycles"), std::string::npos) << r.text;
    EXPECT_NE(r.text.find("cache: progress 10"), std::string::npos) << r.text;
    EXPECT_NE(r.text.find("    mshr 0: waiting for line 0x40\n    mshr 1: free"), std::string::npos)
        << r.text;
    EXPECT_NE(r.text.find("idle_unit: progress 3"), std::string::npos) << r.text;
}

TEST(RtlWatchdog, DoesNotFireWithProgressEveryLimitCycles) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    const uint64_t kLimit = 8;
    uint64_t a = 0, b = 0;
    // Unit a moves every kLimit cycles (kLimit - 1 idle cycles in between: never a deadlock);
    // unit b never moves, which must not matter while a does.
    EdgeProcess unit("unit", [&](uint64_t c) {
        if (c % kLimit == 0) ++a;
    });
    Watchdog dog("dog", kLimit);
    dog.addUnit(
        "a", [&] { return a; }, nullptr);
    dog.addUnit(
        "b", [&] { return b; }, nullptr);
    unit.clk(clk);
    dog.clk(clk);
    test::runCycles(400);
    EXPECT_FALSE(dog.report().fired);
    EXPECT_EQ(a, 50u);
    EXPECT_LT(dog.idleCycles(), kLimit);
}

TEST(RtlWatchdog, FiresWithOneIdleCycleTooMany) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    const uint64_t kLimit = 8;
    uint64_t a = 0;
    EdgeProcess unit("unit", [&](uint64_t c) {
        if (c % (kLimit + 1) == 0) ++a;  // kLimit idle cycles after cycle 0
    });
    Watchdog dog("dog", kLimit);
    dog.addUnit(
        "a", [&] { return a; }, [] { return "stuck"; });
    unit.clk(clk);
    dog.clk(clk);
    sc_core::sc_start(sc_core::sc_time(10000, sc_core::SC_NS));
    ASSERT_TRUE(dog.report().fired);
    EXPECT_EQ(dog.report().cycle, kLimit);  // idle in 1..8
    EXPECT_EQ(a, 1u);
}

TEST(RtlWatchdog, CountsFromTheStartWhenNothingMoves) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    uint64_t zero = 0;
    EXPECT_THROW(Watchdog("bad", 0), std::invalid_argument);
    Watchdog dog("dog", 7);
    dog.addUnit(
        "u", [&] { return zero; }, nullptr);
    dog.clk(clk);
    sc_core::sc_start(sc_core::sc_time(10000, sc_core::SC_NS));
    ASSERT_TRUE(dog.report().fired);
    EXPECT_EQ(dog.report().cycle, 6u);  // cycles 0..6 idle
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_core::sc_time(65, sc_core::SC_NS));
}

}  // namespace
}  // namespace rtsim::rtl
