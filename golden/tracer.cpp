#include "golden/tracer.h"

#include "datapath/affine_transform.h"
#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal.h"
#include "datapath/triangle_record_build.h"

namespace rtsim {

GoldenTracer::GoldenTracer(const Scene& scene, const KdTree& tree, TriangleTestKind test,
                           std::optional<DatapathFormats> formats)
    : scene_(scene), tree_(tree), test_(test), formats_(formats) {
    appendRecords(scene.triangles);
}

void GoldenTracer::appendRecords(const std::vector<Triangle>& triangles) {
    if (test_ == TriangleTestKind::UnitTriangle) {
        unit_records_.reserve(unit_records_.size() + triangles.size());
        for (const Triangle& t : triangles)
            unit_records_.push_back(makeUnitTriangleRecord(t.p[0], t.p[1], t.p[2]));
    } else {
        vertex_records_.reserve(vertex_records_.size() + triangles.size());
        for (size_t i = 0; i < triangles.size(); ++i) {
            const Triangle& t = triangles[i];
            vertex_records_.push_back(makeTriangleRecord(t.p[0], t.p[1], t.p[2], uint32_t(i)));
        }
    }
}

void GoldenTracer::testEvery(const Ray& ray, uint32_t record_base, size_t count,
                             uint32_t first_id, Hit& hit) const {
    if (!isTraceable(ray)) return;
    const PreparedRay pr = prepareRay(ray);
    for (size_t i = 0; i < count; ++i) {
        const size_t r = record_base + i;
        const TriangleRecord* vr = vertex_records_.empty() ? nullptr : &vertex_records_[r];
        const UnitTriangleRecord* ur = unit_records_.empty() ? nullptr : &unit_records_[r];
        intersectTriangle(test_, pr, vr, ur, first_id + uint32_t(i), hit);
    }
}

Hit GoldenTracer::intersectBruteForce(const Ray& ray) const {
    if (formats_) return bruteForceInFormats(ray);
    Hit hit;
    if (!isTraceable(ray)) return hit;
    if (!instanced_) {
        testEvery(ray, 0, scene_.triangles.size(), 0, hit);
        return hit;
    }
    for (const SceneInstance& in : instanced_->instances)
        testEvery(transformRay(in.to_object, in.identity, ray), object_record_base_[in.object],
                  instanced_->object_triangles[in.object]->size(), in.first_triangle, hit);
    return hit;
}

namespace {

/// Trace through the tree with the tracer's records and the test kKind; kAnyHit stops at the
/// first hit; kLog appends the nodes visited to *visits.
template <bool kAnyHit, bool kLog, TriangleTestKind kKind>
Hit traceTreeWith(const KdTree& tree, const std::vector<TriangleRecord>& vertex_records,
                  const std::vector<UnitTriangleRecord>& unit_records, const Ray& ray,
                  TraceCounters* counters, std::vector<KdNodeVisit>* visits) {
    Hit hit;
    if (tree.nodes.empty() || !isTraceable(ray)) return hit;
    const PreparedRay pr = prepareRay(ray);
    const TriangleRecord* vr = vertex_records.empty() ? nullptr : vertex_records.data();
    const UnitTriangleRecord* ur = unit_records.empty() ? nullptr : unit_records.data();
    auto intersect_tri = [&](uint32_t id, const Ray&, Hit& h) {
        return intersectTriangleWith<kKind>(pr, vr ? vr + id : nullptr, ur ? ur + id : nullptr,
                                            id, h);
    };
    // isTraceable was checked above: the traversal does not check it again.
    traverseKdTreeTraceable<kAnyHit, kLog>(tree.nodes.data(), tree.tri_ids.data(), tree.bounds,
                                           ray, hit, intersect_tri, counters, visits);
    return hit;
}

/// traceTreeWith with the test chosen once per ray, outside the traversal loop.
template <bool kAnyHit, bool kLog = false>
Hit traceTree(const KdTree& tree, TriangleTestKind test,
              const std::vector<TriangleRecord>& vertex_records,
              const std::vector<UnitTriangleRecord>& unit_records, const Ray& ray,
              TraceCounters* counters, std::vector<KdNodeVisit>* visits = nullptr) {
    switch (test) {
        case TriangleTestKind::Watertight:
            return traceTreeWith<kAnyHit, kLog, TriangleTestKind::Watertight>(
                tree, vertex_records, unit_records, ray, counters, visits);
        case TriangleTestKind::MollerTrumbore:
            return traceTreeWith<kAnyHit, kLog, TriangleTestKind::MollerTrumbore>(
                tree, vertex_records, unit_records, ray, counters, visits);
        case TriangleTestKind::UnitTriangle:
            return traceTreeWith<kAnyHit, kLog, TriangleTestKind::UnitTriangle>(
                tree, vertex_records, unit_records, ray, counters, visits);
    }
    return Hit{};
}

/// The query `trace(counters)` of a ray whose walk leaves no record of its nodes (the two-level
/// form, emulated formats): its work added to `counters` and, unshared, to `visits` as one
/// kAloneWork record.
template <class Trace>
auto withoutWalkRecord(TraceCounters* counters, std::vector<KdNodeVisit>& visits, Trace&& trace) {
    TraceCounters own;
    const auto result = trace(&own);
    if (counters) *counters += own;
    visits.push_back({kAloneWork, 1u, uint32_t(own.work()), false});
    return result;
}

}  // namespace

template <bool kAnyHit>
Hit GoldenTracer::traceRay(const Ray& ray, TraceCounters* counters,
                           std::vector<KdNodeVisit>* visits) const {
    if (visits && (instanced_ || formats_))
        return withoutWalkRecord(counters, *visits,
                                 [&](TraceCounters* c) { return traceRay<kAnyHit>(ray, c, nullptr); });
    if (visits)
        return traceTree<kAnyHit, true>(tree_, test_, vertex_records_, unit_records_, ray, counters,
                                         visits);
    if (instanced_) return traceInstanced<kAnyHit>(ray, counters);
    if (formats_) return traceInFormats(ray, kAnyHit, counters);
    return traceTree<kAnyHit>(tree_, test_, vertex_records_, unit_records_, ray, counters);
}

Hit GoldenTracer::intersect(const Ray& ray, TraceCounters* counters,
                            std::vector<KdNodeVisit>* visits) const {
    return traceRay<false>(ray, counters, visits);
}

uint64_t GoldenTracer::floatTraversalWork(const Ray& ray, bool any_hit) const {
    TraceCounters c;
    if (any_hit)
        traceTree<true>(tree_, test_, vertex_records_, unit_records_, ray, &c);
    else
        traceTree<false>(tree_, test_, vertex_records_, unit_records_, ray, &c);
    return c.traversal_steps + c.intersection_tests;
}

bool GoldenTracer::occluded(const Ray& ray, TraceCounters* counters,
                            std::vector<KdNodeVisit>* visits) const {
    return traceRay<true>(ray, counters, visits).valid();
}

}  // namespace rtsim
