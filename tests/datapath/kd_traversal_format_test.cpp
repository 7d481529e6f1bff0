// The format-parameterised traversal (datapath/kd_traversal_format.h): fp32 with exact
// rounding equals the chip's float datapath bit for bit (per-ray constants, box clip, steps
// and whole traces through the golden tracer); conservative rounding encloses the exact
// plane distances in every format and loses no hit, only adds visits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "datapath/kd_traversal_format.h"
#include "golden/hard_cases.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"

namespace rtsim {
using rtsim::test::makeRay;

namespace {

/// Random rays with the awkward directions mixed in: zero components of both signs, tiny
/// and huge components, axis rays.
Ray randomRay(std::mt19937& rng, float extent) {
    std::uniform_real_distribution<float> c(-extent, extent), d(-1.0f, 1.0f);
    glm::vec3 dir(d(rng), d(rng), d(rng));
    const int kind = int(rng() % 8);
    const int axis = int(rng() % 3);
    if (kind == 1) dir[axis] = (rng() & 1) ? 0.0f : -0.0f;
    if (kind == 2) dir[axis] = 1e-30f;
    if (kind == 3) dir[axis] = -1e-42f;  // subnormal: its reciprocal overflows
    if (kind == 4) dir = glm::vec3(0.0f), dir[axis] = (rng() & 1) ? 1.0f : -2.0f;
    if (dir == glm::vec3(0.0f)) dir.z = 1.0f;
    return makeRay({c(rng), c(rng), c(rng)}, dir, (kind == 5) ? 0.5f : 0.0f,
                   (kind == 6) ? 3.0f : kInfinity);
}

TraversalPrecision exactFp32() {
    TraversalPrecision p;
    p.format = NumberFormat::fp32();
    p.conservative = false;
    return p;
}

TEST(KdTraversalFormat, Fp32ExactEqualsFloatDatapathStepByStep) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    for (int i = 0; i < 50000; ++i) {
        const Ray ray = randomRay(rng, 4.0f);
        Aabb box;
        box.extend(glm::vec3(u(rng), u(rng), u(rng)));
        box.extend(glm::vec3(u(rng), u(rng), u(rng)));
        const TraversalRay f = makeTraversalRay(ray, box);
        const FormatTraversalRay e = makeFormatTraversalRay(ray, box, exactFp32());
        ASSERT_EQ(double(f.space_margin), e.space_margin);
        ASSERT_EQ(double(f.hit_margin), e.hit_margin);
        for (int a = 0; a < 3; ++a) {
            ASSERT_EQ(f.parallel(a), e.parallel(a)) << i;
            ASSERT_EQ(f.dir_negative[a], e.dir_negative[a]);
            ASSERT_EQ(double(f.t_margin[a]), e.t_margin[a]);
            if (!f.parallel(a)) {
                ASSERT_EQ(double(f.inv_dir[a]), e.inv_dir[a].lo);
            }
        }
        float fn, ff;
        double en, ef;
        const bool fc = clipRayToBox(f, box, fn, ff);
        ASSERT_EQ(fc, clipRayToBox(e, box, en, ef)) << i;
        if (fc) {
            ASSERT_EQ(double(fn), en);
            ASSERT_EQ(double(ff), ef);
        }
        const int axis = int(rng() % 3);
        const float split = (i % 5 == 0) ? ray.org[axis] : u(rng);
        const KdNode node = KdNode::makeInner(axis, split, 2 * uint32_t(i % 100) + 1);
        const float t0 = std::fabs(u(rng)), t1 = t0 + std::fabs(u(rng));
        const KdStep fs = kdTraversalStep(f, node, t0, t1);
        const KdStepT<double> es = kdTraversalStep(e, node, t0, t1);
        ASSERT_EQ(fs.first, es.first);
        ASSERT_EQ(fs.second, es.second);
        ASSERT_EQ(fs.visit_first, es.visit_first) << i;
        ASSERT_EQ(fs.visit_second, es.visit_second) << i;
        ASSERT_EQ(double(fs.first_tnear), es.first_tnear);
        ASSERT_EQ(double(fs.first_tfar), es.first_tfar);
        ASSERT_EQ(double(fs.second_tnear), es.second_tnear);
        ASSERT_EQ(double(fs.second_tfar), es.second_tfar);
    }
}

TEST(KdTraversalFormat, Fp32ThroughTheFormatPathEqualsTheFloatTracer) {
    const Scene s = sphereInCubeScene(4, 2);
    const KdTree tree = buildKdTree(s.triangles);
    DatapathFormats fp32;
    fp32.traversal = exactFp32();
    fp32.intersection = NumberFormat::fp32();
    for (TriangleTestKind k : {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore,
                               TriangleTestKind::UnitTriangle}) {
        SCOPED_TRACE(triangleTestName(k));
        const GoldenTracer chip(s, tree, k), emulated(s, tree, k, fp32);
        std::mt19937 rng(22);
        for (int i = 0; i < 4000; ++i) {
            const Ray ray = randomRay(rng, 2.5f);
            TraceCounters cf, ce;
            const Hit hf = chip.intersect(ray, &cf), he = emulated.intersect(ray, &ce);
            ASSERT_EQ(hf.prim, he.prim) << i;
            ASSERT_EQ(hf.t, he.t);
            ASSERT_EQ(hf.u, he.u);
            ASSERT_EQ(hf.v, he.v);
            ASSERT_EQ(cf.traversal_steps, ce.traversal_steps);
            ASSERT_EQ(cf.intersection_tests, ce.intersection_tests);
            ASSERT_EQ(chip.occluded(ray), emulated.occluded(ray));
        }
    }
}

TEST(KdTraversalFormat, ConservativeStepEnclosesTheExactPlaneDistance) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    for (const char* name : {"fp16", "bf16", "fp24", "float:e6m5:rz", "fixed:8.8", "fp32"}) {
        SCOPED_TRACE(name);
        TraversalPrecision p;
        p.format = parseNumberFormat(name);
        p.slack = 0.0;  // no margins: the rounding alone must enclose the exact value
        Aabb box;
        box.extend(glm::vec3(-3.0f));
        box.extend(glm::vec3(3.0f));
        for (int i = 0; i < 20000; ++i) {
            const Ray ray = randomRay(rng, 2.9f);
            const FormatTraversalRay r = makeFormatTraversalRay(ray, box, p);
            const int axis = int(rng() % 3);
            if (r.parallel(axis) || r.unknown_axis[axis]) continue;
            const float split = u(rng);
            const KdNode node = KdNode::makeInner(axis, split, 1);
            const double exact = (double(split) - double(ray.org[axis])) / double(ray.dir[axis]);
            // The whole line: each child is visited where the exact ray is in it.
            const KdStepT<double> s = kdTraversalStep(r, node, -HUGE_VAL, HUGE_VAL);
            ASSERT_TRUE(s.visit_first && s.visit_second);
            const double hi = s.first_tfar, lo = s.second_tnear;
            ASSERT_LE(lo, exact) << i;
            ASSERT_GE(hi, exact) << i;
            // And the box clip encloses the exact interval of the ray inside the box (the
            // origin is inside, so the exact interval is not empty).
            double tn, tf, exact_near = ray.tmin, exact_far = ray.tmax;
            for (int a = 0; a < 3; ++a) {
                if (ray.dir[a] == 0.0f) continue;
                const double t0 = (-3.0 - double(ray.org[a])) / double(ray.dir[a]);
                const double t1 = (3.0 - double(ray.org[a])) / double(ray.dir[a]);
                exact_near = std::max(exact_near, std::min(t0, t1));
                exact_far = std::min(exact_far, std::max(t0, t1));
            }
            if (exact_near > exact_far) continue;  // [tmin, tmax] ends outside the box
            ASSERT_TRUE(clipRayToBox(r, box, tn, tf)) << i;
            ASSERT_LE(tn, exact_near) << i;
            ASSERT_GE(tf, exact_far) << i;
        }
    }
}

TEST(KdTraversalFormat, ConservativeReducedTraversalLosesNoHit) {
    const Scene s = sphereInCubeScene(4, 2);
    const KdTree tree = buildKdTree(s.triangles);
    for (const char* name : {"fp16", "bf16", "fixed:8.12", "fp24:rz"}) {
        SCOPED_TRACE(name);
        DatapathFormats f;  // reduced traversal, fp32 triangle test: any loss is traversal's
        f.traversal.format = parseNumberFormat(name);
        f.intersection = NumberFormat::fp32();
        const GoldenTracer exact(s, tree, TriangleTestKind::Watertight);
        const GoldenTracer reduced(s, tree, TriangleTestKind::Watertight, f);
        std::mt19937 rng(24);
        TraceCounters ce, cr;
        for (int i = 0; i < 1500; ++i) {
            const Ray ray = randomRay(rng, 1.9f);
            const Hit he = exact.intersect(ray, &ce), hr = reduced.intersect(ray, &cr);
            ASSERT_EQ(he.prim, hr.prim) << i;
            ASSERT_EQ(he.t, hr.t);
            ASSERT_EQ(exact.occluded(ray), reduced.occluded(ray));
        }
        // Extra work only, and bounded.
        EXPECT_GE(cr.intersection_tests, ce.intersection_tests);
        EXPECT_LE(cr.traversal_steps, 4 * ce.traversal_steps);
        std::printf("[ %-9s] steps %llu vs %llu, tests %llu vs %llu\n", name,
                    (unsigned long long)cr.traversal_steps, (unsigned long long)ce.traversal_steps,
                    (unsigned long long)cr.intersection_tests,
                    (unsigned long long)ce.intersection_tests);
    }
}

}  // namespace
}  // namespace rtsim
