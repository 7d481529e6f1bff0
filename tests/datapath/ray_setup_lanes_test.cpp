// The four-lane ray setup (datapath/ray_setup_lanes.h) against the scalar functions it stands
// in for: isTraceable, makeTraversalRay, clipRayToBox and makeWatertightRay, every output bit
// for bit, on random rays and on the hard ones — signed-zero and denormal directions (axes
// parallel to the planes, reciprocals that overflow), origins on and beyond the box's faces,
// coordinates whose distances overflow, NaN and infinite components, empty and reversed
// intervals, and an empty box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "datapath/ray_setup_lanes.h"

namespace rtsim {
namespace {

#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

constexpr size_t kLanes = 8;

uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

/// Sets up `rays` (a multiple of four) four at a time and compares every lane with the scalar
/// functions; returns the number of lanes compared that were traceable.
size_t compareSetup(const std::vector<Ray>& rays, const Aabb& box) {
    size_t traceable_lanes = 0;
    for (size_t p = 0; p + kLanes <= rays.size(); p += kLanes) {
        KdLaneRays<kLanes> lanes;
        alignas(16) float tnear[kLanes], tfar[kLanes], hit_margin[kLanes];
        WatertightLanes4 wt[2];
        RaySetupLanes4 s[2];
        for (int g = 0; g < 2; ++g)
            s[g] = setupRayLanes4(&rays[p + 4 * size_t(g)], box, size_t(4 * g), lanes, tnear,
                                  tfar, hit_margin, wt[g]);
        for (size_t l = 0; l < kLanes; ++l) {
            const Ray& ray = rays[p + l];
            const int g = int(l / 4), i = int(l % 4);
            const bool traceable = s[g].traceable >> i & 1u;
            EXPECT_EQ(traceable, isTraceable(ray)) << "ray " << p + l;
            if (!traceable || !isTraceable(ray)) continue;
            ++traceable_lanes;
            const TraversalRay tr = makeTraversalRay(ray, box);
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(bits(lanes.org[a][l]), bits(axisComponent(tr.org, a))) << l;
                EXPECT_EQ(bits(lanes.inv_dir[a][l]), bits(axisComponent(tr.inv_dir, a))) << l;
                EXPECT_EQ(bits(lanes.t_margin[a][l]), bits(axisComponent(tr.t_margin, a)))
                    << "ray " << p + l << " axis " << a;
                EXPECT_EQ(lanes.parallel[a][l], tr.parallel_axis[a] ? ~0u : 0u) << l;
                EXPECT_EQ(lanes.negative[a][l], tr.dir_negative[a] ? ~0u : 0u) << l;
                EXPECT_EQ(bool(lanes.negative_bits[a] >> l & 1u), tr.dir_negative[a]) << l;
                EXPECT_EQ(bool(s[g].negative[a] >> i & 1u), tr.dir_negative[a]) << l;
            }
            EXPECT_EQ(bits(lanes.space_margin[l]), bits(tr.space_margin)) << "ray " << p + l;
            EXPECT_EQ(bits(hit_margin[l]), bits(tr.hit_margin)) << "ray " << p + l;
            float tn = 0.0f, tf = 0.0f;
            const bool inside = clipRayToBox(tr, box, tn, tf);
            EXPECT_EQ(bool(s[g].inside >> i & 1u), inside) << "ray " << p + l;
            if (inside && (s[g].inside >> i & 1u)) {
                EXPECT_EQ(bits(tnear[l]), bits(tn)) << "ray " << p + l;
                EXPECT_EQ(bits(tfar[l]), bits(tf)) << "ray " << p + l;
            }
            const WatertightRay w = makeWatertightRay(ray);
            int kx, ky, kz;
            watertightPermutation(s[g].kz_x >> i & 1u, s[g].kz_y >> i & 1u,
                                  s[g].swapped >> i & 1u, kx, ky, kz);
            EXPECT_EQ(kx, w.kx) << l;
            EXPECT_EQ(ky, w.ky) << l;
            EXPECT_EQ(kz, w.kz) << l;
            EXPECT_EQ(bits(wt[g].sx[i]), bits(w.sx)) << "ray " << p + l;
            EXPECT_EQ(bits(wt[g].sy[i]), bits(w.sy)) << "ray " << p + l;
            EXPECT_EQ(bits(wt[g].sz[i]), bits(w.sz)) << "ray " << p + l;
            EXPECT_EQ(bits(wt[g].ox[i]), bits(w.ox)) << l;
            EXPECT_EQ(bits(wt[g].oy[i]), bits(w.oy)) << l;
            EXPECT_EQ(bits(wt[g].oz[i]), bits(w.oz)) << l;
        }
    }
    return traceable_lanes;
}



const Aabb kBox{glm::vec3(-1.0f, -2.0f, 0.5f), glm::vec3(3.0f, 1.0f, 4.0f)};

TEST(RaySetupLanes, RandomRaysAsTheScalarSetup) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-6.0f, 6.0f);
    std::vector<Ray> rays;
    for (int k = 0; k < 4000; ++k) {
        const glm::vec3 d(u(rng), u(rng), u(rng));
        rays.push_back(makeRay(glm::vec3(u(rng), u(rng), u(rng)), d, k % 5 == 0 ? u(rng) : 0.0f,
                           k % 7 == 0 ? std::fabs(u(rng)) : kInfinity));
    }
    EXPECT_GT(compareSetup(rays, kBox), 3000u);
}

TEST(RaySetupLanes, HardRaysAsTheScalarSetup) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = kInfinity;
    const float denorm = std::numeric_limits<float>::denorm_min();
    const float big = 3.0e38f;
    // Components for directions: signed zeros, denormals (reciprocals overflow), ties in
    // magnitude (the watertight axis), and ordinary values of both signs.
    const std::vector<float> dirs{0.0f, -0.0f, denorm, -denorm, 1.0f, -1.0f, 0.5f, -2.0f, 1e-30f};
    // Origins inside, on the faces (x = -1 and 3, z = 0.5), outside, and far enough away that
    // the distances and the plane crossings overflow.
    const std::vector<glm::vec3> origins{
        glm::vec3(0.0f), glm::vec3(-1.0f, 0.0f, 1.0f), glm::vec3(3.0f, 1.0f, 0.5f),
        glm::vec3(-5.0f, 7.0f, -3.0f), glm::vec3(big, -big, big), glm::vec3(1.0f, -2.0f, 4.0f)};
    std::vector<Ray> rays;
    for (const glm::vec3& o : origins)
        for (float x : dirs)
            for (float y : dirs)
                for (float z : {dirs[0], dirs[1], dirs[2], dirs[4], dirs[7]})
                    rays.push_back(makeRay(o, glm::vec3(x, y, z)));
    // Untraceable lanes beside good ones, and intervals: empty, reversed, from far along.
    rays.push_back(makeRay(glm::vec3(nan, 0.0f, 0.0f), glm::vec3(1.0f)));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(inf, 1.0f, 0.0f)));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(0.0f)));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(1.0f), 2.0f, 1.0f));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(1.0f), nan, 1.0f));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(0.3f, 0.2f, 1.0f), 1.0f, 1.0f));
    rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(0.3f, 0.2f, 1.0f), 100.0f, inf));
    rays.push_back(makeRay(glm::vec3(inf), glm::vec3(1.0f)));
    while (rays.size() % kLanes)
        rays.push_back(makeRay(glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 1.0f)));
    EXPECT_GT(compareSetup(rays, kBox), 1000u);
    // An empty box: every ray misses it (clipRayToBox), and the rest is still the scalar's.
    EXPECT_GT(compareSetup(rays, Aabb{}), 1000u);
    // A box of one point at the origin, rays from it: no margins, so the plane distances are
    // signed zeros, met by intervals that start at +0 and at -0 (the max and min keep the
    // scalar's operand).
    std::vector<Ray> zeros;
    for (float x : dirs)
        for (float y : dirs)
            for (float tmin : {0.0f, -0.0f})
                zeros.push_back(makeRay(glm::vec3(0.0f), glm::vec3(x, y, -1.0f), tmin,
                                    tmin == 0.0f && std::signbit(tmin) ? 0.0f : -0.0f));
    while (zeros.size() % kLanes) zeros.push_back(makeRay(glm::vec3(0.0f), glm::vec3(1.0f)));
    EXPECT_GT(compareSetup(zeros, Aabb{glm::vec3(0.0f), glm::vec3(0.0f)}), 100u);
}

#else

TEST(RaySetupLanes, NotBuiltWithoutSse2) { GTEST_SKIP() << "no SSE2"; }

#endif

}  // namespace
}  // namespace rtsim
