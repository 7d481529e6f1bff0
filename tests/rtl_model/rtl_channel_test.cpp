// The registered valid/ready channel (rtl_model/channel.h): throughput, latency, full/empty,
// independence from process order, and random back-pressure with a scoreboard.
#include "rtl_model/channel.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

using test::EdgeProcess;
using test::runCycles;

TEST(RtlChannel, OneItemPerCycleAtDepth2) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Channel<int> ch("ch", 2);
    std::vector<uint64_t> push_cycle, pop_cycle;
    int next = 0;
    EdgeProcess prod("prod", [&](uint64_t c) {
        EXPECT_TRUE(ch.canPush()) << "cycle " << c;
        if (ch.canPush()) {
            ch.push(next++);
            push_cycle.push_back(c);
        }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        if (ch.canPop()) {
            EXPECT_EQ(ch.pop(), int(pop_cycle.size()));
            pop_cycle.push_back(c);
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(100);
    ASSERT_EQ(push_cycle.size(), 100u);
    ASSERT_EQ(pop_cycle.size(), 99u);  // the item pushed in the last cycle is still in flight
    for (size_t i = 0; i < pop_cycle.size(); ++i) {
        EXPECT_EQ(push_cycle[i], i);
        EXPECT_EQ(pop_cycle[i], i + 1);
    }
    EXPECT_EQ(ch.counters().pushes, 100u);
    EXPECT_EQ(ch.counters().pops, 99u);
    EXPECT_EQ(ch.counters().max_occupancy, 1u);
}

TEST(RtlChannel, DepthOneHalvesThroughput) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Channel<int> ch("ch", 1);
    std::vector<uint64_t> push_cycle;
    EdgeProcess prod("prod", [&](uint64_t c) {
        if (ch.canPush()) {
            ch.push(int(c));
            push_cycle.push_back(c);
        }
    });
    EdgeProcess cons("cons", [&](uint64_t) {
        if (ch.canPop()) ch.pop();
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(20);
    // Pushed in 0, visible and popped in 1 (slot freed from 2 on), pushed again in 2, ...
    ASSERT_EQ(push_cycle.size(), 10u);
    for (size_t i = 0; i < push_cycle.size(); ++i) EXPECT_EQ(push_cycle[i], 2 * i);
}

TEST(RtlChannel, LatencyIsExactlyOneCycle) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Channel<int> ch("ch", 4);
    std::vector<bool> valid;
    int got = -1;
    uint64_t got_cycle = 0;
    EdgeProcess prod("prod", [&](uint64_t c) {
        if (c == 5) ch.push(42);
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        valid.push_back(ch.canPop());
        if (ch.canPop()) {
            got = ch.pop();
            got_cycle = c;
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(10);
    ASSERT_EQ(valid.size(), 10u);
    for (uint64_t c = 0; c < 10; ++c) EXPECT_EQ(valid[c], c == 6) << "cycle " << c;
    EXPECT_EQ(got, 42);
    EXPECT_EQ(got_cycle, 6u);
    EXPECT_TRUE(ch.empty());
}

TEST(RtlChannel, FullAndEmptyBehaviour) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    Channel<int> ch("ch", 3);
    std::vector<bool> ready, valid;
    std::vector<size_t> size_seen;
    bool push_to_full_threw = false;
    EdgeProcess prod("prod", [&](uint64_t c) {
        ready.push_back(ch.canPush());
        if (ch.canPush()) {
            ch.push(int(c));
        } else if (c == 5) {
            try {
                ch.push(-1);
            } catch (const std::logic_error&) {
                push_to_full_threw = true;
            }
        }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        valid.push_back(ch.canPop());
        size_seen.push_back(ch.size());
        if (c == 10) {
            EXPECT_EQ(ch.pop(), 0);
            // Popping does not let the producer in this cycle, nor expose more than committed.
            EXPECT_TRUE(ch.canPop());
            EXPECT_EQ(ch.front(), 1);
        }
    });
    EdgeProcess observer("observer", [&](uint64_t) { ch.sampleCycle(); });
    prod.clk(clk);
    cons.clk(clk);
    observer.clk(clk);
    runCycles(13);
    EXPECT_TRUE(push_to_full_threw);
    // Pushes in 0, 1, 2 fill the 3 slots; ready again in 11 only, the cycle after the pop.
    for (uint64_t c = 0; c < 13; ++c) EXPECT_EQ(ready[c], c <= 2 || c == 11) << "cycle " << c;
    EXPECT_FALSE(valid[0]);
    for (uint64_t c = 1; c < 13; ++c) EXPECT_TRUE(valid[c]) << "cycle " << c;
    EXPECT_EQ(size_seen[0], 0u);
    EXPECT_EQ(size_seen[1], 1u);
    EXPECT_EQ(size_seen[3], 3u);
    EXPECT_EQ(size_seen[10], 3u);
    EXPECT_EQ(size_seen[11], 2u);
    EXPECT_EQ(size_seen[12], 3u);  // the push of cycle 11
    EXPECT_EQ(ch.counters().pushes, 4u);
    EXPECT_EQ(ch.counters().pops, 1u);
    EXPECT_EQ(ch.counters().max_occupancy, 3u);
    EXPECT_GT(ch.counters().full_cycles, 0u);
    EXPECT_EQ(ch.counters().cycles, 13u);
}

/// One producer/consumer pair with deterministic stalls; logs what each side saw every cycle.
struct PairTrace {
    std::vector<std::string> log;
};

void addPair(const char* name, sc_core::sc_clock& clk, bool producer_first, PairTrace& trace,
             Channel<int>*& ch_out) {
    auto* ch = new Channel<int>((std::string(name) + "_ch").c_str(), 2);
    ch_out = ch;
    auto* next = new int(0);
    auto produce = [ch, next, &trace](uint64_t c) {
        bool stall = (c * 7 + 3) % 5 == 0;
        std::string s = "c" + std::to_string(c) + " ready=" + std::to_string(ch->canPush());
        if (!stall && ch->canPush()) {
            ch->push(*next);
            s += " push " + std::to_string((*next)++);
        }
        trace.log.push_back(s);
    };
    auto consume = [ch, &trace](uint64_t c) {
        bool stall = (c * 3 + 1) % 4 == 0;
        std::string s = "c" + std::to_string(c) + " valid=" + std::to_string(ch->canPop()) +
                        " size=" + std::to_string(ch->size());
        if (!stall && ch->canPop()) s += " pop " + std::to_string(ch->pop());
        trace.log.push_back(s);
    };
    EdgeProcess* a;
    EdgeProcess* b;
    if (producer_first) {
        a = new EdgeProcess((std::string(name) + "_prod").c_str(), produce);
        b = new EdgeProcess((std::string(name) + "_cons").c_str(), consume);
    } else {
        b = new EdgeProcess((std::string(name) + "_cons").c_str(), consume);
        a = new EdgeProcess((std::string(name) + "_prod").c_str(), produce);
    }
    a->clk(clk);
    b->clk(clk);
}

TEST(RtlChannel, IndependentOfProcessOrder) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    PairTrace prod_first, cons_first;
    Channel<int>* ch1 = nullptr;
    Channel<int>* ch2 = nullptr;
    addPair("a", clk, true, prod_first, ch1);
    addPair("b", clk, false, cons_first, ch2);
    runCycles(200);
    // Each side's lines alternate in the order the kernel ran them; compare them per side.
    auto split = [](const std::vector<std::string>& log, const char* key) {
        std::vector<std::string> out;
        for (const auto& l : log)
            if (l.find(key) != std::string::npos) out.push_back(l);
        return out;
    };
    EXPECT_EQ(split(prod_first.log, "ready="), split(cons_first.log, "ready="));
    EXPECT_EQ(split(prod_first.log, "valid="), split(cons_first.log, "valid="));
    EXPECT_EQ(split(prod_first.log, "ready=").size(), 200u);
    EXPECT_EQ(ch1->counters().pushes, ch2->counters().pushes);
    EXPECT_GT(ch1->counters().pushes, 100u);
}

TEST(RtlChannel, RandomBackPressureScoreboard) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    const size_t depths[] = {1, 2, 3, 8};
    struct Bench {
        Channel<uint32_t>* ch;
        std::mt19937 rng;
        uint32_t next_push = 0;
        uint32_t next_pop = 0;
        uint64_t errors = 0;
    };
    std::vector<Bench> benches;
    benches.reserve(4);
    for (size_t i = 0; i < 4; ++i) {
        std::string n = "ch" + std::to_string(depths[i]);
        benches.push_back({new Channel<uint32_t>(n.c_str(), depths[i]), std::mt19937(1234 + i)});
    }
    EdgeProcess prod("prod", [&](uint64_t) {
        for (Bench& b : benches) {
            bool stall = std::uniform_int_distribution<int>(0, 99)(b.rng) < 35;
            if (!stall && b.ch->canPush()) b.ch->push(b.next_push++);
        }
    });
    std::vector<std::mt19937> cons_rng = {std::mt19937(99), std::mt19937(98), std::mt19937(97),
                                          std::mt19937(96)};
    EdgeProcess cons("cons", [&](uint64_t) {
        for (size_t i = 0; i < benches.size(); ++i) {
            Bench& b = benches[i];
            bool stall = std::uniform_int_distribution<int>(0, 99)(cons_rng[i]) < 45;
            if (!stall && b.ch->canPop()) {
                uint32_t v = b.ch->pop();
                if (v != b.next_pop) ++b.errors;
                b.next_pop = v + 1;
            }
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(20000);
    for (size_t i = 0; i < benches.size(); ++i) {
        Bench& b = benches[i];
        SCOPED_TRACE("depth " + std::to_string(depths[i]));
        EXPECT_EQ(b.errors, 0u);
        // No loss, no duplication: what is still inside is exactly the tail of the sequence.
        std::vector<uint32_t> inside = b.ch->peekAll();
        ASSERT_LE(inside.size(), depths[i]);
        for (size_t k = 0; k < inside.size(); ++k) EXPECT_EQ(inside[k], b.next_pop + k);
        EXPECT_EQ(b.next_pop + inside.size(), b.next_push);
        EXPECT_GT(b.next_pop, 5000u);  // it moved
        EXPECT_EQ(b.ch->counters().pushes, b.next_push);
        EXPECT_EQ(b.ch->counters().pops, b.next_pop);
    }
}

TEST(RtlChannel, DepthZeroIsRejected) {
    EXPECT_THROW(Channel<int>("bad", 0), std::invalid_argument);
}

}  // namespace
}  // namespace rtsim::rtl
