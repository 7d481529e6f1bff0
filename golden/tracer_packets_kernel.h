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
/// hits[l]; its work to `work` if `count` (else `work` is left alone).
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
    // The lanes of `crossed` (bit k: lane base + k) whose candidate (t[k], u[k], v[k]) is in
    // the ray's interval and beats its best hit take it; returns those lanes.
    auto accept = [&](const float* t, const float* u, const float* v, uint32_t crossed,
                      int base, uint32_t id, Hit* h) {
        uint32_t replaced = 0;
        for (uint32_t c = crossed; c; c &= c - 1) {
            const int k = __builtin_ctz(c);
            TriangleCandidate cand;
            cand.t = t[k];
            cand.u = u[k];
            cand.v = v[k];
            if (acceptCandidate(cand, p.rays[base + k], id, h[base + k]))
                replaced |= 1u << (base + k);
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
        uint32_t replaced = 0, alone = 0;
        if constexpr (L::kWideWatertight) {
            if (wide) {
                alignas(32) float t[kPacketLanes], u[kPacketLanes], v[kPacketLanes];
                uint32_t crossed = 0, exact_zero = 0;
                L::intersectWide(wide_ray, vr[id], t, u, v, crossed, exact_zero);
                replaced = accept(t, u, v, crossed & active, 0, id, h);
                // An exact zero edge function: the scalar test decides it in double.
                if (const uint32_t zero = exact_zero & active) replaced |= one_by_one(id, zero, h);
                return replaced;
            }
        }
        for (int g = 0; g < kPacketGroups; ++g) {
            const uint32_t in = (active >> (4 * g)) & 15u;
            if (!in) continue;
            if (!(p.four_lane_groups >> g & 1u)) {
                alone |= in << (4 * g);
                continue;
            }
            const WatertightLanesResult res = intersectWatertight4(p.wt[g], vr[id]);
            if (const uint32_t crossed = res.crossed & in) {
                alignas(16) float t[4], u[4], v[4];
                _mm_store_ps(t, res.t);
                _mm_store_ps(u, res.u);
                _mm_store_ps(v, res.v);
                replaced |= accept(t, u, v, crossed, 4 * g, id, h);
            }
            // An exact zero edge function: the scalar test decides it in double.
            alone |= (res.exact_zero & in) << (4 * g);
        }
        if (alone) replaced |= one_by_one(id, alone, h);
        return replaced;
    };
    if (count)
        traverseKdTreePacket<kAnyHit, true, L>(tree.nodes.data(), tree.tri_ids.data(), p.lanes,
                                               p.hit_margin, packet, p.tnear, p.tfar, hits,
                                               intersect, work);
    else
        traverseKdTreePacket<kAnyHit, false, L>(tree.nodes.data(), tree.tri_ids.data(), p.lanes,
                                                p.hit_margin, packet, p.tnear, p.tfar, hits,
                                                intersect, work);
}

#endif

}  // namespace rtsim::packet_kernel
