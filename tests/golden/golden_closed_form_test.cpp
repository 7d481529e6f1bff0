// The golden model against closed-form answers (datapath/shading.h documents the radiometry:
// Whitted Lambert albedo * E * cos without 1/pi, light irradiance E = intensity / d^2,
// head-light irradiance 1).
#include <cmath>

#include <gtest/gtest.h>

#include "datapath/shading.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"

namespace rtsim {
namespace {

/// Append the square [-h, h]^2 in the plane z = z0 (two triangles, normal +z) with material m.
void addQuad(Scene& s, float h, float z0, uint32_t m) {
    glm::vec3 a(-h, -h, z0), b(h, -h, z0), c(h, h, z0), d(-h, h, z0);
    for (auto tri : {std::array<glm::vec3, 3>{a, b, c}, std::array<glm::vec3, 3>{a, c, d}}) {
        Triangle t;
        for (int i = 0; i < 3; ++i) {
            t.p[i] = tri[size_t(i)];
            t.n[i] = glm::vec3(0.0f, 0.0f, 1.0f);
            t.uv[i] = glm::vec2(0.0f);
        }
        t.material = m;
        s.triangles.push_back(t);
    }
}

/// A 64 x 64 camera 10 above the origin looking straight down.
Camera downCamera() {
    Camera c;
    c.from = {0.0f, 0.0f, 10.0f};
    c.at = {0.0f, 0.0f, 0.0f};
    c.up = {0.0f, 1.0f, 0.0f};
    c.fov_y_deg = 40.0f;
    c.width = 64;
    c.height = 64;
    return c;
}

/// The floor z = 0 hit by the primary ray of pixel (x, y), in double.
glm::dvec3 floorPoint(const Camera& cam, int x, int y) {
    Ray r = primaryRay(makeCameraBasis(cam), x, y);
    double t = -double(r.org.z) / double(r.dir.z);
    return glm::dvec3(r.org) + t * glm::dvec3(r.dir);
}

Effects noEffects() {
    Effects e;
    e.shadows = e.reflection = e.refraction = e.textures = e.emission = e.head_light = false;
    e.max_depth = 1;
    return e;
}

constexpr int kPixels[][2] = {{0, 0}, {63, 0}, {31, 31}, {32, 10}, {5, 50}, {63, 63}};

void expectRelNear(float got, double want, double rel, const char* what, int x, int y) {
    EXPECT_NEAR(got, want, rel * std::fabs(want)) << what << " at pixel " << x << "," << y;
}

TEST(GoldenClosedForm, LambertPlaneUnderInverseSquarePointLight) {
    Scene s;
    Material m;
    m.diffuse = glm::vec3(0.5f, 0.25f, 0.75f);
    s.materials.push_back(m);
    addQuad(s, 100.0f, 0.0f, 0);
    Light l;
    l.type = LightType::Point;
    l.position = {1.0f, 2.0f, 5.0f};
    l.intensity = glm::vec3(10.0f, 20.0f, 30.0f);
    s.lights.push_back(l);
    KdTree tree = buildKdTree(s.triangles);
    Effects e = noEffects();
    e.shadows = true;
    GoldenOptions o;
    o.threads = 2;
    o.aov = true;
    Camera cam = downCamera();
    GoldenImage img = renderGolden(s, tree, cam, e, o);
    ASSERT_EQ(img.rgb.size(), 64u * 64u);
    EXPECT_EQ(img.rays.primary, 64u * 64u);
    EXPECT_EQ(img.rays.shadow, 64u * 64u);
    for (const auto& px : kPixels) {
        int x = px[0], y = px[1];
        glm::dvec3 p = floorPoint(cam, x, y);
        glm::dvec3 to_l = glm::dvec3(l.position) - p;
        double d2 = glm::dot(to_l, to_l);
        double cos = to_l.z / std::sqrt(d2);
        const glm::vec3& got = img.rgb[size_t(y) * 64 + size_t(x)];
        for (int c = 0; c < 3; ++c)
            expectRelNear(got[c], double(m.diffuse[c]) * double(l.intensity[c]) * cos / d2, 1e-5,
                          "radiance", x, y);
        expectRelNear(img.z[size_t(y) * 64 + size_t(x)], glm::length(p - glm::dvec3(cam.from)),
                      1e-5, "Z", x, y);
        EXPECT_EQ(img.normal[size_t(y) * 64 + size_t(x)], glm::vec3(0.0f, 0.0f, 1.0f));
        EXPECT_LT(img.primid[size_t(y) * 64 + size_t(x)], 2u);
    }
}

TEST(GoldenClosedForm, DirectionalLightWithoutFalloff) {
    Scene s;
    Material m;
    m.diffuse = glm::vec3(0.8f);
    s.materials.push_back(m);
    addQuad(s, 100.0f, 0.0f, 0);
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(glm::vec3(0.0f, -0.6f, -0.8f));
    l.intensity = glm::vec3(3.0f);
    s.lights.push_back(l);
    KdTree tree = buildKdTree(s.triangles);
    Effects e = noEffects();
    e.shadows = true;
    GoldenImage img = renderGolden(s, tree, downCamera(), e, GoldenOptions{});
    for (const auto& px : kPixels)
        for (int c = 0; c < 3; ++c)
            expectRelNear(img.rgb[size_t(px[1]) * 64 + size_t(px[0])][c], 0.8 * 3.0 * 0.8, 1e-5,
                          "radiance", px[0], px[1]);
}

TEST(GoldenClosedForm, MirrorShowsEmitterAboveTheCamera) {
    Scene s;
    Material mirror;
    mirror.diffuse = glm::vec3(0.0f);
    mirror.reflectivity = 1.0f;
    Material emitter;
    emitter.diffuse = glm::vec3(0.0f);
    emitter.emission = glm::vec3(0.2f, 0.4f, 0.6f);
    s.materials = {mirror, emitter};
    addQuad(s, 100.0f, 0.0f, 0);
    addQuad(s, 1000.0f, 20.0f, 1);
    KdTree tree = buildKdTree(s.triangles);
    Effects e = noEffects();
    e.reflection = e.emission = true;
    e.max_depth = 3;
    GoldenImage img = renderGolden(s, tree, downCamera(), e, GoldenOptions{});
    EXPECT_EQ(img.rays.reflection, 64u * 64u);
    for (const glm::vec3& c : img.rgb) EXPECT_EQ(c, emitter.emission);
    // Depth 1: no reflection rays, and a perfect mirror then shows black.
    GoldenOptions shallow;
    shallow.max_depth = 1;
    GoldenImage flat = renderGolden(s, tree, downCamera(), e, shallow);
    EXPECT_EQ(flat.rays.reflection, 0u);
    for (const glm::vec3& c : flat.rgb) EXPECT_EQ(c, glm::vec3(0.0f));
}

TEST(GoldenClosedForm, HeadLightShowsAlbedoTimesCosine) {
    Scene s;
    Material m;
    m.diffuse = glm::vec3(0.3f, 0.6f, 0.9f);
    s.materials.push_back(m);
    addQuad(s, 100.0f, 0.0f, 0);
    KdTree tree = buildKdTree(s.triangles);
    Effects e = noEffects();
    e.head_light = true;
    Camera cam = downCamera();
    GoldenImage img = renderGolden(s, tree, cam, e, GoldenOptions{});
    EXPECT_EQ(img.rays.shadow, 0u);
    CameraBasis b = makeCameraBasis(cam);
    for (const auto& px : kPixels) {
        float cos = -primaryRay(b, px[0], px[1]).dir.z;
        for (int c = 0; c < 3; ++c)
            expectRelNear(img.rgb[size_t(px[1]) * 64 + size_t(px[0])][c],
                          double(m.diffuse[c]) * cos, 1e-5, "radiance", px[0], px[1]);
    }
}

TEST(GoldenClosedForm, MissShowsBackground) {
    Scene s;
    s.materials.push_back(Material{});
    s.background = glm::vec3(0.1f, 0.2f, 0.3f);
    addQuad(s, 1.0f, 0.0f, 0);
    KdTree tree = buildKdTree(s.triangles);
    Camera cam = downCamera();
    cam.at = {0.0f, 0.0f, 20.0f};  // looking away from the quad
    cam.up = {0.0f, 1.0f, 0.0f};
    GoldenOptions o;
    o.aov = true;
    GoldenImage img = renderGolden(s, tree, cam, noEffects(), o);
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        EXPECT_EQ(img.rgb[i], s.background);
        EXPECT_EQ(img.z[i], kInfinity);
        EXPECT_EQ(img.primid[i], kNoHit);
        EXPECT_EQ(img.normal[i], glm::vec3(0.0f));
    }
}

TEST(GoldenClosedForm, ShadowsOnlyWhenTheEffectIsOn) {
    Scene s;
    Material m;
    m.diffuse = glm::vec3(1.0f);
    s.materials.push_back(m);
    addQuad(s, 100.0f, 0.0f, 0);
    addQuad(s, 2.0f, 12.0f, 0);  // above the camera, between it and the light: not in view
    Light l;
    l.position = {0.0f, 0.0f, 15.0f};
    l.intensity = glm::vec3(100.0f);
    s.lights.push_back(l);
    KdTree tree = buildKdTree(s.triangles);
    Effects off = noEffects();
    GoldenImage lit = renderGolden(s, tree, downCamera(), off, GoldenOptions{});
    EXPECT_EQ(lit.rays.shadow, 0u);
    Effects on = off;
    on.shadows = true;
    GoldenImage shadowed = renderGolden(s, tree, downCamera(), on, GoldenOptions{});
    EXPECT_EQ(shadowed.rays.shadow, 64u * 64u);
    // The centre pixel: lit without shadow rays, in the occluder's shadow with them.
    const size_t centre = 32 * 64 + 32;
    glm::dvec3 to_l = glm::dvec3(l.position) - floorPoint(downCamera(), 32, 32);
    double d2 = glm::dot(to_l, to_l);
    expectRelNear(lit.rgb[centre].x, 100.0 * to_l.z / std::sqrt(d2) / d2, 1e-5, "radiance", 32, 32);
    EXPECT_EQ(shadowed.rgb[centre], glm::vec3(0.0f));
}

TEST(GoldenShading, SpotConeAndRefraction) {
    EXPECT_EQ(spotFalloff(1.0f, 0.9f, 0.8f), 1.0f);
    EXPECT_EQ(spotFalloff(0.7f, 0.9f, 0.8f), 0.0f);
    EXPECT_NEAR(spotFalloff(0.85f, 0.9f, 0.8f), 0.5f, 1e-5f);
    // Snell: 45 degrees into glass of ior 1.5.
    glm::vec3 d = glm::normalize(glm::vec3(1.0f, 0.0f, -1.0f)), t;
    ASSERT_TRUE(refractDirection(d, {0.0f, 0.0f, 1.0f}, refractionEta(true, 1.5f), t));
    EXPECT_NEAR(t.x, std::sin(M_PI / 4) / 1.5, 1e-6);
    EXPECT_LT(t.z, 0.0f);
    // Leaving the glass at 45 degrees is beyond the critical angle (41.8): total reflection.
    EXPECT_FALSE(refractDirection(d, {0.0f, 0.0f, 1.0f}, refractionEta(false, 1.5f), t));
    glm::vec3 r = reflectDirection(d, {0.0f, 0.0f, 1.0f});
    EXPECT_NEAR(r.z, -d.z, 1e-7f);
}

}  // namespace
}  // namespace rtsim
