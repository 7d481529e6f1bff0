// The function of one intersection-unit lane: the configured ray/triangle test of a prepared
// ray against a triangle record's bytes (as read from the memory image). The intersection
// unit (intersection_unit.h) times it; the analytic fidelity mode calls it directly. Beside it,
// the same lane in a number format (intersection.format).
// SystemC-free.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "datapath/intersect_triangle.h"
#include "datapath/intersect_triangle_format.h"
#include "datapath/triangle_record.h"
#include "datapath/triangle_test_watertight_lanes.h"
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

#if RTSIM_WATERTIGHT_LANES

/// A packet's lanes in groups of four for the four-lane watertight test
/// (datapath/triangle_test_watertight_lanes.h): group g holds lanes 4g .. 4g + 3, and is
/// `shared` when its prepared lanes share the shear's axis permutation. N: the packet's most
/// lanes, a multiple of four.
template <size_t N>
struct WatertightGroups {
    static_assert(N % 4 == 0 && N / 4 <= 32, "groups of four lanes, at most 32 groups");
    std::array<WatertightLanes4, N / 4> wt{};
    uint32_t shared = 0;  ///< bit g: group g's `lanes` share one permutation

    /// Group the lanes `lanes` of `prepared`.
    void prepare(const PreparedRay* prepared, uint64_t lanes) {
        shared = 0;
        for (size_t g = 0; g < N / 4; ++g) {
            const uint32_t in = uint32_t(lanes >> (4 * g)) & 15u;
            if (!in) continue;
            bool same = true, first = true;
            for (int i = 0; i < 4 && same; ++i) {
                if (!(in >> i & 1u)) continue;
                const WatertightRay& w = prepared[4 * g + size_t(i)].wt;
                if (first) {
                    wt[g].kx = w.kx;
                    wt[g].ky = w.ky;
                    wt[g].kz = w.kz;
                    first = false;
                } else if (!wt[g].sharesPermutation(w)) {
                    same = false;
                }
                wt[g].set(i, w);
            }
            if (same) shared |= 1u << g;
        }
    }
};

/// testTriangleLane (the watertight test) of every lane in `mask` against the record at
/// `bytes`, decoded once: four lanes at a time in the groups of `groups` that share their
/// permutation (prepared for at least `mask`'s lanes), lane by lane in the others and where
/// an edge function is an exact zero; lane l's hit goes to hits[l]. Returns the lanes that
/// hit. Bit for bit testTriangleLane of each lane.
template <size_t N>
uint64_t testWatertightLanes(const PreparedRay* prepared, const WatertightGroups<N>& groups,
                             const uint8_t* bytes, uint32_t tri_id, uint64_t mask, Hit* hits) {
    const TriangleRecord v = decodeRecord<TriangleRecord>(bytes);
    uint64_t hit_mask = 0;
    const uint64_t alone = testWatertightGroups(
        groups.wt.data(), int(N / 4), uint64_t(groups.shared), v, mask, hit_mask,
        [&](int l, const TriangleCandidate& cand) {
            Hit h;
            if (!acceptCandidate(cand, prepared[l].ray, tri_id, h)) return false;
            hits[l] = h;
            return true;
        });
    for (uint64_t m = alone; m; m &= m - 1) {
        const size_t l = size_t(__builtin_ctzll(m));
        Hit h;
        if (intersectTriangleWith<TriangleTestKind::Watertight>(prepared[l], &v, nullptr, tri_id,
                                                                h)) {
            hit_mask |= uint64_t(1) << l;
            hits[l] = h;
        }
    }
    return hit_mask;
}

#endif  // RTSIM_WATERTIGHT_LANES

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
