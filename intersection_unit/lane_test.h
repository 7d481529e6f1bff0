// The function of one intersection-unit lane: the configured ray/triangle test of a prepared
// ray against a triangle record's bytes (as read from the memory image). The intersection
// unit (intersection_unit.h) times it; the analytic fidelity mode calls it directly. Beside it,
// the same lane in a number format (intersection.format).
// SystemC-free.
#pragma once

#include <cstdint>
#include <type_traits>

#include "datapath/intersect_triangle.h"
#include "datapath/intersect_triangle_format.h"
#include "datapath/triangle_record.h"
#include "intersection_unit/iu_config.h"

namespace rtsim::iu {

/// Test `ray` against the record at `bytes` (kTriangleRecordBytes) of triangle `tri_id` with
/// `test`. `hit` comes in empty; returns true and fills it with the crossing inside the
/// ray's interval.
inline bool testTriangleLane(TriangleTestKind test, const PreparedRay& ray, const uint8_t* bytes,
                             uint32_t tri_id, Hit& hit) {
    auto run = [&](auto kind) {
        constexpr TriangleTestKind kKind = decltype(kind)::value;
        if constexpr (kKind == TriangleTestKind::UnitTriangle) {
            UnitTriangleRecord u = decodeRecord<UnitTriangleRecord>(bytes);
            return intersectTriangleWith<kKind>(ray, nullptr, &u, tri_id, hit);
        } else {
            TriangleRecord v = decodeRecord<TriangleRecord>(bytes);
            return intersectTriangleWith<kKind>(ray, &v, nullptr, tri_id, hit);
        }
    };
    switch (test) {
        case TriangleTestKind::Watertight:
            return run(std::integral_constant<TriangleTestKind, TriangleTestKind::Watertight>{});
        case TriangleTestKind::MollerTrumbore:
            return run(
                std::integral_constant<TriangleTestKind, TriangleTestKind::MollerTrumbore>{});
        case TriangleTestKind::UnitTriangle:
            return run(std::integral_constant<TriangleTestKind, TriangleTestKind::UnitTriangle>{});
    }
    return false;
}

/// testTriangleLane with the test computed in the format `ray` was prepared in
/// (prepareRayInFormat: intersection.format), the golden model's format test
/// (datapath/intersect_triangle_format.h).
inline bool testTriangleLaneInFormat(TriangleTestKind test, const FormatPreparedRay& ray,
                                     const uint8_t* bytes, uint32_t tri_id, Hit& hit) {
    if (test == TriangleTestKind::UnitTriangle) {
        const UnitTriangleRecord u = decodeRecord<UnitTriangleRecord>(bytes);
        return intersectTriangleInFormat(test, ray, nullptr, &u, tri_id, hit);
    }
    const TriangleRecord v = decodeRecord<TriangleRecord>(bytes);
    return intersectTriangleInFormat(test, ray, &v, nullptr, tri_id, hit);
}

}  // namespace rtsim::iu
