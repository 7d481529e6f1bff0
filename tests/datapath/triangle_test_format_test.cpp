// The triangle tests in a NumberFormat (datapath/triangle_test_format.h): fp32 equals the float
// tests bit for bit (hits, misses, t, u, v), including rays through edges and vertices, and
// the reduced formats find the same hits as fp32 well inside triangles, with t close.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "datapath/intersect_triangle_format.h"
#include "datapath/triangle_record_build.h"

namespace rtsim {
using rtsim::test::makeRay;

namespace {

/// One random triangle and a ray aimed at a random point of its plane: inside, on an edge,
/// at a vertex or outside.
struct Case {
    glm::vec3 p[3];
    Ray ray;
};

Case randomCase(std::mt19937& rng, float scale) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), w(-0.2f, 1.2f);
    Case c;
    for (glm::vec3& p : c.p) p = scale * glm::vec3(u(rng), u(rng), u(rng));
    float b1 = w(rng), b2 = w(rng);
    const int kind = int(rng() % 4);
    if (kind == 1) b1 = 0.0f;          // on the edge v0-v2
    if (kind == 2) b1 = 1.0f - b2;     // on the edge v1-v2
    if (kind == 3) b1 = b2 = 0.0f;     // at v0
    const glm::vec3 target = (1.0f - b1 - b2) * c.p[0] + b1 * c.p[1] + b2 * c.p[2];
    const glm::vec3 org = scale * 3.0f * glm::vec3(u(rng), u(rng), u(rng));
    c.ray = makeRay(org, target - org);
    return c;
}

TEST(TriangleTestFormat, Fp32EqualsTheFloatTestsBitForBit) {
    const FormatArith fp32(NumberFormat::fp32());
    std::mt19937 rng(31);
    int hits = 0;
    for (int i = 0; i < 60000; ++i) {
        const Case c = randomCase(rng, (i % 3 == 0) ? 1000.0f : 1.0f);
        if (c.ray.dir == glm::vec3(0.0f)) continue;
        const TriangleRecord vr = makeTriangleRecord(c.p[0], c.p[1], c.p[2], 0);
        const UnitTriangleRecord ur = makeUnitTriangleRecord(c.p[0], c.p[1], c.p[2]);
        TriangleCandidate f, e;
        auto expectSame = [&](bool fc, bool ec, const char* test) {
            ASSERT_EQ(fc, ec) << test << " case " << i;
            if (!fc) return;
            ++hits;
            ASSERT_EQ(f.t, e.t) << test << " case " << i;
            ASSERT_EQ(f.u, e.u) << test;
            ASSERT_EQ(f.v, e.v) << test;
        };
        expectSame(intersectWatertight(makeWatertightRay(c.ray), vr, f),
                   intersectWatertightInFormat(fp32, makeFormatWatertightRay(fp32, c.ray), vr, e),
                   "watertight");
        expectSame(intersectMollerTrumbore(c.ray, vr, f),
                   intersectMollerTrumboreInFormat(fp32, c.ray, vr, e), "moller-trumbore");
        expectSame(intersectUnitTriangle(c.ray, ur, f),
                   intersectUnitTriangleInFormat(fp32, c.ray, ur, e), "unit-triangle");
        if (HasFatalFailure()) return;
    }
    EXPECT_GT(hits, 60000);  // of 180000 tests, the ones aimed inside and on edges hit
}

TEST(TriangleTestFormat, ReducedFormatsHitWellInsideWithCloseT) {
    std::mt19937 rng(32);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), b(0.2f, 0.4f);
    for (const char* name : {"fp64", "fp24", "fp16", "bf16", "fixed:8.16", "float:e6m9:rz"}) {
        SCOPED_TRACE(name);
        const NumberFormat fmt = parseNumberFormat(name);
        // t is good to a few tens of unit roundoffs for these well-conditioned cases.
        const double tolerance = 64.0 * fmt.unitRoundoff() + 1e-6;
        for (TriangleTestKind k : {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore,
                                   TriangleTestKind::UnitTriangle}) {
            SCOPED_TRACE(triangleTestName(k));
            for (int i = 0; i < 2000; ++i) {
                // A fat triangle in front of the origin, the ray aimed at its middle.
                const glm::vec3 a(-1.0f, -1.0f, 4.0f + u(rng)), bb(1.0f, -1.0f, 4.0f + u(rng)),
                    c(0.0f, 1.0f, 4.0f + u(rng));
                const glm::vec3 target = a + b(rng) * (bb - a) + b(rng) * (c - a);
                const Ray ray = makeRay(glm::vec3(0.1f * u(rng)), target);
                const TriangleRecord vr = makeTriangleRecord(a, bb, c, 0);
                const UnitTriangleRecord ur = makeUnitTriangleRecord(a, bb, c);
                Hit ref, got;
                intersectTriangle(k, prepareRay(ray), &vr, &ur, 0, ref);
                intersectTriangleInFormat(k, prepareRayInFormat(ray, fmt), &vr, &ur, 0, got);
                ASSERT_TRUE(ref.valid() && got.valid()) << i;
                ASSERT_NEAR(got.t, ref.t, tolerance * ref.t) << i;
                ASSERT_NEAR(got.u, ref.u, 4.0 * tolerance) << i;
            }
        }
    }
}

}  // namespace
}  // namespace rtsim
