#include <gtest/gtest.h>

#include "support/loader_test_util.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::loadError;
using test::testData;

const Material* findMaterial(const Scene& s, const std::string& name) {
    for (const Material& m : s.materials)
        if (m.name == name) return &m;
    return nullptr;
}

TEST(LoaderObj, CornellBox) {
    Scene s = loadScene(test::sharedScene("obj/cornell_box.obj"));
    // 17 quads (the light and front wall faces are commented out in the file).
    EXPECT_EQ(s.triangles.size(), 34u);
    EXPECT_EQ(s.stats.degenerate_dropped, 0u);
    EXPECT_EQ(s.stats.polygons, 17u);
    ASSERT_EQ(s.materials.size(), 5u);
    const Material* light = findMaterial(s, "light");
    ASSERT_NE(light, nullptr);
    EXPECT_EQ(light->emission, glm::vec3(20.0f));  // Ka 20 20 20
    const Material* red = findMaterial(s, "red");
    ASSERT_NE(red, nullptr);
    EXPECT_EQ(red->diffuse, glm::vec3(1, 0, 0));
    EXPECT_EQ(red->emission, glm::vec3(0.0f));
    EXPECT_FALSE(s.camera.has_value());
    Aabb b = s.bounds();
    EXPECT_FLOAT_EQ(b.hi.x, 556.0f);
    EXPECT_FLOAT_EQ(b.hi.y, 548.8f);
}

TEST(LoaderObj, IndexFormsMaterialsAndConcaveFaces) {
    Scene s = loadScene(testData("obj_features.obj"));
    EXPECT_EQ(s.triangles.size(), 6u);
    EXPECT_EQ(s.stats.degenerate_dropped, 1u);  // the collinear face
    EXPECT_EQ(s.stats.polygons, 1u);
    ASSERT_EQ(s.materials.size(), 3u);
    const Material& emitter = s.materials[0];
    EXPECT_EQ(emitter.name, "emitter");
    EXPECT_EQ(emitter.emission, glm::vec3(20, 10, 5));
    const Material& glass = s.materials[1];
    EXPECT_EQ(glass.specular, glm::vec3(0.9f, 0.7f, 0.5f));
    EXPECT_FLOAT_EQ(glass.shininess, 50.0f);
    EXPECT_FLOAT_EQ(glass.ior, 1.45f);
    EXPECT_FLOAT_EQ(glass.transmission, 0.75f);  // d 0.25
    EXPECT_FLOAT_EQ(glass.reflectivity, 0.9f);   // illum 5: max of Ks
    EXPECT_EQ(glass.emission, glm::vec3(0.5f, 0, 0));
    const Material& tex = s.materials[2];
    EXPECT_FLOAT_EQ(tex.transmission, 0.3f);  // Tr
    ASSERT_EQ(tex.diffuse_texture, 0);
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2);
    EXPECT_EQ(s.textures[0].height, 1);
    EXPECT_EQ(s.textures[0].rgba8, (std::vector<uint8_t>{255, 0, 0, 255, 0, 128, 255, 255}));

    // The concave pentagon (area 10) in 3 triangles of the emitter, all facing +z.
    float area = 0.0f;
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(s.triangles[size_t(i)].material, 0u);
        EXPECT_GT(faceNormal(s.triangles[size_t(i)]).z, 0.99f);
        area += 0.5f * test::doubleArea(s.triangles[size_t(i)]);
    }
    EXPECT_NEAR(area, 10.0f, 1e-5f);
    // Negative indices with UVs (v flipped to the top-left origin), then v//vn and v/vt/vn.
    const Triangle& t = s.triangles[3];
    EXPECT_EQ(t.material, 1u);
    EXPECT_EQ(t.p[1], glm::vec3(4, 0, 0));
    EXPECT_EQ(t.uv[0], glm::vec2(0, 1));
    EXPECT_EQ(t.uv[2], glm::vec2(1, 0));
    EXPECT_EQ(s.triangles[4].n[0], glm::vec3(0, 0, 1));
    EXPECT_EQ(s.triangles[5].uv[1], glm::vec2(1, 1));
}

TEST(LoaderObj, MalformedFilesNameFileAndLine) {
    std::string e = loadError(testData("obj_bad_index.obj"));
    EXPECT_NE(e.find("obj_bad_index.obj:4: vertex index 9 out of range (3 vertices)"),
              std::string::npos)
        << e;
    e = loadError(testData("obj_nan.obj"));
    EXPECT_NE(e.find("obj_nan.obj:2: non-finite"), std::string::npos) << e;
    e = loadError(testData("obj_bad_face.obj"));
    EXPECT_NE(e.find("obj_bad_face.obj:4:"), std::string::npos) << e;
    e = loadError(testData("obj_missing_texture.obj"));
    EXPECT_NE(e.find("obj_missing_texture.mtl:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("does_not_exist.png"), std::string::npos) << e;
}

}  // namespace
}  // namespace rtsim
