#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "support/loader_test_util.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::loadError;
using test::testData;

void expectVec(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, tol) << "x";
    EXPECT_NEAR(a.y, b.y, tol) << "y";
    EXPECT_NEAR(a.z, b.z, tol) << "z";
}

bool hasVertex(const Scene& s, const glm::vec3& p) {
    for (const Triangle& t : s.triangles)
        for (const glm::vec3& q : t.p)
            if (glm::length(q - p) < 1e-5f) return true;
    return false;
}

TEST(LoaderGltf, BoxHasTwelveTrianglesAndItsMaterial) {
    Scene s = loadScene(test::sharedScene("gltf/Box.gltf"));
    EXPECT_EQ(s.triangles.size(), 12u);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_NEAR(s.materials[0].diffuse.x, 0.8f, 1e-6f);
    EXPECT_EQ(s.materials[0].diffuse.y, 0.0f);
    // Defaults metallic 1, roughness 1: no mirror, no highlight colour.
    EXPECT_EQ(s.materials[0].reflectivity, 0.0f);
    EXPECT_EQ(s.materials[0].shininess, 1.0f);
    // The node matrix rotates the Y-up box to Z-up... and it stays a unit cube.
    glm::vec3 e = s.bounds().extent();
    expectVec(e, glm::vec3(1.0f));
    for (const Triangle& t : s.triangles)
        for (const glm::vec3& n : t.n) EXPECT_GT(glm::dot(n, faceNormal(t)), 0.99f);
}

TEST(LoaderGltf, SparseAccessorDisplacesVertices) {
    Scene s = loadScene(test::sharedScene("gltf/SimpleSparseAccessor.gltf"));
    EXPECT_EQ(s.triangles.size(), 12u);
    // Sparse values replace vertices 8, 10 and 12 by (1,2,0), (3,3,0), (5,4,0).
    EXPECT_TRUE(hasVertex(s, {1, 2, 0}));
    EXPECT_TRUE(hasVertex(s, {3, 3, 0}));
    EXPECT_TRUE(hasVertex(s, {5, 4, 0}));
    EXPECT_FALSE(hasVertex(s, {1, 1, 0}));  // the replaced originals
    EXPECT_FALSE(hasVertex(s, {3, 1, 0}));
    EXPECT_FLOAT_EQ(s.bounds().hi.y, 4.0f);
}

TEST(LoaderGltf, TexturedBoxDecodesItsImage) {
    Scene s = loadScene(test::sharedScene("gltf/BoxTextured.gltf"));
    EXPECT_EQ(s.triangles.size(), 12u);
    ASSERT_EQ(s.textures.size(), 1u);
    ASSERT_EQ(s.materials[0].diffuse_texture, 0);
    const Texture& t = s.textures[0];
    EXPECT_GT(t.width, 0);
    EXPECT_EQ(t.rgba8.size(), size_t(t.width) * size_t(t.height) * 4);
}

TEST(LoaderGltf, SimpleMeshesInstancesOneMeshTwice) {
    Scene s = loadScene(test::sharedScene("gltf/SimpleMeshes.gltf"));
    EXPECT_EQ(s.triangles.size(), 2u);
    ASSERT_EQ(s.materials.size(), 1u);                    // the glTF default material
    EXPECT_NE(s.triangles[0].p[0], s.triangles[1].p[0]);  // the second node is translated
}

TEST(LoaderGltf, FeaturesFile) {
    Scene s = loadScene(testData("gltf_features.gltf"));
    // Quads (ubyte and uint indices), the lone triangle and a quad under a mirroring node;
    // the LINES primitive is skipped with a warning naming its mesh.
    EXPECT_EQ(s.triangles.size(), 7u);
    EXPECT_EQ(s.stats.primitives_skipped, 1u);
    bool warned = false;
    for (const std::string& w : s.warnings)
        warned |= w.find("meshes[0]") != std::string::npos &&
                  w.find("quads") != std::string::npos && w.find("LINES") != std::string::npos;
    EXPECT_TRUE(warned);
    // TRS: scale 2, 90 degrees about Z, translate (10, 0, 0): quad corner (1,0,0) -> (10,2,0).
    EXPECT_TRUE(hasVertex(s, {10, 2, 0}));
    EXPECT_TRUE(hasVertex(s, {8, 2, 0}));  // (1,1,0)
    // The child with matrix diag(-1,1,1): (1,0,0) -> (10,-2,0); winding flipped back.
    EXPECT_TRUE(hasVertex(s, {10, -2, 0}));
    for (const Triangle& t : s.triangles) {
        EXPECT_GT(faceNormal(t).z, 0.99f);
        for (const glm::vec3& n : t.n) expectVec(n, {0, 0, 1});
    }
    // Normalized ushort UVs on the first (textured) primitive.
    const Triangle& q = s.triangles[0];
    EXPECT_EQ(q.material, 0u);
    EXPECT_EQ(q.uv[1], glm::vec2(1, 0));
    EXPECT_EQ(q.uv[2], glm::vec2(1, 1));

    ASSERT_EQ(s.materials.size(), 2u);  // "fancy" and the default for primitives without one
    const Material& m = s.materials[0];
    EXPECT_EQ(m.name, "fancy");
    expectVec(m.diffuse, {0.5f, 0.25f, 1.0f});
    EXPECT_FLOAT_EQ(m.reflectivity, 0.25f);
    expectVec(m.specular, {0.135f, 0.0725f, 0.26f});
    EXPECT_NEAR(m.shininess, 30.0f, 1e-3f);  // alpha = 0.25
    expectVec(m.emission, {2.0f, 1.0f, 0.0f});
    EXPECT_FLOAT_EQ(m.transmission, 0.8f);
    EXPECT_FLOAT_EQ(m.ior, 1.3f);
    ASSERT_EQ(m.diffuse_texture, 0);
    const Texture& tex = s.textures[0];
    ASSERT_EQ(tex.width, 2);
    ASSERT_EQ(tex.height, 2);
    EXPECT_EQ(tex.rgba8, (std::vector<uint8_t>{255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255,
                                               255, 255, 255}));

    ASSERT_TRUE(s.camera.has_value());
    expectVec(s.camera->from, {10, 0, 10});
    expectVec(s.camera->at, {10, 0, 9});
    expectVec(glm::normalize(s.camera->up), {-1, 0, 0});
    EXPECT_NEAR(s.camera->fov_y_deg, 0.8f * 180.0f / float(M_PI), 1e-4f);
    EXPECT_EQ(s.camera->width, 768);
    EXPECT_EQ(s.camera->height, 512);

    ASSERT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    expectVec(s.lights[0].position, {0, 103, 0});
    expectVec(s.lights[0].intensity, {4, 2, 1});
    EXPECT_TRUE(s.lights[0].inverse_square);
    EXPECT_EQ(s.lights[1].type, LightType::Spot);
    expectVec(s.lights[1].direction, {0, -1, 0});
    EXPECT_NEAR(s.lights[1].inner_cone_cos, std::cos(0.3f), 1e-6f);
    EXPECT_NEAR(s.lights[1].outer_cone_cos, std::cos(0.6f), 1e-6f);
    EXPECT_EQ(s.lights[2].type, LightType::Directional);
    expectVec(s.lights[2].direction, {0, 0, -1});
    expectVec(s.lights[2].intensity, {3, 3, 3});
}

TEST(LoaderGltf, NormalsFollowTheInverseTranspose) {
    Scene s = loadScene(testData("gltf_nonuniform.gltf"));
    ASSERT_EQ(s.triangles.size(), 1u);
    glm::vec3 expected = glm::normalize(glm::vec3(0.5f, 1.0f, 0.0f));
    expectVec(faceNormal(s.triangles[0]), expected);  // the plane x / 2 + y = 1
    for (const glm::vec3& n : s.triangles[0].n) expectVec(n, expected);
}

TEST(LoaderGltf, CameraIndexOption) {
    LoadOptions o;
    o.camera_index = 0;
    EXPECT_TRUE(loadScene(testData("gltf_features.gltf"), o).camera.has_value());
    o.camera_index = 1;
    std::string e = loadError(testData("gltf_features.gltf"), o);
    EXPECT_NE(e.find("camera index 1 out of range (1 perspective cameras)"), std::string::npos)
        << e;
}

TEST(LoaderGltf, ExternalBufferAndGlb) {
    Scene ext = loadScene(testData("gltf_external.gltf"));
    EXPECT_EQ(ext.triangles.size(), 1u);
    Scene glb = loadScene(testData("gltf_triangle.glb"));
    ASSERT_EQ(glb.triangles.size(), 1u);
    EXPECT_EQ(glb.triangles[0].p[1], glm::vec3(2, 0, 0));
    EXPECT_EQ(glb.triangles[0].n[0], glm::vec3(0, 0, 1));  // flat normal computed
}

TEST(LoaderGltf, MalformedFilesNameFileAndPath) {
    std::string e = loadError(testData("gltf_bad_index.gltf"));
    EXPECT_NE(e.find("gltf_bad_index.gltf: accessors[1]: index 99 out of range (3 vertices)"),
              std::string::npos)
        << e;
    e = loadError(testData("gltf_nan.gltf"));
    EXPECT_NE(e.find("gltf_nan.gltf: accessors[0]: non-finite"), std::string::npos) << e;
    e = loadError(testData("gltf_short_view.gltf"));
    EXPECT_NE(e.find("gltf_short_view.gltf: accessors[0]:"), std::string::npos) << e;
    EXPECT_NE(e.find("bufferViews[0]"), std::string::npos) << e;
    e = loadError(testData("gltf_truncated.glb"));
    EXPECT_NE(e.find("gltf_truncated.glb:"), std::string::npos) << e;
}

TEST(LoaderGltf, OrientationTestLoadsEveryArrow) {
    Scene s = loadScene(test::sharedScene("gltf/OrientationTest.gltf"));
    EXPECT_EQ(s.triangles.size(), 524u);
    // Each arrow material (MatX1 ... MatZ2: quaternion- and matrix-rotated arrows) is used.
    for (const char* name : {"MatX1", "MatX2", "MatY1", "MatY2", "MatZ1", "MatZ2"}) {
        int count = 0;
        for (const Triangle& t : s.triangles) count += s.materials[t.material].name == name;
        EXPECT_GT(count, 0) << name;
    }
}

/// A glTF with one triangle mesh (positions (0,0,0), (1,0,0), (0,1,0)) and the given
/// "nodes" and "scenes" JSON, written to a temporary file.
std::string gltfWithNodes(const std::string& tag, const std::string& nodes, const std::string& scenes) {
    const std::string path = test::makeTempDir(tag) + "/nodes.gltf";
    std::ofstream(path) << R"({"asset": {"version": "2.0"},
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "nodes": )" << nodes << R"(, "scenes": )" << scenes << R"(, "scene": 0})";
    return path;
}

// A legal chain of 200,000 nodes (each translating by 1e-5 in x) is loaded, not mistaken
// for a cycle: the traversal keeps its own stack.
TEST(LoaderGltf, DeepLegalChainLoads) {
    const int n = 200000;
    std::string nodes = "[";
    for (int i = 0; i < n; ++i) {
        nodes += i + 1 < n ? "{\"children\": [" + std::to_string(i + 1) + "], \"translation\": [1e-5, 0, 0]}"
                           : "{\"mesh\": 0}";
        nodes += i + 1 < n ? "," : "]";
    }
    const Scene s = loadScene(gltfWithNodes("gltf_chain", nodes, "[{\"nodes\": [0]}]"));
    ASSERT_EQ(s.triangles.size(), 1u);
    EXPECT_NEAR(s.triangles[0].p[0].x, (n - 1) * 1e-5, 1e-3);
}

// A very wide node (50,000 children, each instancing the mesh) and a scene without nodes.
TEST(LoaderGltf, WideNodesAndEmptyScenes) {
    const int n = 50000;
    std::string nodes = "[{\"children\": [";
    for (int i = 1; i <= n; ++i) nodes += std::to_string(i) + (i < n ? "," : "]}");
    for (int i = 1; i <= n; ++i) nodes += ",{\"mesh\": 0, \"translation\": [" + std::to_string(i) + ", 0, 0]}";
    nodes += "]";
    const Scene wide = loadScene(gltfWithNodes("gltf_wide", nodes, "[{\"nodes\": [0]}]"));
    EXPECT_EQ(wide.triangles.size(), size_t(n));
    // A scene that lists no node is empty, not an error (the kd-tree and the tracers take it).
    const Scene empty = loadScene(gltfWithNodes("gltf_empty", "[{\"mesh\": 0}]", "[{\"nodes\": []}]"));
    EXPECT_TRUE(empty.triangles.empty());
}

// The glTF rules the hierarchy breaks are named: a node with two parents, and a real cycle.
TEST(LoaderGltf, HierarchyRulesAreNamed) {
    std::string e = loadError(gltfWithNodes(
        "gltf_two_parents", R"([{"children": [2]}, {"children": [2]}, {"mesh": 0}])",
        R"([{"nodes": [0, 1]}])"));
    EXPECT_NE(e.find("nodes[2]: the node has two parents (nodes[0] and nodes[1]); glTF requires the "
                     "node hierarchy to be disjoint strict trees"),
              std::string::npos)
        << e;
    e = loadError(gltfWithNodes("gltf_cycle", R"([{"children": [1]}, {"children": [2]}, {"children": [1], "mesh": 0}])",
                                R"([{"nodes": [0]}])"));
    // nodes[1] has parents 0 and 2: the two-parent rule catches it first.
    EXPECT_NE(e.find("two parents"), std::string::npos) << e;
    e = loadError(gltfWithNodes("gltf_loop", R"([{"children": [1], "mesh": 0}, {"children": [0]}])",
                                R"([{"nodes": [0]}])"));
    EXPECT_NE(e.find("the node hierarchy has a cycle"), std::string::npos) << e;
    e = loadError(gltfWithNodes("gltf_child_range", R"([{"children": [7], "mesh": 0}])", R"([{"nodes": [0]}])"));
    EXPECT_NE(e.find("nodes[0].children[0]: node 7 out of range (1 nodes)"), std::string::npos) << e;
}

}  // namespace
}  // namespace rtsim

namespace rtsim {
namespace {

// The two-level form: a mesh used by several nodes is one object; each node an instance with
// its transform and inverse; the flattened triangles are the instances' copies in node order.
TEST(LoaderGltfInstances, SharedMeshIsOneObjectWithOneInstancePerNode) {
    const Scene s = loadScene(gltfWithNodes(
        "gltf_instances",
        R"([{"mesh": 0}, {"mesh": 0, "translation": [5, 0, 0]},
            {"mesh": 0, "scale": [-1, 1, 1]}, {"mesh": 0, "scale": [1, 0, 1]}])",
        R"([{"nodes": [0, 1, 2, 3]}])"));
    ASSERT_EQ(s.objects.size(), 1u);
    ASSERT_EQ(s.objects[0].triangles.size(), 1u);
    // The singular node (scale 0 in y) is flattened only (as before: its copy is degenerate
    // and dropped), with a warning.
    ASSERT_EQ(s.instances.size(), 3u);
    EXPECT_EQ(s.stats.singular_instances, 1u);
    bool warned = false;
    for (const std::string& w : s.warnings) warned |= w.find("nodes[3]: singular") != std::string::npos;
    EXPECT_TRUE(warned);
    ASSERT_EQ(s.triangles.size(), 3u);
    EXPECT_TRUE(s.instances[0].identity);
    EXPECT_FALSE(s.instances[1].identity);
    EXPECT_EQ(s.instances[1].to_world.m[0][3], 5.0f);
    EXPECT_EQ(s.instances[1].to_object.m[0][3], -5.0f);
    EXPECT_TRUE(s.instances[2].mirrored);
    for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(s.instances[i].first_triangle, i);
    // Copies: instance 1 moved by 5 in x; instance 2 mirrored, corners 1 and 2 swapped.
    expectVec(s.triangles[1].p[1], glm::vec3(6, 0, 0));
    expectVec(s.triangles[2].p[1], glm::vec3(0, 1, 0));
    expectVec(s.triangles[2].p[2], glm::vec3(-1, 0, 0));
    expectVec(s.objects[0].triangles[0].p[1], glm::vec3(1, 0, 0));
}

// The shared scenes: SimpleMeshes instances one mesh twice; OrientationTest places 13 meshes
// by rotations; every flattened copy is its object's triangles through the float transform
// (within rounding: the loader flattens in double).
TEST(LoaderGltfInstances, SharedScenesFlattenToTheirInstances) {
    for (const char* name : {"gltf/SimpleMeshes.gltf", "gltf/OrientationTest.gltf", "gltf/Box.gltf",
                             "gltf/BoxTextured.gltf"}) {
        const Scene s = loadScene(test::sharedScene(name));
        ASSERT_FALSE(s.instances.empty()) << name;
        size_t copies = 0;
        for (const SceneInstance& in : s.instances) {
            const SceneObject& o = s.objects[in.object];
            ASSERT_EQ(in.first_triangle, copies) << name;
            for (size_t k = 0; k < o.triangles.size(); ++k) {
                const Triangle& flat = s.triangles[in.first_triangle + k];
                for (int c = 0; c < 3; ++c) {
                    const int from = in.mirrored ? (c == 0 ? 0 : 3 - c) : c;
                    const glm::vec3 w = transformPoint(in.to_world, o.triangles[k].p[from]);
                    EXPECT_LT(glm::length(w - flat.p[c]), 1e-5f * (1.0f + glm::length(w)))
                        << name << " " << in.name;
                }
            }
            copies += o.triangles.size();
        }
        EXPECT_EQ(copies, s.triangles.size()) << name;
    }
    const Scene simple = loadScene(test::sharedScene("gltf/SimpleMeshes.gltf"));
    EXPECT_EQ(simple.objects.size(), 1u);
    EXPECT_EQ(simple.instances.size(), 2u);
}

}  // namespace
}  // namespace rtsim
