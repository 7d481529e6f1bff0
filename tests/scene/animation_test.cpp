// Scenes over time (scene/animation.h): channel sampling (linear, spherical, step, clamped),
// posing a scene (instances and flattened copies placed again, objects kept), the two-level
// structure's top-level update, glTF animations and their errors, and the built-in `orbit`.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/animation.h"
#include "scene/instanced_tree.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

std::string animatedScene() { return std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf"; }

AnimationChannel channel(AnimationPath path, Interpolation in, std::vector<double> times,
                         std::vector<glm::dvec4> values) {
    AnimationChannel c;
    c.path = path;
    c.interpolation = in;
    c.times = std::move(times);
    c.values = std::move(values);
    return c;
}

TEST(Animation, ChannelsInterpolateAndClamp) {
    const AnimationChannel t = channel(AnimationPath::Translation, Interpolation::Linear,
                                       {1.0, 3.0}, {glm::dvec4(0.0), glm::dvec4(2.0, 4.0, -2.0, 0.0)});
    EXPECT_EQ(sampleChannel(t, 0.0), glm::dvec4(0.0));               // before the first key
    EXPECT_EQ(sampleChannel(t, 2.0), glm::dvec4(1.0, 2.0, -1.0, 0.0));
    EXPECT_EQ(sampleChannel(t, 9.0), glm::dvec4(2.0, 4.0, -2.0, 0.0));  // after the last
    const AnimationChannel s = channel(AnimationPath::Scale, Interpolation::Step, {0.0, 1.0, 2.0},
                                       {glm::dvec4(1.0), glm::dvec4(2.0), glm::dvec4(3.0)});
    EXPECT_EQ(sampleChannel(s, 0.999), glm::dvec4(1.0));
    EXPECT_EQ(sampleChannel(s, 1.0), glm::dvec4(2.0));
    EXPECT_EQ(sampleChannel(s, 1.5), glm::dvec4(2.0));
    // Rotation: slerp, along the shorter arc even when the next key is stored negated.
    const double h = std::sqrt(0.5);
    const AnimationChannel r = channel(AnimationPath::Rotation, Interpolation::Linear, {0.0, 1.0},
                                       {glm::dvec4(0, 0, 0, 1), glm::dvec4(0, -h, 0, -h)});
    const glm::dvec4 mid = sampleChannel(r, 0.5);  // a quarter turn's half: 45 degrees about y
    EXPECT_NEAR(mid.y, std::sin(M_PI / 8), 1e-12);
    EXPECT_NEAR(mid.w, std::cos(M_PI / 8), 1e-12);
}

TEST(Animation, GltfChannelsPoseTheInstances) {
    const Scene s = loadScene(animatedScene());
    ASSERT_EQ(s.objects.size(), 2u);       // cube and floor, each stored once
    ASSERT_EQ(s.instances.size(), 5u);     // four cubes and the floor
    ASSERT_EQ(s.animations.size(), 3u);
    EXPECT_DOUBLE_EQ(animationEnd(s), 2.0);
    // Posed at 0 it is the loaded scene (within the rounding of normalised object normals).
    const Scene p0 = poseScene(s, 0.0);
    ASSERT_EQ(p0.triangles.size(), s.triangles.size());
    for (size_t i = 0; i < s.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(p0.triangles[i].p[k], s.triangles[i].p[k]) << i;
    // At 1 s: the spinner has turned 90 degrees about +y (its right cube from +x to -z), the
    // mover is at (0, 1, -1), the pulse has stepped to (1.5, 0.5, 1.5).
    const Scene p1 = poseScene(s, 1.0);
    const SceneInstance& right = p1.instances[0];
    EXPECT_NEAR(right.to_world.m[0][3], 0.0f, 1e-6f);
    EXPECT_NEAR(right.to_world.m[2][3], -2.5f, 1e-6f);
    EXPECT_EQ(p1.instances[2].to_world.m[1][3], 1.0f);
    EXPECT_EQ(p1.instances[2].to_world.m[2][3], -1.0f);
    EXPECT_EQ(p1.instances[3].to_world.m[0][0], 1.5f);
    EXPECT_EQ(p1.instances[3].to_world.m[1][1], 0.5f);
    EXPECT_TRUE(p1.instances[1].mirrored);
    EXPECT_EQ(poseScene(s, 1.999).instances[3].to_world.m[1][1], 0.5f);  // step: held
    EXPECT_EQ(poseScene(s, 2.0).instances[3].to_world.m[1][1], 1.0f);
    // Each instance's flattened copy is its object through its new transform.
    for (const SceneInstance& in : p1.instances)
        for (size_t k = 0; k < p1.objects[in.object].triangles.size(); ++k) {
            const Triangle& o = p1.objects[in.object].triangles[k];
            const Triangle& f = p1.triangles[in.first_triangle + k];
            const int c1 = in.mirrored ? 2 : 1;
            EXPECT_LT(glm::length(f.p[c1] - transformPoint(in.to_world, o.p[1])), 1e-5f);
        }
}

TEST(Animation, TheTopLevelIsRebuiltAndTheObjectsKept) {
    const Scene s = loadScene(animatedScene());
    InstancedTree it = buildInstancedTree(s);
    const uint64_t cube_tree = kdTreeDigest(it.objects[0]);
    for (double t : {0.25, 1.0, 1.7}) {
        const Scene p = poseScene(s, t);
        const double seconds = updateInstances(it, p);
        EXPECT_GE(seconds, 0.0);
        EXPECT_EQ(kdTreeDigest(it.objects[0]), cube_tree);
        const InstancedTree fresh = buildInstancedTree(p);
        EXPECT_EQ(kdTreeDigest(it.top), kdTreeDigest(fresh.top)) << t;
        EXPECT_EQ(it.instances[2].to_world, p.instances[2].to_world);
    }
    Scene other = loadScene("cornell");
    EXPECT_THROW(updateInstances(it, other), std::invalid_argument);
}

/// The animated test scene with `edit` applied to its JSON, written to a temporary file.
template <class Edit>
std::string editedScene(const std::string& tag, Edit edit) {
    nlohmann::json j = nlohmann::json::parse(test::readText(animatedScene()));
    edit(j);
    const std::string path = test::makeTempDir(tag) + "/edited.gltf";
    std::ofstream(path) << j.dump();
    return path;
}

std::string loadErrorOf(const std::string& path) {
    try {
        loadScene(path);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

TEST(Animation, GltfAnimationErrorsNameTheirPlace) {
    EXPECT_NE(loadErrorOf(editedScene("anim_cubic", [](nlohmann::json& j) {
                  j["animations"][0]["samplers"][1]["interpolation"] = "CUBICSPLINE";
              })).find("animations[0].samplers[1].interpolation: CUBICSPLINE is not supported"),
              std::string::npos);
    EXPECT_NE(loadErrorOf(editedScene("anim_matrix", [](nlohmann::json& j) {
                  j["nodes"][3].erase("translation");
                  j["nodes"][3]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
              })).find("animations[0].channels[1]: animates nodes[3], which has a matrix"),
              std::string::npos);
    EXPECT_NE(loadErrorOf(editedScene("anim_path", [](nlohmann::json& j) {
                  j["animations"][0]["channels"][0]["target"]["path"] = "colour";
              })).find("channels[0].target.path: 'colour'"),
              std::string::npos);
    EXPECT_NE(loadErrorOf(editedScene("anim_node", [](nlohmann::json& j) {
                  j["animations"][0]["channels"][0]["target"]["node"] = 99;
              })).find("target.node: node 99 out of range"),
              std::string::npos);
    // Morph-target weights are skipped with a warning, not refused.
    const Scene w = loadScene(editedScene("anim_weights", [](nlohmann::json& j) {
        j["animations"][0]["channels"][2]["target"]["path"] = "weights";
    }));
    EXPECT_EQ(w.animations.size(), 2u);
    bool warned = false;
    for (const std::string& m : w.warnings) warned |= m.find("weights are not supported") != std::string::npos;
    EXPECT_TRUE(warned);
}

TEST(Animation, BuiltinOrbitIsDynamic) {
    const Scene s = loadScene("orbit");
    EXPECT_EQ(s.objects.size(), 3u);
    EXPECT_EQ(s.instances.size(), 10u);  // floor, planet, 8 moons of one object
    EXPECT_GT(s.animations.size(), 8u);
    const Scene later = poseScene(s, 1.0);
    EXPECT_EQ(later.triangles.size(), s.triangles.size());
    EXPECT_NE(later.instances[2].to_world, s.instances[2].to_world);  // the moons have moved
    EXPECT_EQ(loadScene("orbit:1").instances.size(), 3u);
    EXPECT_THROW(loadScene("orbit:0"), SceneError);
    EXPECT_THROW(loadScene("orbit:1001"), SceneError);
}

}  // namespace
}  // namespace rtsim
