// The three ray/triangle tests: hand-made hits and misses, agreement on random rays away from
// the edges, degenerate triangles never hit, and watertightness on a closed mesh.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "support/closed_mesh.h"
#include "datapath/intersect_triangle.h"
#include "datapath/triangle_record_build.h"

namespace rtsim {
using rtsim::test::makeRay;

namespace {

constexpr TriangleTestKind kAllTests[] = {
    TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore, TriangleTestKind::UnitTriangle};

/// Intersect one triangle (id 0) with the given test, through the shared dispatch.
Hit intersectOne(TriangleTestKind kind, const Ray& ray, const glm::vec3& a, const glm::vec3& b,
                 const glm::vec3& c) {
    TriangleRecord vr = makeTriangleRecord(a, b, c, 0);
    UnitTriangleRecord ur = makeUnitTriangleRecord(a, b, c);
    Hit hit;
    intersectTriangle(kind, prepareRay(ray), &vr, &ur, 0, hit);
    return hit;
}

const glm::vec3 kA(0.0f, 0.0f, 0.0f), kB(1.0f, 0.0f, 0.0f), kC(0.0f, 1.0f, 0.0f);

TEST(TriangleTest, HandMadeHitsFromBothSides) {
    for (TriangleTestKind k : kAllTests) {
        SCOPED_TRACE(triangleTestName(k));
        Hit h = intersectOne(k, makeRay({0.25f, 0.5f, 2.0f}, {0.0f, 0.0f, -1.0f}), kA, kB, kC);
        ASSERT_TRUE(h.valid());
        EXPECT_NEAR(h.t, 2.0f, 1e-6f);
        EXPECT_NEAR(h.u, 0.25f, 1e-6f);
        EXPECT_NEAR(h.v, 0.5f, 1e-6f);
        Hit back = intersectOne(k, makeRay({0.25f, 0.5f, -4.0f}, {0.0f, 0.0f, 2.0f}), kA, kB, kC);
        ASSERT_TRUE(back.valid());
        EXPECT_NEAR(back.t, 2.0f, 1e-6f);
        EXPECT_NEAR(back.u, 0.25f, 1e-6f);
        EXPECT_NEAR(back.v, 0.5f, 1e-6f);
        // Oblique ray, unnormalised direction: t is in units of the direction.
        Hit ob = intersectOne(k, makeRay({-1.0f, 0.1f, 1.0f}, {1.2f, 0.0f, -1.0f}), kA, kB, kC);
        ASSERT_TRUE(ob.valid());
        EXPECT_NEAR(ob.t, 1.0f, 1e-6f);
        EXPECT_NEAR(ob.u, 0.2f, 1e-6f);
        EXPECT_NEAR(ob.v, 0.1f, 1e-6f);
    }
}

TEST(TriangleTest, HandMadeMisses) {
    for (TriangleTestKind k : kAllTests) {
        SCOPED_TRACE(triangleTestName(k));
        // Outside each edge.
        EXPECT_FALSE(intersectOne(k, makeRay({0.6f, 0.6f, 1.0f}, {0, 0, -1}), kA, kB, kC).valid());
        EXPECT_FALSE(intersectOne(k, makeRay({-0.1f, 0.5f, 1.0f}, {0, 0, -1}), kA, kB, kC).valid());
        EXPECT_FALSE(intersectOne(k, makeRay({0.5f, -0.1f, 1.0f}, {0, 0, -1}), kA, kB, kC).valid());
        // Pointing away (the plane is behind the origin).
        EXPECT_FALSE(intersectOne(k, makeRay({0.2f, 0.2f, 1.0f}, {0, 0, 1}), kA, kB, kC).valid());
        // Parallel to the plane, above it and inside it.
        EXPECT_FALSE(intersectOne(k, makeRay({-1.0f, 0.2f, 0.5f}, {1, 0, 0}), kA, kB, kC).valid());
        EXPECT_FALSE(intersectOne(k, makeRay({-1.0f, 0.2f, 0.0f}, {1, 0, 0}), kA, kB, kC).valid());
        // Outside [tmin, tmax].
        EXPECT_FALSE(
            intersectOne(k, makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}, 0.0f, 0.5f), kA, kB, kC)
                .valid());
        EXPECT_FALSE(
            intersectOne(k, makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}, 1.5f, 9.0f), kA, kB, kC)
                .valid());
        EXPECT_TRUE(intersectOne(k, makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}, 1.0f, 1.0f), kA, kB, kC)
                        .valid());
    }
}

TEST(TriangleTest, TieBreakPrefersSmallerIdAtEqualT) {
    for (TriangleTestKind k : kAllTests) {
        SCOPED_TRACE(triangleTestName(k));
        TriangleRecord vr = makeTriangleRecord(kA, kB, kC, 0);
        UnitTriangleRecord ur = makeUnitTriangleRecord(kA, kB, kC);
        PreparedRay pr = prepareRay(makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}));
        Hit hit;
        EXPECT_TRUE(intersectTriangle(k, pr, &vr, &ur, 7, hit));
        EXPECT_TRUE(intersectTriangle(k, pr, &vr, &ur, 3, hit));
        EXPECT_FALSE(intersectTriangle(k, pr, &vr, &ur, 5, hit));
        EXPECT_EQ(hit.prim, 3u);
    }
}

/// A random well-shaped triangle: vertices in a box, area not tiny against its edges.
void randomTriangle(std::mt19937& rng, glm::vec3 v[3]) {
    std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
    for (;;) {
        for (int i = 0; i < 3; ++i) v[i] = {coord(rng), coord(rng), coord(rng)};
        glm::vec3 e1 = v[1] - v[0], e2 = v[2] - v[0], e3 = v[2] - v[1];
        float longest = std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e3, e3)});
        if (glm::length(glm::cross(e1, e2)) > 0.2f * longest) return;
    }
}

TEST(TriangleTest, RandomRaysAgreeAwayFromEdges) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
    int hits_checked = 0, misses_checked = 0;
    for (int iter = 0; hits_checked + misses_checked < 100000; ++iter) {
        glm::vec3 v[3];
        randomTriangle(rng, v);
        // Barycentrics: inside with margin 0.02, or outside one edge by at least 0.02.
        float b1 = unit(rng), b2 = unit(rng);
        bool inside = iter % 2 == 0;
        float b0 = 1.0f - b1 - b2;
        float lo = std::min({b0, b1, b2});
        if (inside ? lo < 0.02f : lo > -0.02f) continue;
        glm::vec3 target = b0 * v[0] + b1 * v[1] + b2 * v[2];
        glm::vec3 org(coord(rng), coord(rng), coord(rng));
        glm::vec3 dir = target - org;
        glm::vec3 n = glm::normalize(glm::cross(v[1] - v[0], v[2] - v[0]));
        if (std::fabs(glm::dot(glm::normalize(dir), n)) < 0.1f) continue;
        Ray ray = makeRay(org, dir);
        for (TriangleTestKind k : kAllTests) {
            Hit h = intersectOne(k, ray, v[0], v[1], v[2]);
            ASSERT_EQ(h.valid(), inside) << triangleTestName(k) << " iteration " << iter;
            if (!inside) continue;
            ASSERT_NEAR(h.t, 1.0f, 1e-4f) << triangleTestName(k) << " iteration " << iter;
            ASSERT_NEAR(h.u, b1, 1e-3f) << triangleTestName(k) << " iteration " << iter;
            ASSERT_NEAR(h.v, b2, 1e-3f) << triangleTestName(k) << " iteration " << iter;
        }
        (inside ? hits_checked : misses_checked)++;
    }
    EXPECT_GT(hits_checked, 40000);
    EXPECT_GT(misses_checked, 40000);
}

TEST(TriangleTest, DegenerateNeverHit) {
    const glm::vec3 degenerate[][3] = {
        {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}},                             // collinear
        {{0.3f, 0.3f, 0.3f}, {0.3f, 0.3f, 0.3f}, {0.3f, 0.3f, 0.3f}},  // a point
        {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}},                             // two equal vertices
        {{1e5f, 1e5f, 0}, {1e5f + 1, 1e5f + 1, 0}, {1e5f + 3, 1e5f + 3, 0}},
    };
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
    for (const auto& tri : degenerate) {
        EXPECT_NE(makeTriangleRecord(tri[0], tri[1], tri[2], 0).pad[0] & kTriangleFlagDegenerate,
                  0u);
        EXPECT_TRUE(isDegenerateUnitRecord(makeUnitTriangleRecord(tri[0], tri[1], tri[2])));
        for (int i = 0; i < 2000; ++i) {
            // Rays aimed exactly at points of the degenerate triangle and at random.
            float s = float(i % 11) / 10.0f;
            glm::vec3 target = (i % 3 == 0) ? tri[0] : tri[0] + s * (tri[2] - tri[0]);
            glm::vec3 org = target + glm::vec3(coord(rng), coord(rng), coord(rng));
            Ray ray = makeRay(org, target - org);
            for (TriangleTestKind k : kAllTests)
                ASSERT_FALSE(intersectOne(k, ray, tri[0], tri[1], tri[2]).valid())
                    << triangleTestName(k) << " ray " << i;
        }
    }
}

/// Rays from points inside the closed cube to points on its shared edges and vertices.
/// Returns the number of rays that found no triangle (holes).
int countHoles(TriangleTestKind kind, const glm::vec3& center, float half) {
    std::vector<Triangle> cube = test::makeSubdividedCube(center, half, 6);
    std::vector<TriangleRecord> vr;
    std::vector<UnitTriangleRecord> ur;
    for (size_t i = 0; i < cube.size(); ++i) {
        vr.push_back(makeTriangleRecord(cube[i].p[0], cube[i].p[1], cube[i].p[2], uint32_t(i)));
        ur.push_back(makeUnitTriangleRecord(cube[i].p[0], cube[i].p[1], cube[i].p[2]));
    }
    const glm::vec3 origins[] = {center, center + half * glm::vec3(0.31f, -0.17f, 0.23f),
                                 center + half * glm::vec3(-0.77f, 0.61f, -0.13f)};
    int holes = 0;
    for (const glm::vec3& org : origins)
        for (const glm::vec3& target : test::cubeEdgeTargets(cube)) {
            PreparedRay pr = prepareRay(makeRay(org, target - org));
            Hit hit;
            for (size_t i = 0; i < cube.size(); ++i)
                intersectTriangle(kind, pr, &vr[i], &ur[i], uint32_t(i), hit);
            if (!hit.valid()) ++holes;
        }
    return holes;
}

TEST(TriangleTest, WatertightClosedMeshHasNoHoles) {
    const glm::vec3 far_center(148376.0f, 1234.0f, -223423.0f);
    EXPECT_EQ(countHoles(TriangleTestKind::Watertight, glm::vec3(0.0f), 1.0f), 0);
    EXPECT_EQ(countHoles(TriangleTestKind::Watertight, glm::vec3(0.3f, -0.2f, 0.1f), 0.7f), 0);
    EXPECT_EQ(countHoles(TriangleTestKind::Watertight, far_center, 10.0f), 0);
    // The other two tests are not watertight; report, do not assert.
    for (TriangleTestKind k : {TriangleTestKind::MollerTrumbore, TriangleTestKind::UnitTriangle}) {
        std::printf("[ holes    ] %s: %d near the origin, %d offset, %d far from the origin\n",
                    triangleTestName(k), countHoles(k, glm::vec3(0.0f), 1.0f),
                    countHoles(k, glm::vec3(0.3f, -0.2f, 0.1f), 0.7f),
                    countHoles(k, far_center, 10.0f));
    }
}

}  // namespace
}  // namespace rtsim
