// intersectTriangle (datapath/intersect_triangle.h) with the test computed in a NumberFormat
// (datapath/triangle_test_format.h): the same [tmin, tmax] range and tie-break.
#pragma once

#include <cstdint>

#include "datapath/intersect_triangle.h"
#include "datapath/triangle_test_format.h"

namespace rtsim {

/// A ray with the per-ray constants of every test, in one format.
struct FormatPreparedRay {
    Ray ray;                 ///< the ray as traced, with its [tmin, tmax]
    FormatArith arith{NumberFormat::fp32()};  ///< the intersection datapath's format
    FormatWatertightRay wt;  ///< shear constants of the watertight test, in the format
};

/// Precompute the per-ray constants in `format`; `ray` must be traceable.
inline FormatPreparedRay prepareRayInFormat(const Ray& ray, const NumberFormat& format) {
    FormatPreparedRay p;
    p.ray = ray;
    p.arith = FormatArith(format);
    p.wt = makeFormatWatertightRay(p.arith, ray);
    return p;
}

/// intersectTriangleWith with the test `kKind` in the ray's format.
template <TriangleTestKind kKind>
bool intersectTriangleInFormat(const FormatPreparedRay& ray, const TriangleRecord* vertices,
                               const UnitTriangleRecord* unit, uint32_t tri_id, Hit& hit) {
    TriangleCandidate c;
    bool crossed = false;
    if constexpr (kKind == TriangleTestKind::Watertight)
        crossed = intersectWatertightInFormat(ray.arith, ray.wt, *vertices, c);
    else if constexpr (kKind == TriangleTestKind::MollerTrumbore)
        crossed = intersectMollerTrumboreInFormat(ray.arith, ray.ray, *vertices, c);
    else
        crossed = intersectUnitTriangleInFormat(ray.arith, ray.ray, *unit, c);
    return crossed && acceptCandidate(c, ray.ray, tri_id, hit);
}

/// intersectTriangleInFormat with the test `kind` chosen at run time.
inline bool intersectTriangleInFormat(TriangleTestKind kind, const FormatPreparedRay& ray,
                                      const TriangleRecord* vertices,
                                      const UnitTriangleRecord* unit, uint32_t tri_id, Hit& hit) {
    switch (kind) {
        case TriangleTestKind::Watertight:
            return intersectTriangleInFormat<TriangleTestKind::Watertight>(ray, vertices, unit,
                                                                           tri_id, hit);
        case TriangleTestKind::MollerTrumbore:
            return intersectTriangleInFormat<TriangleTestKind::MollerTrumbore>(ray, vertices,
                                                                               unit, tri_id, hit);
        case TriangleTestKind::UnitTriangle:
            return intersectTriangleInFormat<TriangleTestKind::UnitTriangle>(ray, vertices, unit,
                                                                             tri_id, hit);
    }
    return false;
}

}  // namespace rtsim
