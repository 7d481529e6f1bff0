// The golden tracer over a two-level scene (scene/instanced_tree.h): the top-level kd-tree is
// walked by the same traversal as a triangle tree, with "test an instance" in place of "test a
// triangle": the ray is taken into the instance's object space (datapath/affine_transform.h),
// its constants are prepared there, and the object's tree is walked with the best hit so far.
// Hit distances are comparable across instances because the direction is transformed, not
// renormalised.

#include <stdexcept>

#include "datapath/affine_transform.h"
#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal.h"
#include "datapath/triangle_record_build.h"
#include "golden/tracer.h"

namespace rtsim {

GoldenTracer::GoldenTracer(const Scene& scene, const InstancedTree& instanced,
                           TriangleTestKind test, std::optional<DatapathFormats> formats)
    : scene_(scene), tree_(instanced.top), test_(test), formats_(formats), instanced_(&instanced) {
    if (formats_)
        throw std::invalid_argument(
            "two-level scenes are traced in the chip's float datapath only (no emulated "
            "number formats); flatten the scene to study formats");
    buildObjectRecords();
}

void GoldenTracer::buildObjectRecords() {
    for (const std::vector<Triangle>* tris : instanced_->object_triangles) {
        object_record_base_.push_back(uint32_t(test_ == TriangleTestKind::UnitTriangle
                                                   ? unit_records_.size()
                                                   : vertex_records_.size()));
        appendRecords(*tris);
    }
}

namespace {

/// Everything an instance visit needs, for one query.
struct InstancedQuery {
    const InstancedTree& it;
    const TriangleRecord* vertex_records;   ///< every object's, object after object
    const UnitTriangleRecord* unit_records;
    const uint32_t* record_base;            ///< object k's first record
    TraversalCounters& object_work;         ///< steps, leaves and tests in the objects' trees
};

/// Enter instance `index` with the world ray `ray`: walk its object's tree with the ray in
/// object space, updating `hit` (ids of the flattened scene). True if `hit` changed.
template <bool kAnyHit, TriangleTestKind kKind>
bool visitInstance(const InstancedQuery& q, uint32_t index, const Ray& ray, Hit& hit) {
    const SceneInstance& in = q.it.instances[index];
    const KdTree& tree = q.it.objects[in.object];
    const Ray obj = transformRay(in.to_object, in.identity, ray);
    if (tree.nodes.empty() || !isTraceable(obj)) return false;
    const PreparedRay pr = prepareRay(obj);
    const uint32_t base = q.record_base[in.object];
    const TriangleRecord* vr = q.vertex_records ? q.vertex_records + base : nullptr;
    const UnitTriangleRecord* ur = q.unit_records ? q.unit_records + base : nullptr;
    const uint32_t first = in.first_triangle;
    bool changed = false;
    auto intersect_tri = [&](uint32_t id, const Ray&, Hit& h) {
        const bool c = intersectTriangleWith<kKind>(pr, vr ? vr + id : nullptr,
                                                    ur ? ur + id : nullptr, first + id, h);
        changed |= c;
        return c;
    };
    TraversalCounters c;
    traverseKdTreeTraceable<kAnyHit>(tree.nodes.data(), tree.tri_ids.data(), tree.bounds, obj,
                                     hit, intersect_tri, &c);
    q.object_work += c;
    return changed;
}

template <bool kAnyHit, TriangleTestKind kKind>
Hit traceInstancedWith(const InstancedQuery& q, const Ray& ray, TraceCounters* counters) {
    Hit hit;
    const KdTree& top = q.it.top;
    if (top.nodes.empty() || !isTraceable(ray)) return hit;
    auto visit = [&](uint32_t index, const Ray& r, Hit& h) {
        return visitInstance<kAnyHit, kKind>(q, index, r, h);
    };
    TraversalCounters top_work;
    traverseKdTreeTraceable<kAnyHit>(top.nodes.data(), top.tri_ids.data(), top.bounds, ray, hit,
                                     visit, &top_work);
    if (counters) {
        TraversalCounters c = q.object_work;
        c.top_level_steps = top_work.traversal_steps;
        c.top_level_leaves = top_work.leaves_visited;
        c.instance_visits = top_work.intersection_tests;
        *counters += c;
    }
    return hit;
}

}  // namespace

template <bool kAnyHit>
Hit GoldenTracer::traceInstanced(const Ray& ray, TraceCounters* counters) const {
    TraversalCounters object_work;
    const InstancedQuery q{*instanced_, vertex_records_.empty() ? nullptr : vertex_records_.data(),
                           unit_records_.empty() ? nullptr : unit_records_.data(),
                           object_record_base_.data(), object_work};
    switch (test_) {
        case TriangleTestKind::Watertight:
            return traceInstancedWith<kAnyHit, TriangleTestKind::Watertight>(q, ray, counters);
        case TriangleTestKind::MollerTrumbore:
            return traceInstancedWith<kAnyHit, TriangleTestKind::MollerTrumbore>(q, ray, counters);
        case TriangleTestKind::UnitTriangle:
            return traceInstancedWith<kAnyHit, TriangleTestKind::UnitTriangle>(q, ray, counters);
    }
    return Hit{};
}

template Hit GoldenTracer::traceInstanced<false>(const Ray&, TraceCounters*) const;
template Hit GoldenTracer::traceInstanced<true>(const Ray&, TraceCounters*) const;

}  // namespace rtsim
