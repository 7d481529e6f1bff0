// Tests of the traversal unit (traversal_unit/traversal_unit.h) with a real list unit and
// intersection unit behind it (tests/tu_testbench.h): every packet result lane by lane
// against the golden tracer (primary tiles, random rays, shadow rays), randomised
// back-pressure with several seeds and thread counts, a stack overflow, the exact cycle of a
// single-lane packet on a tiny tree, thread interleaving, and the statistics' invariants.
#include <gtest/gtest.h>

#include "support/config_test_util.h"
#include "support/tu_testbench.h"
#include "support/unit_test_scene.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <systemc>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal.h"
#include "datapath/triangle_record.h"
#include "golden/tracer.h"
#include "rtl_model/params.h"
#include "rtl_model/stack_memory.h"
#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "scene/scene.h"

namespace rtsim::tu {
namespace {

using rtl::PacketResult;
using rtl::RayKind;
using rtl::RayPacket;
using testbench::runTuBench;
using testbench::TuBenchOutcome;
using testbench::TuBenchParams;

int popcount(uint64_t m) {
    return __builtin_popcountll(m);
}

bool sameBits(const Hit& a, const Hit& b) {
    return std::memcmp(&a.t, &b.t, 4) == 0 && std::memcmp(&a.u, &b.u, 4) == 0 &&
           std::memcmp(&a.v, &b.v, 4) == 0 && a.prim == b.prim;
}

Aabb sceneBox(const Scene& scene) {
    Aabb b;
    for (const Triangle& t : scene.triangles)
        for (const glm::vec3& p : t.p) b.extend(p);
    return b;
}

// ---- packet sources ------------------------------------------------------------------------

/// Clears about one lane in eight (never all of them) of a packet of `lanes` lanes.
uint64_t laneMask(int lanes, std::mt19937& rng, bool holes) {
    uint64_t m = lanes == 64 ? ~uint64_t(0) : (uint64_t(1) << lanes) - 1;
    if (!holes || lanes == 1) return m;
    uint64_t keep = m;
    for (int l = 0; l < lanes; ++l)
        if (rng() % 8 == 0) keep &= ~(uint64_t(1) << l);
    return keep ? keep : m;
}

/// Camera tiles of `lanes` pixels (1, 4, 16 or 64: square tiles) over a 32 x 24 image.
std::vector<RayPacket> cameraPackets(const Scene& scene, int lanes, int count, uint32_t first_id,
                                     std::mt19937& rng) {
    Camera cam = scene.camera ? *scene.camera : frameBounds(sceneBox(scene), 32, 24);
    cam.width = 32;
    cam.height = 24;
    const CameraBasis b = makeCameraBasis(cam);
    const int side = int(std::lround(std::sqrt(double(lanes))));
    std::vector<RayPacket> out;
    for (int i = 0; i < count; ++i) {
        RayPacket p;
        p.id = first_id + uint32_t(i);
        p.kind = RayKind::Primary;
        p.lane_mask = laneMask(lanes, rng, true);
        const int x0 = int(rng() % uint32_t(cam.width - side + 1));
        const int y0 = int(rng() % uint32_t(cam.height - side + 1));
        for (int l = 0; l < lanes; ++l)
            p.rays[size_t(l)] = primaryRay(b, x0 + l % side, y0 + l / side);
        out.push_back(p);
    }
    return out;
}

/// A random ray: origins inside and outside the scene box, random and axis-parallel
/// directions (signed zeros included), shortened intervals, and untraceable rays.
Ray randomRay(const Aabb& box, std::mt19937& rng) {
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    const glm::vec3 ext = box.hi - box.lo;
    Ray r;
    const int where = int(rng() % 3);
    const float spread = where == 0 ? 1.0f : 2.0f;  // 0: inside the box
    r.org = box.lo + ext * (0.5f - 0.5f * spread) +
            spread * ext * glm::vec3(u01(rng), u01(rng), u01(rng));
    const int mode = int(rng() % 16);
    if (mode < 9) {
        // Towards a random point of the box.
        r.dir = box.lo + ext * glm::vec3(u01(rng), u01(rng), u01(rng)) - r.org;
    } else if (mode < 13) {
        // Parallel to one or two axes.
        r.dir = glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
        const int a = int(rng() % 3);
        r.dir[a] = rng() % 2 ? 0.0f : -0.0f;
        if (mode >= 11) r.dir[(a + 1) % 3] = rng() % 2 ? 0.0f : -0.0f;
    } else if (mode == 13) {
        r.org.x = std::numeric_limits<float>::quiet_NaN();
    } else if (mode == 14) {
        r.dir = glm::vec3(0.0f);
    } else {
        r.dir = glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
        r.tmin = 2.0f;
        r.tmax = 1.0f;  // empty interval: untraceable
    }
    if (r.dir == glm::vec3(0.0f) && mode < 13) r.dir = glm::vec3(0.0f, 1.0f, 0.0f);
    if (mode < 13 && rng() % 4 == 0) r.tmax = 0.3f + u01(rng);
    return r;
}

std::vector<RayPacket> randomPackets(const Aabb& box, int lanes, int count, uint32_t first_id,
                                     std::mt19937& rng) {
    std::vector<RayPacket> out;
    for (int i = 0; i < count; ++i) {
        RayPacket p;
        p.id = first_id + uint32_t(i);
        p.kind = i % 3 == 2 ? RayKind::Reflection : RayKind::Primary;
        p.lane_mask = laneMask(lanes, rng, true);
        for (int l = 0; l < lanes; ++l) p.rays[size_t(l)] = randomRay(box, rng);
        out.push_back(p);
    }
    return out;
}

/// Shadow packets: from points in the box (or camera hit points) towards the scene's lights
/// or random points, tmax < 1 (the segment stops short of the target).
std::vector<RayPacket> shadowPackets(const Scene& scene, const GoldenTracer& golden, int lanes,
                                     int count, uint32_t first_id, std::mt19937& rng) {
    const Aabb box = sceneBox(scene);
    const glm::vec3 ext = box.hi - box.lo;
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::vector<RayPacket> cams = cameraPackets(scene, lanes, count, 0, rng);
    std::vector<RayPacket> out;
    for (int i = 0; i < count; ++i) {
        RayPacket p;
        p.id = first_id + uint32_t(i);
        p.kind = RayKind::Shadow;
        p.lane_mask = laneMask(lanes, rng, true);
        for (int l = 0; l < lanes; ++l) {
            glm::vec3 from = box.lo + ext * glm::vec3(u01(rng), u01(rng), u01(rng));
            const Ray& c = cams[size_t(i)].rays[size_t(l)];
            const Hit h = golden.intersect(c);
            if (h.valid() && rng() % 2 == 0) from = c.org + (h.t * 0.999f) * c.dir;
            glm::vec3 to = box.lo + ext * glm::vec3(u01(rng), u01(rng), u01(rng));
            if (!scene.lights.empty() && rng() % 2 == 0)
                to = scene.lights[rng() % scene.lights.size()].position;
            Ray r;
            r.org = from;
            r.dir = to - from;
            if (r.dir == glm::vec3(0.0f)) r.dir = glm::vec3(0.0f, -1.0f, 0.0f);
            r.tmin = 1e-4f;
            r.tmax = 0.999f;
            p.rays[size_t(l)] = r;
        }
        out.push_back(p);
    }
    return out;
}

// ---- checks ---------------------------------------------------------------------------------

/// The scoreboard: every packet answered exactly once, every lane equal to the golden tracer
/// (closest hit: t, u, v, prim bitwise; any hit: occluded). Returns the lanes checked.
uint64_t checkResults(const TuBenchOutcome& o, const std::vector<RayPacket>& packets,
                      const GoldenTracer& golden) {
    std::map<uint32_t, const RayPacket*> by_id;
    for (const RayPacket& p : packets) by_id[p.id] = &p;
    EXPECT_EQ(o.received.size(), packets.size()) << "deadlock, loss or duplication; TU state:\n"
                                                 << o.describe;
    std::map<uint32_t, int> seen;
    uint64_t lanes = 0;
    int reported = 0;
    for (const auto& got : o.received) {
        const PacketResult& r = got.result;
        auto it = by_id.find(r.id);
        if (it == by_id.end()) {
            ADD_FAILURE() << "result for unknown packet " << r.id;
            continue;
        }
        if (++seen[r.id] > 1) ADD_FAILURE() << "packet " << r.id << " answered twice";
        const RayPacket& p = *it->second;
        EXPECT_EQ(r.kind, p.kind);
        EXPECT_EQ(r.lane_mask, p.lane_mask);
        EXPECT_EQ(r.hit_mask & ~p.lane_mask, 0u) << "packet " << r.id;
        for (int l = 0; l < rtl::kMaxPacketLanes; ++l) {
            if (!(p.lane_mask >> l & 1)) continue;
            ++lanes;
            const Ray& ray = p.rays[size_t(l)];
            const bool got_hit = r.hit_mask >> l & 1;
            if (p.anyHit()) {
                const bool want = golden.occluded(ray);
                if (got_hit != want && reported++ < 10)
                    ADD_FAILURE() << "packet " << r.id << " lane " << l << ": occluded " << got_hit
                                  << ", golden " << want;
                if (got_hit) {
                    const Hit& h = r.hits[size_t(l)];
                    EXPECT_TRUE(h.valid() && h.t >= ray.tmin && h.t <= ray.tmax);
                }
            } else {
                const Hit want = golden.intersect(ray);
                const Hit got_h = got_hit ? r.hits[size_t(l)] : Hit{};
                if ((got_hit != want.valid() || !sameBits(got_h, want)) && reported++ < 10)
                    ADD_FAILURE() << "packet " << r.id << " lane " << l << ": got t " << got_h.t
                                  << " prim " << got_h.prim << ", golden t " << want.t << " prim "
                                  << want.prim;
            }
        }
    }
    return lanes;
}

/// The counters' relations (documented in traversal_unit.h).
void checkStats(const TuBenchOutcome& o, const std::vector<RayPacket>& packets, uint32_t lanes) {
    const TraversalUnitStats& s = o.stats;
    uint64_t rays = 0;
    for (const RayPacket& p : packets) rays += uint64_t(popcount(p.lane_mask));
    EXPECT_EQ(s.packets, packets.size());
    EXPECT_EQ(s.results, packets.size());
    EXPECT_EQ(s.rays, rays);
    EXPECT_EQ(s.node_requests, s.traversal_steps + s.leaves_visited + s.empty_leaves_visited);
    EXPECT_EQ(s.node_bytes_requested, 8 * s.node_requests);
    EXPECT_EQ(o.node_taken.size(), s.node_requests);
    EXPECT_LE(s.lane_steps, s.traversal_steps * lanes);
    EXPECT_GE(s.lane_steps, s.traversal_steps);
    EXPECT_LE(s.lane_leaf_visits, s.leaves_visited * lanes);
    EXPECT_GE(s.lane_leaf_visits, s.leaves_visited);
    EXPECT_EQ(o.lu_stats.leaf_requests, s.leaves_visited);
    EXPECT_EQ(s.intersection_results, o.lu_stats.ids);
    EXPECT_EQ(s.intersection_results, o.iu_stats.results);
    EXPECT_LE(s.stack_pops, s.stack_pushes);
    EXPECT_EQ(s.busy_cycles + s.stall_memory_cycles + s.stall_output_cycles + s.idle_cycles,
              s.cycles);
    if (s.traversal_steps > 0) {
        EXPECT_DOUBLE_EQ(o.packet_occupancy,
                         double(s.lane_steps) / (double(s.traversal_steps) * double(lanes)));
    }
    EXPECT_TRUE(o.all_idle);
    EXPECT_EQ(o.describe, "");
}

TuBenchParams defaultParams(uint32_t threads) {
    TuBenchParams p;
    p.tu.threads = threads;
    p.tu.lanes = 64;
    p.tu.stack_depth = 32;
    p.tu.step_latency = 2;
    p.iu.lanes = 16;
    p.iu.latency = 6;
    p.iu.jobs_in_flight = 8;
    p.lu.ids_per_cycle = 1;
    p.stall.mem_latency_min = p.stall.mem_latency_max = 6;
    p.node_latency_min = p.node_latency_max = 6;
    p.stall.max_cycles = 3000000;
    return p;
}

void report(const char* what, const TuBenchOutcome& o, uint64_t lanes) {
    const TraversalUnitStats& s = o.stats;
    std::printf(
        "[tu] %s: %llu packets, %llu lanes, %llu cycles, %llu steps (occupancy %.3f), "
        "%llu leaves, %llu empty, %llu results, %llu pushes, max depth %llu, %llu "
        "early-terminated\n",
        what, (unsigned long long)s.packets, (unsigned long long)lanes,
        (unsigned long long)s.cycles, (unsigned long long)s.traversal_steps, o.packet_occupancy,
        (unsigned long long)s.leaves_visited, (unsigned long long)s.empty_leaves_visited,
        (unsigned long long)s.intersection_results, (unsigned long long)s.stack_pushes,
        (unsigned long long)s.max_stack_depth, (unsigned long long)s.early_terminated_lanes);
}

// ---- (a) scoreboards --------------------------------------------------------------------------

TEST(TraversalUnit, PrimaryTilesMatchGolden) {
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(101);
    std::vector<RayPacket> packets;
    const int counts[] = {200, 100, 50, 30};
    const int sizes[] = {1, 4, 16, 64};
    for (int k = 0; k < 4; ++k) {
        auto more = cameraPackets(s.scene, sizes[k], counts[k], uint32_t(packets.size()), rng);
        packets.insert(packets.end(), more.begin(), more.end());
    }
    TuBenchParams p = defaultParams(8);
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    uint64_t lanes = checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    EXPECT_GT(o.stats.stack_pushes, 0u);
    EXPECT_GT(o.stats.early_terminated_lanes, 0u);
    report("primary tiles", o, lanes);
}

TEST(TraversalUnit, SingleLaneCountsEqualGolden) {
    // One lane per packet: the packet's walk is the golden single-ray walk, node for node.
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(7);
    std::vector<RayPacket> packets = cameraPackets(s.scene, 1, 200, 0, rng);
    auto more = randomPackets(sceneBox(s.scene), 1, 300, 200, rng);
    packets.insert(packets.end(), more.begin(), more.end());
    TraceCounters c;
    for (const RayPacket& p : packets)
        if (p.lane_mask) golden.intersect(p.rays[0], &c);
    TuBenchOutcome o = runTuBench(defaultParams(4), s.image, packets);
    checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    EXPECT_EQ(o.stats.traversal_steps, c.traversal_steps);
    EXPECT_EQ(o.stats.leaves_visited + o.stats.empty_leaves_visited, c.leaves_visited);
    EXPECT_EQ(o.stats.intersection_results, c.intersection_tests);
    EXPECT_EQ(o.stats.lane_steps, o.stats.traversal_steps);
}

TEST(TraversalUnit, RandomRaysMatchGolden) {
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(202);
    const Aabb box = sceneBox(s.scene);
    std::vector<RayPacket> packets;
    const int sizes[] = {1, 4, 16, 64};
    const int counts[] = {300, 100, 40, 20};
    for (int k = 0; k < 4; ++k) {
        auto more = randomPackets(box, sizes[k], counts[k], uint32_t(packets.size()), rng);
        packets.insert(packets.end(), more.begin(), more.end());
    }
    // A packet of untraceable rays only, and one with no lanes at all.
    RayPacket bad;
    bad.id = uint32_t(packets.size());
    bad.lane_mask = 0xF;
    for (int l = 0; l < 4; ++l) bad.rays[size_t(l)].dir = glm::vec3(0.0f);
    packets.push_back(bad);
    RayPacket none;
    none.id = uint32_t(packets.size());
    packets.push_back(none);
    TuBenchOutcome o = runTuBench(defaultParams(8), s.image, packets);
    uint64_t lanes = checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    report("random rays", o, lanes);
}

TEST(TraversalUnit, ShadowRaysMatchGolden) {
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(303);
    std::vector<RayPacket> packets;
    const int sizes[] = {1, 4, 16, 64};
    const int counts[] = {200, 80, 30, 15};
    for (int k = 0; k < 4; ++k) {
        auto more =
            shadowPackets(s.scene, golden, sizes[k], counts[k], uint32_t(packets.size()), rng);
        packets.insert(packets.end(), more.begin(), more.end());
    }
    TuBenchOutcome o = runTuBench(defaultParams(8), s.image, packets);
    uint64_t lanes = checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    uint64_t occluded = 0, free = 0;
    for (const auto& r : o.received) {
        occluded += uint64_t(popcount(r.result.hit_mask));
        free += uint64_t(popcount(r.result.lane_mask & ~r.result.hit_mask));
    }
    EXPECT_GT(occluded, 0u);
    EXPECT_GT(free, 0u);
    report("shadow rays", o, lanes);
}

TEST(TraversalUnit, FourLaneUnitMatchesGolden) {
    // A unit built for packets of 4 lanes (the RPU's packet size), with a 4-lane ray buffer.
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(606);
    std::vector<RayPacket> packets = cameraPackets(s.scene, 4, 60, 0, rng);
    auto b = randomPackets(sceneBox(s.scene), 4, 60, 60, rng);
    packets.insert(packets.end(), b.begin(), b.end());
    auto c = shadowPackets(s.scene, golden, 4, 60, 120, rng);
    packets.insert(packets.end(), c.begin(), c.end());
    TuBenchParams p = defaultParams(4);
    p.tu.lanes = 4;
    p.iu.lanes = 4;
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    uint64_t lanes = checkResults(o, packets, golden);
    checkStats(o, packets, 4);
    report("4-lane unit", o, lanes);
}

// ---- (b) random back-pressure -------------------------------------------------------------------

struct StressCase {
    uint32_t threads;
    uint32_t seed;
};

class TraversalUnitStress : public ::testing::TestWithParam<StressCase> {};

TEST_P(TraversalUnitStress, ScoreboardUnderBackPressure) {
    const StressCase sc = GetParam();
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(sc.seed * 31u + sc.threads);
    std::vector<RayPacket> packets;
    const Aabb box = sceneBox(s.scene);
    const int sizes[] = {1, 4, 16, 64};
    for (int k = 0; k < 4; ++k) {
        int n = k < 3 ? 20 : 6;
        auto a = cameraPackets(s.scene, sizes[k], n, uint32_t(packets.size()), rng);
        packets.insert(packets.end(), a.begin(), a.end());
        auto b = randomPackets(box, sizes[k], n, uint32_t(packets.size()), rng);
        packets.insert(packets.end(), b.begin(), b.end());
        auto c = shadowPackets(s.scene, golden, sizes[k], n, uint32_t(packets.size()), rng);
        packets.insert(packets.end(), c.begin(), c.end());
    }
    std::shuffle(packets.begin(), packets.end(), rng);
    TuBenchParams p = defaultParams(sc.threads);
    p.tu.step_latency = 1 + sc.seed % 3;
    p.tu.stack_depth = 40;
    p.stall.seed = sc.seed;
    p.stall.mem_latency_min = 1;
    p.stall.mem_latency_max = 20;
    p.stall.mem_accept_permille = 700;
    p.node_latency_min = 1;
    p.node_latency_max = 25;
    p.stall.source_push_permille = 400;
    p.stall.sink_accept_permille = 300;
    p.result_depth = 1 + sc.seed % 2;
    p.stall.max_cycles = 2000000;
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    EXPECT_LT(o.end_cycle, p.stall.max_cycles - 1) << "no progress: deadlock?";
    uint64_t lanes = checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    EXPECT_GT(o.result_full_cycles, 0u) << "the sink never back-pressured";
    char what[64];
    std::snprintf(what, sizeof what, "stress threads %u seed %u", sc.threads, sc.seed);
    report(what, o, lanes);
}

INSTANTIATE_TEST_SUITE_P(TuSeeds, TraversalUnitStress,
                         ::testing::Values(StressCase{1, 1}, StressCase{1, 2}, StressCase{1, 3},
                                           StressCase{8, 1}, StressCase{8, 2}, StressCase{8, 3},
                                           StressCase{3, 4}),
                         [](const ::testing::TestParamInfo<StressCase>& i) {
                             return "threads" + std::to_string(i.param.threads) + "_seed" +
                                    std::to_string(i.param.seed);
                         });

// ---- (c) stack overflow ------------------------------------------------------------------------

TEST(TraversalUnit, StackOverflowIsReported) {
    test::UnitTestScene s = test::loadUnitTestScene();
    std::mt19937 rng(404);
    std::vector<RayPacket> packets = cameraPackets(s.scene, 64, 4, 0, rng);
    TuBenchParams p = defaultParams(2);
    p.tu.stack_depth = 1;
    std::string message;
    try {
        runTuBench(p, s.image, packets);
    } catch (const std::exception& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("stack overflow"), std::string::npos) << "message: " << message;
    std::printf("[tu] stack_depth 1: %s\n", message.c_str());
}

// ---- (d) cycle boundaries ----------------------------------------------------------------------

/// A node of a single ray's walk through the tree, in visiting order.
struct WalkNode {
    uint32_t node;
    bool leaf;
    uint32_t count;
};

/// The golden single-ray walk (datapath/kd_traversal.h, closest hit), recording every node
/// fetched; a single-lane packet visits exactly these nodes in this order.
std::vector<WalkNode> walkRay(const KdTree& tree, const MemoryImage& image, const Ray& ray,
                              Hit& hit) {
    std::vector<WalkNode> out;
    const TraversalRay r = makeTraversalRay(ray, image.kd_bounds);
    float tnear, tfar;
    if (!isTraceable(ray) || !clipRayToBox(r, image.kd_bounds, tnear, tfar)) return out;
    const PreparedRay pr = prepareRay(ray);
    const uint64_t tri_base = image.section("triangles").base;
    std::vector<KdStackEntry> stack;
    uint32_t index = 0;
    for (;;) {
        const KdNode node = tree.nodes[index];
        out.push_back({index, node.isLeaf(), node.isLeaf() ? node.triangleCount() : 0});
        bool next_found = false;
        if (!node.isLeaf()) {
            const KdStep st = kdTraversalStep(r, node, tnear, tfar);
            if (st.visit_first && st.visit_second)
                stack.push_back({st.second, st.second_tnear, st.second_tfar});
            if (st.visit_first || st.visit_second) {
                index = st.visit_first ? st.first : st.second;
                tnear = st.visit_first ? st.first_tnear : st.second_tnear;
                tfar = st.visit_first ? st.first_tfar : st.second_tfar;
                next_found = true;
            }
        } else {
            for (uint32_t i = 0; i < node.triangleCount(); ++i) {
                const uint32_t id = tree.tri_ids[node.firstTriangle() + i];
                const TriangleRecord v = decodeRecord<TriangleRecord>(
                    image.bytes.data() + tri_base + uint64_t(kTriangleRecordBytes) * id);
                intersectTriangle(TriangleTestKind::Watertight, pr, &v, nullptr, id, hit);
            }
        }
        while (!next_found) {
            if (stack.empty()) return out;
            const KdStackEntry e = stack.back();
            stack.pop_back();
            if (hit.t + r.hit_margin < e.tnear) continue;
            index = e.node;
            tnear = e.tnear;
            tfar = e.tfar;
            next_found = true;
        }
    }
}

/// The timing contract of traversal_unit.h (and, for leaves of one triangle, those of
/// list_unit.h and intersection_unit.h) for a single-lane packet accepted at `accept` into
/// an idle design with fixed latencies and no back-pressure: the cycle each node request is
/// pushed, the cycle each leaf's intersection result is visible, and the cycle the packet
/// result is visible. Memory latency L: a request pushed at c is visible at c + 1, taken by
/// the test memory then, and its response is visible at c + 1 + L.
struct Timeline {
    std::vector<uint64_t> node_push;
    std::vector<uint64_t> hit_visible;
    uint64_t result_visible = 0;
};

Timeline expectedTimeline(const std::vector<WalkNode>& walk, uint64_t accept,
                          const TuBenchParams& p, const MemoryImage& image, const KdTree& tree) {
    Timeline tl;
    const uint64_t ln = p.node_latency_min, ll = p.stall.mem_latency_min,
                   lt = p.stall.mem_latency_min;
    const uint64_t tri_base = image.section("triangles").base;
    uint64_t c = accept;  // the root's request is pushed in the accept cycle
    for (const WalkNode& w : walk) {
        tl.node_push.push_back(c);
        const uint64_t d = c + 1 + ln;                 // response taken (step starts at once)
        const uint64_t a = d + p.tu.step_latency - 1;  // the step's action
        if (!w.leaf || w.count == 0) {
            c = a;  // next node request, or (empty leaf) the pop in the same cycle
            continue;
        }
        EXPECT_EQ(w.count, 1u) << "the tiny scene should have leaves of one triangle";
        // Leaf request pushed at a; the LU takes it at a + 1 and pushes its list piece then;
        // the list is visible at a + 2 + ll; the job is visible one cycle later and taken by
        // the IU, which pushes the record's pieces in that cycle; the test memory takes one
        // piece per cycle.
        const uint64_t job_visible = a + 2 + ll + 1;
        const uint32_t id = tree.tri_ids[tree.nodes[w.node].firstTriangle()];
        const uint64_t rec = tri_base + uint64_t(kTriangleRecordBytes) * id;
        const uint64_t pieces =
            (rec + kTriangleRecordBytes - 1) / p.iu.line_bytes - rec / p.iu.line_bytes + 1;
        const uint64_t record_done = job_visible + pieces + lt;
        const uint64_t r = record_done + p.iu.latency;  // result visible and taken
        tl.hit_visible.push_back(r);
        c = r + 1;  // the pop follows the cycle the last result is taken
    }
    tl.result_visible = c + 2;  // finished at c, pushed at c + 1, visible at c + 2
    return tl;
}

/// A few small triangles spread along x and y, so that the tree has inner nodes, empty
/// leaves and leaves of one triangle.
test::UnitTestScene tinyScene() {
    test::UnitTestScene s;
    s.scene.materials.push_back(Material{});
    auto tri = [&](glm::vec3 o) {
        Triangle t;
        t.p[0] = o;
        t.p[1] = o + glm::vec3(1.0f, 0.0f, 0.0f);
        t.p[2] = o + glm::vec3(0.0f, 1.0f, 0.0f);
        for (auto& n : t.n) n = glm::vec3(0.0f, 0.0f, 1.0f);
        s.scene.triangles.push_back(t);
    };
    tri({0.0f, 0.0f, 0.0f});
    tri({10.0f, 0.0f, 0.0f});
    tri({20.0f, 0.0f, 0.0f});
    tri({0.0f, 10.0f, 0.0f});
    tri({10.0f, 10.0f, 5.0f});
    s.tree = buildKdTree(s.scene.triangles);
    s.image = buildMemoryImage(s.scene, s.tree, TriangleRecordKind::Vertices, 4, 4);
    return s;
}

struct TimingCase {
    uint32_t step_latency;
    uint32_t node_latency;
    uint32_t mem_latency;
};

class TraversalUnitTiming : public ::testing::TestWithParam<TimingCase> {};

TEST_P(TraversalUnitTiming, ExactCyclesOfSingleLanePackets) {
    const TimingCase tc = GetParam();
    test::UnitTestScene s = tinyScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    Ray miss;
    miss.org = glm::vec3(5.0f, 5.0f, -3.0f);
    miss.dir = glm::vec3(0.1f, 0.05f, 1.0f);
    Ray hit;
    hit.org = glm::vec3(-5.0f, 0.25f, 3.0f);
    hit.dir = glm::vec3(15.25f, 0.0f, -3.0f);
    std::vector<RayPacket> packets(2);
    packets[0].id = 0;
    packets[0].lane_mask = 1;
    packets[0].rays[0] = miss;
    packets[1].id = 1;
    packets[1].lane_mask = 1;
    packets[1].rays[0] = hit;
    Hit h0, h1;
    const std::vector<WalkNode> w0 = walkRay(s.tree, s.image, miss, h0);
    const std::vector<WalkNode> w1 = walkRay(s.tree, s.image, hit, h1);
    ASSERT_FALSE(h0.valid());
    ASSERT_EQ(h1.prim, 1u);
    ASSERT_EQ(golden.intersect(hit).prim, 1u);
    auto show = [](const char* what, const std::vector<WalkNode>& w) {
        std::printf("[tu] %s walk:", what);
        for (const WalkNode& n : w)
            std::printf(" %u%s", n.node, n.leaf ? (n.count ? "(leaf)" : "(empty)") : "");
        std::printf("\n");
    };
    show("miss", w0);
    show("hit", w1);
    ASSERT_GE(w0.size(), 3u);
    ASSERT_GE(w1.size(), 3u);

    TuBenchParams p = defaultParams(2);
    p.tu.step_latency = tc.step_latency;
    p.node_latency_min = p.node_latency_max = tc.node_latency;
    p.stall.mem_latency_min = p.stall.mem_latency_max = tc.mem_latency;
    p.iu.latency = 7;
    p.stall.max_cycles = 5000;
    p.may_push = [](size_t next, size_t answered) { return next == answered; };
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    ASSERT_EQ(o.received.size(), 2u);
    size_t node_i = 0, hit_i = 0;
    const std::vector<WalkNode>* walks[2] = {&w0, &w1};
    for (size_t k = 0; k < 2; ++k) {
        const uint64_t accept = o.push_cycles[k] + 1;  // visible one cycle after the push
        const Timeline tl = expectedTimeline(*walks[k], accept, p, s.image, s.tree);
        for (size_t i = 0; i < tl.node_push.size(); ++i, ++node_i) {
            ASSERT_LT(node_i, o.node_taken.size());
            EXPECT_EQ(o.node_taken[node_i].cycle, tl.node_push[i] + 1)
                << "packet " << k << " node " << i;
            EXPECT_EQ(o.node_taken[node_i].req.addr,
                      s.image.section("nodes").base + 8 * uint64_t((*walks[k])[i].node));
        }
        for (size_t i = 0; i < tl.hit_visible.size(); ++i, ++hit_i) {
            ASSERT_LT(hit_i, o.hit_visible.size());
            EXPECT_EQ(o.hit_visible[hit_i], tl.hit_visible[i]) << "packet " << k << " leaf " << i;
        }
        // The sink pops every cycle: the cycle it popped is the first the result was visible.
        EXPECT_EQ(o.received[k].cycle, tl.result_visible) << "packet " << k;
        EXPECT_EQ(o.received[k].result.id, k);
    }
    EXPECT_EQ(node_i, o.node_taken.size());
    EXPECT_EQ(hit_i, o.hit_visible.size());
    EXPECT_EQ(o.received[1].result.hit_mask, 1u);
    EXPECT_TRUE(sameBits(o.received[1].result.hits[0], h1));
    EXPECT_EQ(o.received[0].result.hit_mask, 0u);
    checkStats(o, packets, 64);
}

INSTANTIATE_TEST_SUITE_P(TuLatencies, TraversalUnitTiming,
                         ::testing::Values(TimingCase{3, 5, 4}, TimingCase{1, 1, 1},
                                           TimingCase{1, 9, 2}, TimingCase{6, 2, 7}),
                         [](const ::testing::TestParamInfo<TimingCase>& i) {
                             return "step" + std::to_string(i.param.step_latency) + "_node" +
                                    std::to_string(i.param.node_latency) + "_mem" +
                                    std::to_string(i.param.mem_latency);
                         });

TEST(TraversalUnit, EmptyPacketAnsweredNextCycle) {
    // No lane enters the tree: no node request, the result is pushed the cycle after accept.
    test::UnitTestScene s = tinyScene();
    std::vector<RayPacket> packets(2);
    packets[0].id = 5;
    packets[0].lane_mask = 0x3;
    packets[0].rays[0].dir = glm::vec3(0.0f);                    // untraceable
    packets[0].rays[1].org = glm::vec3(100.0f, 100.0f, 100.0f);  // misses the root cell
    packets[1].id = 6;                                           // no lanes at all
    TuBenchParams p = defaultParams(1);
    p.stall.max_cycles = 100;
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    ASSERT_EQ(o.received.size(), 2u);
    // Pushed at c, accepted at c + 1, result pushed at c + 2, visible at c + 3.
    EXPECT_EQ(o.received[0].cycle, o.push_cycles[0] + 3);
    EXPECT_EQ(o.received[1].cycle, o.push_cycles[1] + 3);
    EXPECT_EQ(o.received[0].result.hit_mask, 0u);
    EXPECT_EQ(o.stats.node_requests, 0u);
    checkStats(o, packets, 64);
}

// ---- (e) threads interleave -----------------------------------------------------------------

TEST(TraversalUnit, ThreadsHideNodeLatency) {
    // The same 8 packets, first one at a time, then all at once into 8 threads, with a slow
    // node memory: the second phase takes well under the first's time.
    test::UnitTestScene s = test::loadUnitTestScene();
    GoldenTracer golden(s.scene, s.tree, TriangleTestKind::Watertight);
    std::mt19937 rng(505);
    std::vector<RayPacket> packets = cameraPackets(s.scene, 16, 8, 0, rng);
    for (int i = 0; i < 8; ++i) {
        RayPacket again = packets[size_t(i)];
        again.id = 8 + uint32_t(i);
        packets.push_back(again);
    }
    TuBenchParams p = defaultParams(8);
    p.node_latency_min = p.node_latency_max = 40;
    p.may_push = [](size_t next, size_t answered) {
        return next < 8 ? next == answered : answered >= 8;
    };
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    checkResults(o, packets, golden);
    checkStats(o, packets, 64);
    ASSERT_EQ(o.received.size(), 16u);
    const double serial = double(o.received[7].cycle - o.push_cycles[0]);
    const double parallel = double(o.received[15].cycle - o.push_cycles[8]);
    std::printf(
        "[tu] 8 packets of 16 lanes, node latency 40: one at a time %.0f cycles, "
        "8 threads %.0f cycles (ratio %.3f)\n",
        serial, parallel, parallel / serial);
    EXPECT_LT(parallel, 0.5 * serial);
}

TEST(TraversalUnit, DescribeNamesWhatEachThreadWaitsFor) {
    // A node memory slower than the run: both packets are held, waiting for the root.
    test::UnitTestScene s = tinyScene();
    std::vector<RayPacket> packets(2);
    for (int i = 0; i < 2; ++i) {
        packets[size_t(i)].id = 40 + uint32_t(i);
        packets[size_t(i)].lane_mask = 1;
        packets[size_t(i)].rays[0].org = glm::vec3(5.0f, 5.0f, -3.0f);
    }
    TuBenchParams p = defaultParams(2);
    p.node_latency_min = p.node_latency_max = 200;
    p.stall.max_cycles = 30;
    TuBenchOutcome o = runTuBench(p, s.image, packets);
    EXPECT_TRUE(o.received.empty());
    EXPECT_NE(o.describe.find("thread 0 packet 40"), std::string::npos) << o.describe;
    EXPECT_NE(o.describe.find("thread 1 packet 41"), std::string::npos) << o.describe;
    EXPECT_NE(o.describe.find("waiting node 0"), std::string::npos) << o.describe;
    EXPECT_EQ(o.stats.node_requests, 2u);
    EXPECT_EQ(o.stats.stall_memory_cycles + o.stats.busy_cycles + o.stats.idle_cycles,
              o.stats.cycles);
    EXPECT_FALSE(o.all_idle);
}

// ---- configuration -----------------------------------------------------------------------------

TEST(TraversalUnitConfig, ValidateRejectsCopiedFieldsOutOfRange) {
    // The keys (threads, stack_depth, step_latency, format) are refused by the registry
    // (DeclaresItsParameters); validate() checks the fields the builder copies.
    TraversalUnitConfig ok;
    EXPECT_NO_THROW(ok.validate("traversal"));
    auto bad = [](auto change) {
        TraversalUnitConfig c;
        change(c);
        EXPECT_THROW(c.validate("traversal"), rtl::ConfigError);
    };
    bad([](TraversalUnitConfig& c) { c.lanes = 0; });
    bad([](TraversalUnitConfig& c) { c.lanes = 65; });
    bad([](TraversalUnitConfig& c) { c.line_bytes = 8; });
    bad([](TraversalUnitConfig& c) { c.line_bytes = 48; });
    bad([](TraversalUnitConfig& c) { c.line_bytes = 512; });
    bad([](TraversalUnitConfig& c) { c.nodes_base = 4; });
    try {
        TraversalUnitConfig c;
        c.line_bytes = 48;
        c.validate("traversal");
        ADD_FAILURE() << "line_bytes = 48 accepted";
    } catch (const rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("traversal.line_bytes"), std::string::npos);
    }
}

TEST(TraversalUnitConfig, DeclaresItsParameters) {
    rtl::ParamRegistry reg;
    TraversalUnitConfig c;
    c.threads = 3;
    TraversalUnitConfig::declareParams(reg, "traversal", c);
    EXPECT_EQ(c.threads, 8u);  // the default, assigned at declaration
    EXPECT_TRUE(reg.has("traversal.threads"));
    EXPECT_TRUE(reg.has("traversal.stack_depth"));
    EXPECT_TRUE(reg.has("traversal.step_latency"));
    EXPECT_FALSE(reg.has("traversal.lanes"));
    reg.set("traversal.stack_depth=12");
    EXPECT_EQ(c.stack_depth, 12u);
    test::expectEachRefusedNamingItsKey(
        reg, {"traversal.threads=0", "traversal.threads=65", "traversal.stack_depth=0",
              "traversal.stack_depth=257", "traversal.step_latency=0",
              "traversal.step_latency=65", "traversal.format=fp64"});
    EXPECT_EQ(c.stack_depth, 12u) << "a refused value is not applied";
}

}  // namespace
}  // namespace rtsim::tu
