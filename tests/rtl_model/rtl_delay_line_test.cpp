// The pipeline delay line (rtl_model/delay_line.h): exact latency, W items per cycle, both
// stall modes, and random back-pressure with a scoreboard.
#include "rtl_model/delay_line.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

using test::EdgeProcess;
using test::runCycles;

TEST(RtlDelayLine, FirstResultAfterExactlyLatencyCycles) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    DelayLine<int> line("line", 5, 1);
    line.clk(clk);
    std::vector<bool> ready;
    uint64_t got_cycle = 0;
    EdgeProcess prod("prod", [&](uint64_t c) {
        if (c == 3) line.insert(7);
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        ready.push_back(line.ready());
        if (line.ready()) {
            EXPECT_EQ(line.pop(), 7);
            got_cycle = c;
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(12);
    for (uint64_t c = 0; c < 12; ++c) EXPECT_EQ(ready[c], c == 8) << "cycle " << c;
    EXPECT_EQ(got_cycle, 8u);  // inserted in 3, latency 5; not ready in 7
    EXPECT_TRUE(line.empty());
    EXPECT_EQ(line.counters().inserts, 1u);
    EXPECT_EQ(line.counters().pops, 1u);
    EXPECT_EQ(line.counters().cycles, 12u);
    EXPECT_EQ(line.counters().occupancy_sum, 5u);  // held at the edges of cycles 4..8
    EXPECT_EQ(line.counters().stall_cycles, 0u);
}

TEST(RtlDelayLine, ThroughputIsWidthItemsPerCycle) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    struct Case {
        unsigned latency, width;
    };
    const Case cases[] = {{1, 1}, {4, 3}, {7, 2}};
    struct Bench {
        DelayLine<uint32_t>* line = nullptr;
        uint32_t next = 0, expect = 0;
        std::vector<uint64_t> pop_cycle;
        bool always_accepting = true;
    };
    std::vector<Bench> benches;
    for (const Case& k : cases) {
        std::string n = "line_l" + std::to_string(k.latency) + "_w" + std::to_string(k.width);
        auto* l = new DelayLine<uint32_t>(n.c_str(), k.latency, k.width, StallMode::StallAll);
        l->clk(clk);
        Bench b;
        b.line = l;
        benches.push_back(b);
    }
    EdgeProcess prod("prod", [&](uint64_t) {
        for (Bench& b : benches)
            for (unsigned i = 0; i < b.line->width(); ++i) {
                if (!b.line->canAccept()) b.always_accepting = false;
                if (b.line->canAccept()) b.line->insert(b.next++);
            }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        for (Bench& b : benches)
            while (b.line->ready()) {
                EXPECT_EQ(b.line->pop(), b.expect++);
                b.pop_cycle.push_back(c);
            }
    });
    prod.clk(clk);
    cons.clk(clk);
    const uint64_t kCycles = 50;
    runCycles(kCycles);
    for (size_t i = 0; i < benches.size(); ++i) {
        const Bench& b = benches[i];
        const unsigned L = cases[i].latency, W = cases[i].width;
        SCOPED_TRACE("L=" + std::to_string(L) + " W=" + std::to_string(W));
        EXPECT_TRUE(b.always_accepting);
        EXPECT_EQ(b.next, kCycles * W);
        ASSERT_EQ(b.pop_cycle.size(), (kCycles - L) * W);
        // Item k was inserted in cycle k / W and leaves exactly L cycles later.
        for (size_t k = 0; k < b.pop_cycle.size(); ++k) EXPECT_EQ(b.pop_cycle[k], k / W + L);
        EXPECT_EQ(b.line->occupancy(), size_t(L) * W);
        EXPECT_EQ(b.line->counters().max_occupancy, size_t(L) * W);
    }
}

TEST(RtlDelayLine, StallAllFreezesThePipe) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    DelayLine<int> line("line", 3, 1, StallMode::StallAll);
    line.clk(clk);
    std::vector<uint64_t> ins, pops;
    int next = 0, expect = 0;
    EdgeProcess prod("prod", [&](uint64_t c) {
        if (line.canAccept()) {
            line.insert(next++);
            ins.push_back(c);
        }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        if (c >= 20 && line.ready()) {
            EXPECT_EQ(line.pop(), expect++);
            pops.push_back(c);
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(30);
    // Three stages and the skid register fill (cycles 0..3), then nothing until the pop of 20
    // lets the pipe move at the end of cycle 20.
    ASSERT_GE(ins.size(), 5u);
    EXPECT_EQ((std::vector<uint64_t>(ins.begin(), ins.begin() + 5)),
              (std::vector<uint64_t>{0, 1, 2, 3, 21}));
    for (size_t k = 4; k < ins.size(); ++k) EXPECT_EQ(ins[k], 17 + k);
    ASSERT_EQ(pops.size(), 10u);
    for (size_t k = 0; k < pops.size(); ++k) EXPECT_EQ(pops[k], 20 + k);
    EXPECT_EQ(line.counters().max_occupancy, 4u);
    EXPECT_EQ(line.counters().stall_cycles, 17u);  // cycles 3..19 ended with item 0 not taken
    EXPECT_EQ(line.counters().skid_cycles, 17u);   // item 3 waited at the input in 3..19
}

TEST(RtlDelayLine, FillBubblesKeepsAcceptingWhileThereAreBubbles) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    DelayLine<int> rigid("rigid", 4, 1, StallMode::StallAll);
    DelayLine<int> bubbly("bubbly", 4, 1, StallMode::FillBubbles);
    rigid.clk(clk);
    bubbly.clk(clk);
    struct Side {
        DelayLine<int>* line = nullptr;
        int next = 0, expect = 0;
        int accepted_before_release = 0;
        std::vector<uint64_t> ins;
    };
    Side sides[2];
    sides[0].line = &rigid;
    sides[1].line = &bubbly;
    EdgeProcess prod("prod", [&](uint64_t c) {
        for (Side& s : sides) {
            if (c % 2 == 0 && s.line->canAccept()) {  // a bubble every other cycle
                s.line->insert(s.next++);
                s.ins.push_back(c);
                if (c < 30) ++s.accepted_before_release;
            }
        }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        for (Side& s : sides)
            if (c >= 30 && s.line->ready()) {
                EXPECT_EQ(s.line->pop(), s.expect++);
            }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(80);
    // Rigid: item 0 at the output (cycle 4), item 1 frozen behind a bubble, item 2 in the skid
    // register. Bubbly: the four stages and the skid register fill.
    EXPECT_EQ(sides[0].accepted_before_release, 3);
    EXPECT_EQ(sides[1].accepted_before_release, 5);
    EXPECT_EQ(rigid.counters().max_occupancy, 3u);
    EXPECT_EQ(bubbly.counters().max_occupancy, 5u);
    for (Side& s : sides) {
        EXPECT_GT(s.expect, 20);
        EXPECT_EQ(size_t(s.next - s.expect), s.line->occupancy());
    }
}

TEST(RtlDelayLine, RandomBackPressureScoreboard) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    struct Item {
        uint32_t seq;
        uint64_t inserted;
    };
    struct Bench {
        DelayLine<Item>* line;
        std::mt19937 prod_rng, cons_rng;
        uint32_t next = 0, expect = 0;
        uint64_t errors = 0, min_latency = ~uint64_t(0), exact = 0;
    };
    const StallMode modes[] = {StallMode::StallAll, StallMode::FillBubbles};
    std::vector<Bench> benches;
    for (int m = 0; m < 2; ++m) {
        auto* l = new DelayLine<Item>(m == 0 ? "rigid" : "bubbly", 6, 2, modes[m]);
        l->clk(clk);
        benches.push_back({l, std::mt19937(17 + m), std::mt19937(71 + m)});
    }
    EdgeProcess prod("prod", [&](uint64_t c) {
        for (Bench& b : benches) {
            int want = std::uniform_int_distribution<int>(0, 2)(b.prod_rng);
            for (int i = 0; i < want && b.line->canAccept(); ++i) b.line->insert({b.next++, c});
        }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        for (Bench& b : benches) {
            int want = std::uniform_int_distribution<int>(0, 2)(b.cons_rng);
            for (int i = 0; i < want && b.line->ready(); ++i) {
                Item it = b.line->pop();
                if (it.seq != b.expect) ++b.errors;
                b.expect = it.seq + 1;
                uint64_t lat = c - it.inserted;
                if (lat < b.min_latency) b.min_latency = lat;
                if (lat == 6) ++b.exact;
            }
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(20000);
    for (Bench& b : benches) {
        SCOPED_TRACE(b.line->name());
        EXPECT_EQ(b.errors, 0u);
        EXPECT_EQ(b.min_latency, 6u);  // never early
        EXPECT_GT(b.exact, 100u);      // and on time whenever nothing stalls
        std::vector<Item> inside = b.line->peekAll();
        ASSERT_EQ(inside.size(), b.line->occupancy());
        for (size_t k = 0; k < inside.size(); ++k) EXPECT_EQ(inside[k].seq, b.expect + k);
        EXPECT_EQ(b.expect + inside.size(), b.next);
        EXPECT_LE(inside.size(), 6u * 2 + 2);
        EXPECT_GT(b.expect, 10000u);
        EXPECT_EQ(b.line->counters().inserts, b.next);
        EXPECT_EQ(b.line->counters().pops, b.expect);
    }
}

TEST(RtlDelayLine, RejectsBadShapeAndMisuse) {
    EXPECT_THROW(DelayLine<int>("l0", 0, 1), std::invalid_argument);
    EXPECT_THROW(DelayLine<int>("w0", 1, 0), std::invalid_argument);
    DelayLine<int> line("line", 2, 1);
    line.insert(1);
    EXPECT_FALSE(line.canAccept());
    EXPECT_THROW(line.insert(2), std::logic_error);
    EXPECT_FALSE(line.ready());
    EXPECT_THROW(line.pop(), std::logic_error);
}

}  // namespace
}  // namespace rtsim::rtl
