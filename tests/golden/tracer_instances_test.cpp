// The two-level golden tracer (golden/tracer_instances.cpp) against the flattened one, brute
// force and Embree's own instancing: identical hits, counters and images where the flattening
// is exact (single-object scenes, identity and exact transforms), the same triangles within
// rounding elsewhere, and the hard cases of transforms (mirrored, far from the origin, nearly
// singular scales, rays grazing instance bounds).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "bench/embree_tracer.h"
#include "datapath/camera.h"
#include "golden/tracer.h"
#include "scene/animation.h"
#include "scene/effects.h"
#include "scene/instanced_tree.h"
#include "scene/instances.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

bool sameHit(const Hit& a, const Hit& b) { return std::memcmp(&a, &b, sizeof(Hit)) == 0; }

Camera cameraFor(const Scene& s, int w, int h) {
    Camera c = s.camera ? *s.camera : frameBounds(s.bounds(), w, h);
    c.width = w;
    c.height = h;
    return c;
}

std::vector<Ray> primaryRays(const Camera& cam) {
    const CameraBasis b = makeCameraBasis(cam);
    std::vector<Ray> rays;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) rays.push_back(primaryRay(b, x, y));
    return rays;
}

/// Rays from random points in (and around) the scene's box towards random points in it.
std::vector<Ray> randomRays(const Aabb& box, size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.2f, 1.2f);
    const glm::vec3 e = box.extent();
    std::vector<Ray> rays;
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3 a = box.lo + glm::vec3(u(rng), u(rng), u(rng)) * e;
        const glm::vec3 b = box.lo + glm::vec3(u(rng), u(rng), u(rng)) * e;
        rays.push_back(makeRay(a, b - a));
    }
    return rays;
}

/// `n` rays at each box: from random points of a cube around it (its largest extent on every
/// side, so thin boxes are crossed too) towards random points inside it.
std::vector<Ray> raysAtBoxes(const std::vector<Aabb>& boxes, size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> s(-1.0f, 1.0f), u(0.0f, 1.0f);
    std::vector<Ray> rays;
    for (const Aabb& b : boxes) {
        const glm::vec3 e = b.extent();
        const float half = std::max({e.x, e.y, e.z});
        for (size_t i = 0; i < n; ++i) {
            const glm::vec3 from = b.center() + glm::vec3(s(rng), s(rng), s(rng)) * half;
            const glm::vec3 to = b.lo + glm::vec3(u(rng), u(rng), u(rng)) * e;
            rays.push_back(makeRay(from, to - from));
        }
    }
    return rays;
}

/// Renders the frame through the flattened tree and through the two-level one (one thread,
/// with AOVs) and expects the same image, primid AOV and ray counts bit for bit; returns the
/// two-level render.
GoldenImage expectTheFlattenedImage(const Scene& scene, const KdTree& tree,
                                    const InstancedTree& it, const Camera& cam,
                                    const std::string& what) {
    GoldenOptions o;
    o.threads = 1;
    o.aov = true;
    const Effects fx = analyzeEffects(scene);
    const GoldenImage a = renderGolden(scene, tree, cam, fx, o);
    GoldenImage b = renderGolden(scene, it, cam, fx, o);
    EXPECT_EQ(std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(glm::vec3)), 0)
        << what;
    EXPECT_EQ(a.primid, b.primid) << what;
    EXPECT_EQ(a.rays.total(), b.rays.total()) << what;
    return b;
}

/// One object (the scene's own triangles) placed by `transforms`; validated.
Scene instancedCopies(const Scene& base, const std::vector<glm::dmat4>& transforms) {
    Scene s = base;
    s.triangles.clear();
    s.objects.assign(1, SceneObject{});
    s.objects[0].name = base.name;
    s.objects[0].triangles = base.triangles;
    for (size_t i = 0; i < transforms.size(); ++i)
        EXPECT_TRUE(placeObject(s, 0, transforms[i], "copy " + std::to_string(i)));
    validateScene(s, "test");
    return s;
}

// Single-object scenes (every shared scene, glTF ones flattened, and the built-ins): the two-level form is
// one identity instance of a tree equal to the flattened one, so every hit and the objects'
// counters are bit for bit the flattened tracer's, and so is the image.
class InstancesOnFlatScene : public ::testing::TestWithParam<std::string> {};

TEST_P(InstancesOnFlatScene, EqualsTheFlattenedTracer) {
    LoadOptions lo;
    lo.tessellation = 0;
    Scene scene = loadScene(GetParam(), lo);
    // A glTF scene's instances are the other tests' subject: here its flattened triangles
    // are the one object.
    scene.objects.clear();
    scene.instances.clear();
    const KdTree tree = buildKdTree(scene.triangles);
    const InstancedTree it = buildInstancedTree(scene);
    const GoldenTracer flat(scene, tree, TriangleTestKind::Watertight);
    const GoldenTracer two(scene, it, TriangleTestKind::Watertight);
    const Camera cam = cameraFor(scene, 40, 30);
    std::vector<Ray> rays = primaryRays(cam);
    const std::vector<Ray> extra = randomRays(scene.bounds(), 2000, 5);
    rays.insert(rays.end(), extra.begin(), extra.end());
    size_t differ = 0, hits = 0;
    for (const Ray& r : rays) {
        TraceCounters cf, ct;
        const Hit hf = flat.intersect(r, &cf);
        const Hit ht = two.intersect(r, &ct);
        hits += hf.valid();
        TraceCounters objects_only = ct;
        objects_only.top_level_steps = objects_only.top_level_leaves = 0;
        objects_only.instance_visits = 0;
        differ += !sameHit(hf, ht) || cf != objects_only ||
                  flat.occluded(r) != two.occluded(r);
    }
    EXPECT_EQ(differ, 0u) << GetParam();
    EXPECT_GT(hits, 0u) << GetParam();
    const GoldenImage b = expectTheFlattenedImage(scene, tree, it, cam, GetParam());
    EXPECT_GT(b.counters.instance_visits, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllScenes, InstancesOnFlatScene,
                         ::testing::ValuesIn(test::scenesAnd({"cornell", "sphereflake:1"})),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             return test::sceneParamName(info.param, info.index);
                         });

// glTF scenes with instances: identity and axis-permuting transforms (Box, BoxTextured,
// SimpleMeshes) flatten exactly, so the two-level image is the flattened one bit for bit;
// OrientationTest's rotations do not, and its hits are the same triangles within rounding.
TEST(InstancesGltf, ExactTransformsGiveTheFlattenedImage) {
    for (const char* name : {"gltf/Box.gltf", "gltf/BoxTextured.gltf", "gltf/SimpleMeshes.gltf"}) {
        const Scene scene = loadScene(test::sharedScene(name));
        const KdTree tree = buildKdTree(scene.triangles);
        const InstancedTree it = buildInstancedTree(scene);
        expectTheFlattenedImage(scene, tree, it, cameraFor(scene, 64, 48), name);
    }
}

TEST(InstancesGltf, RotatedInstancesHitTheSameTriangles) {
    const Scene scene = loadScene(test::sharedScene("gltf/OrientationTest.gltf"));
    ASSERT_GT(scene.instances.size(), 10u);
    const KdTree tree = buildKdTree(scene.triangles);
    const InstancedTree it = buildInstancedTree(scene);
    const GoldenTracer flat(scene, tree, TriangleTestKind::Watertight);
    const GoldenTracer two(scene, it, TriangleTestKind::Watertight);
    const std::vector<Ray> rays = primaryRays(cameraFor(scene, 160, 120));
    size_t same = 0, hits = 0;
    for (const Ray& r : rays) {
        const Hit hf = flat.intersect(r);
        const Hit ht = two.intersect(r);
        hits += hf.valid();
        same += hf.prim == ht.prim &&
                (!hf.valid() || std::fabs(hf.t - ht.t) <= 1e-5f * std::fabs(hf.t));
        // The tree finds what testing every instance's every triangle finds.
        EXPECT_TRUE(sameHit(ht, two.intersectBruteForce(r)));
    }
    EXPECT_GT(hits, rays.size() / 10);
    EXPECT_GE(double(same), 0.999 * double(rays.size())) << same << " of " << rays.size();
}

// Hard cases of transforms, each against brute force over the instances (exact: the same
// hit bit for bit) and against the flattened scene (the same triangles within rounding).
struct TransformCase {
    const char* name;
    std::vector<glm::dmat4> transforms;
    /// Rays that hit, and rays whose triangle the flattened scene names too, at least. The
    /// squashed copies are slivers in world space, seen edge-on by most rays, and their
    /// flattened triangles round differently from the transformed rays.
    double min_hits = 0.1, min_same = 0.995;
};

/// Placements of the sphereflake (24 units wide, with its floor) that do not overlap: copies
/// whose floors coincided would make ties that rounding decides either way.
std::vector<TransformCase> transformCases() {
    const glm::dmat4 I(1.0);
    return {
        {"mirrored", {I, glm::scale(glm::translate(I, {30, 0, 0}), {-1, 1, 1}),
                      glm::scale(glm::translate(I, {0, 30, 0}), {1, -1, -1})}},
        {"far from the origin", {glm::translate(I, {1e5, 2e5, -1e5}),
                                 glm::rotate(glm::translate(I, {1e5 + 40, 2e5, -1e5}), 0.3,
                                             glm::dvec3(0, 1, 0))}},
        {"nearly singular",
         {glm::scale(I, {1, 1e-6, 1}), glm::scale(glm::translate(I, {30, 0, 0}), {1e-5, 1, 1})},
         0.02, 0.99},
        {"rotated and sheared", {glm::rotate(I, 1.1, glm::dvec3(1, 2, 3)),
                                 glm::dmat4(1, 0.5, 0, 0, 0, 1, 0.25, 0, 0, 0, 1, 0, 40, 0, 0, 1)}},
    };
}

TEST(InstancesHardCases, TreeEqualsBruteForceAndTheFlattenedScene) {
    LoadOptions lo;
    lo.tessellation = 1;
    const Scene base = loadScene("sphereflake:1", lo);
    for (const TransformCase& tc : transformCases()) {
        const Scene s = instancedCopies(base, tc.transforms);
        const KdTree tree = buildKdTree(s.triangles);
        const InstancedTree it = buildInstancedTree(s);
        const GoldenTracer flat(s, tree, TriangleTestKind::Watertight);
        const GoldenTracer two(s, it, TriangleTestKind::Watertight);
        std::vector<Ray> rays = raysAtBoxes(it.instance_bounds, 1000, 17);
        // Rays grazing each instance's bounds: along its box's faces and edges.
        for (const Aabb& b : it.instance_bounds) {
            const glm::vec3 c = b.center();
            for (int a = 0; a < 3; ++a) {
                glm::vec3 d(0.0f);
                d[(a + 1) % 3] = 1.0f;
                for (float face : {b.lo[a], b.hi[a]}) {
                    glm::vec3 o = c;
                    o[a] = face;
                    o[(a + 1) % 3] = b.lo[(a + 1) % 3] - 1.0f;
                    rays.push_back(makeRay(o, d));
                    rays.push_back(makeRay(o, d + glm::vec3(1e-7f)));
                }
            }
        }
        size_t same = 0, hits = 0;
        for (const Ray& r : rays) {
            const Hit ht = two.intersect(r);
            EXPECT_TRUE(sameHit(ht, two.intersectBruteForce(r))) << tc.name;
            EXPECT_EQ(two.occluded(r), ht.valid()) << tc.name;
            const Hit hf = flat.intersect(r);
            hits += hf.valid();
            same += hf.prim == ht.prim;
        }
        EXPECT_GT(double(hits), tc.min_hits * double(rays.size())) << tc.name;
        EXPECT_GE(double(same), tc.min_same * double(rays.size())) << tc.name << ": " << same;
    }
}

// Embree's own two-level form (RTC_GEOMETRY_TYPE_INSTANCE over one scene per object) on the
// same rays: the same triangle and distance on nearly every ray.
TEST(InstancesEmbree, SameHitsAsEmbreeInstancing) {
    LoadOptions lo;
    lo.tessellation = 1;
    std::vector<Scene> scenes;
    scenes.push_back(loadScene(test::sharedScene("gltf/OrientationTest.gltf")));
    for (const TransformCase& tc : transformCases())
        scenes.push_back(instancedCopies(loadScene("sphereflake:1", lo), tc.transforms));
    for (const Scene& s : scenes) {
        const InstancedTree it = buildInstancedTree(s);
        const GoldenTracer two(s, it, TriangleTestKind::Watertight);
        const EmbreeTracer embree(s, true);
        std::vector<Ray> rays = primaryRays(cameraFor(s, 64, 48));
        const std::vector<Ray> extra = raysAtBoxes(it.instance_bounds, 500, 23);
        rays.insert(rays.end(), extra.begin(), extra.end());
        size_t agree = 0, hits = 0;
        for (const Ray& r : rays) {
            const Hit g = two.intersect(r);
            const EmbreeHit e = embree.intersect1(r);
            hits += g.valid();
            agree += g.prim == e.prim ||
                     (g.valid() && e.valid() && std::fabs(g.t - e.t) <= 1e-5f * g.t);
        }
        EXPECT_GT(hits, rays.size() / 20) << s.name;
        EXPECT_GE(double(agree), 0.999 * double(rays.size())) << s.name << ": " << agree;
    }
}

// Every frame of the animated scenes (the test glTF and the built-in orbit), posed and traced
// two-level with the top level rebuilt: the tree finds what brute force finds, the flattened
// scene of the same pose names the same triangles (the test glTF's exact, symmetric layout
// puts a few primary rays exactly on cube edges seen edge-on, which either form may call), and
// so does Embree's instancing.
// The hard-case glTF (mirrored, flattened, sheared, turned and 1e-6-thin instances 10^5 from
// the origin) is checked the same way, at poses of a scene without animation.
TEST(InstancesAnimated, EveryFrameAgreesWithBruteForceFlatteningAndEmbree) {
    LoadOptions lo;
    lo.tessellation = 0;
    for (const std::string& name :
         {std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf", std::string("orbit"),
          std::string(RTSIM_TEST_DATA) + "/gltf/hard_instances.gltf"}) {
        const Scene scene = loadScene(name, lo);
        InstancedTree it = buildInstancedTree(scene);
        for (double t : {0.0, 0.4, 1.1, 1.7, 3.3}) {
            const Scene posed = poseScene(scene, t);
            updateInstances(it, posed);
            const GoldenTracer two(posed, it, TriangleTestKind::Watertight);
            const KdTree tree = buildKdTree(posed.triangles);
            const GoldenTracer flat(posed, tree, TriangleTestKind::Watertight);
            const EmbreeTracer embree(posed, true);
            std::vector<Ray> rays = primaryRays(cameraFor(posed, 48, 36));
            const std::vector<Ray> extra = raysAtBoxes(it.instance_bounds, 100, uint32_t(t * 10));
            rays.insert(rays.end(), extra.begin(), extra.end());
            size_t same = 0, embree_same = 0, hits = 0;
            for (const Ray& r : rays) {
                const Hit h = two.intersect(r);
                EXPECT_TRUE(sameHit(h, two.intersectBruteForce(r))) << name << " t=" << t;
                const Hit f = flat.intersect(r);
                const EmbreeHit e = embree.intersect1(r);
                hits += h.valid();
                same += f.prim == h.prim || (f.valid() && h.valid() && f.t == h.t);
                embree_same += e.prim == h.prim ||
                               (e.valid() && h.valid() && std::fabs(e.t - h.t) <= 1e-5f * h.t);
            }
            EXPECT_GT(hits, rays.size() / 10) << name << " t=" << t;
            // 10^5 from the origin (the hard-case scene) the flattened copies' corners are
            // rounded to 1/128: rays at the boxes' edges see them differ from the object space
            // the two-level form keeps exact (98.9 % agree there).
            const bool far = name.find("hard_instances") != std::string::npos;
            EXPECT_GE(double(same), (far ? 0.97 : 0.99) * double(rays.size()))
                << name << " t=" << t;
            EXPECT_GE(double(embree_same), 0.99 * double(rays.size())) << name << " t=" << t;
        }
    }
}

TEST(InstancesTracer, PacketsAreSingleRaysAndFormatsAreRefused) {
    LoadOptions lo;
    lo.tessellation = 0;
    const Scene s = instancedCopies(loadScene("sphereflake:1", lo), transformCases()[0].transforms);
    const InstancedTree it = buildInstancedTree(s);
    const GoldenTracer two(s, it, TriangleTestKind::Watertight);
    const std::vector<Ray> rays = primaryRays(cameraFor(s, 32, 16));
    constexpr int kLanes = GoldenTracer::kPacketLanes;
    for (size_t p = 0; p + kLanes <= rays.size(); p += kLanes) {
        Hit hits[kLanes];
        TraceCounters c[kLanes];
        two.intersectPacket(&rays[p], 0xFFu, hits, c);
        for (int l = 0; l < kLanes; ++l) {
            TraceCounters single;
            EXPECT_TRUE(sameHit(hits[l], two.intersect(rays[p + l], &single)));
            EXPECT_EQ(single, c[l]);
        }
    }
    EXPECT_THROW(GoldenTracer(s, it, TriangleTestKind::Watertight,
                              DatapathFormats::both(NumberFormat::fp32())),
                 std::invalid_argument);
}

}  // namespace
}  // namespace rtsim
