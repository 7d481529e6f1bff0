#include <gtest/gtest.h>

#include "support/loader_test_util.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"

namespace rtsim {
namespace {

using test::loadError;

TEST(LoaderBuiltin, NamesAndDispatch) {
    EXPECT_EQ(builtinSceneNames(), (std::vector<std::string>{"cornell", "sphereflake", "terrain", "orbit"}));
    EXPECT_TRUE(isBuiltinScene("cornell"));
    EXPECT_TRUE(isBuiltinScene("terrain:708"));
    EXPECT_TRUE(isBuiltinScene("orbit:12"));
    EXPECT_FALSE(isBuiltinScene("cornell.obj"));
    EXPECT_STREQ(kDefaultScene, "cornell");
    EXPECT_NE(loadError("terrain:abc").find("terrain:abc"), std::string::npos);
    EXPECT_NE(loadError("sphereflake:9").find("out of range"), std::string::npos);
    EXPECT_NE(loadError("cornell:3").find("no size"), std::string::npos);
}

TEST(LoaderBuiltin, CornellBox) {
    Scene s = loadScene("cornell");
    EXPECT_EQ(s.source, "builtin:cornell");
    EXPECT_EQ(s.triangles.size(), 12u + 2u * 5120u);
    EXPECT_EQ(s.stats.degenerate_dropped, 0u);
    ASSERT_TRUE(s.camera.has_value());
    EXPECT_EQ(s.camera->from, glm::vec3(278, 273, -800));
    EXPECT_EQ(s.camera->at, glm::vec3(278, 273, 0));
    EXPECT_FLOAT_EQ(s.camera->fov_y_deg, 39.3f);
    EXPECT_EQ(s.camera->width, 512);
    EXPECT_EQ(s.camera->height, 512);
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& l = s.lights[0];
    EXPECT_TRUE(l.inverse_square);
    EXPECT_LT(l.position.y, 548.8f);
    // Radiance from the white floor below the light: albedo * I / d^2 ~ 0.5.
    float radiance = 0.73f * l.intensity.x / (l.position.y * l.position.y);
    EXPECT_NEAR(radiance, 0.5f, 0.05f);
    bool mirror = false, glass = false, red = false, green = false;
    for (const Material& m : s.materials) {
        mirror |= m.reflectivity >= 0.85f && m.transmission == 0.0f;
        glass |= m.transmission >= 0.9f && m.ior == 1.5f;
        red |= m.diffuse.r > 0.5f && m.diffuse.g < 0.1f;
        green |= m.diffuse.g > 0.4f && m.diffuse.r < 0.2f;
    }
    EXPECT_TRUE(mirror && glass && red && green);
    // Red wall on the left of the image: the camera's right vector points to -x.
    CameraBasis b = makeCameraBasis(*s.camera);
    EXPECT_LT(b.r.x, -0.99f);
}

TEST(LoaderBuiltin, SizeParameterScalesTriangles) {
    LoadOptions o;
    EXPECT_EQ(loadScene("terrain:8").triangles.size(), 128u);
    EXPECT_EQ(loadScene("terrain:32").triangles.size(), 2048u);
    o.builtin_size = 16;
    EXPECT_EQ(loadScene("terrain", o).triangles.size(), 512u);
    EXPECT_EQ(loadScene("terrain:4", o).triangles.size(), 32u);  // the name's size wins
    EXPECT_EQ(loadScene("sphereflake:0").triangles.size(), 2u + 80u);
    EXPECT_EQ(loadScene("sphereflake:1").triangles.size(), 2u + 10u * 80u);
    Scene flake = loadScene("sphereflake:2");
    EXPECT_EQ(flake.triangles.size(), 2u + 91u * 80u);
    EXPECT_EQ(flake.stats.spheres, 91u);
    EXPECT_EQ(flake.stats.degenerate_dropped, 0u);
    o = LoadOptions();
    o.tessellation = 0;
    EXPECT_EQ(loadScene("sphereflake:2", o).triangles.size(), 2u + 91u * 20u);
}

TEST(LoaderBuiltin, DefaultsAndDeterminism) {
    Scene flake = loadScene("sphereflake");
    EXPECT_EQ(flake.triangles.size(), 2u + 820u * 80u);
    EXPECT_EQ(flake.lights.size(), 3u);
    Scene t1 = loadScene("terrain");
    EXPECT_EQ(t1.triangles.size(), 2u * 256u * 256u);
    Scene t2 = loadScene("terrain");
    ASSERT_EQ(t1.triangles.size(), t2.triangles.size());
    EXPECT_EQ(t1.triangles[1000].p[2], t2.triangles[1000].p[2]);
    ASSERT_TRUE(t1.camera.has_value());
    EXPECT_EQ(t1.lights.size(), 1u);
    glm::vec3 e = t1.bounds().extent();
    EXPECT_GT(e.z, 0.05f);  // not flat
    EXPECT_LT(e.z, 1.0f);
}

TEST(LongLoaderBuiltin, MillionsOfTriangles) {
    Scene t = loadScene("terrain:708");
    EXPECT_EQ(t.triangles.size(), 1002528u);
    LoadOptions coarse;
    coarse.tessellation = 0;
    Scene f = loadScene("sphereflake:5", coarse);
    EXPECT_EQ(f.triangles.size(), 2u + 66430u * 20u);
}

}  // namespace
}  // namespace rtsim
