// The golden image must not depend on the number of threads (DESIGN.md: deterministic).
#include <cstring>

#include <gtest/gtest.h>

#include "golden/tracer.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/loader.h"

namespace rtsim {
namespace {

bool sameBits(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    return a.size() == b.size() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

TEST(GoldenThreads, ImageBitIdenticalFor1And2And8Threads) {
    LoadOptions lo;
    lo.tessellation = 0;
    Scene scene = loadScene("cornell", lo);
    KdTree tree = buildKdTree(scene.triangles);
    Effects effects = analyzeEffects(scene, 5);
    ASSERT_TRUE(effects.shadows && effects.reflection && effects.refraction);
    Camera cam = scene.camera.value_or(frameBounds(scene.bounds(), 64, 64));
    cam.width = 64;
    cam.height = 64;
    GoldenOptions o;
    o.aov = true;
    o.work = true;
    o.tile_size = 8;
    o.threads = 1;
    GoldenImage one = renderGolden(scene, tree, cam, effects, o);
    EXPECT_EQ(one.threads_used, 1);
    EXPECT_GT(one.rays.shadow, 0u);
    EXPECT_GT(one.rays.reflection, 0u);
    EXPECT_GT(one.rays.refraction, 0u);
    for (int threads : {2, 8}) {
        o.threads = threads;
        int progress_calls = 0;
        double last = -1.0;
        o.progress = [&](double f) {
            EXPECT_GE(f, last);
            last = f;
            ++progress_calls;
        };
        GoldenImage img = renderGolden(scene, tree, cam, effects, o);
        EXPECT_EQ(img.threads_used, threads);
        EXPECT_TRUE(sameBits(one.rgb, img.rgb)) << threads << " threads";
        EXPECT_TRUE(sameBits(one.normal, img.normal)) << threads << " threads";
        EXPECT_EQ(one.z, img.z);
        EXPECT_EQ(one.primid, img.primid);
        EXPECT_EQ(one.work, img.work);
        EXPECT_EQ(one.packet_work, img.packet_work);
        EXPECT_EQ(one.rays.total(), img.rays.total());
        EXPECT_EQ(one.rays.shadow, img.rays.shadow);
        EXPECT_EQ(one.counters.intersection_tests, img.counters.intersection_tests);
        EXPECT_EQ(one.counters.traversal_steps, img.counters.traversal_steps);
        EXPECT_GE(progress_calls, 1);
        EXPECT_EQ(last, 1.0);
    }
}

}  // namespace
}  // namespace rtsim
