// Closest hit through the kd-tree equals the brute-force closest hit (same triangle, same t
// bit for bit) on random and adversarial rays, for shared NFF scenes at the origin and
// translated far from it. Every ray goes through datapath traverseKdTree (closest and any hit);
// every 16th also through the golden model's GoldenTracer (intersect, occluded and
// intersectBruteForce).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal.h"
#include "datapath/triangle_record_build.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

/// Far-away offset: coordinates around 2^17 leave only 2^-6 of float resolution.
const glm::vec3 kFarOffset(148376.0f, 1234.0f, -223423.0f);

Scene loadShared(const std::string& name, glm::vec3 offset) {
    Scene s = loadScene(test::sharedScene(name));
    if (offset != glm::vec3(0.0f))
        for (Triangle& t : s.triangles)
            for (glm::vec3& p : t.p) p += offset;
    return s;
}

/// Random and adversarial rays: towards vertices, edge points and centroids, along axes
/// exactly through vertices (with signed-zero components), along triangle edges (grazing),
/// from points on triangles, short segments, and a few untraceable ones.
std::vector<Ray> makeRays(const Scene& scene, int count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::uniform_int_distribution<size_t> pick_tri(0, scene.triangles.size() - 1);
    std::uniform_int_distribution<int> pick3(0, 2);
    const Aabb b = scene.bounds();
    const glm::vec3 ext = glm::max(b.extent(), glm::vec3(1e-3f));
    auto randomPoint = [&] {  // in the box grown by half its size on each side
        return b.lo - 0.5f * ext + 2.0f * ext * glm::vec3(u(rng), u(rng), u(rng));
    };
    auto signedZero = [&] { return u(rng) < 0.5f ? 0.0f : -0.0f; };
    std::vector<Ray> rays;
    rays.reserve(count);
    for (int i = 0; i < count; ++i) {
        const Triangle& t = scene.triangles[pick_tri(rng)];
        const int k = pick3(rng);
        const glm::vec3& va = t.p[k];
        const glm::vec3& vb = t.p[(k + 1) % 3];
        Ray r;
        const int kind = i % 10;
        switch (kind) {
            case 0:
            case 1:
            case 2: {  // towards a vertex
                r.org = randomPoint();
                r.dir = va - r.org;
                break;
            }
            case 3: {  // towards a point on an edge
                r.org = randomPoint();
                r.dir = va + u(rng) * (vb - va) - r.org;
                break;
            }
            case 4: {  // towards the centroid
                r.org = randomPoint();
                r.dir = (t.p[0] + t.p[1] + t.p[2]) / 3.0f - r.org;
                break;
            }
            case 5:
            case 6: {  // along an axis exactly through a vertex, from outside the box
                const int axis = pick3(rng);
                const bool up = u(rng) < 0.5f;
                r.org = va;
                r.org[axis] = up ? b.lo[axis] - 0.25f * ext[axis] : b.hi[axis] + 0.25f * ext[axis];
                for (int a = 0; a < 3; ++a) r.dir[a] = signedZero();
                r.dir[axis] = up ? 1.0f : -1.0f;
                if (u(rng) < 0.3f) r.org[axis] = va[axis];  // origin on the vertex itself
                break;
            }
            case 7: {  // grazing: along an edge, from before its start
                r.org = va - (0.5f + u(rng)) * (vb - va);
                r.dir = vb - va;
                break;
            }
            case 8: {  // from a point on a triangle, in a random direction (shadow-ray like)
                float x = u(rng), y = u(rng);
                if (x + y > 1.0f) {
                    x = 1.0f - x;
                    y = 1.0f - y;
                }
                r.org = t.p[0] + x * (t.p[1] - t.p[0]) + y * (t.p[2] - t.p[0]);
                r.dir = glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
                break;
            }
            default: {  // a segment with random [tmin, tmax] towards a vertex
                r.org = randomPoint();
                r.dir = va - r.org;
                r.tmin = 0.5f * u(rng);
                r.tmax = r.tmin + 1.5f * u(rng);
                if (i % 1000 == 9) r.org.x = std::numeric_limits<float>::quiet_NaN();
                break;
            }
        }
        rays.push_back(r);
    }
    return rays;
}

/// Brute force with a conservative pre-test: triangles are taken in clusters of
/// kClusterSize consecutive ones (the NFF tessellations are spatially coherent), and a
/// cluster is skipped only if the ray's line passes its bounding sphere by far more than any
/// rounding of the triangle tests (checked in double with a relative slack of 1e-5).
/// Every other triangle is tested, so the result equals testing all of them; the test below
/// also checks that against GoldenTracer::intersectBruteForce.
class FilteredBruteForce {
public:
    static constexpr size_t kClusterSize = 32;

    FilteredBruteForce(const Scene& scene, TriangleTestKind kind,
                       const std::vector<TriangleRecord>& vrec,
                       const std::vector<UnitTriangleRecord>& urec)
        : kind_(kind), vrec_(vrec), urec_(urec), count_(scene.triangles.size()) {
        for (size_t first = 0; first < count_; first += kClusterSize) {
            Aabb b;
            for (size_t i = first; i < std::min(count_, first + kClusterSize); ++i)
                for (const glm::vec3& p : scene.triangles[i].p) b.extend(p);
            glm::dvec3 lo(b.lo), hi(b.hi);
            center_.push_back(0.5 * (lo + hi));
            radius_.push_back(0.5 * glm::length(hi - lo));
        }
    }
    Hit intersect(const Ray& ray) const {
        Hit hit;
        if (!isTraceable(ray)) return hit;
        const PreparedRay pr = prepareRay(ray);
        const glm::dvec3 o(ray.org), d(ray.dir);
        const double inv_len2 = 1.0 / glm::dot(d, d);
        for (size_t c = 0; c < center_.size(); ++c) {
            const glm::dvec3 w = center_[c] - o;
            const glm::dvec3 x = glm::cross(w, d);
            // |w|_1 >= |w|: the slack only grows.
            const double reach =
                radius_[c] + 1e-5 * (std::fabs(w.x) + std::fabs(w.y) + std::fabs(w.z) + radius_[c]);
            if (glm::dot(x, x) * inv_len2 > reach * reach) continue;
            const size_t end = std::min(count_, (c + 1) * kClusterSize);
            for (size_t i = c * kClusterSize; i < end; ++i)
                intersectTriangle(kind_, pr, &vrec_[i], &urec_[i], uint32_t(i), hit);
        }
        return hit;
    }

private:
    TriangleTestKind kind_;
    const std::vector<TriangleRecord>& vrec_;
    const std::vector<UnitTriangleRecord>& urec_;
    size_t count_;
    std::vector<glm::dvec3> center_;
    std::vector<double> radius_;
};

/// GoldenTracer queries run on every kGoldenStride-th ray (they may be brute force while the
/// golden model is being written); the datapath traversal runs on every ray.
constexpr int kGoldenStride = 16;

struct Mismatch {
    int count = 0;
    std::string first;
};

void compareScene(const std::string& name, glm::vec3 offset, int ray_count, TriangleTestKind kind,
                  int min_hits_percent) {
    Scene scene = loadShared(name, offset);
    ASSERT_FALSE(scene.triangles.empty());
    KdTree tree = buildKdTree(scene.triangles);
    GoldenTracer golden(scene, tree, kind);
    std::vector<TriangleRecord> vrec;
    std::vector<UnitTriangleRecord> urec;
    for (size_t i = 0; i < scene.triangles.size(); ++i) {
        const Triangle& t = scene.triangles[i];
        vrec.push_back(makeTriangleRecord(t.p[0], t.p[1], t.p[2], uint32_t(i)));
        urec.push_back(makeUnitTriangleRecord(t.p[0], t.p[1], t.p[2]));
    }
    FilteredBruteForce brute(scene, kind, vrec, urec);
    std::vector<Ray> rays = makeRays(scene, ray_count, 1234u + uint32_t(scene.triangles.size()));
    Mismatch m;
    int hits = 0;
    TraversalCounters counters;
    auto note = [&](int i, const char* what, const Hit& got, const Hit& want) {
        if (m.count++ == 0)
            m.first = std::string(what) + " ray " + std::to_string(i) + ": got prim " +
                      std::to_string(got.prim) + " t " + std::to_string(got.t) + ", want prim " +
                      std::to_string(want.prim) + " t " + std::to_string(want.t);
    };
    for (int i = 0; i < int(rays.size()); ++i) {
        const Ray& r = rays[i];
        const Hit want = brute.intersect(r);
        hits += want.valid();
        // Datapath traversal with the same test.
        Hit got;
        if (isTraceable(r)) {
            const PreparedRay pr = prepareRay(r);
            auto test = [&](uint32_t tri, const Ray&, Hit& h) {
                return intersectTriangle(kind, pr, &vrec[tri], &urec[tri], tri, h);
            };
            traverseKdTree<false>(tree.nodes.data(), tree.tri_ids.data(), tree.bounds, r, got,
                                  test, &counters);
            Hit any;
            traverseKdTree<true>(tree.nodes.data(), tree.tri_ids.data(), tree.bounds, r, any,
                                 test, nullptr);
            if (any.valid() != want.valid()) note(i, "any-hit", any, want);
        }
        if (got.prim != want.prim || std::memcmp(&got.t, &want.t, 4) != 0)
            note(i, "traverseKdTree", got, want);
        if (i % kGoldenStride != 0) continue;
        // The golden model's own brute force and tree queries.
        const Hit gb = golden.intersectBruteForce(r);
        if (gb.prim != want.prim || std::memcmp(&gb.t, &want.t, 4) != 0)
            note(i, "GoldenTracer::intersectBruteForce", gb, want);
        const Hit g = golden.intersect(r);
        if (g.prim != want.prim || std::memcmp(&g.t, &want.t, 4) != 0)
            note(i, "GoldenTracer::intersect", g, want);
        if (golden.occluded(r) != want.valid()) note(i, "GoldenTracer::occluded", g, want);
    }
    EXPECT_EQ(m.count, 0) << name << " (" << scene.triangles.size() << " triangles, test "
                          << triangleTestName(kind) << "): " << m.count
                          << " mismatches; first: " << m.first;
    // The rays are meant to hit often, and the tree must do far less work than brute force.
    EXPECT_GE(hits * 100, min_hits_percent * ray_count) << name;
    EXPECT_LT(double(counters.intersection_tests) / double(ray_count),
              0.1 * double(scene.triangles.size()))
        << name;
}

constexpr int kRays = 100000;

TEST(KdTreeVsBruteForce, Tetra) {
    compareScene("nff/tetra.nff", glm::vec3(0.0f), kRays, TriangleTestKind::Watertight, 30);
}
TEST(KdTreeVsBruteForce, TetraFarFromOrigin) {
    compareScene("nff/tetra.nff", kFarOffset, kRays, TriangleTestKind::Watertight, 30);
}
TEST(KdTreeVsBruteForce, Mount) {
    compareScene("nff/mount.nff", glm::vec3(0.0f), kRays, TriangleTestKind::Watertight, 30);
}
TEST(KdTreeVsBruteForce, MountFarFromOrigin) {
    compareScene("nff/mount.nff", kFarOffset, kRays, TriangleTestKind::Watertight, 30);
}
TEST(KdTreeVsBruteForce, Teapot) {
    compareScene("nff/teapot.nff", glm::vec3(0.0f), kRays, TriangleTestKind::Watertight, 30);
}
TEST(KdTreeVsBruteForce, TeapotFarFromOrigin) {
    compareScene("nff/teapot.nff", kFarOffset, kRays, TriangleTestKind::Watertight, 30);
}

// More rays, the unit-triangle test, a bigger scene. The unit-triangle test runs near the
// origin only: its affine map works in absolute coordinates, so far from the origin it
// reports crossings up to ~2^-22 * |coordinate| outside a triangle (0.05 at 2^17), beyond the
// traversal margins, which scale with the ray's distance to the scene (see ray_box.h).
// Möller-Trumbore is not run: for rays lying in a triangle's plane (the grazing rays) it
// reports crossings far outside the triangle, which no spatial structure can reproduce.
TEST(LongKdTreeVsBruteForce, MoreRays) {
    for (const char* name : {"nff/tetra.nff", "nff/mount.nff", "nff/teapot.nff"}) {
        SCOPED_TRACE(name);
        compareScene(name, glm::vec3(0.0f), 500000, TriangleTestKind::Watertight, 30);
        compareScene(name, kFarOffset, 500000, TriangleTestKind::Watertight, 30);
        compareScene(name, glm::vec3(0.0f), 300000, TriangleTestKind::UnitTriangle, 30);
    }
}

TEST(LongKdTreeVsBruteForce, Gears) {
    compareScene("nff/gears.nff", glm::vec3(0.0f), 30000, TriangleTestKind::Watertight, 20);
    compareScene("nff/gears.nff", kFarOffset, 30000, TriangleTestKind::Watertight, 20);
}

}  // namespace
}  // namespace rtsim
