// Placing objects (scene/instances.h), the validation that keeps both scene forms' triangle
// ids the same, the kd-tree over boxes and the two-level structure (scene/instanced_tree.h).
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/instanced_tree.h"
#include "scene/instances.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::makeTriangle;

TEST(PlaceObject, CopiesAndInstancesStayAlignedThroughValidation) {
    Scene s;
    SceneObject o;
    o.triangles.push_back(makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
    o.triangles.push_back(makeTriangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0}));  // degenerate: dropped
    o.triangles.push_back(makeTriangle({0, 0, 1}, {1, 0, 1}, {0, 1, 1}));
    s.objects.push_back(o);
    // A loose triangle of no instance, between the instances.
    ASSERT_TRUE(placeObject(s, 0, glm::dmat4(1.0), "a"));
    s.triangles.push_back(makeTriangle({9, 9, 9}, {9, 9, 9}, {9, 9, 9}));  // degenerate, no instance
    s.triangles.push_back(makeTriangle({5, 5, 5}, {6, 5, 5}, {5, 6, 5}));
    ASSERT_TRUE(placeObject(s, 0, glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, 10)), "b"));
    EXPECT_FALSE(placeObject(s, 0, glm::scale(glm::dmat4(1.0), glm::dvec3(1, 1, 0)), "flat"));
    ASSERT_EQ(s.instances.size(), 2u);
    EXPECT_EQ(s.triangles.size(), 3u + 2u + 3u + 3u);
    validateScene(s, "test");
    ASSERT_EQ(s.objects[0].triangles.size(), 2u);
    ASSERT_EQ(s.instances[0].first_triangle, 0u);
    ASSERT_EQ(s.instances[1].first_triangle, 3u);  // 2 copies + the loose one kept
    EXPECT_EQ(s.triangles[2].p[0], glm::vec3(5, 5, 5));
    for (const SceneInstance& in : s.instances)
        for (size_t k = 0; k < 2; ++k)
            for (int c = 0; c < 3; ++c)
                EXPECT_EQ(s.triangles[in.first_triangle + k].p[c],
                          transformPoint(in.to_world, s.objects[0].triangles[k].p[c]));
    // The singular placement is flattened only: its copies are judged on their own (the
    // degenerate one dropped; the triangles at z = 0 and z = 1 both land in z = 0 and keep
    // their area).
    EXPECT_EQ(s.triangles.size(), 3u + 2u + 2u);
    // Idempotent: a second pass changes nothing.
    const Scene before = s;
    validateScene(s, "test");
    EXPECT_EQ(s.triangles.size(), before.triangles.size());
    EXPECT_EQ(s.instances[1].first_triangle, before.instances[1].first_triangle);
}

TEST(PlaceObject, RefusesBadInputWithAClearError) {
    Scene s;
    EXPECT_THROW(placeObject(s, 0, glm::dmat4(1.0), "x"), std::out_of_range);
    s.objects.emplace_back();
    SceneInstance bad;
    bad.object = 3;
    s.instances.push_back(bad);
    try {
        validateScene(s, "scene.gltf");
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("scene.gltf: instances[0]"), std::string::npos)
            << e.what();
    }
}

TEST(KdTreeOverBoxes, EveryBoxIsListedWhereverItReaches) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    std::vector<Aabb> boxes;
    for (int i = 0; i < 300; ++i) {
        Aabb b;
        const glm::vec3 c(u(rng), u(rng), u(rng));
        b.extend(c);
        b.extend(c + glm::abs(glm::vec3(u(rng), u(rng), u(rng))) * 0.1f);
        boxes.push_back(b);
    }
    boxes.push_back(Aabb{});  // empty: left out
    const KdTree t = buildKdTreeOverBoxes(boxes);
    EXPECT_EQ(validateKdTree(t, boxes.size()) > 0, true);
    EXPECT_GT(t.stats.leaves, 10u);
    // Walk the tree: every box appears in every leaf whose cell it overlaps, and only there.
    struct Item { uint32_t node; Aabb cell; };
    std::vector<Item> stack{{0, t.bounds}};
    std::vector<int> listed(boxes.size(), 0);
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        const KdNode& n = t.nodes[it.node];
        if (n.isLeaf()) {
            for (uint32_t k = 0; k < n.triangleCount(); ++k) ++listed[t.tri_ids[n.firstTriangle() + k]];
            for (size_t b = 0; b + 1 < boxes.size(); ++b) {
                bool overlaps = true;
                for (int a = 0; a < 3; ++a)
                    overlaps &= boxes[b].lo[a] < it.cell.hi[a] && boxes[b].hi[a] > it.cell.lo[a];
                if (!overlaps) continue;
                bool found = false;
                for (uint32_t k = 0; k < n.triangleCount(); ++k)
                    found |= t.tri_ids[n.firstTriangle() + k] == b;
                EXPECT_TRUE(found) << "box " << b << " missing from a leaf it overlaps";
            }
            continue;
        }
        Aabb l = it.cell, r = it.cell;
        l.hi[n.axis()] = n.split();
        r.lo[n.axis()] = n.split();
        stack.push_back({n.leftChild(), l});
        stack.push_back({n.leftChild() + 1, r});
    }
    EXPECT_EQ(listed.back(), 0);
    for (size_t b = 0; b + 1 < boxes.size(); ++b) EXPECT_GT(listed[b], 0) << b;
}

TEST(InstancedTree, BoundsHoldEveryTransformedTriangleAndIdsMapBack) {
    Scene s = loadScene("sphereflake:1");
    SceneObject o;
    o.triangles = s.triangles;
    s.triangles.clear();
    s.objects.push_back(o);
    glm::dmat4 far = glm::translate(glm::dmat4(1.0), glm::dvec3(1e5, -3e4, 7.0));
    far = glm::rotate(far, 0.7, glm::dvec3(0.2, 1.0, 0.1));
    placeObject(s, 0, glm::dmat4(1.0), "origin");
    placeObject(s, 0, far, "far");
    placeObject(s, 0, glm::scale(glm::dmat4(1.0), glm::dvec3(-1, 1e-6, 2)), "mirrored, thin");
    validateScene(s, "test");
    const InstancedTree it = buildInstancedTree(s);
    ASSERT_EQ(it.instances.size(), 3u);
    ASSERT_EQ(it.objects.size(), 1u);
    for (uint32_t i = 0; i < it.instances.size(); ++i) {
        const SceneInstance& in = it.instances[i];
        for (size_t k = 0; k < s.objects[0].triangles.size(); ++k) {
            const uint32_t prim = in.first_triangle + uint32_t(k);
            EXPECT_EQ(it.instanceOf(prim), i);
            const Triangle w = it.worldTriangle(prim);
            for (const glm::vec3& p : w.p)
                for (int a = 0; a < 3; ++a) {
                    EXPECT_GE(p[a], it.instance_bounds[i].lo[a]) << in.name;
                    EXPECT_LE(p[a], it.instance_bounds[i].hi[a]) << in.name;
                }
        }
    }
    // A scene without instances is one identity instance of itself.
    const Scene flat = loadScene("cornell");
    const InstancedTree one = buildInstancedTree(flat);
    ASSERT_EQ(one.instances.size(), 1u);
    EXPECT_TRUE(one.instances[0].identity);
    EXPECT_EQ(kdTreeDigest(one.objects[0]), kdTreeDigest(buildKdTree(flat.triangles)));
}

}  // namespace
}  // namespace rtsim
