// Hard cases of ray tracing robustness, through GoldenTracer over the SAH kd-tree (with the
// watertight test, the default) and checked against brute force where a closest hit is
// compared: the tree must give exactly the brute-force answer (t and triangle id).
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "support/closed_mesh.h"
#include "datapath/ray_offset.h"
#include "golden/hard_cases.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/tessellate.h"

namespace rtsim {
using rtsim::test::makeRay;

namespace {

/// Tree and brute force agree exactly; returns the tree's hit.
Hit expectTreeEqualsBruteForce(const GoldenTracer& tracer, const Ray& ray) {
    Hit tree = tracer.intersect(ray);
    Hit brute = tracer.intersectBruteForce(ray);
    EXPECT_EQ(tree.prim, brute.prim)
        << "ray org " << ray.org.x << "," << ray.org.y << "," << ray.org.z << " dir " << ray.dir.x
        << "," << ray.dir.y << "," << ray.dir.z;
    if (tree.valid() && brute.valid()) {
        EXPECT_EQ(tree.t, brute.t);
    }
    EXPECT_EQ(tracer.occluded(ray), brute.valid());
    return tree;
}

void checkSharedEdges(const glm::vec3& center, float half) {
    Scene s = sceneOfTriangles(test::makeSubdividedCube(center, half, 6));
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    const glm::vec3 origins[] = {center, center + half * glm::vec3(0.31f, -0.17f, 0.23f),
                                 center + half * glm::vec3(-0.77f, 0.61f, -0.13f)};
    int holes = 0, rays = 0;
    for (const glm::vec3& org : origins)
        for (const glm::vec3& target : test::cubeEdgeTargets(s.triangles)) {
            Hit h = expectTreeEqualsBruteForce(tracer, makeRay(org, target - org));
            holes += !h.valid();
            ++rays;
        }
    EXPECT_EQ(holes, 0) << "of " << rays << " rays through shared edges and vertices";
}

TEST(HardCases, SharedEdgesNoHoles) {
    checkSharedEdges(glm::vec3(0.0f), 1.0f);
}

TEST(HardCases, SharedEdgesNoHolesFarFromOrigin) {
    checkSharedEdges(glm::vec3(148376.0f, 1234.0f, -223423.0f), 10.0f);
}

TEST(HardCases, DegenerateTriangleNeverHit) {
    std::vector<Triangle> tris = test::makeSubdividedCube(glm::vec3(0.0f), 1.0f, 2);
    const Triangle line = degenerateLineTriangle(), point = degeneratePointTriangle();
    const uint32_t line_id = uint32_t(tris.size()), point_id = line_id + 1;
    tris.push_back(line);
    tris.push_back(point);
    Scene s = sceneOfTriangles(tris);
    KdTree tree = buildKdTree(s.triangles);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> coord(-0.9f, 0.9f), frac(0.0f, 1.0f);
    for (TriangleTestKind k : {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore,
                               TriangleTestKind::UnitTriangle}) {
        GoldenTracer tracer(s, tree, k);
        for (int i = 0; i < 3000; ++i) {
            glm::vec3 target =
                (i % 2) ? line.p[0] + frac(rng) * (line.p[2] - line.p[0]) : point.p[0];
            glm::vec3 org(coord(rng), coord(rng), coord(rng));
            Hit h = tracer.intersect(makeRay(org, target - org));
            ASSERT_TRUE(h.valid()) << triangleTestName(k);  // the cube around always is
            ASSERT_NE(h.prim, line_id) << triangleTestName(k);
            ASSERT_NE(h.prim, point_id) << triangleTestName(k);
        }
    }
}

TEST(HardCases, AxisParallelRays) {
    Scene s = sphereInCubeScene(4, 2);
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> coord(-1.9f, 1.9f);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
        // Origins on a coarse lattice too, so rays run exactly along shared edges and planes.
        glm::vec3 org = (i % 4 == 0) ? glm::round(glm::vec3(coord(rng), coord(rng), coord(rng)))
                                     : glm::vec3(coord(rng), coord(rng), coord(rng));
        for (int axis = 0; axis < 3; ++axis)
            for (float sign : {1.0f, -1.0f}) {
                glm::vec3 dir(0.0f);
                dir[axis] = sign * (1.0f + float(i % 3));
                hits += expectTreeEqualsBruteForce(tracer, makeRay(org, dir)).valid();
            }
    }
    EXPECT_EQ(hits, 2000 * 6);  // every origin is inside the closed cube
}

TEST(HardCases, OriginOnSplitPlane) {
    Scene s = sphereInCubeScene(4, 2);
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> coord(-1.9f, 1.9f), dcoord(-1.0f, 1.0f);
    int planes = 0;
    for (const KdNode& n : tree.nodes) {
        if (n.isLeaf()) continue;
        ++planes;
        for (int i = 0; i < 8; ++i) {
            glm::vec3 org(coord(rng), coord(rng), coord(rng));
            org[n.axis()] = n.split();
            glm::vec3 dir(dcoord(rng), dcoord(rng), dcoord(rng));
            if (i % 4 == 0) dir[n.axis()] = 0.0f;  // inside the plane
            if (i % 4 == 1) dir = glm::vec3(0.0f), dir[(n.axis() + 1) % 3] = 1.0f;
            if (glm::dot(dir, dir) == 0.0f) continue;
            EXPECT_TRUE(expectTreeEqualsBruteForce(tracer, makeRay(org, dir)).valid());
        }
    }
    EXPECT_GT(planes, 10);
}

TEST(HardCases, SignedZeroDirections) {
    Scene s = sphereInCubeScene(4, 2);
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    const float z = 0.0f, nz = -0.0f;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> coord(-1.9f, 1.9f), dcoord(-1.0f, 1.0f);
    for (int i = 0; i < 500; ++i) {
        glm::vec3 org(coord(rng), coord(rng), coord(rng));
        if (i % 5 == 0) org = glm::vec3(0.0f);
        float a = dcoord(rng), b = dcoord(rng);
        for (int axis = 0; axis < 3; ++axis) {
            // One zero component of either sign, or two.
            glm::vec3 pos(a, b, a), neg(a, b, a);
            pos[axis] = z;
            neg[axis] = nz;
            Hit hp = expectTreeEqualsBruteForce(tracer, makeRay(org, pos));
            Hit hn = expectTreeEqualsBruteForce(tracer, makeRay(org, neg));
            EXPECT_EQ(hp.prim, hn.prim);
            EXPECT_EQ(hp.t, hn.t);
            glm::vec3 two(z, nz, z);
            two[axis] = a;
            glm::vec3 two_neg(nz, z, nz);
            two_neg[axis] = a;
            Hit ht = expectTreeEqualsBruteForce(tracer, makeRay(org, two));
            Hit htn = expectTreeEqualsBruteForce(tracer, makeRay(org, two_neg));
            EXPECT_EQ(ht.prim, htn.prim);
            EXPECT_TRUE(ht.valid());
        }
    }
}

TEST(HardCases, CoincidentDuplicateTrianglesTieBreak) {
    std::vector<Triangle> tris = test::makeSubdividedCube(glm::vec3(0.0f), 1.0f, 3);
    // Each face triangle three more times, interleaved at the end: hits tie in t exactly.
    const size_t n = tris.size();
    for (int copy = 0; copy < 3; ++copy)
        for (size_t i = 0; i < n; ++i) tris.push_back(tris[i]);
    Scene s = sceneOfTriangles(tris);
    KdTree tree = buildKdTree(s.triangles);
    for (TriangleTestKind k : {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore,
                               TriangleTestKind::UnitTriangle}) {
        GoldenTracer tracer(s, tree, k);
        std::mt19937 rng(13);
        std::uniform_real_distribution<float> coord(-0.9f, 0.9f), dcoord(-1.0f, 1.0f);
        for (int i = 0; i < 3000; ++i) {
            Ray ray = makeRay({coord(rng), coord(rng), coord(rng)},
                              {dcoord(rng), dcoord(rng), dcoord(rng)});
            if (glm::dot(ray.dir, ray.dir) == 0.0f) continue;
            Hit h = expectTreeEqualsBruteForce(tracer, ray);
            if (h.valid()) {
                EXPECT_LT(h.prim, n) << triangleTestName(k);  // the original wins
            }
        }
    }
}

TEST(HardCases, NanInfRaysMiss) {
    Scene s = sphereInCubeScene(4, 2);
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    for (const Ray& r : untraceableRays()) {
        EXPECT_FALSE(tracer.intersect(r).valid());
        EXPECT_FALSE(tracer.occluded(r));
        EXPECT_FALSE(tracer.intersectBruteForce(r).valid());
    }
    EXPECT_TRUE(tracer.intersect(makeRay({0, 0, 0}, {0, 0, 1})).valid());  // the control
}

TEST(HardCases, SecondaryRaysNoSelfHit) {
    // Triangles whose size and position span 1e-6 .. 1e6, and unit-size triangles far out.
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> jitter(0.5f, 1.5f), sgn(-1.0f, 1.0f);
    std::vector<Triangle> tris;
    for (int e = -6; e <= 6; ++e) {
        const float scale = std::pow(10.0f, float(e));
        for (int k = 0; k < 4; ++k) {
            Triangle t;
            glm::vec3 base = scale * glm::vec3(jitter(rng) * (sgn(rng) < 0 ? -1.0f : 1.0f),
                                               jitter(rng), -jitter(rng));
            float size = (k < 2) ? scale : std::min(scale, 1.0f);
            for (glm::vec3& p : t.p) p = base + size * glm::vec3(sgn(rng), sgn(rng), sgn(rng));
            tris.push_back(t);
        }
    }
    // Triangles in the coordinate planes with large other coordinates (a Cornell box wall at
    // x = 0): the near-zero component's offset must scale with the large ones.
    for (float big : {1.0f, 550.0f, 1e5f})
        for (int axis = 0; axis < 3; ++axis) {
            Triangle t;
            const glm::vec3 corners[3] = {
                {0.1f, 0.1f, 0.0f}, {1.0f, 0.1f, 0.0f}, {0.1f, 1.0f, 0.0f}};
            for (int v = 0; v < 3; ++v) {
                t.p[v][axis] = 0.0f;
                t.p[v][(axis + 1) % 3] = big * corners[v].x;
                t.p[v][(axis + 2) % 3] = big * corners[v].y;
            }
            tris.push_back(t);
        }
    Scene s = sceneOfTriangles(tris);
    KdTree tree = buildKdTree(s.triangles);
    GoldenTracer tracer(s, tree, TriangleTestKind::Watertight);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::normal_distribution<float> gauss;
    int rays = 0, self_hits = 0;
    for (uint32_t id = 0; id < tris.size(); ++id) {
        const Triangle& t = tris[id];
        const glm::vec3 ng = glm::normalize(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]));
        for (int i = 0; i < 1000; ++i) {
            float b1 = unit(rng), b2 = unit(rng);
            if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
            if (i % 10 == 0) b1 = 0.0f;  // on an edge
            const glm::vec3 p = (1.0f - b1 - b2) * t.p[0] + b1 * t.p[1] + b2 * t.p[2];
            glm::vec3 d = glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng)));
            float c = glm::dot(d, ng);
            if (i % 4 == 0)
                d = glm::normalize(d - (c - 0.01f * (c < 0 ? -1.0f : 1.0f)) * ng);  // grazing
            c = glm::dot(d, ng);
            if (c == 0.0f) continue;
            const glm::vec3 side = c > 0.0f ? ng : -ng;
            Ray ray = makeRay(offsetRayOrigin(p, side), d);
            Hit h = tracer.intersect(ray);
            ++rays;
            if (h.prim == id) ++self_hits;
            EXPECT_NE(h.prim, id) << "triangle " << id << " scale p " << p.x << "," << p.y << ","
                                  << p.z << " cos " << c;
            EXPECT_EQ(h.prim, tracer.intersectBruteForce(ray).prim);
        }
    }
    std::printf("[ offset   ] %d secondary rays, %d self-hits\n", rays, self_hits);
}

}  // namespace
}  // namespace rtsim
