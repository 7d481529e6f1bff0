// GoldenTracer's queries with the emulated reduced-precision datapaths: traversal in
// formats_->traversal (datapath/kd_traversal_format.h), triangle tests in
// formats_->intersection (datapath/intersect_triangle_format.h), with the per-ray work cap of
// formats_->work_cap.
#include <algorithm>
#include <cmath>
#include <cstdint>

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
    uint64_t budget = UINT64_MAX;
    if (formats_->work_cap > 0.0) {
        const double reference = std::max<double>(
            double(floatTraversalWork(ray, any_hit)), std::max(tree_.stats.max_depth, 1u));
        const double work = std::ceil(formats_->work_cap * reference);
        if (work < 1.8e19) budget = uint64_t(work);
    }
    if (any_hit)
        traverseKdTreeInFormat<true>(nodes, ids, tree_.bounds, ray, formats_->traversal, hit,
                                     intersect_tri, counters, budget);
    else
        traverseKdTreeInFormat<false>(nodes, ids, tree_.bounds, ray, formats_->traversal, hit,
                                      intersect_tri, counters, budget);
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
