// Robustness of single-ray kd-tree traversal (datapath/kd_traversal.h, datapath/ray_box.h) on
// small hand-made trees: rays parallel to split planes, origins on planes, signed zeros,
// hits on cell boundaries, early termination, any-hit, untraceable rays, stack depth.
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal.h"
#include "datapath/triangle_record_build.h"
#include "scene/kdtree.h"

namespace rtsim {
using rtsim::test::makeRay;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A set of triangles with a tree (hand-made or built), traced with the watertight test.
struct TinyScene {
    std::vector<TriangleRecord> records;
    std::vector<KdNode> nodes;
    std::vector<uint32_t> ids;
    Aabb bounds;

    uint32_t add(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        uint32_t id = uint32_t(records.size());
        records.push_back(makeTriangleRecord(a, b, c, id));
        return id;
    }
    void fitBounds() {
        bounds = Aabb{};
        for (const TriangleRecord& r : records) {
            bounds.extend(r.v0);
            bounds.extend(r.v1);
            bounds.extend(r.v2);
        }
    }
    /// Append a leaf list and return the leaf node for it.
    KdNode leaf(std::vector<uint32_t> list) {
        KdNode n = KdNode::makeLeaf(uint32_t(list.size()), uint32_t(ids.size()));
        ids.insert(ids.end(), list.begin(), list.end());
        return n;
    }
    template <bool kAnyHit = false>
    Hit trace(const Ray& ray, TraversalCounters* counters = nullptr, int* calls = nullptr) const {
        Hit hit;
        PreparedRay pr = isTraceable(ray) ? prepareRay(ray) : PreparedRay{};
        traverseKdTree<kAnyHit>(
            nodes.data(), ids.data(), bounds, ray, hit,
            [&](uint32_t tri, const Ray&, Hit& h) {
                if (calls) ++*calls;
                return intersectTriangle(TriangleTestKind::Watertight, pr, &records[tri], nullptr,
                                         tri, h);
            },
            counters);
        return hit;
    }
    Hit bruteForce(const Ray& ray) const {
        Hit hit;
        if (!isTraceable(ray)) return hit;
        PreparedRay pr = prepareRay(ray);
        for (uint32_t i = 0; i < records.size(); ++i)
            intersectTriangle(TriangleTestKind::Watertight, pr, &records[i], nullptr, i, hit);
        return hit;
    }
};

void expectSameHit(const Hit& a, const Hit& b) {
    EXPECT_EQ(a.prim, b.prim);
    if (a.valid() && b.valid()) {
        EXPECT_EQ(std::memcmp(&a.t, &b.t, 4), 0) << a.t << " vs " << b.t;
    }
}

/// Root split at x = 0; a triangle lying in the plane x = 0, referenced by one side only.
TinyScene planarInSplitPlane(bool in_left) {
    TinyScene s;
    s.add({0, -2, -2}, {0, 2, -2}, {0, 0, 2});  // 0: in the plane x = 0
    s.add({1, -2, -2}, {1, -1, -2}, {1, -2, -1});  // 1: small, far from the test rays
    s.bounds.lo = {-1, -2, -2};
    s.bounds.hi = {1, 2, 2};
    s.nodes.resize(3);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = s.leaf(in_left ? std::vector<uint32_t>{0} : std::vector<uint32_t>{});
    s.nodes[2] = s.leaf(in_left ? std::vector<uint32_t>{1} : std::vector<uint32_t>{0, 1});
    return s;
}

TEST(KdTraversal, TriangleInSplitPlaneIsFoundFromBothSides) {
    for (bool in_left : {true, false}) {
        TinyScene s = planarInSplitPlane(in_left);
        for (float sx : {-1.0f, 1.0f}) {
            // Straight at the plane, and obliquely.
            Hit h = s.trace(makeRay({sx * 0.75f, 0.1f, 0.2f}, {-sx, 0.0f, 0.0f}));
            EXPECT_EQ(h.prim, 0u) << "in_left=" << in_left << " side=" << sx;
            EXPECT_EQ(h.t, 0.75f);
            Hit o = s.trace(makeRay({sx * 0.5f, -0.3f, 0.4f}, {-sx * 0.5f, 0.25f, -0.125f}));
            EXPECT_EQ(o.prim, 0u) << "in_left=" << in_left << " side=" << sx;
        }
        // Origin exactly on the plane, moving away from it: the hit at t = 0 is found.
        for (float dx : {-1.0f, 1.0f}) {
            Hit h = s.trace(makeRay({0.0f, 0.1f, 0.2f}, {dx, 0.3f, 0.1f}));
            expectSameHit(h, s.bruteForce(makeRay({0.0f, 0.1f, 0.2f}, {dx, 0.3f, 0.1f})));
        }
    }
}

/// Root split at x = 0; a triangle touching the plane from the left (edge on x = 0, at z = 3)
/// and one touching it from the right (edge on x = 0, at z = 2), each referenced by its side.
TinyScene edgesOnSplitPlane() {
    TinyScene s;
    s.add({0, -1, 3}, {-1, -1, 3}, {0, 1, 3});  // 0: left only
    s.add({0, -1, 2}, {1, -1, 2}, {0, 1, 2});   // 1: right only
    s.fitBounds();
    s.bounds.extend(glm::vec3(0, 0, 0));
    s.nodes.resize(3);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = s.leaf({0});
    s.nodes[2] = s.leaf({1});
    return s;
}

TEST(KdTraversal, RayInsideSplitPlaneVisitsBothSides) {
    TinyScene s = edgesOnSplitPlane();
    for (float dx : {0.0f, -0.0f}) {
        Ray r = makeRay({0.0f, 0.0f, 0.0f}, {dx, 0.0f, 1.0f});
        Hit h = s.trace(r);
        EXPECT_EQ(h.prim, 1u) << "dir.x sign bit " << std::signbit(dx);
        EXPECT_EQ(h.t, 2.0f);
        expectSameHit(h, s.bruteForce(r));
        // Going the other way from behind both: the z = 3 triangle is nearer.
        Ray back = makeRay({0.0f, 0.0f, 5.0f}, {dx, -0.0f, -1.0f});
        Hit hb = s.trace(back);
        EXPECT_EQ(hb.prim, 0u);
        EXPECT_EQ(hb.t, 2.0f);
    }
}

TEST(KdTraversal, DeferredCellsOfARayInASplitPlaneAreAllVisited) {
    // Root split x = 0; the ray lies in that plane (dir.x = -0: right side first) and defers
    // the whole left side with its full interval. In the right side it finds a hit at t = 1
    // and defers a cell starting at t = 2: that one may be dropped, but the left side below
    // it on the stack still holds the closer hit at t = 0.5.
    TinyScene s;
    s.add({0, -1, 0.5f}, {-1, -1, 0.5f}, {0, 1, 0.5f});  // 0: left only, z = 0.5
    s.add({0, -1, 1}, {1, -1, 1}, {0, 1, 1});            // 1: right only, z = 1
    s.bounds.lo = {-1, -1, 0};
    s.bounds.hi = {1, 1, 3};
    s.nodes.resize(5);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = s.leaf({0});
    s.nodes[2] = KdNode::makeInner(2, 2.0f, 3);
    s.nodes[3] = s.leaf({1});
    s.nodes[4] = s.leaf({});
    Ray r = makeRay({0, 0, 0}, {-0.0f, 0, 1});
    Hit h = s.trace(r);
    EXPECT_EQ(h.prim, 0u);
    EXPECT_EQ(h.t, 0.5f);
    expectSameHit(h, s.bruteForce(r));
}

TEST(KdTraversal, ParallelRayOffThePlaneVisitsOnlyItsSide) {
    TinyScene s = edgesOnSplitPlane();
    TraversalCounters c;
    Hit h = s.trace(makeRay({-0.5f, -0.5f, 0.0f}, {0.0f, 0.0f, 1.0f}), &c);
    EXPECT_EQ(h.prim, 0u);  // the right triangle at z = 2 is not under this ray
    EXPECT_EQ(c.leaves_visited, 1u);
    EXPECT_EQ(c.traversal_steps, 1u);
    EXPECT_EQ(c.intersection_tests, 1u);
}

TEST(KdTraversal, SharedEdgeInSplitPlaneAgreesWithBruteForce) {
    // Two coplanar triangles (z = 1) share the edge x = 0; each is referenced by its own side.
    TinyScene s;
    s.add({0, -1, 1}, {1, -1, 1}, {0, 1, 1});   // 0: right only
    s.add({0, -1, 1}, {0, 1, 1}, {-1, 1, 1});   // 1: left only
    s.fitBounds();
    s.bounds.lo.z = -1.0f;
    s.nodes.resize(3);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = s.leaf({1});
    s.nodes[2] = s.leaf({0});
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
        // Rays from below through points exactly on the shared edge.
        glm::vec3 target(0.0f, u(rng) * 0.9f, 1.0f);
        glm::vec3 org(u(rng), u(rng), -1.0f + 0.5f * u(rng));
        Ray r = makeRay(org, target - org);
        Hit h = s.trace(r);
        expectSameHit(h, s.bruteForce(r));
        hits += h.valid();
    }
    EXPECT_GT(hits, 1900);  // the watertight test counts edge hits
}

TEST(KdTraversal, EarlyTerminationOnlyForHitsInsideTheCell) {
    // Root split x = 0. Triangle 0 is slanted and spans both cells; ray hits it at x = 0.8,
    // inside the right cell. Triangle 1 (right cell, plane x = 0.5) is nearer.
    TinyScene s;
    s.add({-1, -2, -2}, {1, -2, 2}, {1, 2, 2});          // 0: plane x = z / 2, x in [-1, 1]
    s.add({0.5f, -2, -2}, {0.5f, 2, -2}, {0.5f, 0, 2});  // 1
    s.bounds.lo = {-2, -2, -2};
    s.bounds.hi = {2, 2, 2};
    s.nodes.resize(3);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = s.leaf({0});
    s.nodes[2] = s.leaf({0, 1});
    Ray r = makeRay({-2.0f, 0.1f, 1.6f}, {1.0f, 0.0f, 0.0f});
    Hit bf = s.bruteForce(r);
    ASSERT_EQ(bf.prim, 1u);
    Hit h = s.trace(r);
    expectSameHit(h, bf);
}

TEST(KdTraversal, ClosestHitStopsAfterTheCellWithTheHit) {
    // Four cells along x, one wall per cell: the closest hit is in the first cell and the
    // traversal must not visit the others.
    TinyScene s;
    for (int i = 0; i < 4; ++i) {
        float x = -1.5f + float(i);
        s.add({x, -2, -2}, {x, 2, -2}, {x, 0, 2});
    }
    s.bounds.lo = {-2, -2, -2};
    s.bounds.hi = {2, 2, 2};
    s.nodes.resize(7);
    s.nodes[0] = KdNode::makeInner(0, 0.0f, 1);
    s.nodes[1] = KdNode::makeInner(0, -1.0f, 3);
    s.nodes[2] = KdNode::makeInner(0, 1.0f, 5);
    s.nodes[3] = s.leaf({0});
    s.nodes[4] = s.leaf({1});
    s.nodes[5] = s.leaf({2});
    s.nodes[6] = s.leaf({3});
    TraversalCounters c;
    Hit h = s.trace(makeRay({-1.9f, 0.1f, 0.0f}, {1.0f, 0.0f, 0.0f}), &c);
    EXPECT_EQ(h.prim, 0u);
    EXPECT_EQ(c.leaves_visited, 1u);
    TraversalCounters back;
    Hit hb = s.trace(makeRay({1.9f, 0.1f, 0.0f}, {-1.0f, 0.0f, 0.0f}), &back);
    EXPECT_EQ(hb.prim, 3u);
    EXPECT_EQ(back.leaves_visited, 1u);
    // tmax before the first wall: every cell up to tmax, no hit.
    TraversalCounters shortc;
    Hit hs = s.trace(makeRay({-1.9f, 0.1f, 0.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 0.3f), &shortc);
    EXPECT_FALSE(hs.valid());
    EXPECT_EQ(shortc.leaves_visited, 1u);
    // Any-hit from the far end with tmin past two walls: the cells before tmin are skipped
    // and wall 1 is the first and only test.
    int calls = 0;
    Hit ha = s.trace<true>(makeRay({1.9f, 0.1f, 0.0f}, {-1.0f, 0.0f, 0.0f}, 2.0f), nullptr, &calls);
    EXPECT_EQ(ha.prim, 1u);
    EXPECT_EQ(calls, 1);
    // Any-hit through all four walls stops at the first one.
    calls = 0;
    EXPECT_TRUE(s.trace<true>(makeRay({-1.9f, 0.1f, 0.0f}, {1.0f, 0, 0}), nullptr, &calls).valid());
    EXPECT_EQ(calls, 1);
}

TEST(KdTraversal, UntraceableRaysMissWithoutWork) {
    TinyScene s = planarInSplitPlane(true);
    const float inf = kInfinity;
    std::vector<Ray> bad = {
        makeRay({kNaN, 0, 0}, {1, 0, 0}),       makeRay({0, 0, 0}, {kNaN, 1, 0}),
        makeRay({inf, 0, 0}, {-1, 0, 0}),       makeRay({0, 0, 0}, {-inf, 0, 0}),
        makeRay({0.5f, 0, 0}, {0, 0, 0}),       makeRay({0.5f, 0, 0}, {-0.0f, -0.0f, 0.0f}),
        makeRay({0.5f, 0, 0}, {-1, 0, 0}, 1.0f, 0.5f),
        makeRay({0.5f, 0, 0}, {-1, 0, 0}, kNaN, 1.0f),
        makeRay({0.5f, 0, 0}, {-1, 0, 0}, 0.0f, kNaN),
    };
    for (const Ray& r : bad) {
        TraversalCounters c;
        int calls = 0;
        Hit h = s.trace(r, &c, &calls);
        EXPECT_FALSE(h.valid());
        EXPECT_EQ(calls, 0);
        EXPECT_EQ(c.traversal_steps + c.leaves_visited + c.intersection_tests, 0u);
        Hit a = s.trace<true>(r, &c, &calls);
        EXPECT_FALSE(a.valid());
    }
}

TEST(KdTraversal, EmptyTreeAndMissedRootBox) {
    TinyScene s;
    s.nodes = {KdNode::makeLeaf(0, 0)};
    TraversalCounters c;
    EXPECT_FALSE(s.trace(makeRay({0, 0, 0}, {1, 0, 0}), &c).valid());  // empty bounds
    EXPECT_EQ(c.leaves_visited, 0u);
    TinyScene p = planarInSplitPlane(true);
    EXPECT_FALSE(p.trace(makeRay({0, 5, 0}, {1, 0, 0}), &c).valid());  // passes above the box
    EXPECT_FALSE(p.trace(makeRay({3, 0, 0}, {1, 0, 0}), &c).valid());  // box is behind
    EXPECT_EQ(c.leaves_visited, 0u);
}

TEST(KdTraversal, StepOrdersChildrenByDirectionAndSplitsTheInterval) {
    Aabb box;
    box.lo = glm::vec3(-1);
    box.hi = glm::vec3(1);
    KdNode n = KdNode::makeInner(0, 0.25f, 10);
    // Crossing the plane at t = 1.25 while inside [0.5, 2]: both, left first.
    TraversalRay r = makeTraversalRay(makeRay({-1.0f, 0, 0}, {1.0f, 0, 0}), box);
    KdStep s = kdTraversalStep(r, n, 0.5f, 2.0f);
    EXPECT_TRUE(s.visit_first && s.visit_second);
    EXPECT_EQ(s.first, 10u);
    EXPECT_EQ(s.second, 11u);
    EXPECT_EQ(s.first_tnear, 0.5f);
    EXPECT_NEAR(s.first_tfar, 1.25f, 1e-3f);
    EXPECT_GE(s.first_tfar, 1.25f);  // widened, never narrowed
    EXPECT_LE(s.second_tnear, 1.25f);
    EXPECT_EQ(s.second_tfar, 2.0f);
    // Segment entirely before the plane: near side only.
    s = kdTraversalStep(r, n, 0.0f, 1.0f);
    EXPECT_TRUE(s.visit_first);
    EXPECT_FALSE(s.visit_second);
    // Segment entirely after the plane: far side only.
    s = kdTraversalStep(r, n, 1.5f, 2.0f);
    EXPECT_FALSE(s.visit_first);
    EXPECT_TRUE(s.visit_second);
    EXPECT_EQ(s.second, 11u);
    // Negative direction: right child first.
    TraversalRay l = makeTraversalRay(makeRay({1.0f, 0, 0}, {-1.0f, 0, 0}), box);
    s = kdTraversalStep(l, n, 0.0f, 2.0f);
    EXPECT_EQ(s.first, 11u);
    EXPECT_EQ(s.second, 10u);
    // Origin on the plane, moving +x: left gets [.., ~0], right gets [~0, ..].
    TraversalRay o = makeTraversalRay(makeRay({0.25f, 0, 0}, {1.0f, 0, 0}), box);
    s = kdTraversalStep(o, n, 0.0f, 0.75f);
    EXPECT_TRUE(s.visit_first && s.visit_second);
    EXPECT_EQ(s.first, 10u);
    // Parallel: decided by the origin, both when on the plane, never NaN.
    for (float dx : {0.0f, -0.0f}) {
        TraversalRay p = makeTraversalRay(makeRay({0.25f, 0, 0}, {dx, 1.0f, 0}), box);
        s = kdTraversalStep(p, n, 0.0f, 1.0f);
        EXPECT_TRUE(s.visit_first && s.visit_second);
        EXPECT_EQ(s.first, std::signbit(dx) ? 11u : 10u);
        EXPECT_EQ(s.first_tnear, 0.0f);
        EXPECT_EQ(s.first_tfar, 1.0f);
        EXPECT_EQ(s.second_tfar, 1.0f);
        TraversalRay q = makeTraversalRay(makeRay({0.5f, 0, 0}, {dx, 1.0f, 0}), box);
        s = kdTraversalStep(q, n, 0.0f, 1.0f);
        EXPECT_EQ(int(s.visit_first) + int(s.visit_second), 1);
        EXPECT_EQ(s.visit_first ? s.first : s.second, 11u);
    }
}

TEST(KdTraversal, ClipRayToBoxHandlesParallelAndSignedZero) {
    Aabb box;
    box.lo = glm::vec3(-1);
    box.hi = glm::vec3(1);
    float tn, tf;
    for (float z : {0.0f, -0.0f}) {
        TraversalRay in = makeTraversalRay(makeRay({-3, 0.5f, 0.5f}, {1, z, z}), box);
        ASSERT_TRUE(clipRayToBox(in, box, tn, tf));
        EXPECT_NEAR(tn, 2.0f, 1e-3f);
        EXPECT_NEAR(tf, 4.0f, 1e-3f);
        EXPECT_FALSE(std::isnan(tn) || std::isnan(tf));
        TraversalRay out = makeTraversalRay(makeRay({-3, 1.5f, 0.5f}, {1, z, z}), box);
        EXPECT_FALSE(clipRayToBox(out, box, tn, tf));
        // On the face of the box (closed): inside.
        TraversalRay face = makeTraversalRay(makeRay({-3, 1.0f, -1.0f}, {1, z, z}), box);
        EXPECT_TRUE(clipRayToBox(face, box, tn, tf));
    }
    // Flat box (zero extent in z), ray in its plane.
    Aabb flat = box;
    flat.lo.z = flat.hi.z = 0.0f;
    TraversalRay f = makeTraversalRay(makeRay({-3, 0, 0}, {1, 0.1f, 0}), flat);
    EXPECT_TRUE(clipRayToBox(f, flat, tn, tf));
    EXPECT_FALSE(clipRayToBox(f, Aabb{}, tn, tf));
}

TEST(KdTraversal, TooDeepTreeIsReportedNotOverflowed) {
    // A chain of 70 inner nodes all splitting x = 0 through their left children, each with
    // an empty right leaf; a ray in the plane x = 0 with dir.x = +0 descends left and pushes
    // the right leaf at every level.
    TinyScene s;
    s.add({-1, -1, 1}, {1, -1, 1}, {0, 1, 1});
    s.bounds.lo = {-1, -1, -1};
    s.bounds.hi = {1, 1, 1};
    const int depth = 70;
    s.nodes.resize(1 + 2 * depth);
    uint32_t node = 0;
    for (int i = 0; i < depth; ++i) {
        s.nodes[node] = KdNode::makeInner(0, 0.0f, uint32_t(2 * i + 1));
        s.nodes[2 * i + 2] = s.leaf({});
        node = uint32_t(2 * i + 1);
    }
    s.nodes[node] = s.leaf({0});
    EXPECT_THROW(s.trace(makeRay({0, 0, 0}, {0, 0, 1})), std::length_error);
    // A ray left of the plane pushes nothing and reaches the bottom leaf.
    Hit h = s.trace(makeRay({-0.25f, 0, 0}, {0, 0, 1}));
    EXPECT_EQ(h.prim, 0u);
    EXPECT_EQ(h.t, 1.0f);
}

TEST(KdTraversal, SignedZeroAndAxisRaysMatchBruteForceOnBuiltTree) {
    // A grid of axis-aligned quads (many triangles in split planes) plus random triangles.
    std::vector<Triangle> tris;
    auto quad = [&](glm::vec3 o, glm::vec3 a, glm::vec3 b) {
        Triangle t1, t2;
        t1.p[0] = o; t1.p[1] = o + a; t1.p[2] = o + a + b;
        t2.p[0] = o; t2.p[1] = o + a + b; t2.p[2] = o + b;
        tris.push_back(t1);
        tris.push_back(t2);
    };
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            quad({float(i), float(j), 0.0f}, {1, 0, 0}, {0, 1, 0});
            quad({float(i), 0.0f, float(j)}, {1, 0, 0}, {0, 0, 1});
            quad({float(i), float(j), 3.0f}, {1, 0, 0}, {0, 1, 0});
        }
    KdTree tree = buildKdTree(tris);
    TinyScene s;
    for (const Triangle& t : tris) s.add(t.p[0], t.p[1], t.p[2]);
    s.nodes = tree.nodes;
    s.ids = tree.tri_ids;
    s.bounds = tree.bounds;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> cell(0, 6);
    std::uniform_int_distribution<int> pick(0, 5);
    int hits = 0;
    for (int i = 0; i < 20000; ++i) {
        // Origins on grid lines and planes, directions with exact zeros of either sign.
        glm::vec3 org(float(cell(rng)) * 0.5f, float(cell(rng)) * 0.5f, -1.0f + float(cell(rng)));
        glm::vec3 dir(0.0f);
        int a = pick(rng) % 3;
        dir[a] = pick(rng) < 3 ? 1.0f : -1.0f;
        for (int b = 0; b < 3; ++b)
            if (b != a) dir[b] = (pick(rng) < 2) ? 0.0f : (pick(rng) < 3 ? -0.0f : 0.25f);
        Ray r = makeRay(org, dir);
        Hit h = s.trace(r);
        Hit bf = s.bruteForce(r);
        ASSERT_EQ(h.prim, bf.prim) << "ray " << i << " org " << org.x << " " << org.y << " "
                                   << org.z << " dir " << dir.x << " " << dir.y << " " << dir.z
                                   << " t " << h.t << " vs " << bf.t;
        if (bf.valid()) {
            ASSERT_EQ(std::memcmp(&h.t, &bf.t, 4), 0);
        }
        hits += bf.valid();
    }
    EXPECT_GT(hits, 5000);
}

}  // namespace
}  // namespace rtsim
