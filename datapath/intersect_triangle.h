// One entry point for every ray/triangle test: the golden model's traversal and the chip's
// intersection unit call this with the record bytes they fetched, so both apply the same
// test, the same [tmin, tmax] range and the same tie-break.
#pragma once

#include <cstdint>

#include "datapath/ray.h"
#include "datapath/triangle_candidate.h"
#include "datapath/triangle_record.h"
#include "datapath/triangle_test.h"
#include "datapath/triangle_test_moller.h"
#include "datapath/triangle_test_unit.h"
#include "datapath/triangle_test_watertight.h"

namespace rtsim {

/// A ray with the per-ray constants of every test, computed once before traversal.
struct PreparedRay {
    Ray ray;           ///< the ray as traced, with its [tmin, tmax]
    WatertightRay wt;  ///< shear constants of the watertight test
};

/// Precompute the per-ray constants; `ray` must be traceable (isTraceable).
RTSIM_FORCE_INLINE PreparedRay prepareRay(const Ray& ray) {
    PreparedRay p;
    p.ray = ray;
    p.wt = makeWatertightRay(ray);
    return p;
}

/// The common tail of every test: a crossing `c` of triangle `tri_id` replaces `hit` (and the
/// function returns true) if it lies in [ray.tmin, ray.tmax] and beats `hit` under closerHit.
RTSIM_FORCE_INLINE bool acceptCandidate(const TriangleCandidate& c, const Ray& ray,
                                        uint32_t tri_id, Hit& hit) {
    if (!(c.t >= ray.tmin && c.t <= ray.tmax)) return false;
    if (!closerHit(c.t, tri_id, hit)) return false;
    hit.t = c.t;
    hit.u = c.u;
    hit.v = c.v;
    hit.prim = tri_id;
    return true;
}

/// Intersect one triangle with the test `kKind`, chosen at compile time (callers that test
/// many triangles with one test dispatch once, outside their loop). The watertight and
/// Möller–Trumbore tests read `vertices`, the unit-triangle test reads `unit`; the other may
/// be null. If the crossing lies in [ray.tmin, ray.tmax] and beats `hit` under closerHit
/// (smaller t, then smaller id), `hit` is replaced and the function returns true.
template <TriangleTestKind kKind>
RTSIM_FORCE_INLINE bool intersectTriangleWith(const PreparedRay& ray,
                                              const TriangleRecord* vertices,
                                              const UnitTriangleRecord* unit, uint32_t tri_id,
                                              Hit& hit) {
    TriangleCandidate c;
    bool crossed = false;
    if constexpr (kKind == TriangleTestKind::Watertight)
        crossed = intersectWatertight(ray.wt, *vertices, c);
    else if constexpr (kKind == TriangleTestKind::MollerTrumbore)
        crossed = intersectMollerTrumbore(ray.ray, *vertices, c);
    else
        crossed = intersectUnitTriangle(ray.ray, *unit, c);
    return crossed && acceptCandidate(c, ray.ray, tri_id, hit);
}

/// intersectTriangleWith with the test `kind` chosen at run time.
inline bool intersectTriangle(TriangleTestKind kind, const PreparedRay& ray,
                              const TriangleRecord* vertices, const UnitTriangleRecord* unit,
                              uint32_t tri_id, Hit& hit) {
    switch (kind) {
        case TriangleTestKind::Watertight:
            return intersectTriangleWith<TriangleTestKind::Watertight>(ray, vertices, unit,
                                                                       tri_id, hit);
        case TriangleTestKind::MollerTrumbore:
            return intersectTriangleWith<TriangleTestKind::MollerTrumbore>(ray, vertices, unit,
                                                                           tri_id, hit);
        case TriangleTestKind::UnitTriangle:
            return intersectTriangleWith<TriangleTestKind::UnitTriangle>(ray, vertices, unit,
                                                                         tri_id, hit);
    }
    return false;
}

}  // namespace rtsim
