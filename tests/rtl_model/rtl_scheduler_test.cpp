// The activity-driven scheduler (rtl_model/scheduler.h): a producer that pushes every 5th cycle
// (and sleeps in between) and a consumer that sleeps until an item arrives give exactly the
// counters of the same design run on every edge of a plain sc_clock, with far fewer edges run.
#include "rtl_model/scheduler.h"

#include <gtest/gtest.h>

#include <algorithm>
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

/// Records the falling edges it is shown; stops as StopAt does.
struct Recorder : StopAt {
    std::vector<uint64_t> seen, idle_before, watched;
    bool fallingEdge(uint64_t cycle, uint64_t idle, const std::vector<size_t>& ran) override {
        seen.push_back(cycle);
        idle_before.push_back(idle);
        watched.push_back(ran.size());
        return StopAt::fallingEdge(cycle, idle, ran);
    }
};

TEST(RtlScheduler, AnObserverOfWatchedProcessesSeesOnlyTheCyclesTheyRanIn) {
    // The producer (unwatched) runs at every 5th cycle, the consumer (watched) in the cycles
    // after an item arrives: with only_watched the observer is shown the consumer's cycles and
    // the must-see cycle, the producer's own cycles are idle to it, and every cycle up to the
    // last one shown is either shown or counted in an idle_before.
    struct Watched : Consumer {
        std::vector<uint64_t> ran_at;
        using Consumer::Consumer;
        void clockEdge() override {
            ran_at.push_back(cycles);
            Consumer::clockEdge();
        }
    };
    struct Unwatched : Producer {
        std::vector<uint64_t> ran_at;
        using Producer::Producer;
        void clockEdge() override {
            ran_at.push_back(cycle);
            Producer::clockEdge();
        }
    };
    Scheduler s("scheduler");
    const int d = s.addDomain(sc_core::sc_time(10, sc_core::SC_NS));
    Channel<int> ch("ch", 2);
    Unwatched p(ch);
    Watched c(ch);
    s.add(p, d);
    s.add(c, d, /*watched=*/true);
    Recorder rec;
    s.observe(d, rec, /*only_watched=*/true);
    sc_core::sc_start();
    s.finish();
    s.rethrow();
    expectExact(p, c);  // the counters do not depend on what the observer is shown

    std::vector<uint64_t> expected = c.ran_at;
    if (expected.empty() || expected.back() != kCycles - 1) expected.push_back(kCycles - 1);
    EXPECT_EQ(rec.seen, expected);
    uint64_t next = 0;
    for (size_t k = 0; k < rec.seen.size(); ++k) {
        EXPECT_EQ(rec.idle_before[k], rec.seen[k] - next) << "edge " << rec.seen[k];
        const bool consumer_ran =
            std::find(c.ran_at.begin(), c.ran_at.end(), rec.seen[k]) != c.ran_at.end();
        EXPECT_EQ(rec.watched[k], consumer_ran ? 1u : 0u) << "edge " << rec.seen[k];
        next = rec.seen[k] + 1;
    }
    // The producer ran in cycles the consumer did not (0, 5, ...): none of them was shown.
    size_t producer_only = 0;
    for (uint64_t cyc : p.ran_at) {
        if (std::find(c.ran_at.begin(), c.ran_at.end(), cyc) != c.ran_at.end()) continue;
        if (cyc == kCycles - 1) continue;
        ++producer_only;
        EXPECT_EQ(std::find(rec.seen.begin(), rec.seen.end(), cyc), rec.seen.end()) << cyc;
    }
    EXPECT_GT(producer_only, 10u);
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
