// The activity-driven scheduler (rtl_model/scheduler.h): a producer that pushes every 5th cycle
// (and sleeps in between) and a consumer that sleeps until an item arrives give exactly the
// counters of the same design run on every edge of a plain sc_clock, with far fewer edges run.
#include "rtl_model/scheduler.h"

#include <gtest/gtest.h>

#include <vector>

#include "rtl_model/channel.h"
#include "rtl_model/clock.h"
#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

constexpr uint64_t kPeriod = 5;   // the producer pushes at cycles 0, 5, 10, ...
constexpr uint64_t kCycles = 100;  // the run

/// Pushes one item at every multiple of kPeriod; counts the cycles it waited.
struct Producer : Clocked {
    Channel<int>& out;
    uint64_t cycle = 0, waited = 0, pushed = 0;
    explicit Producer(Channel<int>& o) : out(o) {
        perCycle(&cycle);
        perCycle(&waited);
    }
    void clockEdge() override {
        if (cycle % kPeriod == 0 && out.canPush()) {
            out.push(int(pushed++));
        } else {
            ++waited;
        }
        ++cycle;
    }
    uint64_t quietCycles() const override {
        const uint64_t next = (cycle + kPeriod - 1) / kPeriod * kPeriod;  // next push cycle
        return next - cycle;
    }
    const char* processName() const override { return "producer"; }
};

/// Takes every item (checking the order); counts the cycles it found nothing.
struct Consumer : Clocked {
    Channel<int>& in;
    uint64_t cycles = 0, idle = 0;
    std::vector<uint64_t> got_at;
    explicit Consumer(Channel<int>& i) : in(i) {
        perCycle(&cycles);
        perCycle(&idle);
    }
    void clockEdge() override {
        if (in.canPop()) {
            EXPECT_EQ(in.pop(), int(got_at.size()));
            got_at.push_back(cycles);
        } else {
            ++idle;
        }
        ++cycles;
    }
    uint64_t quietCycles() const override { return kForever; }  // waits for the channel
    const char* processName() const override { return "consumer"; }
};

/// Stops the scheduled run at the falling edge of cycle kCycles - 1.
struct StopAt : CycleObserver {
    bool fallingEdge(uint64_t cycle, uint64_t, const std::vector<size_t>&) override {
        return cycle + 1 >= kCycles;
    }
    uint64_t mustSee(uint64_t from) const override {
        return from <= kCycles - 1 ? kCycles - 1 : Scheduler::kNever;
    }
    uint64_t syncCycle(uint64_t) const override { return Scheduler::kNever; }
};

void expectExact(const Producer& p, const Consumer& c) {
    EXPECT_EQ(p.cycle, kCycles);
    EXPECT_EQ(p.pushed, kCycles / kPeriod);
    EXPECT_EQ(p.waited, kCycles - kCycles / kPeriod);
    EXPECT_EQ(c.cycles, kCycles);
    ASSERT_EQ(c.got_at.size(), kCycles / kPeriod);
    for (size_t k = 0; k < c.got_at.size(); ++k)
        EXPECT_EQ(c.got_at[k], k * kPeriod + 1) << "item " << k;  // one cycle of latency
    EXPECT_EQ(c.idle, kCycles - kCycles / kPeriod);
}

TEST(RtlScheduler, PlainClockReference) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Channel<int> ch("ch", 2);
    Producer p(ch);
    Consumer c(ch);
    test::EdgeProcess pe("pe", [&](uint64_t) { p.clockEdge(); });
    test::EdgeProcess ce("ce", [&](uint64_t) { c.clockEdge(); });
    pe.clk(clk);
    ce.clk(clk);
    test::runCycles(kCycles);
    expectExact(p, c);
}

TEST(RtlScheduler, SleepingUnitsGiveTheSameCountsWithFewerEdges) {
    Scheduler s("scheduler");
    const int d = s.addDomain(sc_core::sc_time(10, sc_core::SC_NS));
    Channel<int> ch("ch", 2);
    Producer p(ch);
    Consumer c(ch);
    s.add(p, d);
    s.add(c, d);
    StopAt stop;
    s.observe(d, stop);
    sc_core::sc_start();
    s.finish();
    s.rethrow();
    expectExact(p, c);
    // Every edge of both units is accounted, most of them without running.
    EXPECT_EQ(s.edgesRun() + s.edgesSkipped(), 2 * kCycles);
    EXPECT_LT(s.edgesRun(), kCycles);
    EXPECT_EQ(s.edgesRunOf(p) + s.edgesRunOf(c), s.edgesRun());
}

TEST(RtlScheduler, AnEdgeThatThrowsStopsTheRunAndIsRethrown) {
    struct Thrower : Clocked {
        uint64_t cycle = 0;
        void clockEdge() override {
            if (++cycle == 7) throw std::runtime_error("unit failed at cycle 6");
        }
        const char* processName() const override { return "thrower"; }
    } t;
    Scheduler s("scheduler");
    const int d = s.addDomain(sc_core::sc_time(10, sc_core::SC_NS));
    s.add(t, d);
    StopAt stop;
    s.observe(d, stop);
    sc_core::sc_start();
    s.finish();
    EXPECT_THROW(s.rethrow(), std::runtime_error);
    EXPECT_EQ(t.cycle, 7u);
    EXPECT_EQ(s.stopTime(), sc_core::sc_time(60, sc_core::SC_NS).value());
}

}  // namespace
}  // namespace rtsim::rtl
