// The packet kernel of GoldenTracer's packet queries (golden/tracer_packets.cpp): the lanes of
// one packet, prepared by the caller, through the tree (datapath/kd_traversal_packet.h) with
// the triangle test kKind, the watertight test four lanes at a time where a group of four
// shares its shear permutation (all eight at once where the lanes type is that wide). Written
// once over a lanes type L (the traversal's SIMD arithmetic): SseLanes in
// golden/tracer_packets.cpp, eight AVX lanes in golden/tracer_packets_avx2.cpp, which includes
// this header after switching its instruction set. Templates only, for that reason:
// PacketLanes and every other header it uses come before (golden/packet_lanes.h).
#pragma once

#include <cstdint>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal_packet.h"
#include "datapath/triangle_test_watertight_lanes.h"
#include "golden/packet_lanes.h"

namespace rtsim::packet_kernel {

#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

/// The packet traversal of the lanes `packet` of `p` (prepared, signs shared, each clipped to
/// the root cell) with the triangle test kKind and the lanes type L. Lane l's hit goes to
/// hits[l]; its work to `work` if `count` (else `work` is left alone), and then the nodes it
/// visits to *work.visits if that is not null.
template <bool kAnyHit, TriangleTestKind kKind, class L>
void tracePacketWith(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work, bool count) {
    static_assert(L::kLanes == kPacketLanes, "the lanes type holds the packet");
    auto one_by_one = [&](uint32_t id, uint32_t active, Hit* h) {
        uint32_t replaced = 0;
        for (; active; active &= active - 1) {
            const int l = __builtin_ctz(active);
            if (intersectTriangleWith<kKind>(p.preparedRay(l), vr ? vr + id : nullptr,
                                             ur ? ur + id : nullptr, id, h[l]))
                replaced |= 1u << l;
        }
        return replaced;
    };
    // Every lane in one test where the lanes type is that wide and the groups share the
    // permutation (L::kWideWatertight: the AVX2 kernel's eight lanes).
    [[maybe_unused]] const bool wide = [&] {
        if constexpr (L::kWideWatertight)
            return p.four_lane_groups == (1u << kPacketGroups) - 1u && L::sharePermutation(p.wt);
        return false;
    }();
    [[maybe_unused]] const auto wide_ray = [&] {
        if constexpr (L::kWideWatertight) return L::wideRay(p.wt);
        else return 0;
    }();
    auto intersect = [&](uint32_t id, uint32_t active, Hit* h) {
        if (kKind != TriangleTestKind::Watertight) return one_by_one(id, active, h);
        uint32_t replaced = 0;
        // A crossing lane takes the candidate if it is in the ray's interval and beats the
        // lane's best hit.
        auto take = [&p, h, id](int l, const TriangleCandidate& cand) {
            return acceptCandidate(cand, p.rays[l], id, h[l]);
        };
        if constexpr (L::kWideWatertight) {
            if (wide) {
                alignas(32) float t[kPacketLanes], u[kPacketLanes], v[kPacketLanes];
                uint32_t crossed = 0, exact_zero = 0;
                L::intersectWide(wide_ray, vr[id], t, u, v, crossed, exact_zero);
                replaced = forEachCandidate(t, u, v, crossed & active, take);
                // An exact zero edge function: the scalar test decides it in double.
                if (const uint32_t zero = exact_zero & active) replaced |= one_by_one(id, zero, h);
                return replaced;
            }
        }
        const uint32_t alone =
            testWatertightGroups(p.wt, kPacketGroups, p.four_lane_groups, vr[id], active,
                                 replaced, take);
        if (alone) replaced |= one_by_one(id, alone, h);
        return replaced;
    };
    const KdNode* nodes = tree.nodes.data();
    const uint32_t* ids = tree.tri_ids.data();
    if (count && work.visits)
        traverseKdTreePacket<kAnyHit, true, true, L>(nodes, ids, p.lanes, p.hit_margin, packet,
                                                     p.tnear, p.tfar, hits, intersect, work);
    else if (count)
        traverseKdTreePacket<kAnyHit, true, false, L>(nodes, ids, p.lanes, p.hit_margin, packet,
                                                      p.tnear, p.tfar, hits, intersect, work);
    else
        traverseKdTreePacket<kAnyHit, false, false, L>(nodes, ids, p.lanes, p.hit_margin, packet,
                                                       p.tnear, p.tfar, hits, intersect, work);
}

#endif

}  // namespace rtsim::packet_kernel
