// The four-lane watertight test against the scalar one, lane by lane: a lane the four-lane
// test decides (not exact_zero) must cross exactly when intersectWatertight does, with the
// same t, u and v bit for bit; a lane it leaves to the scalar test must be one whose float edge
// functions hold an exact zero. Random triangles and rays, and adversarial ones: rays through
// shared edges and vertices, grazing and parallel rays, triangles behind the origin,
// degenerate and huge triangles, and coordinates far from the origin.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "datapath/triangle_test_watertight_lanes.h"

namespace rtsim {
namespace {

#if RTSIM_WATERTIGHT_LANES

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/// Runs both tests on four rays and one triangle; returns the number of lanes that differ and
/// counts the lanes that crossed and the exact zeros. Four rays without one shear permutation
/// (which the four-lane test does not take) are skipped.
int compareLanes(const Ray* rays, const TriangleRecord& tri, int& crossings, int& zeros) {
    WatertightRay w[4];
    for (int l = 0; l < 4; ++l) w[l] = makeWatertightRay(rays[l]);
    WatertightLanes4 lanes;
    lanes.kx = w[0].kx;
    lanes.ky = w[0].ky;
    lanes.kz = w[0].kz;
    for (int l = 0; l < 4; ++l) {
        if (!lanes.sharesPermutation(w[l])) return 0;
        lanes.set(l, w[l]);
    }
    const WatertightLanesResult res = intersectWatertight4(lanes, tri);
    alignas(16) float t[4], u[4], v[4];
    _mm_store_ps(t, res.t);
    _mm_store_ps(u, res.u);
    _mm_store_ps(v, res.v);
    EXPECT_EQ(res.crossed & res.exact_zero, 0u);
    int differing = 0;
    for (int l = 0; l < 4; ++l) {
        TriangleCandidate c;
        const bool crossed = intersectWatertight(w[l], tri, c);
        if (res.exact_zero >> l & 1u) {
            ++zeros;
            continue;
        }
        const bool lane_crossed = (res.crossed >> l & 1u) != 0;
        if (crossed) ++crossings;
        if (crossed != lane_crossed ||
            (crossed && !(sameBits(c.t, t[l]) && sameBits(c.u, u[l]) && sameBits(c.v, v[l]))))
            ++differing;
    }
    return differing;
}

/// Four rays from near `org` with directions near `dir` (one dominant axis and sign).
void nearbyRays(std::mt19937& rng, const glm::vec3& org, const glm::vec3& dir, float spread,
                Ray* rays) {
    std::uniform_real_distribution<float> jitter(-1.0f, 1.0f);
    for (int l = 0; l < 4; ++l) {
        const glm::vec3 o = org + spread * glm::vec3(jitter(rng), jitter(rng), jitter(rng));
        const glm::vec3 d = dir + 0.01f * glm::vec3(jitter(rng), jitter(rng), jitter(rng));
        rays[l] = makeRay(o, glm::normalize(d));
    }
}

TEST(WatertightLanes, RandomTrianglesAsTheScalarTest) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    int crossings = 0, zeros = 0, differing = 0;
    for (int round = 0; round < 20000; ++round) {
        const float scale = round % 3 == 0 ? 1e4f : 1.0f;
        const glm::vec3 offset = round % 5 == 0 ? glm::vec3(148376.0f, 1234.0f, -223423.0f)
                                                : glm::vec3(0.0f);
        TriangleRecord tri;
        tri.v0 = offset + scale * glm::vec3(unit(rng), unit(rng), unit(rng));
        tri.v1 = offset + scale * glm::vec3(unit(rng), unit(rng), unit(rng));
        tri.v2 = offset + scale * glm::vec3(unit(rng), unit(rng), unit(rng));
        if (round % 7 == 0) tri.v2 = tri.v1;  // degenerate
        const glm::vec3 centre = (tri.v0 + tri.v1 + tri.v2) / 3.0f;
        const glm::vec3 org = centre - 3.0f * scale * glm::vec3(unit(rng), unit(rng), unit(rng));
        // Aimed at the triangle, or (one round in eleven) away from it: behind the origin.
        const glm::vec3 dir = round % 11 == 0 ? org - centre : centre - org;
        Ray rays[4];
        nearbyRays(rng, org, dir, 0.3f * scale, rays);
        differing += compareLanes(rays, tri, crossings, zeros);
    }
    EXPECT_EQ(differing, 0);
    EXPECT_GT(crossings, 10000);  // the rounds do test crossings
}

TEST(WatertightLanes, SharedEdgesVerticesAndGrazesAsTheScalarTest) {
    // Two triangles sharing the edge v1-v2 of a quad, rays aimed exactly at points of the edge
    // and at the vertices, and rays lying in the triangles' plane.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    int crossings = 0, zeros = 0, differing = 0;
    for (const glm::vec3 offset :
         {glm::vec3(0.0f), glm::vec3(148376.0f, 1234.0f, -223423.0f)}) {
        TriangleRecord a, b;
        a.v0 = offset + glm::vec3(0.0f, 0.0f, 0.0f);
        a.v1 = offset + glm::vec3(1.0f, 0.0f, 0.0f);
        a.v2 = offset + glm::vec3(0.0f, 1.0f, 0.0f);
        b.v0 = offset + glm::vec3(1.0f, 1.0f, 0.0f);
        b.v1 = a.v2;
        b.v2 = a.v1;
        for (int round = 0; round < 3000; ++round) {
            Ray rays[4];
            for (int l = 0; l < 4; ++l) {
                const float s = unit(rng);
                glm::vec3 target = a.v1 + s * (a.v2 - a.v1);  // on the shared edge
                if (round % 4 == 1) target = l % 2 ? a.v1 : a.v2;  // on a vertex
                const glm::vec3 org =
                    target + glm::vec3(0.1f * unit(rng), 0.1f * unit(rng), 2.0f + unit(rng));
                rays[l] = makeRay(org, glm::normalize(target - org));
                if (round % 4 == 3) {  // in the plane z = offset.z, along -x
                    rays[l] = makeRay(offset + glm::vec3(2.0f, s, 0.0f),
                                      glm::vec3(-1.0f, 0.0f, 0.0f));
                }
            }
            differing += compareLanes(rays, a, crossings, zeros);
            differing += compareLanes(rays, b, crossings, zeros);
        }
    }
    EXPECT_EQ(differing, 0);
    EXPECT_GT(crossings, 1000);
    EXPECT_GT(zeros, 0);  // the vertex and edge rays do reach the exact-zero fallback
}

TEST(WatertightLanes, ExactZeroLanesAreLeftToTheScalarTest) {
    // A ray straight through a vertex has two exact-zero edge functions.
    TriangleRecord tri;
    tri.v0 = glm::vec3(0.0f, 0.0f, 5.0f);
    tri.v1 = glm::vec3(1.0f, 0.0f, 5.0f);
    tri.v2 = glm::vec3(0.0f, 1.0f, 5.0f);
    Ray rays[4];
    for (int l = 0; l < 4; ++l)
        rays[l] = makeRay(glm::vec3(0.25f, 0.25f, 0.0f), glm::vec3(0.0f, 0.0f, 1.0f));
    rays[2] = makeRay(glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0.0f, 0.0f, 1.0f));  // vertex v0
    int crossings = 0, zeros = 0;
    EXPECT_EQ(compareLanes(rays, tri, crossings, zeros), 0);
    EXPECT_EQ(zeros, 1);
    EXPECT_EQ(crossings, 3);
}

#endif  // RTSIM_WATERTIGHT_LANES

}  // namespace
}  // namespace rtsim
