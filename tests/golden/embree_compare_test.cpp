// The golden model's primary visibility against an independent tracer (Embree 3) on the same
// rays, for every shipped scene: hit/miss, distance and geometric normal must agree on at
// least 99.99% of the pixels, and every pixel where they differ must be a tie or an edge
// graze that two correct tracers may legitimately resolve differently.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/embree_tracer.h"
#include "datapath/camera.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/scene.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

/// Fraction of pixels on which the tracers must agree.
constexpr double kMinAgreement = 0.9999;
/// Distances agree if within this relative difference.
constexpr double kDistanceRelTol = 1e-4;
/// Normals agree (up to sign: geometry is two-sided) if |dot| is at least this.
constexpr double kNormalDotTol = 0.9999;
/// Unexplained mismatches that are also traced by brute force (each costs a full scene pass).
constexpr size_t kMaxBruteForceChecks = 10;
/// Two hits tie if their distances are within this relative difference.
constexpr double kTieRelTol = 1e-5;
/// A ray grazes a triangle's edge if it passes within this distance of it, relative to the
/// magnitude of the coordinates involved (|origin| + t |dir|). fp32 rounding of the ray and
/// the vertices is ~6e-8 of that magnitude, so this allows some 16 ulps for the two tests'
/// own rounding. (Barycentric distance is reported too, but not used: on slivers a
/// barycentric 1e-2 can be a few ulps away from the edge, on large triangles 1e-6 is far.)
constexpr double kGrazeRelTol = 1e-6;

glm::dvec3 toD(const glm::vec3& v) {
    return glm::dvec3(v);
}

glm::vec3 geometricNormal(const Triangle& tri) {
    glm::vec3 n = glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
    float len = glm::length(n);
    return len > 0.0f ? n / len : n;
}

/// The ray against one triangle's plane in double precision: where it crosses the plane and
/// how far that point lies from the triangle's boundary.
struct PlaneProbe {
    bool parallel = true;    ///< the ray does not cross the plane
    double t = 0.0;          ///< ray parameter of the crossing
    double min_bary = 0.0;   ///< smallest barycentric coordinate (< 0: outside)
    double edge_dist = 0.0;  ///< world distance from the crossing to the nearest edge
    double scale = 0.0;      ///< |org| + |t dir|: the magnitude rounding errors scale with
};

double pointSegmentDistance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
    glm::dvec3 ab = b - a;
    double len2 = glm::dot(ab, ab);
    double s = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + s * ab));
}

PlaneProbe probePlane(const Ray& ray, const Triangle& tri) {
    PlaneProbe pr;
    glm::dvec3 o = toD(ray.org), d = toD(ray.dir);
    glm::dvec3 a = toD(tri.p[0]), b = toD(tri.p[1]), c = toD(tri.p[2]);
    glm::dvec3 n = glm::cross(b - a, c - a);
    double denom = glm::dot(n, d);
    if (denom == 0.0) return pr;
    pr.parallel = false;
    pr.t = glm::dot(n, a - o) / denom;
    glm::dvec3 p = o + pr.t * d;
    double n2 = glm::dot(n, n);
    double w1 = glm::dot(glm::cross(p - a, c - a), n) / n2;  // weight of vertex 1
    double w2 = glm::dot(glm::cross(b - a, p - a), n) / n2;  // weight of vertex 2
    pr.min_bary = std::min({1.0 - w1 - w2, w1, w2});
    pr.edge_dist = std::min({pointSegmentDistance(p, a, b), pointSegmentDistance(p, b, c),
                             pointSegmentDistance(p, c, a)});
    pr.scale = glm::length(o) + std::fabs(pr.t) * glm::length(d);
    return pr;
}

/// True if the ray passes the triangle's boundary so closely that whether it hits depends on
/// rounding (it may be just inside or just outside).
bool grazesEdge(const Ray& ray, const Triangle& tri, std::string* why) {
    PlaneProbe pr = probePlane(ray, tri);
    if (pr.parallel) {
        *why = "ray parallel to the triangle's plane";
        return true;
    }
    std::ostringstream s;
    s << "edge distance " << pr.edge_dist << " (" << pr.edge_dist / pr.scale
      << " relative), barycentric " << pr.min_bary;
    *why = s.str();
    return pr.edge_dist <= kGrazeRelTol * pr.scale;
}

/// True if the ray crosses the triangle inside it or within graze distance of its boundary.
bool meets(const Ray& ray, const Triangle& tri) {
    PlaneProbe pr = probePlane(ray, tri);
    if (pr.parallel) return true;
    return pr.min_bary >= 0.0 || pr.edge_dist <= kGrazeRelTol * pr.scale;
}

bool shareVertex(const Triangle& a, const Triangle& b) {
    for (const glm::vec3& p : a.p)
        for (const glm::vec3& q : b.p)
            if (p == q) return true;
    return false;
}

bool coplanar(const Triangle& a, const Triangle& b) {
    glm::dvec3 na = glm::normalize(glm::cross(toD(a.p[1] - a.p[0]), toD(a.p[2] - a.p[0])));
    glm::dvec3 nb = glm::normalize(glm::cross(toD(b.p[1] - b.p[0]), toD(b.p[2] - b.p[0])));
    if (std::fabs(glm::dot(na, nb)) < kNormalDotTol) return false;
    double extent = 0.0;
    for (const glm::vec3& p : a.p) extent = std::max(extent, glm::length(toD(p - a.p[0])));
    for (const glm::vec3& q : b.p)
        if (std::fabs(glm::dot(na, toD(q - a.p[0]))) > kGrazeRelTol * (extent + 1e-30))
            return false;
    return true;
}

/// One tracer's answer for a pixel, reduced to what is compared.
struct Answer {
    bool hit = false;        ///< the ray hit something
    float t = kInfinity;     ///< hit distance (primary rays have unit direction)
    uint32_t prim = kNoHit;  ///< triangle index into Scene::triangles
    glm::vec3 normal{0.0f};  ///< unit geometric normal, sign as the tracer reports it
};

/// Hit/miss, distance and normal (up to sign) agree; the triangle id may differ (duplicates).

bool agree(const Answer& g, const Answer& e) {
    if (g.hit != e.hit) return false;
    if (!g.hit) return true;
    double dt = std::fabs(double(g.t) - double(e.t));
    if (dt > kDistanceRelTol * std::max(std::fabs(double(g.t)), std::fabs(double(e.t))))
        return false;
    return std::fabs(glm::dot(g.normal, e.normal)) >= kNormalDotTol;
}

/// Why the tracers may legitimately differ on this ray; empty if nothing explains it.
std::string explainMismatch(const Scene& scene, const Ray& ray, const Answer& g, const Answer& e) {
    std::string why;
    auto tri = [&](uint32_t id) -> const Triangle& { return scene.triangles[id]; };
    if (g.hit && e.hit) {
        if (g.prim == e.prim) return "";  // same triangle, different answer: a real bug
        double dt = std::fabs(double(g.t) - double(e.t));
        if (dt <= kTieRelTol * std::max(double(g.t), double(e.t))) {
            // A tie is only legitimate where the ray really meets both triangles there.
            if (!meets(ray, tri(g.prim)) || !meets(ray, tri(e.prim))) return "";
            if (shareVertex(tri(g.prim), tri(e.prim))) return "tie at a shared edge/vertex";
            if (coplanar(tri(g.prim), tri(e.prim))) return "tie between coplanar triangles";
            std::string why_e;
            if (grazesEdge(ray, tri(g.prim), &why) || grazesEdge(ray, tri(e.prim), &why_e))
                return "tie where the ray grazes an edge: " + why + why_e;
            return "";
        }
        // Different surfaces: the tracer that went further missed the nearer triangle,
        // which is only legitimate if the ray merely grazes that triangle's edge.
        if (g.t < e.t) {
            if (grazesEdge(ray, tri(g.prim), &why)) return "Embree missed a graze: " + why;
        } else if (grazesEdge(ray, tri(e.prim), &why)) {
            return "golden missed a graze: " + why;
        }
        return "";
    }
    if (g.hit) return grazesEdge(ray, tri(g.prim), &why) ? "Embree missed a graze: " + why : "";
    return grazesEdge(ray, tri(e.prim), &why) ? "golden missed a graze: " + why : "";
}

std::string describe(const Answer& a) {
    if (!a.hit) return "miss";
    std::ostringstream s;
    s << "prim " << a.prim << " t " << a.t << " n (" << a.normal.x << ", " << a.normal.y << ", "
      << a.normal.z << ")";
    return s.str();
}

/// The comparison of one frame.
struct CompareResult {
    uint64_t pixels = 0;                   ///< rays compared
    uint64_t mismatches = 0;               ///< pixels where agree() fails
    uint64_t golden_hits = 0;              ///< rays the golden kd-tree tracer says hit
    uint64_t embree_hits = 0;              ///< rays Embree says hit
    std::vector<std::string> explained;    ///< one line per explained mismatch
    std::vector<std::string> unexplained;  ///< one line per unexplained mismatch
};

/// Traces every pixel of `camera` through both tracers and classifies the differences.
CompareResult compareScene(const Scene& scene, const Camera& camera) {
    KdTree tree = buildKdTree(scene.triangles);
    GoldenTracer golden(scene, tree, TriangleTestKind::Watertight);
    EmbreeTracer embree(scene);
    CameraBasis basis = makeCameraBasis(camera);
    CompareResult res;
    for (int y = 0; y < camera.height; ++y) {
        for (int x = 0; x < camera.width; ++x) {
            Ray ray = primaryRay(basis, x, y);
            Hit gh = golden.intersect(ray);
            EmbreeHit eh = embree.intersect1(ray);
            Answer g, e;
            if (gh.valid()) {
                g = {true, gh.t, gh.prim, geometricNormal(scene.triangles.at(gh.prim))};
                ++res.golden_hits;
            }
            if (eh.valid()) {
                e = {true, eh.t, eh.prim, eh.normal};
                ++res.embree_hits;
            }
            ++res.pixels;
            if (agree(g, e)) continue;
            ++res.mismatches;
            std::ostringstream line;
            line << "pixel (" << x << ", " << y << "): golden " << describe(g) << ", Embree "
                 << describe(e);
            std::string why = explainMismatch(scene, ray, g, e);
            if (why.empty()) {
                // Say which side the exhaustive test takes, to point at tree or test.
                if (res.unexplained.size() < kMaxBruteForceChecks) {
                    Hit bf = golden.intersectBruteForce(ray);
                    line << "; golden brute force: "
                         << (bf.valid()
                                 ? "prim " + std::to_string(bf.prim) + " t " + std::to_string(bf.t)
                                 : std::string("miss"))
                         << (bf.prim == eh.prim   ? " (= Embree: the kd-tree path lost it)"
                             : bf.prim == gh.prim ? " (= golden kd-tree)"
                                                  : "");
                }
                res.unexplained.push_back(line.str());
            } else {
                res.explained.push_back(line.str() + " -- " + why);
            }
        }
    }
    return res;
}

/// The scene's own camera at its own resolution, or one framing the scene's bounds.
Camera sceneCamera(const Scene& scene, int width, int height) {
    if (scene.camera) {
        Camera c = *scene.camera;
        if (width > 0) {
            c.width = width;
            c.height = height;
        }
        return c;
    }
    Camera defaults;
    return frameBounds(scene.bounds(), width > 0 ? width : defaults.width,
                       height > 0 ? height : defaults.height);
}

/// Compares the tracers on one scene; width/height 0 = the scene's own resolution.
void checkScene(const std::string& path_or_name, int width, int height, int tessellation) {
    LoadOptions options;
    options.tessellation = tessellation;
    Scene scene = loadScene(path_or_name, options);
    Camera camera = sceneCamera(scene, width, height);
    CompareResult res = compareScene(scene, camera);
    double agreement = 1.0 - double(res.mismatches) / double(res.pixels);
    std::ostringstream summary;
    summary << path_or_name << ": " << scene.triangles.size() << " triangles, " << camera.width
            << "x" << camera.height << ", golden hits " << res.golden_hits << ", Embree hits "
            << res.embree_hits << ", mismatches " << res.mismatches << " (" << res.explained.size()
            << " explained), agreement " << agreement;
    std::printf("%s\n", summary.str().c_str());
    for (const std::string& s : res.explained) std::printf("  explained: %s\n", s.c_str());
    EXPECT_GT(res.golden_hits, 0u) << summary.str() << ": the camera sees nothing";
    EXPECT_GE(agreement, kMinAgreement) << summary.str();
    std::ostringstream bad;
    for (const std::string& s : res.unexplained) bad << "\n  " << s;
    EXPECT_TRUE(res.unexplained.empty())
        << summary.str() << "\nunexplained mismatches:" << bad.str();
}

std::vector<std::string> comparedScenes() {
    std::vector<std::string> out = test::allSharedScenes();
    out.push_back(kDefaultScene);
    return out;
}

/// "nff/balls.nff" -> "nff_balls"; built-in names stay as they are.
std::string testName(const testing::TestParamInfo<std::string>& info) {
    std::filesystem::path p(info.param);
    std::string name = p.has_parent_path()
                           ? p.parent_path().filename().string() + "_" + p.stem().string()
                           : info.param;
    for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return name;
}

// The classifier must reject differences that no rounding explains, or the comparison
// below could not fail.
TEST(EmbreeCompareClassifier, ExplainsOnlyTiesAndGrazes) {
    Scene s;
    Triangle a, b, far;
    a.p[0] = {0, 0, 0}, a.p[1] = {1, 0, 0}, a.p[2] = {0, 1, 0};
    b.p[0] = {1, 0, 0}, b.p[1] = {1, 1, 0}, b.p[2] = {0, 1, 0};  // shares a's hypotenuse
    far.p[0] = {0, 0, -3}, far.p[1] = {4, 0, -3}, far.p[2] = {0, 4, -3};
    s.triangles = {a, b, far};
    glm::vec3 nz(0, 0, 1);
    auto down = [](float x, float y) {
        Ray r;
        r.org = {x, y, 2.0f};
        r.dir = {0.0f, 0.0f, -1.0f};
        return r;
    };
    Answer miss;
    Answer hit_a{true, 2.0f, 0, nz}, hit_b{true, 2.0f, 1, nz}, hit_far{true, 5.0f, 2, nz};
    // Through the middle of a: missing it or seeing the far triangle instead is a bug.
    EXPECT_EQ(explainMismatch(s, down(0.25f, 0.25f), hit_a, miss), "");
    EXPECT_EQ(explainMismatch(s, down(0.25f, 0.25f), miss, hit_a), "");
    EXPECT_EQ(explainMismatch(s, down(0.25f, 0.25f), hit_a, hit_far), "");
    EXPECT_EQ(explainMismatch(s, down(0.25f, 0.25f), hit_a, hit_b), "");  // b is not there
    // Same triangle with another distance is never explained.
    Answer hit_a_later{true, 2.5f, 0, nz};
    EXPECT_EQ(explainMismatch(s, down(0.25f, 0.25f), hit_a, hit_a_later), "");
    // On the shared edge: a tie, and a graze if one tracer sees neither.
    EXPECT_NE(explainMismatch(s, down(0.5f, 0.5f), hit_a, hit_b), "");
    EXPECT_NE(explainMismatch(s, down(0.5f, 0.5f), hit_a, hit_far), "");
    // On a's outer edge x = 0 (only a touches it), missing a is a graze.
    EXPECT_NE(explainMismatch(s, down(0.0f, 0.3f), hit_a, miss), "");
    EXPECT_NE(explainMismatch(s, down(0.0f, 0.3f), miss, hit_a), "");
    // 1e-3 inside that edge is not a graze.
    EXPECT_EQ(explainMismatch(s, down(1e-3f, 0.3f), hit_a, miss), "");
}

class EmbreeCompare : public testing::TestWithParam<std::string> {};

// The quick tier: 160x120 and the coarsest tessellation (SPD spheres of 20 triangles) keep
// the largest scenes near 150k triangles, so the whole suite runs in seconds.
TEST_P(EmbreeCompare, PrimaryVisibilityAgreesAtLowResolution) {
    checkScene(GetParam(), 160, 120, 0);
}

INSTANTIATE_TEST_SUITE_P(AllScenes, EmbreeCompare, testing::ValuesIn(comparedScenes()), testName);

class LongEmbreeCompare : public testing::TestWithParam<std::string> {};

TEST_P(LongEmbreeCompare, PrimaryVisibilityAgreesAtSceneResolution) {
    checkScene(GetParam(), 0, 0, LoadOptions{}.tessellation);
}

INSTANTIATE_TEST_SUITE_P(AllScenes, LongEmbreeCompare, testing::ValuesIn(comparedScenes()),
                         testName);

}  // namespace
}  // namespace rtsim
