#include <cmath>

#include <gtest/gtest.h>

#include "support/loader_test_util.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::loadError;
using test::testData;

TEST(LoaderNff, EveryEntityOfTheSmallFile) {
    Scene s = loadScene(testData("nff_small.nff"));
    EXPECT_EQ(s.name, "nff_small");
    EXPECT_EQ(s.background, glm::vec3(0.1f, 0.2f, 0.3f));
    // 80 (sphere) + 2 * 32 (cones) + 3 (concave pentagon) + 1 (patch); the collinear
    // triangle is dropped.
    EXPECT_EQ(s.triangles.size(), 148u);
    EXPECT_EQ(s.stats.degenerate_dropped, 1u);
    EXPECT_EQ(s.stats.spheres, 1u);
    EXPECT_EQ(s.stats.cones, 2u);
    EXPECT_EQ(s.stats.polygons, 3u);
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_FLOAT_EQ(m.diffuse.x, 0.8f);
    EXPECT_FLOAT_EQ(m.diffuse.y, 0.4f);
    EXPECT_FLOAT_EQ(m.diffuse.z, 0.2f);
    EXPECT_FLOAT_EQ(m.specular.x, 0.3f);
    EXPECT_FLOAT_EQ(m.reflectivity, 0.3f);
    EXPECT_FLOAT_EQ(m.shininess, 12.0f);
    EXPECT_FLOAT_EQ(m.transmission, 0.4f);
    EXPECT_FLOAT_EQ(m.ior, 1.33f);
    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_FALSE(s.lights[0].inverse_square);
    EXPECT_NEAR(s.lights[0].intensity.x, 1.0f / std::sqrt(2.0f), 1e-6f);  // no colour given
    EXPECT_EQ(s.lights[1].intensity, glm::vec3(0.5f, 0.25f, 1.0f));
    EXPECT_EQ(s.lights[1].position, glm::vec3(-5, 5, 5));
    ASSERT_TRUE(s.camera.has_value());
    EXPECT_EQ(s.camera->width, 200);
    EXPECT_EQ(s.camera->height, 100);
    EXPECT_EQ(s.camera->from, glm::vec3(0, -5, 1));
    EXPECT_EQ(s.camera->up, glm::vec3(0, 0, 1));
}

TEST(LoaderNff, CameraAngleIsBetweenPixelRowCentres) {
    Scene s = loadScene(testData("nff_small.nff"));
    // tan(fov / 2) = tan(angle / 2) * height / (height - 1) with angle 40, height 100.
    double expected = 2.0 * std::atan(std::tan(20.0 * M_PI / 180.0) * 100.0 / 99.0) * 180.0 / M_PI;
    EXPECT_NEAR(s.camera->fov_y_deg, expected, 1e-4);
    EXPECT_GT(s.camera->fov_y_deg, 40.0f);
    // The rays through the centres of the top and bottom rows are 40 degrees apart.
    CameraBasis b = makeCameraBasis(*s.camera);
    Ray top = primaryRay(b, 100, 0), bottom = primaryRay(b, 100, 99);
    // Column 100 of 200 is half a pixel right of centre: compare the vertical angle only.
    glm::vec3 t = top.dir - glm::dot(top.dir, b.r) * b.r;
    glm::vec3 u = bottom.dir - glm::dot(bottom.dir, b.r) * b.r;
    float angle = std::acos(glm::dot(glm::normalize(t), glm::normalize(u))) * 180.0f / float(M_PI);
    EXPECT_NEAR(angle, 40.0f, 1e-3f);
}

TEST(LoaderNff, PolygonsConesAndPatchesHaveCorrectGeometry) {
    Scene s = loadScene(testData("nff_small.nff"));
    float pentagon_area = 0.0f;
    int inward = 0;
    for (const Triangle& t : s.triangles) {
        glm::vec3 fn = faceNormal(t);
        if (t.p[0].z == 0.0f && t.p[1].z == 0.0f && t.p[2].z == 0.0f && std::fabs(fn.z) > 0.99f) {
            pentagon_area += 0.5f * test::doubleArea(t);
            EXPECT_GT(fn.z, 0.0f);  // counter-clockwise seen from +z
            EXPECT_EQ(t.n[0], glm::vec3(0, 0, 1));
        }
        if (t.p[0].z == 3.0f && t.p[1].z == 3.0f) {
            for (const glm::vec3& n : t.n) EXPECT_EQ(n, glm::vec3(0, 0, 1));  // the zero one filled
        }
        // The cylinder with negative radii (axis x = 2, y = 0): normals point to the axis.
        glm::vec3 c = (t.p[0] + t.p[1] + t.p[2]) / 3.0f;
        if (std::fabs(c.x - 2.0f) < 0.25f && std::fabs(c.y) < 0.25f && c.z > 0 && c.z < 1) {
            glm::vec3 radial = glm::normalize(glm::vec3(c.x - 2.0f, c.y, 0.0f));
            if (glm::dot(fn, radial) < 0.0f && glm::dot(t.n[0], radial) < 0.0f) ++inward;
        }
    }
    EXPECT_NEAR(pentagon_area, 3.0f, 1e-5f);  // concave: the fan would give more
    EXPECT_EQ(inward, 32);
}

TEST(LoaderNff, TessellationScalesSpheresAndCones) {
    LoadOptions o;
    o.tessellation = 0;
    Scene s0 = loadScene(testData("nff_small.nff"), o);
    o.tessellation = 2;
    Scene s2 = loadScene(testData("nff_small.nff"), o);
    EXPECT_EQ(s0.triangles.size(), 20u + 16u + 16u + 4u);
    EXPECT_EQ(s2.triangles.size(), 320u + 64u + 64u + 4u);
    o.tessellation = 99;
    EXPECT_NE(loadError(testData("nff_small.nff"), o).find("tessellation"), std::string::npos);
}

TEST(LoaderNff, MalformedFilesNameFileAndLine) {
    std::string e = loadError(testData("nff_truncated.nff"));
    EXPECT_NE(e.find("nff_truncated.nff:"), std::string::npos) << e;
    EXPECT_NE(e.find("end of file"), std::string::npos) << e;
    e = loadError(testData("nff_nan.nff"));
    EXPECT_NE(e.find("nff_nan.nff:11:"), std::string::npos) << e;
    EXPECT_NE(e.find("non-finite"), std::string::npos) << e;
    e = loadError(testData("nff_bad_count.nff"));
    EXPECT_NE(e.find("nff_bad_count.nff:9:"), std::string::npos) << e;
    e = loadError(testData("nff_unknown.nff"));
    EXPECT_NE(e.find("nff_unknown.nff:8: unknown entity 'q'"), std::string::npos) << e;
}

TEST(LoaderNff, SharedScenesHaveTheExpectedCounts) {
    // At the default tessellation (1): spheres 80 triangles, cones 32.
    Scene tetra = loadScene(test::sharedScene("nff/tetra.nff"));
    EXPECT_EQ(tetra.triangles.size(), 4096u);
    EXPECT_EQ(tetra.stats.degenerate_dropped, 0u);
    EXPECT_EQ(tetra.lights.size(), 1u);
    Scene mount = loadScene(test::sharedScene("nff/mount.nff"));
    EXPECT_EQ(mount.triangles.size(), 8192u + 4u * 80u);
    EXPECT_EQ(mount.stats.spheres, 4u);
    ASSERT_TRUE(mount.camera.has_value());
    EXPECT_EQ(mount.camera->from, glm::vec3(-1.6f, 1.6f, 1.7f));
    EXPECT_EQ(mount.camera->width, 512);
    Scene gears = loadScene(test::sharedScene("nff/gears.nff"));
    EXPECT_EQ(gears.stats.polygons, 9345u);
    EXPECT_EQ(gears.lights.size(), 5u);
    EXPECT_NEAR(gears.lights[0].intensity.x, 1.0f / std::sqrt(5.0f), 1e-6f);
}

}  // namespace
}  // namespace rtsim
