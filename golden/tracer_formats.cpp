// GoldenTracer's queries with the emulated reduced-precision datapaths: traversal in
// formats_->traversal (datapath/kd_traversal_format.h), triangle tests in
// formats_->intersection (datapath/intersect_triangle_format.h).
#include "datapath/intersect_triangle_format.h"
#include "datapath/kd_traversal_format.h"
#include "golden/tracer.h"

namespace rtsim {

Hit GoldenTracer::traceInFormats(const Ray& ray, bool any_hit, TraceCounters* counters) const {
    Hit hit;
    if (tree_.nodes.empty() || !isTraceable(ray)) return hit;
    const FormatPreparedRay pr = prepareRayInFormat(ray, formats_->intersection);
    const TriangleRecord* vr = vertex_records_.empty() ? nullptr : vertex_records_.data();
    const UnitTriangleRecord* ur = unit_records_.empty() ? nullptr : unit_records_.data();
    auto intersect_tri = [&](uint32_t id, const Ray&, Hit& h) {
        return intersectTriangleInFormat(test_, pr, vr ? vr + id : nullptr,
                                         ur ? ur + id : nullptr, id, h);
    };
    const KdNode* nodes = tree_.nodes.data();
    const uint32_t* ids = tree_.tri_ids.data();
    if (any_hit)
        traverseKdTreeInFormat<true>(nodes, ids, tree_.bounds, ray, formats_->traversal, hit,
                                     intersect_tri, counters);
    else
        traverseKdTreeInFormat<false>(nodes, ids, tree_.bounds, ray, formats_->traversal, hit,
                                      intersect_tri, counters);
    return hit;
}

Hit GoldenTracer::bruteForceInFormats(const Ray& ray) const {
    Hit hit;
    if (!isTraceable(ray)) return hit;
    const FormatPreparedRay pr = prepareRayInFormat(ray, formats_->intersection);
    for (size_t i = 0; i < scene_.triangles.size(); ++i) {
        const TriangleRecord* vr = vertex_records_.empty() ? nullptr : &vertex_records_[i];
        const UnitTriangleRecord* ur = unit_records_.empty() ? nullptr : &unit_records_[i];
        intersectTriangleInFormat(test_, pr, vr, ur, uint32_t(i), hit);
    }
    return hit;
}

}  // namespace rtsim
