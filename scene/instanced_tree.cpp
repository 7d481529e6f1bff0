#include "scene/instanced_tree.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace rtsim {

namespace {

/// World bounds of object box `b` under `a`: the eight corners mapped in double, the box of
/// them widened by 2^-20 of its largest coordinate magnitude and rounded outward to float.
/// The widening covers the float rounding of the ray's transform: the point a ray reaches at
/// t in object space is, in world space, within a few float ulps of where the exact inverse
/// would put it, and the top-level traversal must meet the instance there.
Aabb transformedBounds(const AffineTransform& a, const Aabb& b) {
    if (b.empty()) return Aabb{};
    glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p(corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                           corner & 4 ? b.hi.z : b.lo.z);
        for (int r = 0; r < 3; ++r) {
            const double w = double(a.m[r][0]) * p.x + double(a.m[r][1]) * p.y +
                             double(a.m[r][2]) * p.z + double(a.m[r][3]);
            lo[r] = std::min(lo[r], w);
            hi[r] = std::max(hi[r], w);
        }
    }
    double scale = 0.0;
    for (int r = 0; r < 3; ++r) scale = std::max({scale, std::fabs(lo[r]), std::fabs(hi[r])});
    const double pad = std::ldexp(scale, -20);
    Aabb out;
    for (int r = 0; r < 3; ++r) {
        lo[r] -= pad;
        hi[r] += pad;
        float l = float(lo[r]), h = float(hi[r]);
        if (double(l) > lo[r]) l = std::nextafter(l, -kInfinity);
        if (double(h) < hi[r]) h = std::nextafter(h, kInfinity);
        (&out.lo.x)[r] = l;
        (&out.hi.x)[r] = h;
    }
    return out;
}

/// The objects' triangles and the instances of `scene` (a scene without objects: one
/// identity instance of its flattened triangles; a scene with objects but, in this pose, no
/// instance — every node singular — has none), into `it`.
void takeInstances(InstancedTree& it, const Scene& scene) {
    it.object_triangles.clear();
    if (scene.objects.empty()) {
        it.object_triangles.push_back(&scene.triangles);
        SceneInstance whole;
        whole.name = "the whole scene";
        whole.identity = true;
        it.instances.assign(1, whole);
    } else {
        for (const SceneObject& o : scene.objects) it.object_triangles.push_back(&o.triangles);
        it.instances = scene.instances;
    }
}

/// The instances' bounds and the top-level tree over them.
void buildTopLevel(InstancedTree& it, const KdBuildParams& params) {
    it.instance_bounds.clear();
    for (const SceneInstance& in : it.instances)
        it.instance_bounds.push_back(transformedBounds(in.to_world, it.objects[in.object].bounds));
    it.top = buildKdTreeOverBoxes(it.instance_bounds, params);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

uint32_t InstancedTree::instanceOf(uint32_t prim) const {
    const auto it = std::upper_bound(
        instances.begin(), instances.end(), prim,
        [](uint32_t p, const SceneInstance& in) { return p < in.first_triangle; });
    return uint32_t(it - instances.begin()) - 1;
}

Triangle InstancedTree::worldTriangle(uint32_t prim) const {
    const SceneInstance& in = instances[instanceOf(prim)];
    Triangle t = (*object_triangles[in.object])[prim - in.first_triangle];
    if (in.identity) return t;
    for (int k = 0; k < 3; ++k) {
        t.p[k] = transformPoint(in.to_world, t.p[k]);
        t.n[k] = transformNormal(in.to_object, t.n[k]);
    }
    return t;
}

bool wantsTwoLevel(const Scene& scene) {
    if (scene.instances.size() > 1) return true;
    for (const SceneInstance& in : scene.instances)
        if (!in.identity) return true;
    return false;
}

InstancedTree buildInstancedTree(const Scene& scene, const KdBuildParams& params) {
    const auto t0 = std::chrono::steady_clock::now();
    InstancedTree it;
    takeInstances(it, scene);
    it.objects.reserve(it.object_triangles.size());
    for (const std::vector<Triangle>* tris : it.object_triangles)
        it.objects.push_back(buildKdTree(*tris, params));
    const auto t1 = std::chrono::steady_clock::now();
    buildTopLevel(it, params);
    it.top_build_seconds = secondsSince(t1);
    it.build_seconds = secondsSince(t0);
    return it;
}

double updateInstances(InstancedTree& it, const Scene& posed, const KdBuildParams& params) {
    const auto t0 = std::chrono::steady_clock::now();
    // The scene the trees were built from may be gone (a previous pose): compare with the
    // trees' own triangle counts, not through the old pointers.
    takeInstances(it, posed);
    bool same = it.objects.size() == it.object_triangles.size();
    for (size_t k = 0; same && k < it.objects.size(); ++k)
        same = it.objects[k].stats.triangles == it.object_triangles[k]->size();
    if (!same)
        throw std::invalid_argument("updateInstances: the posed scene's objects are not the ones "
                                    "the trees were built for");
    buildTopLevel(it, params);
    it.top_build_seconds = secondsSince(t0);
    return it.top_build_seconds;
}

}  // namespace rtsim
