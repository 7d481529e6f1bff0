#include "golden/hard_cases.h"

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "datapath/ray_offset.h"
#include "scene/closed_mesh.h"
#include "scene/kdtree.h"
#include "scene/tessellate.h"

namespace rtsim {
namespace {

/// One case being run: the scene's tracer, the tally, and the seeded random numbers.
class CaseRun {
public:
    CaseRun(const Scene& scene, const std::optional<DatapathFormats>& formats,
            TriangleTestKind test, HardCaseResult& result)
        : tree_(buildKdTree(scene.triangles)),
          tracer_(scene, tree_, test, formats),
          result_(result),
          rng_(uint32_t(std::hash<std::string>{}(result.name))) {}

    /// The case scene's tracer (formats and test of the run) and its kd-tree.
    const GoldenTracer& tracer() const { return tracer_; }
    const KdTree& tree() const { return tree_; }
    /// A uniform random number in [lo, hi).
    float uniform(float lo, float hi) {
        return std::uniform_real_distribution<float>(lo, hi)(rng_);
    }
    /// A point with uniform random coordinates in [lo, hi).
    glm::vec3 uniform3(float lo, float hi) {
        return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
    }
    /// A uniform random unit direction.
    glm::vec3 direction() {
        std::normal_distribution<float> g;
        glm::vec3 d(g(rng_), g(rng_), g(rng_));
        return glm::dot(d, d) > 0.0f ? glm::normalize(d) : glm::vec3(0.0f, 0.0f, 1.0f);
    }

    /// Closest hit through the tree (counted; NaN hits tallied).
    Hit trace(const Ray& ray) {
        ++result_.rays;
        const Hit h = tracer_.intersect(ray);
        if (h.valid() && (std::isnan(h.t) || std::isnan(h.u) || std::isnan(h.v)))
            ++result_.nan_hits;
        return h;
    }
    /// trace(), failing the ray if the tree's hit differs from brute force's.
    Hit traceAgainstBruteForce(const Ray& ray) {
        const Hit h = trace(ray);
        const Hit b = tracer_.intersectBruteForce(ray);
        if (h.prim != b.prim || (h.valid() && h.t != b.t)) fail();
        return h;
    }
    /// Counts one ray that broke the case's property.
    void fail() { ++result_.failures; }
    /// Fails the ray unless `ok`.
    void require(bool ok) {
        if (!ok) fail();
    }

private:
    KdTree tree_;
    GoldenTracer tracer_;
    HardCaseResult& result_;
    std::mt19937 rng_;
};

using CaseFn = void (*)(const std::optional<DatapathFormats>&, TriangleTestKind, HardCaseResult&);

/// Rays from random points inside the closed cube center + [-half, half]^3 all hit it.
void closedCube(const glm::vec3& center, float half, const std::optional<DatapathFormats>& f,
                TriangleTestKind test, HardCaseResult& r) {
    const Scene s = sceneOfTriangles(makeSubdividedCube(center, half, 4));
    CaseRun run(s, f, test, r);
    for (int i = 0; i < 250; ++i)
        run.require(run.trace(makeRay(center + half * run.uniform3(-0.9f, 0.9f), run.direction()))
                        .valid());
}

void closedMeshNear(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                    HardCaseResult& r) {
    closedCube(glm::vec3(0.0f), 1.0f, f, t, r);
}

void closedMeshFar(const std::optional<DatapathFormats>& f, TriangleTestKind t, HardCaseResult& r) {
    closedCube(glm::vec3(148376.0f, 1234.0f, -223423.0f), 10.0f, f, t, r);
}

void sharedEdgesVertices(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                         HardCaseResult& r) {
    const Scene s = sceneOfTriangles(makeSubdividedCube(glm::vec3(0.0f), 1.0f, 4));
    CaseRun run(s, f, t, r);
    for (const glm::vec3& org : {glm::vec3(0.0f), glm::vec3(0.31f, -0.17f, 0.23f)})
        for (const glm::vec3& target : cubeEdgeTargets(s.triangles))
            run.require(run.trace(makeRay(org, target - org)).valid());
}

void degenerateTriangles(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                         HardCaseResult& r) {
    std::vector<Triangle> tris = makeSubdividedCube(glm::vec3(0.0f), 1.0f, 2);
    const Triangle line = degenerateLineTriangle(), point = degeneratePointTriangle();
    const uint32_t line_id = uint32_t(tris.size()), point_id = line_id + 1;
    tris.push_back(line);
    tris.push_back(point);
    const Scene s = sceneOfTriangles(tris);
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 300; ++i) {
        const glm::vec3 target =
            (i % 2) ? line.p[0] + run.uniform(0.0f, 1.0f) * (line.p[2] - line.p[0]) : point.p[0];
        const glm::vec3 org = run.uniform3(-0.9f, 0.9f);
        const Hit h = run.trace(makeRay(org, target - org));
        run.require(h.prim != line_id && h.prim != point_id);
    }
}

void axisParallelRays(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                      HardCaseResult& r) {
    const Scene s = sphereInCubeScene(3, 1);
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 60; ++i) {
        // Lattice origins too, so that rays run exactly along shared edges and planes.
        glm::vec3 org = run.uniform3(-1.9f, 1.9f);
        if (i % 4 == 0) org = glm::round(org);
        for (int axis = 0; axis < 3; ++axis)
            for (float sign : {1.0f, -1.0f}) {
                glm::vec3 dir(0.0f);
                dir[axis] = sign * (1.0f + float(i % 3));
                run.traceAgainstBruteForce(makeRay(org, dir));
            }
    }
}

void originOnSplitPlane(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                        HardCaseResult& r) {
    const Scene s = sphereInCubeScene(3, 1);
    CaseRun run(s, f, t, r);
    int planes = 0;
    for (const KdNode& n : run.tree().nodes) {
        if (n.isLeaf() || ++planes > 60) continue;
        for (int i = 0; i < 4; ++i) {
            glm::vec3 org = run.uniform3(-1.9f, 1.9f);
            org[n.axis()] = n.split();
            glm::vec3 dir = run.direction();
            if (i == 0) dir[n.axis()] = 0.0f;  // inside the plane
            if (i == 1) dir = glm::vec3(0.0f), dir[(n.axis() + 1) % 3] = 1.0f;
            if (glm::dot(dir, dir) == 0.0f) continue;
            run.traceAgainstBruteForce(makeRay(org, dir));
        }
    }
}

void signedZeros(const std::optional<DatapathFormats>& f, TriangleTestKind t, HardCaseResult& r) {
    const Scene s = sphereInCubeScene(3, 1);
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 60; ++i) {
        const glm::vec3 org = (i % 5 == 0) ? glm::vec3(0.0f) : run.uniform3(-1.9f, 1.9f);
        const float a = run.uniform(-1.0f, 1.0f), b = run.uniform(-1.0f, 1.0f);
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 pos(a, b, a), neg(a, b, a);
            pos[axis] = 0.0f;
            neg[axis] = -0.0f;
            const Hit hp = run.traceAgainstBruteForce(makeRay(org, pos));
            const Hit hn = run.traceAgainstBruteForce(makeRay(org, neg));
            run.require(hp.prim == hn.prim && (!hp.valid() || hp.t == hn.t));
        }
    }
}

void coincidentTriangles(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                         HardCaseResult& r) {
    std::vector<Triangle> tris = makeSubdividedCube(glm::vec3(0.0f), 1.0f, 2);
    const size_t n = tris.size();
    for (int copy = 0; copy < 3; ++copy)
        for (size_t i = 0; i < n; ++i) tris.push_back(tris[i]);
    const Scene s = sceneOfTriangles(tris);
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 200; ++i) {
        const Ray ray = makeRay(run.uniform3(-0.9f, 0.9f), run.direction());
        const Hit h = run.traceAgainstBruteForce(ray);
        run.require(!h.valid() || h.prim < n);  // the original wins the tie
    }
}

void nanInfRays(const std::optional<DatapathFormats>& f, TriangleTestKind t, HardCaseResult& r) {
    const Scene s = sphereInCubeScene(3, 1);
    CaseRun run(s, f, t, r);
    for (const Ray& ray : untraceableRays()) {
        run.require(!run.trace(ray).valid());
        run.require(!run.tracer().occluded(ray));
        run.require(!run.tracer().intersectBruteForce(ray).valid());
    }
}

void secondarySelfHit(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                      HardCaseResult& r) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> jitter(0.5f, 1.5f), sgn(-1.0f, 1.0f);
    std::vector<Triangle> tris;
    for (int e = -6; e <= 6; ++e) {
        const float scale = std::pow(10.0f, float(e));
        for (int k = 0; k < 2; ++k) {
            Triangle tri;
            const glm::vec3 base = scale * glm::vec3(jitter(rng) * (k ? -1.0f : 1.0f),
                                                     jitter(rng), -jitter(rng));
            const float size = k ? std::min(scale, 1.0f) : scale;
            for (glm::vec3& p : tri.p) p = base + size * glm::vec3(sgn(rng), sgn(rng), sgn(rng));
            tris.push_back(tri);
        }
    }
    const Scene s = sceneOfTriangles(tris);
    CaseRun run(s, f, t, r);
    for (uint32_t id = 0; id < tris.size(); ++id) {
        const Triangle& tri = tris[id];
        const glm::vec3 ng = glm::normalize(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]));
        for (int i = 0; i < 20; ++i) {
            float b1 = run.uniform(0.0f, 1.0f), b2 = run.uniform(0.0f, 1.0f);
            if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
            if (i % 5 == 0) b1 = 0.0f;  // on an edge
            const glm::vec3 p = (1.0f - b1 - b2) * tri.p[0] + b1 * tri.p[1] + b2 * tri.p[2];
            glm::vec3 d = run.direction();
            float c = glm::dot(d, ng);
            if (i % 4 == 0) d = glm::normalize(d - (c - 0.01f * (c < 0 ? -1.0f : 1.0f)) * ng);
            c = glm::dot(d, ng);
            if (c == 0.0f) continue;
            run.require(run.trace(makeRay(offsetRayOrigin(p, c > 0.0f ? ng : -ng,
                                                         f ? &f->intersection : nullptr),
                                         d))
                            .prim != id);
        }
    }
}

void grazingRays(const std::optional<DatapathFormats>& f, TriangleTestKind t, HardCaseResult& r) {
    const Scene s = sceneOfTriangles(makeSubdividedCube(glm::vec3(0.0f), 1.0f, 4));
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 250; ++i) {
        const int axis = i % 3;
        const float side = (i / 3) % 2 ? 1.0f : -1.0f;
        glm::vec3 p = run.uniform3(-0.5f, 0.5f);
        p[axis] = side;  // a point on a face
        glm::vec3 tangent = run.direction();
        tangent[axis] = 0.0f;
        if (glm::dot(tangent, tangent) == 0.0f) tangent[(axis + 1) % 3] = 1.0f;
        tangent = glm::normalize(tangent);
        glm::vec3 normal(0.0f);
        normal[axis] = side;
        const glm::vec3 d = tangent + 1e-3f * normal;  // toward the face at cos 1e-3
        run.require(run.trace(makeRay(p - 0.4f * d, d)).valid());
    }
}

void tinyFarTriangles(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                      HardCaseResult& r) {
    const Scene s = sceneOfTriangles(makeSubdividedCube(glm::vec3(0.0f), 0.01f, 2));
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 200; ++i) {
        const glm::vec3 org = 1e4f * run.direction();
        const glm::vec3 target = run.uniform3(-0.005f, 0.005f);
        run.require(run.trace(makeRay(org, target - org)).valid());
    }
}

void hugeCoordinateRange(const std::optional<DatapathFormats>& f, TriangleTestKind t,
                         HardCaseResult& r) {
    std::vector<Triangle> tris = makeSubdividedCube(glm::vec3(0.0f), 1e-3f, 2);
    const uint32_t tiny = uint32_t(tris.size());
    for (const Triangle& tri : makeSubdividedCube(glm::vec3(0.0f), 1e5f, 2)) tris.push_back(tri);
    const Scene s = sceneOfTriangles(tris);
    CaseRun run(s, f, t, r);
    for (int i = 0; i < 200; ++i) {
        const bool inside_tiny = i % 2 == 0;
        const glm::vec3 org = inside_tiny ? run.uniform3(-0.9e-3f, 0.9e-3f)
                                          : run.uniform(10.0f, 1000.0f) * run.direction();
        const Hit h = run.traceAgainstBruteForce(makeRay(org, run.direction()));
        run.require(h.valid() && (!inside_tiny || h.prim < tiny));
    }
}

/// Which guarantee of the header's table a case has.
enum class Guarantee { Always, Traversal, Watertight, WatertightProducts };

/// A case: its function, its guarantee, and the coordinates the formats must resolve: the
/// largest coordinate, and the smallest feature with the magnitude of coordinates around it.
struct CaseSpec {
    const char* name;
    CaseFn fn;
    Guarantee guarantee;
    double range, feature, feature_at;
};

const CaseSpec kCases[] = {
    {"closed_mesh_near", closedMeshNear, Guarantee::Watertight, 1.0, 0.5, 1.0},
    {"closed_mesh_far", closedMeshFar, Guarantee::Watertight, 2.3e5, 5.0, 2.3e5},
    {"shared_edges_vertices", sharedEdgesVertices, Guarantee::Watertight, 1.0, 0.25, 1.0},
    {"degenerate_triangles", degenerateTriangles, Guarantee::Always, 1.0, 0.25, 1.0},
    {"axis_parallel_rays", axisParallelRays, Guarantee::Traversal, 2.0, 0.3, 2.0},
    {"origin_on_split_plane", originOnSplitPlane, Guarantee::Traversal, 2.0, 0.3, 2.0},
    {"signed_zeros", signedZeros, Guarantee::Traversal, 2.0, 0.3, 2.0},
    {"coincident_triangles", coincidentTriangles, Guarantee::Traversal, 1.0, 0.5, 1.0},
    {"nan_inf_rays", nanInfRays, Guarantee::Always, 2.0, 0.3, 2.0},
    {"secondary_self_hit", secondarySelfHit, Guarantee::WatertightProducts, 1.5e6, 1e-6, 1e-6},
    {"grazing_rays", grazingRays, Guarantee::Watertight, 1.0, 4e-4, 1.0},
    {"tiny_far_triangles", tinyFarTriangles, Guarantee::Watertight, 1e4, 0.01, 1e4},
    {"huge_coordinate_range", hugeCoordinateRange, Guarantee::Watertight, 1e5, 1e-3, 1e-3},
};

const CaseSpec* findCase(const std::string& name) {
    for (const CaseSpec& c : kCases)
        if (name == c.name) return &c;
    return nullptr;
}

/// The format holds twice `range`, and its step at magnitude `feature_at` is below
/// feature / 8. Fixed point's step is absolute, and the triangle tests form products of two
/// coordinate differences, so there it must be below feature^2 / 8 (else the edge functions
/// of small triangles round to zero and the triangles vanish).
bool resolves(const NumberFormat& f, const CaseSpec& c) {
    if (!(2.0 * c.range < f.maxFinite())) return false;
    if (f.kind == NumberFormat::Kind::Fixed)
        return 8.0 * std::ldexp(1.0, -f.fraction_bits) <= c.feature * c.feature;
    const int emin = 2 - (1 << (f.exponent_bits - 1));
    const double step =
        std::ldexp(1.0, std::max(std::ilogb(c.feature_at), emin) - f.mantissa_bits);
    return 8.0 * step <= c.feature;
}

/// A float format that holds the products the triangle tests form of the case's coordinates
/// (4 x range^2): the offset origins of offsetRayOrigin, sized in the format's steps, then stay
/// off their surface.
bool holdsProducts(const NumberFormat& f, const CaseSpec& c) {
    return f.kind == NumberFormat::Kind::Float && 4.0 * c.range * c.range < f.maxFinite();
}

}  // namespace

Scene sceneOfTriangles(std::vector<Triangle> triangles) {
    Scene s;
    s.triangles = std::move(triangles);
    s.materials.push_back(Material{});
    return s;
}

Scene sphereInCubeScene(int cube_n, int sphere_level) {
    std::vector<Triangle> tris = makeSubdividedCube(glm::vec3(0.0f), 2.0f, cube_n);
    appendIcosphere(tris, glm::vec3(0.2f, -0.1f, 0.3f), 1.0f, sphere_level, 0);
    return sceneOfTriangles(tris);
}

Triangle degenerateLineTriangle() {
    Triangle line;
    line.p[0] = {-0.5f, -0.5f, 0.0f};
    line.p[1] = {0.0f, 0.0f, 0.0f};
    line.p[2] = {0.5f, 0.5f, 0.0f};
    return line;
}

Triangle degeneratePointTriangle() {
    Triangle point;
    point.p[0] = point.p[1] = point.p[2] = glm::vec3(0.25f, -0.25f, 0.125f);
    return point;
}

std::vector<Ray> untraceableRays() {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = kInfinity;
    return {
        makeRay({nan, 0, 0}, {0, 0, 1}),          makeRay({0, 0, 0}, {nan, 0, 1}),
        makeRay({inf, 0, 0}, {-1, 0, 0}),         makeRay({0, 0, 0}, {inf, 0, 0}),
        makeRay({0, 0, 0}, {-inf, 1, 0}),         makeRay({0, 0, 0}, {0, 0, 0}),
        makeRay({0, 0, 0}, {-0.0f, 0.0f, -0.0f}), makeRay({0, 0, 0}, {0, 0, 1}, nan, inf),
        makeRay({0, 0, 0}, {0, 0, 1}, 0.0f, nan), makeRay({0, 0, 0}, {0, 0, 1}, 2.0f, 1.0f),
    };
}

const std::vector<std::string>& hardCaseNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const CaseSpec& c : kCases) n.push_back(c.name);
        return n;
    }();
    return names;
}

std::vector<HardCaseResult> runHardCases(const std::optional<DatapathFormats>& formats,
                                         TriangleTestKind test) {
    std::vector<HardCaseResult> out;
    for (const CaseSpec& c : kCases) {
        HardCaseResult r;
        r.name = c.name;
        c.fn(formats, test, r);
        r.pass = r.failures == 0 && r.nan_hits == 0;
        out.push_back(r);
    }
    return out;
}

bool hardCaseGuaranteed(const std::string& case_name,
                        const std::optional<DatapathFormats>& formats, TriangleTestKind test) {
    const CaseSpec* c = findCase(case_name);
    if (!c) return false;
    const NumberFormat traversal = formats ? formats->traversal.format : NumberFormat::fp32();
    const NumberFormat intersection = formats ? formats->intersection : NumberFormat::fp32();
    // The float datapath, or a format path with conservative traversal.
    const bool conservative = !formats || formats->traversal.conservative ||
                              formats->traversal.format == NumberFormat::fp32();
    const bool resolved = conservative && resolves(traversal, *c) && resolves(intersection, *c);
    switch (c->guarantee) {
        case Guarantee::Always: return true;
        case Guarantee::Traversal: return resolved;
        case Guarantee::Watertight: return resolved && test == TriangleTestKind::Watertight;
        case Guarantee::WatertightProducts:
            return resolved && test == TriangleTestKind::Watertight &&
                   holdsProducts(intersection, *c);
    }
    return false;
}

}  // namespace rtsim
