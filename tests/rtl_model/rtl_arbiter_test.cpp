// Arbiters (rtl_model/arbiter.h): round robin rotation and fairness, fixed priority, and the
// ChannelArbiter + ChannelRouter round trip under random stalls.
#include "rtl_model/arbiter.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "rtl_model/payloads.h"
#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

using test::EdgeProcess;
using test::runCycles;

TEST(RtlArbiter, RoundRobinRotatesWhenAllRequest) {
    Arbiter arb(4, ArbiterPolicy::RoundRobin);
    std::vector<int> grants;
    for (int i = 0; i < 12; ++i) grants.push_back(arb.grant(0xF));
    EXPECT_EQ(grants, (std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3}));
    for (unsigned i = 0; i < 4; ++i) {
        EXPECT_EQ(arb.counters().grants[i], 3u);
        EXPECT_EQ(arb.counters().wait_cycles[i], 9u);  // requested 12 times, granted 3
    }
    // The pointer moves past the granted input: after 3 (wrapped), 1 and 3 alternate.
    EXPECT_EQ(arb.grant(0b1010), 1);
    EXPECT_EQ(arb.grant(0b1010), 3);
    EXPECT_EQ(arb.grant(0b1010), 1);
    EXPECT_EQ(arb.grant(0b0001), 0);
    EXPECT_EQ(arb.peek(0b1111), 1);
    EXPECT_EQ(arb.peek(0b1111), 1);  // peek has no side effect
    EXPECT_EQ(arb.grant(0), -1);
    EXPECT_EQ(arb.grant(0b1111), 1);
    EXPECT_EQ(arb.grant(1u << 7), -1);  // bits above the inputs are ignored
}

TEST(RtlArbiter, RoundRobinGrantsAPersistentRequesterWithinNArbitrations) {
    const unsigned n = 5;
    Arbiter arb(n, ArbiterPolicy::RoundRobin);
    std::mt19937 rng(5);
    std::vector<int> since(n, 0);
    int worst = 0;
    for (int step = 0; step < 10000; ++step) {
        uint64_t mask = 1 | (rng() & 0x1E);  // input 0 always requests, the rest at random
        int g = arb.grant(mask);
        ASSERT_GE(g, 0);
        ASSERT_TRUE(mask >> g & 1);
        ++since[0];
        if (g == 0) {
            worst = std::max(worst, since[0]);
            since[0] = 0;
        }
    }
    EXPECT_LE(worst, int(n));
    EXPECT_GE(worst, 2);
}

TEST(RtlArbiter, FixedPriorityLowestIndexWins) {
    Arbiter arb(3, ArbiterPolicy::FixedPriority);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(arb.grant(0b111), 0);
    EXPECT_EQ(arb.grant(0b110), 1);
    EXPECT_EQ(arb.grant(0b110), 1);
    EXPECT_EQ(arb.grant(0b100), 2);
    EXPECT_EQ(arb.grant(0), -1);
    EXPECT_EQ(arb.counters().grants, (std::vector<uint64_t>{5, 2, 1}));
    EXPECT_EQ(arb.counters().wait_cycles, (std::vector<uint64_t>{0, 5, 7}));
    EXPECT_THROW(Arbiter(0, ArbiterPolicy::FixedPriority), std::invalid_argument);
    EXPECT_THROW(Arbiter(65, ArbiterPolicy::RoundRobin), std::invalid_argument);
    Arbiter wide(64, ArbiterPolicy::RoundRobin);
    EXPECT_EQ(wide.grant(uint64_t(1) << 63), 63);
}

TEST(RtlArbiter, ChannelArbiterRotatesAtOneItemPerCycle) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    const unsigned n = 3;
    std::vector<Channel<MemRequest>*> ins;
    for (unsigned i = 0; i < n; ++i)
        ins.push_back(new Channel<MemRequest>(("in" + std::to_string(i)).c_str(), 2));
    Channel<MemRequest> out("out", 2);
    ChannelArbiter<MemRequest> arb("arb", ins, out, ArbiterPolicy::RoundRobin);
    arb.clk(clk);
    std::vector<uint16_t> sources;
    std::vector<uint64_t> cycles;
    EdgeProcess prod("prod", [&](uint64_t c) {
        for (unsigned i = 0; i < n; ++i)
            if (ins[i]->canPush()) {
                MemRequest r;
                r.addr = i;
                ins[i]->push(r);
            }
    });
    EdgeProcess cons("cons", [&](uint64_t c) {
        if (out.canPop()) {
            MemRequest r = out.pop();
            EXPECT_EQ(r.source, r.addr);
            sources.push_back(r.source);
            cycles.push_back(c);
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(32);
    // Pushed in 0, arbitrated in 1, popped from `out` in 2, then one per cycle.
    ASSERT_EQ(sources.size(), 30u);
    for (size_t k = 0; k < sources.size(); ++k) {
        EXPECT_EQ(sources[k], k % n);
        EXPECT_EQ(cycles[k], k + 2);
    }
    for (unsigned i = 0; i < n; ++i) EXPECT_EQ(arb.counters().grants[i], 31u / n + (i < 31 % n));
}

TEST(RtlArbiter, ChannelArbiterFixedPriorityStarvesLowerInputs) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    std::vector<Channel<MemRequest>*> ins = {new Channel<MemRequest>("in0", 2),
                                             new Channel<MemRequest>("in1", 2)};
    Channel<MemRequest> out("out", 2);
    ChannelArbiter<MemRequest> arb("arb", ins, out, ArbiterPolicy::FixedPriority);
    arb.clk(clk);
    EdgeProcess prod("prod", [&](uint64_t) {
        for (auto* in : ins)
            if (in->canPush()) in->push(MemRequest{});
    });
    EdgeProcess cons("cons", [&](uint64_t) {
        if (out.canPop()) {
            EXPECT_EQ(out.pop().source, 0);
        }
    });
    prod.clk(clk);
    cons.clk(clk);
    runCycles(20);
    EXPECT_EQ(arb.counters().grants[0], 19u);
    EXPECT_EQ(arb.counters().grants[1], 0u);
    EXPECT_EQ(arb.counters().wait_cycles[1], 19u);
}

TEST(RtlArbiter, ArbiterRouterRoundTripUnderRandomStalls) {
    sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
    const unsigned n = 4;
    std::vector<Channel<MemRequest>*> req;
    std::vector<Channel<MemResponse>*> resp;
    for (unsigned i = 0; i < n; ++i) {
        req.push_back(new Channel<MemRequest>(("req" + std::to_string(i)).c_str(), 2));
        resp.push_back(new Channel<MemResponse>(("resp" + std::to_string(i)).c_str(), 2));
    }
    Channel<MemRequest> merged("merged", 2);
    Channel<MemResponse> answers("answers", 3);
    ChannelArbiter<MemRequest> arb("arb", req, merged, ArbiterPolicy::RoundRobin);
    ChannelRouter<MemResponse> router("router", answers, resp);
    arb.clk(clk);
    router.clk(clk);

    struct Requester {
        std::mt19937 rng;
        uint32_t next_tag = 0, expect_tag = 0;
        uint64_t errors = 0;
    };
    std::vector<Requester> reqs;
    for (unsigned i = 0; i < n; ++i) reqs.push_back({std::mt19937(300 + i)});
    EdgeProcess requesters("requesters", [&](uint64_t) {
        for (unsigned i = 0; i < n; ++i) {
            Requester& r = reqs[i];
            std::uniform_int_distribution<int> pct(0, 99);
            if (pct(r.rng) < 60 && req[i]->canPush()) {
                MemRequest m;
                m.addr = uint64_t(i) * 1000000 + r.next_tag;
                m.tag = r.next_tag++;
                m.size = 4;
                m.source = 77;  // overwritten by the arbiter
                req[i]->push(m);
            }
            if (pct(r.rng) < 50 && resp[i]->canPop()) {
                MemResponse a = resp[i]->pop();
                if (a.tag != r.expect_tag || a.source != i ||
                    a.addr != uint64_t(i) * 1000000 + a.tag || a.data[0] != uint8_t(a.addr))
                    ++r.errors;
                r.expect_tag = a.tag + 1;
            }
        }
    });
    std::mt19937 server_rng(9);
    uint64_t served = 0;
    EdgeProcess server("server", [&](uint64_t) {
        if (std::uniform_int_distribution<int>(0, 99)(server_rng) < 30) return;  // stall
        if (merged.canPop() && answers.canPush()) {
            MemRequest m = merged.pop();
            MemResponse a;
            a.addr = m.addr;
            a.size = m.size;
            a.tag = m.tag;
            a.source = m.source;
            a.data[0] = uint8_t(m.addr);
            answers.push(a);
            ++served;
        }
    });
    requesters.clk(clk);
    server.clk(clk);
    runCycles(20000);
    uint64_t granted = 0, returned = 0;
    for (unsigned i = 0; i < n; ++i) {
        SCOPED_TRACE("requester " + std::to_string(i));
        EXPECT_EQ(reqs[i].errors, 0u);
        EXPECT_GT(reqs[i].expect_tag, 2000u);
        // Everything issued is returned, granted, or waiting in one of the channels.
        uint64_t in_flight = reqs[i].next_tag - reqs[i].expect_tag;
        EXPECT_LE(in_flight, 2u + 2 + 3 + 2);
        granted += arb.counters().grants[i];
        returned += router.counters().routed[i];
        EXPECT_EQ(router.counters().routed[i], reqs[i].expect_tag + resp[i]->size());
    }
    EXPECT_EQ(granted, served + merged.size());
    EXPECT_EQ(returned + answers.size(), served);
    EXPECT_GT(router.counters().blocked_cycles, 0u);
}

}  // namespace
}  // namespace rtsim::rtl
