// The functional packet model on several threads: the helpers walk ray trees ahead, and the
// packets handed out — their order, numbering, work and queue counts — are those of one
// thread; a walk's error reaches the caller; the observer sees every packet once.
#include <gtest/gtest.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/fidelity/packet_model.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/scene_setup.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

/// One packet as next() handed it out, with the queue count after it.
struct Handed {
    uint32_t pipeline;
    uint64_t seq, parent, lane_mask;
    uint32_t tree;
    int kind;
    size_t queued;
    uint64_t node_requests, lane_tests, lanes_shaded, framebuffer_bytes;
    std::vector<uint64_t> accesses;  // kind, address, size and group of each, packed
    std::vector<uint64_t> groups;    // fixed, busy and resource of each, packed
    size_t writes;

    bool operator==(const Handed& o) const {
        return pipeline == o.pipeline && seq == o.seq && parent == o.parent &&
               lane_mask == o.lane_mask && tree == o.tree && kind == o.kind &&
               queued == o.queued && node_requests == o.node_requests &&
               lane_tests == o.lane_tests && lanes_shaded == o.lanes_shaded &&
               framebuffer_bytes == o.framebuffer_bytes && accesses == o.accesses &&
               groups == o.groups && writes == o.writes;
    }
};

struct Walked {
    std::vector<Handed> packets;
    uint64_t observed = 0;  // packets the observer saw
};

/// Every packet of the frame, pipelines taken in turn (one packet each while any has one
/// left), as the analytic mode takes them; `threads` walk the model.
Walked walkAll(const PreparedFrame& m, unsigned threads) {
    fidelity::PacketModel model(m.cc.chip, m.setup.image, m.frame, threads);
    EXPECT_EQ(model.threads(), threads);
    Walked out;
    std::mutex mu;
    model.setHitObserver([&](const rtl::RayPacket&, const rtl::PacketResult&) {
        std::lock_guard<std::mutex> lock(mu);
        ++out.observed;
    });
    fidelity::PacketWork w;
    std::vector<bool> done(model.pipelines(), false);
    for (size_t live = done.size(); live > 0;) {
        for (uint32_t p = 0; p < model.pipelines(); ++p) {
            if (done[p]) continue;
            if (!model.next(p, w)) {
                done[p] = true;
                --live;
                continue;
            }
            Handed h{w.pipeline, w.seq, w.parent, w.lane_mask, w.tree, int(w.kind),
                     model.queuedSecondary(p), w.counters.tu.node_requests,
                     w.counters.iu.lane_tests, w.counters.rgs.lanes_shaded,
                     w.counters.rgs.framebuffer_bytes, {}, {}, w.framebuffer_writes.size()};
            for (const fidelity::CacheAccess& a : w.accesses)
                h.accesses.push_back((uint64_t(a.kind) << 60) ^ (a.addr << 16) ^
                                     (uint64_t(a.size) << 8) ^ a.group);
            for (const fidelity::WorkGroup& g : w.groups)
                h.groups.push_back((uint64_t(g.fixed) << 32) ^ (uint64_t(g.busy) << 4) ^
                                   uint64_t(g.resource));
            out.packets.push_back(std::move(h));
        }
    }
    return out;
}

/// Prepare `m` (filled in place: it must not move) for `scene` at w x h under `sets`.
void prepare(PreparedFrame& m, const std::string& scene, int w, int h,
             const std::vector<std::string>& sets) {
    SceneArgs sa;
    sa.scene = scene;
    sa.width = w;
    sa.height = h;
    prepareFrame(m, sa, "", sets, 5);
}

// Three pipelines of 16-ray packets over a scene with reflections, refractions and shadows:
// one, two and five threads hand out the same packets in the same order.
TEST(PacketModelThreads, HandOutThePacketsOfOneThread) {
    PreparedFrame m;
    prepare(m, "cornell", 40, 36, {"pipelines=3", "packet.rays=16"});
    const Walked one = walkAll(m, 1);
    ASSERT_GT(one.packets.size(), 100u);
    EXPECT_EQ(one.observed, one.packets.size());
    bool secondary = false;
    for (const Handed& h : one.packets) secondary |= h.parent != UINT64_MAX;
    EXPECT_TRUE(secondary) << "the frame should spawn secondary packets";
    for (unsigned t : {2u, 5u}) {
        const Walked many = walkAll(m, t);
        EXPECT_EQ(many.observed, many.packets.size()) << t << " threads";
        ASSERT_EQ(many.packets.size(), one.packets.size()) << t << " threads";
        for (size_t i = 0; i < one.packets.size(); ++i)
            ASSERT_TRUE(many.packets[i] == one.packets[i])
                << t << " threads: packet " << i << " (pipeline " << one.packets[i].pipeline
                << ", seq " << one.packets[i].seq << ") differs";
    }
}

// A walk that fails (the traversal stack overflows) throws from next() whichever thread
// walked the tree, and the model can still be destroyed with its helpers busy.
TEST(PacketModelThreads, AWalkErrorReachesTheCaller) {
    PreparedFrame m;
    prepare(m, "cornell", 32, 32, {"traversal.stack_depth=1"});
    for (unsigned t : {1u, 2u, 4u}) {
        fidelity::PacketModel model(m.cc.chip, m.setup.image, m.frame, t);
        fidelity::PacketWork w;
        EXPECT_THROW(
            {
                while (model.next(0, w)) {
                }
            },
            std::length_error)
            << t << " threads";
    }
}

/// stats.json of `rtsim run ARGS --out DIR` with every wall-clock figure removed.
nlohmann::json runWithoutWallClock(const std::string& tag, const std::string& args) {
    const std::string dir = test::makeTempDir(tag);
    const test::RunResult r = test::runRtsim(args + " --out " + dir);
    EXPECT_EQ(r.status, 0) << r.output;
    nlohmann::json j = test::readJsonFile(dir + "/stats.json");
    for (const char* k : {"wall_seconds", "hit_check_seconds", "model_threads"})
        j["fidelity"].erase(k);
    j.erase("golden");
    j.erase("timing");
    j.erase("kdtree");
    j.erase("files");
    return j;
}

// The command line: --model-threads K is reported and changes no figure; a negative count is
// refused as bad input.
TEST(PacketModelThreads, TheCommandLineCountChangesNoFigure) {
    const std::string frame = "run cornell --width 40 --height 32 --set pipelines=2 ";
    for (const char* mode : {"tlm", "analytic"}) {
        const std::string args = frame + "--fidelity " + mode;
        const std::string dir = test::makeTempDir(std::string("model_threads_") + mode);
        const test::RunResult r = test::runRtsim(args + " --model-threads 3 --out " + dir);
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_EQ(test::readJsonFile(dir + "/stats.json")["fidelity"]["model_threads"], 3);
        EXPECT_NE(r.output.find("on 3 thread(s)"), std::string::npos) << r.output;
        EXPECT_EQ(runWithoutWallClock(std::string("model_threads_1_") + mode,
                                      args + " --model-threads 1"),
                  runWithoutWallClock(std::string("model_threads_3_") + mode,
                                      args + " --model-threads 3"))
            << mode;
    }
    const test::RunResult bad = test::runRtsim(frame + "--fidelity tlm --model-threads -1");
    EXPECT_EQ(bad.status, 2) << bad.output;
    EXPECT_NE(bad.output.find("--model-threads"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace rtsim
