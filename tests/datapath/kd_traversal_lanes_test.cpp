// The four-lane traversal step (datapath/kd_traversal_lanes.h) against the scalar one
// (kdTraversalStep): the same visits and, for every child visited, the same interval bit for
// bit, on random lanes and on the hard ones — axes parallel to the plane, planes whose t
// overflows, signed zeros, infinite intervals, origins on the plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_lanes.h"

namespace rtsim {
namespace {

#if RTSIM_KD_TRAVERSAL_LANES

constexpr size_t kLanes = 16;

uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

/// Lane `l`'s scalar step equals what kdTraversalStep4 wrote for it.
void expectSameLane(const TraversalRay& ray, const KdNode& node, float tnear, float tfar,
                    unsigned visits, size_t l, const float* left_tnear, const float* left_tfar,
                    const float* right_tnear, const float* right_tfar) {
    const KdStep s = kdTraversalStep(ray, node, tnear, tfar);
    const uint32_t left = node.leftChild();
    const size_t i = l % 4;
    const bool visit_left = (visits >> i) & 1u, visit_right = (visits >> (4 + i)) & 1u;
    const bool first_left = s.first == left;
    EXPECT_EQ(visit_left, first_left ? s.visit_first : s.visit_second) << "lane " << l;
    EXPECT_EQ(visit_right, first_left ? s.visit_second : s.visit_first) << "lane " << l;
    if (visit_left) {
        EXPECT_EQ(bits(left_tnear[l]), bits(first_left ? s.first_tnear : s.second_tnear)) << l;
        EXPECT_EQ(bits(left_tfar[l]), bits(first_left ? s.first_tfar : s.second_tfar)) << l;
    }
    if (visit_right) {
        EXPECT_EQ(bits(right_tnear[l]), bits(first_left ? s.second_tnear : s.first_tnear)) << l;
        EXPECT_EQ(bits(right_tfar[l]), bits(first_left ? s.second_tfar : s.first_tfar)) << l;
    }
}

/// Step every group of `rays` (with intervals tnear / tfar) at `node` both ways.
void compareAt(const TraversalRay (&rays)[kLanes], const KdNode& node,
               const float (&tnear)[kLanes], const float (&tfar)[kLanes]) {
    KdLaneRays<kLanes> lanes;
    for (size_t l = 0; l < kLanes; ++l) lanes.set(l, rays[l]);
    float left_tnear[kLanes], left_tfar[kLanes], right_tnear[kLanes], right_tfar[kLanes];
    for (size_t l0 = 0; l0 < kLanes; l0 += 4) {
        const unsigned visits = kdTraversalStep4(lanes, node, l0, tnear, tfar, left_tnear,
                                                 left_tfar, right_tnear, right_tfar);
        for (size_t l = l0; l < l0 + 4; ++l)
            expectSameLane(rays[l], node, tnear[l], tfar[l], visits, l, left_tnear, left_tfar,
                           right_tnear, right_tfar);
    }
}

TEST(KdTraversalLanes, FourLanesStepAsTheScalarStepOnRandomLanes) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coord(-10.0f, 10.0f), unit(-1.0f, 1.0f), t(0.0f, 40.0f);
    std::uniform_int_distribution<int> axis(0, 2), pick(0, 9);
    const Aabb bounds{glm::vec3(-10.0f), glm::vec3(10.0f)};
    for (int round = 0; round < 2000; ++round) {
        TraversalRay rays[kLanes];
        float tnear[kLanes], tfar[kLanes];
        for (size_t l = 0; l < kLanes; ++l) {
            Ray r;
            r.org = {coord(rng), coord(rng), coord(rng)};
            r.dir = {unit(rng), unit(rng), unit(rng)};
            for (int a = 0; a < 3; ++a) {
                const int p = pick(rng);
                if (p == 0) r.dir[a] = 0.0f;                   // parallel
                if (p == 1) r.dir[a] = -0.0f;                  // parallel, negative zero
                if (p == 2) r.dir[a] = std::copysign(1e-38f, r.dir[a]);  // reciprocal overflows
                if (p == 3) r.org[a] = 0.5f;                   // on the plane below
            }
            if (r.dir == glm::vec3(0.0f)) r.dir.z = 1.0f;
            rays[l] = makeTraversalRay(r, bounds);
            const float a = t(rng), b = t(rng);
            tnear[l] = std::min(a, b);
            tfar[l] = std::max(a, b);
            const int p = pick(rng);
            if (p == 0) tnear[l] = -0.0f;
            if (p == 1) tfar[l] = std::numeric_limits<float>::infinity();
            if (p == 2) tnear[l] = tfar[l];
        }
        const int a = axis(rng);
        const float split = pick(rng) == 0 ? 0.5f : coord(rng);
        compareAt(rays, KdNode::makeInner(a, split, 2 * uint32_t(round) + 1), tnear, tfar);
        if (HasFailure()) return;
    }
}

// Lanes built field by field from values where the operand order of a comparison, a min or
// a max shows (signed zeros, infinities, NaN, the float range's ends), with intervals that
// end exactly on the plane's lo or hi.
TEST(KdTraversalLanes, AdversarialLanesStepAsTheScalarStep) {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float pool[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -2.5f, 1e-38f, -1e-38f, 3e38f,
                          -3e38f, inf, -inf, nan, 7.25f, 1e-45f};
    constexpr size_t kPool = sizeof(pool) / sizeof(pool[0]);
    std::mt19937 rng(11);
    std::uniform_int_distribution<size_t> any(0, kPool - 1);
    std::uniform_int_distribution<int> axis(0, 2), coin(0, 3);
    for (int round = 0; round < 20000; ++round) {
        const int a = axis(rng);
        const float split = coin(rng) == 0 ? 0.0f : pool[any(rng)];
        const KdNode node = KdNode::makeInner(a, std::isnan(split) ? 1.0f : split, 5);
        TraversalRay rays[kLanes];
        float tnear[kLanes], tfar[kLanes];
        for (size_t l = 0; l < kLanes; ++l) {
            TraversalRay& r = rays[l];
            for (int k = 0; k < 3; ++k) {
                r.org[k] = coin(rng) == 0 ? node.split() : pool[any(rng)];
                r.inv_dir[k] = pool[any(rng)];
                r.t_margin[k] = coin(rng) == 0 ? 0.0f : pool[any(rng)];
                r.parallel_axis[k] = coin(rng) == 0;
                r.dir_negative[k] = coin(rng) < 2;
            }
            r.space_margin = coin(rng) == 0 ? 0.0f : pool[any(rng)];
            tnear[l] = pool[any(rng)];
            tfar[l] = pool[any(rng)];
            // Intervals ending exactly on the crossing's bounds: tnear == hi, lo == tfar.
            const float t_split = (node.split() - axisComponent(r.org, a)) *
                                  axisComponent(r.inv_dir, a);
            const int edge = coin(rng);
            if (edge == 0) tnear[l] = t_split + axisComponent(r.t_margin, a);
            if (edge == 1) tfar[l] = t_split - axisComponent(r.t_margin, a);
        }
        compareAt(rays, node, tnear, tfar);
        if (HasFailure()) return;
    }
}

TEST(KdTraversalLanes, PlaneDistancesBeyondFloatRangeVisitBothChildren) {
    const Aabb bounds{glm::vec3(-1e38f), glm::vec3(1e38f)};
    TraversalRay rays[kLanes];
    float tnear[kLanes], tfar[kLanes];
    for (size_t l = 0; l < kLanes; ++l) {
        Ray r;
        r.org = {l % 2 ? 3e38f : -3e38f, 0.0f, 0.0f};
        r.dir = {l % 3 ? 1e-30f : -1e-30f, 1.0f, 0.0f};
        rays[l] = makeTraversalRay(r, bounds);
        tnear[l] = l % 4 ? 0.0f : -0.0f;
        tfar[l] = l % 5 ? 1e30f : std::numeric_limits<float>::infinity();
    }
    compareAt(rays, KdNode::makeInner(0, -2e38f, 1), tnear, tfar);
    compareAt(rays, KdNode::makeInner(0, 0.0f, 1), tnear, tfar);
    compareAt(rays, KdNode::makeInner(2, 0.0f, 1), tnear, tfar);  // parallel to z
}

#else

TEST(KdTraversalLanes, NotBuiltWithoutSse2) {
    GTEST_SKIP() << "no SSE2: the packet walk steps lane by lane";
}

#endif

}  // namespace
}  // namespace rtsim
