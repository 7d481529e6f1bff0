// Rays through the kd-tree as one packet of 4 * G lanes, each lane bit for bit the single-ray
// traversal of datapath/kd_traversal.h: the same cells in the same order, the same triangle
// tests, the same hit and the same counts of steps, leaves and tests. The golden model's fast
// path for coherent rays (golden/tracer_packets.cpp); the steps run four lanes at a time in
// SSE2 (kdTraversalStepLanes when a lane is parallel to the axis or its plane distance
// overflows, the crossing rule alone when none is).
//
// Why each lane does what it would alone. The lanes must share the sign of their direction on
// every axis (the caller traces other rays one by one), so at every inner node they agree on
// which child comes first. The packet descends into the first child with the lanes that visit
// it, and defers the second child with the lanes that visit it; when no lane visits the first
// child it goes straight to the second. A lane therefore meets its cells in the order it would
// alone: only other lanes act in between, and they do not touch its hit. Two rules keep the
// early termination the same:
//  - A lane that visits only the second child would descend into it at once, without the
//    check against its best hit that a deferred cell gets; such lanes are marked in the
//    deferred entry (`unchecked`) and are not dropped when it is taken.
//  - Every other lane of a deferred entry is dropped, as it would be alone, when the cell
//    starts (with slack) beyond its best hit at the time the entry is taken.
// An any-hit lane leaves the packet at its first hit, and its tests stop there too.
// Tests: tests/golden/tracer_packets_test.cpp (every lane against the single-ray query).
#pragma once

#include <cstdint>

#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_lanes.h"

namespace rtsim {

#if RTSIM_KD_TRAVERSAL_LANES

/// The work of a packet traversal of G groups of four lanes, counted per group and per set of
/// active lanes in the group (index: the group's 4-bit mask), so the hot loop increments one
/// counter per group and step, leaf or test; addTo turns the counts into each lane's
/// TraversalCounters.
template <int G>
struct KdPacketWork {
    uint32_t steps[G][16] = {};
    uint32_t leaves[G][16] = {};
    uint32_t tests[G][16] = {};

    /// Count one step (leaf, test) of the lanes `active` in `counts`.
    static RTSIM_FORCE_INLINE void count(uint32_t (&counts)[G][16], uint32_t active) {
        for (int g = 0; g < G; ++g) ++counts[g][(active >> (4 * g)) & 15u];
    }
    /// Count `n` tests of the lanes `active`.
    RTSIM_FORCE_INLINE void countTests(uint32_t active, uint32_t n) {
        for (int g = 0; g < G; ++g) tests[g][(active >> (4 * g)) & 15u] += n;
    }
    /// Add lane l's work to counters[l] for each lane l set in `lanes`.
    void addTo(TraversalCounters* counters, uint32_t lanes) const {
        for (int l = 0; l < 4 * G; ++l) {
            if (!(lanes >> l & 1u)) continue;
            const int g = l / 4, bit = l % 4;
            TraversalCounters& c = counters[l];
            for (unsigned m = 1; m < 16; ++m) {
                if (!(m >> bit & 1u)) continue;
                c.traversal_steps += steps[g][m];
                c.leaves_visited += leaves[g][m];
                c.intersection_tests += tests[g][m];
            }
        }
    }
};

/// The traversal loop from the root for the lanes `lanes` of `r` (prepared by
/// makeTraversalRay, one sign of the direction per axis among them), each already clipped to
/// the root cell: lane l inside [tnear[l], tfar[l]], with early-termination slack
/// hit_margin[l] (arrays of 4 * G, 16-byte aligned). `intersect(triangle_index, lanes, hits)
/// -> uint32_t` tests one triangle in the given lanes and returns the lanes whose hit it
/// replaced (the closerHit rule and the ray's [tmin, tmax] are its business, as for
/// traverseKdTree). hits[l] comes in as lane l's best hit so far. kAnyHit: a lane stops at
/// its first hit.
template <bool kAnyHit, int G, class IntersectLanes>
void traverseKdTreePacket(const KdNode* nodes, const uint32_t* tri_ids,
                          const KdLaneRays<4 * G>& r, const float* hit_margin, uint32_t lanes,
                          const float* tnear0, const float* tfar0, Hit* hits,
                          IntersectLanes& intersect, KdPacketWork<G>& work) {
    struct Deferred {
        __m128 tnear[G], tfar[G];
        uint32_t node;
        uint32_t lanes;      ///< lanes that visit the cell
        uint32_t unchecked;  ///< of which those that are not dropped by their best hit
    };
    Deferred stack[kKdStackSize + 1];
    int sp = 0;
    uint32_t index = 0;
    uint32_t active = lanes;
    uint32_t finished = 0;  // any-hit lanes that have hit
    __m128 tnear[G], tfar[G];
    for (int g = 0; g < G; ++g) {
        tnear[g] = _mm_load_ps(tnear0 + 4 * g);
        tfar[g] = _mm_load_ps(tfar0 + 4 * g);
    }
    auto group = [](uint32_t mask, int g) { return (mask >> (4 * g)) & 15u; };
    for (;;) {
        KdNode node = nodes[index];
        bool descended = true;
        while (!node.isLeaf()) {
            KdPacketWork<G>::count(work.steps, active);
            const int a = node.axis();
            const uint32_t left_child = node.leftChild();
            // The lanes share the sign: the right child is first on a negative direction.
            const bool right_first = (r.negative_bits[a] & active) != 0;
            const __m128 split = _mm_set1_ps(node.split());
            // Each group's visits and intervals in the first and the second child.
            uint32_t first = 0, second = 0;
            __m128 first_tnear[G], first_tfar[G], second_tnear[G], second_tfar[G];
            // Every group, active or not: a branch on the group's lanes would mispredict
            // more often than the arithmetic costs.
#pragma GCC unroll 8
            for (int g = 0; g < G; ++g) {
                const uint32_t in = group(active, g);
                // The common case, every lane crossing the plane at a finite t:
                // kdTraversalStep's crossing rule alone (lo / hi finite; a lane parallel to
                // the axis has an infinite margin, so it takes the general step below).
                const __m128 t_split = _mm_mul_ps(_mm_sub_ps(split, _mm_load_ps(&r.org[a][4 * g])),
                                                  _mm_load_ps(&r.inv_dir[a][4 * g]));
                const __m128 margin = _mm_load_ps(&r.t_margin[a][4 * g]);
                const __m128 lo = _mm_sub_ps(t_split, margin);
                const __m128 hi = _mm_add_ps(t_split, margin);
                // x - x is NaN exactly when x is not finite.
                const uint32_t odd = uint32_t(_mm_movemask_ps(_mm_cmpunord_ps(
                                         _mm_sub_ps(lo, lo), _mm_sub_ps(hi, hi)))) &
                                     in;
                uint32_t f, s;
                if (__builtin_expect(odd == 0, 1)) {
                    f = uint32_t(_mm_movemask_ps(_mm_cmple_ps(tnear[g], hi)));
                    s = uint32_t(_mm_movemask_ps(_mm_cmple_ps(lo, tfar[g])));
                    first_tnear[g] = tnear[g];
                    first_tfar[g] = _mm_min_ps(hi, tfar[g]);
                    second_tnear[g] = _mm_max_ps(lo, tnear[g]);
                    second_tfar[g] = tfar[g];
                } else {
                    const KdStepLanes4 st =
                        kdTraversalStepLanes(r, a, node.split(), size_t(4 * g), tnear[g], tfar[g]);
                    const uint32_t left = uint32_t(_mm_movemask_ps(st.visit_left));
                    const uint32_t right = uint32_t(_mm_movemask_ps(st.visit_right));
                    f = right_first ? right : left;
                    s = right_first ? left : right;
                    first_tnear[g] = right_first ? st.right_tnear : st.left_tnear;
                    first_tfar[g] = right_first ? st.right_tfar : st.left_tfar;
                    second_tnear[g] = right_first ? st.left_tnear : st.right_tnear;
                    second_tfar[g] = right_first ? st.left_tfar : st.right_tfar;
                }
                first |= (f & in) << (4 * g);
                second |= (s & in) << (4 * g);
            }
            if (!(first | second)) {
                descended = false;  // the margins make this unreachable; stay safe anyway
                break;
            }
            const uint32_t first_child = left_child + uint32_t(right_first);
            const uint32_t second_child = left_child + uint32_t(!right_first);
            // Into the first child if any lane visits it, deferring the second child's lanes;
            // else into the second. The deferred entry is written in any case and kept by
            // bumping sp.
            const bool into_first = first != 0;
            Deferred& d = stack[sp];
            d.node = second_child;
            d.lanes = second;
            d.unchecked = second & ~first;
            for (int g = 0; g < G; ++g) {
                d.tnear[g] = second_tnear[g];
                d.tfar[g] = second_tfar[g];
            }
            sp += int(into_first & (second != 0));
            if (sp > kKdStackSize) detail::throwKdStackOverflow();
            // A predicted branch, not a select: it lets the next node's load start early.
            if (into_first) {
                index = first_child;
                active = first;
                for (int g = 0; g < G; ++g) {
                    tnear[g] = first_tnear[g];
                    tfar[g] = first_tfar[g];
                }
            } else {
                index = second_child;
                active = second;
                for (int g = 0; g < G; ++g) {
                    tnear[g] = second_tnear[g];
                    tfar[g] = second_tfar[g];
                }
            }
            node = nodes[index];
        }
        if (descended) {
            KdPacketWork<G>::count(work.leaves, active);
            const uint32_t count = node.triangleCount();
            const uint32_t first = node.firstTriangle();
            if constexpr (kAnyHit) {
                for (uint32_t i = 0; i < count && active; ++i) {
                    KdPacketWork<G>::count(work.tests, active);
                    const uint32_t hit_lanes = intersect(tri_ids[first + i], active, hits);
                    finished |= hit_lanes;
                    active &= ~hit_lanes;
                }
            } else {
                work.countTests(active, count);
                for (uint32_t i = 0; i < count; ++i) intersect(tri_ids[first + i], active, hits);
            }
        }
        // The next deferred cell that still has lanes.
        for (;;) {
            if (sp == 0) return;
            const Deferred& d = stack[--sp];
            uint32_t take = d.lanes & ~finished;
            if (!take) continue;
            if (const uint32_t checked = take & ~d.unchecked) {
                uint32_t beyond = 0;
#pragma GCC unroll 8
                for (int g = 0; g < G; ++g) {
                    const Hit* h = hits + 4 * g;
                    const __m128 best =
                        _mm_add_ps(_mm_setr_ps(h[0].t, h[1].t, h[2].t, h[3].t),
                                   _mm_load_ps(hit_margin + 4 * g));
                    beyond |= uint32_t(_mm_movemask_ps(_mm_cmplt_ps(best, d.tnear[g])))
                              << (4 * g);
                }
                take &= ~(beyond & checked);
                if (!take) continue;
            }
            index = d.node;
            active = take;
            for (int g = 0; g < G; ++g) {
                tnear[g] = d.tnear[g];
                tfar[g] = d.tfar[g];
            }
            break;
        }
    }
}

#endif  // RTSIM_KD_TRAVERSAL_LANES

}  // namespace rtsim
