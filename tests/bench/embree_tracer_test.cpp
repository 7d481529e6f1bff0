// The Embree reference wrapper itself, on hand-made scenes with known answers, so that the
// golden-vs-Embree comparison rests on a wrapper that is checked on its own.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "bench/embree_tracer.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::makeTriangle;

/// Two unit right triangles facing +z: one at z = 0, one at z = -2 (hidden behind it), and a
/// third far off to the side at x = 10.
Scene threeTriangles() {
    Scene s;
    s.name = "three";
    s.triangles.push_back(makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
    s.triangles.push_back(makeTriangle({0, 0, -2}, {1, 0, -2}, {0, 1, -2}));
    s.triangles.push_back(makeTriangle({10, 0, 0}, {11, 0, 0}, {10, 1, 0}));
    s.materials.emplace_back();
    return s;
}

Ray rayDown(float x, float y, float z = 5.0f) {
    Ray r;
    r.org = {x, y, z};
    r.dir = {0.0f, 0.0f, -1.0f};
    return r;
}

TEST(EmbreeTracer, ClosestHitDistanceBarycentricsAndNormal) {
    Scene s = threeTriangles();
    EmbreeTracer tracer(s);
    EXPECT_EQ(tracer.triangleCount(), 3u);
    EXPECT_GE(tracer.buildSeconds(), 0.0);

    EmbreeHit h = tracer.intersect1(rayDown(0.25f, 0.5f));
    ASSERT_TRUE(h.valid());
    EXPECT_EQ(h.prim, 0u);
    EXPECT_NEAR(h.t, 5.0f, 1e-6f);
    EXPECT_NEAR(h.u, 0.25f, 1e-6f);  // weight of vertex 1 = (1, 0, 0)
    EXPECT_NEAR(h.v, 0.5f, 1e-6f);   // weight of vertex 2 = (0, 1, 0)
    EXPECT_NEAR(std::fabs(h.normal.z), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::length(h.normal), 1.0f, 1e-6f);

    // The far triangle is found by its primID; a ray between them misses.
    EmbreeHit far = tracer.intersect1(rayDown(10.2f, 0.2f));
    ASSERT_TRUE(far.valid());
    EXPECT_EQ(far.prim, 2u);
    EXPECT_FALSE(tracer.intersect1(rayDown(5.0f, 0.2f)).valid());
}

TEST(EmbreeTracer, RespectsRayInterval) {
    Scene s = threeTriangles();
    EmbreeTracer tracer(s);
    Ray r = rayDown(0.2f, 0.2f);
    r.tmin = 6.0f;  // skips the front triangle at t = 5
    EmbreeHit h = tracer.intersect1(r);
    ASSERT_TRUE(h.valid());
    EXPECT_EQ(h.prim, 1u);
    EXPECT_NEAR(h.t, 7.0f, 1e-6f);
    r.tmin = 0.0f;
    r.tmax = 4.0f;  // ends before the front triangle
    EXPECT_FALSE(tracer.intersect1(r).valid());
}

TEST(EmbreeTracer, GeometryIsTwoSided) {
    Scene s = threeTriangles();
    EmbreeTracer tracer(s);
    Ray r;
    r.org = {0.2f, 0.2f, -5.0f};
    r.dir = {0.0f, 0.0f, 1.0f};
    EmbreeHit h = tracer.intersect1(r);
    ASSERT_TRUE(h.valid());
    EXPECT_EQ(h.prim, 1u);
    EXPECT_NEAR(h.t, 3.0f, 1e-6f);
}

TEST(EmbreeTracer, UntraceableRaysMiss) {
    Scene s = threeTriangles();
    EmbreeTracer tracer(s);
    Ray zero = rayDown(0.2f, 0.2f);
    zero.dir = glm::vec3(0.0f);
    Ray nan = rayDown(0.2f, 0.2f);
    nan.org.x = std::numeric_limits<float>::quiet_NaN();
    Ray inf = rayDown(0.2f, 0.2f);
    inf.dir.y = kInfinity;
    EXPECT_FALSE(tracer.intersect1(zero).valid());
    EXPECT_FALSE(tracer.intersect1(nan).valid());
    EXPECT_FALSE(tracer.intersect1(inf).valid());
}

TEST(EmbreeTracer, PacketOf16MatchesSingleRaysAndHonoursMask) {
    Scene s = threeTriangles();
    EmbreeTracer tracer(s);
    Ray rays[kEmbreePacketSize];
    for (int i = 0; i < kEmbreePacketSize; ++i) {
        // A 4x4 grid with hits on the near and the far triangles and misses in between.
        const float xs[4] = {0.1f, 0.3f, 5.0f, 10.2f};
        rays[i] = rayDown(xs[i % 4], 0.1f + 0.15f * float(i / 4));
    }
    rays[5].dir = glm::vec3(0.0f);         // untraceable lane
    uint32_t mask = 0xFFFFu & ~(1u << 9);  // lane 9 inactive
    EmbreeHit hits[kEmbreePacketSize];
    tracer.intersect16(rays, mask, hits);
    int hit_lanes = 0;
    for (int i = 0; i < kEmbreePacketSize; ++i) {
        EmbreeHit single = tracer.intersect1(rays[i]);
        if (i == 9) {
            EXPECT_FALSE(hits[i].valid()) << "inactive lane " << i;
            continue;
        }
        EXPECT_EQ(hits[i].prim, single.prim) << "lane " << i;
        EXPECT_EQ(hits[i].t, single.t) << "lane " << i;
        if (single.valid()) {
            ++hit_lanes;
            EXPECT_FLOAT_EQ(hits[i].normal.z, single.normal.z) << "lane " << i;
        }
    }
    EXPECT_FALSE(hits[5].valid());
    EXPECT_GE(hit_lanes, 3);

    // An all-inactive packet never reaches Embree and reports misses only.
    tracer.intersect16(rays, 0u, hits);
    for (int i = 0; i < kEmbreePacketSize; ++i) EXPECT_FALSE(hits[i].valid());
}

TEST(EmbreeTracer, EmptySceneMissesEverything) {
    Scene s;
    s.materials.emplace_back();
    EmbreeTracer tracer(s);
    EXPECT_FALSE(tracer.intersect1(rayDown(0.0f, 0.0f)).valid());
}

}  // namespace
}  // namespace rtsim
