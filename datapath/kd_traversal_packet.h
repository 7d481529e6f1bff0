// Rays through the kd-tree as one packet of lanes, each lane bit for bit the single-ray
// traversal of datapath/kd_traversal.h: the same cells in the same order, the same triangle
// tests, the same hit and the same counts of steps, leaves and tests. The golden model's fast
// path for coherent rays (golden/tracer_packets.cpp); the steps run every lane at once
// (kdTraversalStepLanes, four lanes at a time, when a lane is parallel to the axis or its
// plane distance overflows, the crossing rule alone when none is).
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
//
// The lanes' arithmetic comes from a lanes type L (SseLanes<G> below: G groups of four SSE2
// lanes; golden/tracer_packets_avx2.cpp has eight lanes in one AVX register): the loop is
// written once, and each type does every lane's operation exactly as the scalar step does.
// The header holds templates only, so that a translation unit for another instruction set can
// include it after switching (its other headers before).
#pragma once

#include <cstddef>
#include <cstdint>

#include "datapath/kd_packet_work.h"
#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_lanes.h"

namespace rtsim {

#if RTSIM_KD_TRAVERSAL_LANES

/// One step of a packet at an inner node: the lanes that visit the first and the second child
/// (bit l for lane l, before masking with the active lanes) and every lane's interval in each.
template <class L>
struct KdPacketStep {
    uint32_t first = 0, second = 0;
    typename L::V first_tnear, first_tfar, second_tnear, second_tfar;
};

/// G groups of four lanes in SSE2 registers: the lanes type of the x86-64 baseline. Every
/// operation is per lane, in the scalar step's order and rounding; masks have bit l for lane l.
template <int G>
struct SseLanes {
    static constexpr int kGroups = G;
    static constexpr int kLanes = 4 * G;
    /// Whether the lanes type tests a triangle in every lane at once (else group by group).
    static constexpr bool kWideWatertight = false;
    struct V {
        __m128 g[G];
    };
    static RTSIM_FORCE_INLINE V load(const float* p) {  // 16-byte aligned
        V v;
        for (int i = 0; i < G; ++i) v.g[i] = _mm_load_ps(p + 4 * i);
        return v;
    }
    template <class Op>
    static RTSIM_FORCE_INLINE V map(V a, V b, Op op) {
        V v;
        for (int i = 0; i < G; ++i) v.g[i] = op(a.g[i], b.g[i]);
        return v;
    }
    template <class Cmp>
    static RTSIM_FORCE_INLINE uint32_t mask(V a, V b, Cmp cmp) {
        uint32_t m = 0;
        for (int i = 0; i < G; ++i) m |= uint32_t(_mm_movemask_ps(cmp(a.g[i], b.g[i]))) << (4 * i);
        return m;
    }
    static RTSIM_FORCE_INLINE V rsub(V a, float s) {  // s - a, per lane
        V v;
        const __m128 x = _mm_set1_ps(s);
        for (int i = 0; i < G; ++i) v.g[i] = _mm_sub_ps(x, a.g[i]);
        return v;
    }
    static RTSIM_FORCE_INLINE V sub(V a, V b) {
        return map(a, b, [](__m128 x, __m128 y) { return _mm_sub_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE V add(V a, V b) {
        return map(a, b, [](__m128 x, __m128 y) { return _mm_add_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE V mul(V a, V b) {
        return map(a, b, [](__m128 x, __m128 y) { return _mm_mul_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE V min(V a, V b) {  // minps: b where a is not below
        return map(a, b, [](__m128 x, __m128 y) { return _mm_min_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE V max(V a, V b) {
        return map(a, b, [](__m128 x, __m128 y) { return _mm_max_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE uint32_t le(V a, V b) {
        return mask(a, b, [](__m128 x, __m128 y) { return _mm_cmple_ps(x, y); });
    }
    static RTSIM_FORCE_INLINE uint32_t lt(V a, V b) {
        return mask(a, b, [](__m128 x, __m128 y) { return _mm_cmplt_ps(x, y); });
    }
    /// The lanes where a or b is NaN.
    static RTSIM_FORCE_INLINE uint32_t unordered(V a, V b) {
        return mask(a, b, [](__m128 x, __m128 y) { return _mm_cmpunord_ps(x, y); });
    }
    /// Each lane's hit distance, hits[l].t.
    static RTSIM_FORCE_INLINE V hitT(const Hit* h) {
        V v;
        for (int i = 0; i < G; ++i)
            v.g[i] = _mm_setr_ps(h[4 * i].t, h[4 * i + 1].t, h[4 * i + 2].t, h[4 * i + 3].t);
        return v;
    }
    /// The general step (kdGeneralStepGroups) of the groups with a lane in `odd` (active
    /// lanes with a parallel axis or an overflowing plane distance), over `st`.
    template <size_t N>
    static RTSIM_FORCE_INLINE void generalStep(const KdLaneRays<N>& r, int axis, float split,
                                               bool right_first, uint32_t odd, const V& tn,
                                               const V& tf, KdPacketStep<SseLanes>& st) {
        kdGeneralStepGroups<G>(r, axis, split, right_first, odd, tn.g, tf.g, st.first,
                               st.second, st.first_tnear.g, st.first_tfar.g,
                               st.second_tnear.g, st.second_tfar.g);
    }
};

/// The traversal loop from the root for the lanes `lanes` of `r` (prepared by
/// makeTraversalRay, one sign of the direction per axis among them), each already clipped to
/// the root cell: lane l inside [tnear[l], tfar[l]], with early-termination slack
/// hit_margin[l] (arrays of L::kLanes, aligned for L::load). `intersect(triangle_index,
/// lanes, hits) -> uint32_t` tests one triangle in the given lanes and returns the lanes
/// whose hit it replaced (the closerHit rule and the ray's [tmin, tmax] are its business, as
/// for traverseKdTree). hits[l] comes in as lane l's best hit so far. kAnyHit: a lane stops
/// at its first hit. kCount: count the lanes' work into `work` (else it is left alone: a
/// caller that wants no counters pays nothing for them). kLog (with kCount): also append each
/// node visited to *work.visits (KdNodeVisit).
template <bool kAnyHit, bool kCount, bool kLog, class L, class IntersectLanes>
void traverseKdTreePacket(const KdNode* nodes, const uint32_t* tri_ids,
                          const KdLaneRays<L::kLanes>& r, const float* hit_margin,
                          uint32_t lanes, const float* tnear0, const float* tfar0, Hit* hits,
                          IntersectLanes& intersect, KdPacketWork<L::kGroups>& work) {
    using V = typename L::V;
    constexpr int G = L::kGroups;
    struct Deferred {
        V tnear, tfar;
        uint32_t node;
        uint32_t lanes;      ///< lanes that visit the cell
        uint32_t unchecked;  ///< of which those that are not dropped by their best hit
    };
    Deferred stack[kKdStackSize + 1];
    int sp = 0;
    uint32_t index = 0;
    uint32_t active = lanes;
    uint32_t finished = 0;  // any-hit lanes that have hit
    V tnear = L::load(tnear0), tfar = L::load(tfar0);
    // The lanes share the sign: on a negative direction the right child is first (bit a).
    uint32_t right_first_axes = 0;
    for (int a = 0; a < 3; ++a)
        if (r.negative_bits[a] & lanes) right_first_axes |= 1u << a;
    for (;;) {
        KdNode node = nodes[index];
        bool descended = true;
        while (!node.isLeaf()) {
            if constexpr (kCount) KdPacketWork<G>::count(work.steps, active);
            if constexpr (kLog) work.visits->push_back({index, active, 0, false});
            const int a = node.axis();
            const uint32_t left_child = node.leftChild();
            const uint32_t right_first = (right_first_axes >> a) & 1u;
            // The common case, every active lane crossing the plane at a finite t:
            // kdTraversalStep's crossing rule alone (lo / hi finite; a lane parallel to the
            // axis has an infinite margin, so it takes the general step). Every lane is
            // computed, active or not: a branch on the groups would mispredict more often
            // than the arithmetic costs.
            const V t_split = L::mul(L::rsub(L::load(r.org[a]), node.split()),
                                     L::load(r.inv_dir[a]));
            const V margin = L::load(r.t_margin[a]);
            const V lo = L::sub(t_split, margin);
            const V hi = L::add(t_split, margin);
            KdPacketStep<L> st;
            st.first = L::le(tnear, hi);
            st.second = L::le(lo, tfar);
            st.first_tnear = tnear;
            st.first_tfar = L::min(hi, tfar);
            st.second_tnear = L::max(lo, tnear);
            st.second_tfar = tfar;
            // x - x is NaN exactly when x is not finite.
            const uint32_t odd = L::unordered(L::sub(lo, lo), L::sub(hi, hi)) & active;
            if (__builtin_expect(odd != 0, 0))
                L::generalStep(r, a, node.split(), right_first, odd, tnear, tfar, st);
            const uint32_t first = st.first & active;
            const uint32_t second = st.second & active;
            if (!(first | second)) {
                descended = false;  // the margins make this unreachable; stay safe anyway
                break;
            }
            const uint32_t first_child = left_child + right_first;
            const uint32_t second_child = left_child + (right_first ^ 1u);
            // Into the first child if any lane visits it, deferring the second child's lanes;
            // else into the second. The deferred entry is written in any case and kept by
            // bumping sp.
            const bool into_first = first != 0;
            Deferred& d = stack[sp];
            d.node = second_child;
            d.lanes = second;
            d.unchecked = second & ~first;
            d.tnear = st.second_tnear;
            d.tfar = st.second_tfar;
            sp += int(into_first & (second != 0));
            if (sp > kKdStackSize) detail::throwKdStackOverflow();
            // A predicted branch, not a select: it lets the next node's load start early.
            if (into_first) {
                index = first_child;
                active = first;
                tnear = st.first_tnear;
                tfar = st.first_tfar;
            } else {
                index = second_child;
                active = second;
                tnear = st.second_tnear;
                tfar = st.second_tfar;
            }
            node = nodes[index];
        }
        if (descended) {
            if constexpr (kCount) KdPacketWork<G>::count(work.leaves, active);
            const uint32_t count = node.triangleCount();
            const uint32_t first = node.firstTriangle();
            [[maybe_unused]] const uint32_t entered = active;
            [[maybe_unused]] uint32_t tested = count;
            if constexpr (kAnyHit) {
                uint32_t i = 0;
                for (; i < count && active; ++i) {
                    if constexpr (kCount) KdPacketWork<G>::count(work.tests, active);
                    const uint32_t hit_lanes = intersect(tri_ids[first + i], active, hits);
                    finished |= hit_lanes;
                    active &= ~hit_lanes;
                }
                tested = i;
            } else {
                if constexpr (kCount) work.countTests(active, count);
                for (uint32_t i = 0; i < count; ++i) intersect(tri_ids[first + i], active, hits);
            }
            if constexpr (kLog) work.visits->push_back({index, entered, tested, true});
        }
        // The next deferred cell that still has lanes.
        for (;;) {
            if (sp == 0) return;
            const Deferred& d = stack[--sp];
            uint32_t take = d.lanes & ~finished;
            if (!take) continue;
            if (const uint32_t checked = take & ~d.unchecked) {
                const V best = L::add(L::hitT(hits), L::load(hit_margin));
                take &= ~(L::lt(best, d.tnear) & checked);
                if (!take) continue;
            }
            index = d.node;
            active = take;
            tnear = d.tnear;
            tfar = d.tfar;
            break;
        }
    }
}

#endif  // RTSIM_KD_TRAVERSAL_LANES

}  // namespace rtsim
