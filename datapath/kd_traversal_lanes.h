// The traversal step of four packet lanes at once: kdTraversalStep (datapath/kd_traversal.h)
// of each lane, bit for bit, in SSE2 (the x86-64 baseline), for the lock-step packet walk
// (traversal_unit/packet_walk.h). Every lane does the operations of the scalar step in the
// same order and the same rounding (no fused operations): t_split = (split - o) * inv_dir,
// lo / hi = t_split -/+ t_margin, the visits tnear <= hi and lo <= tfar, the clipped ends
// min(tfar, hi) and max(tnear, lo) with std::min / std::max's operand order; a lane parallel
// to the axis tests its origin against split -/+ space_margin, and a lane whose lo or hi is
// not finite visits both children with the whole interval. Lanes whose lane bit is not set
// compute garbage that the caller masks off. Tests: tests/datapath/kd_traversal_lanes_test.cpp
// compares it with kdTraversalStep on random, parallel, overflowing and signed-zero lanes.
#pragma once

#include <cfloat>
#include <cstddef>
#include <cstdint>

#include "datapath/kd_node.h"
#include "datapath/ray_box.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define RTSIM_KD_TRAVERSAL_LANES 1
#else
#define RTSIM_KD_TRAVERSAL_LANES 0
#endif

namespace rtsim {

/// The per-lane constants the step reads (makeTraversalRay's), per axis, structure of arrays
/// so that four lanes load at once. N: lanes, a multiple of 4.
template <size_t N>
struct KdLaneRays {
    static_assert(N % 4 == 0, "lanes come in groups of four");
    alignas(16) float org[3][N] = {};
    alignas(16) float inv_dir[3][N] = {};
    alignas(16) float t_margin[3][N] = {};
    alignas(16) float space_margin[N] = {};
    alignas(16) uint32_t parallel[3][N] = {};  ///< all ones: parallel_axis[axis]
    alignas(16) uint32_t negative[3][N] = {};  ///< all ones: dir_negative[axis]
    uint64_t negative_bits[3] = {};            ///< dir_negative[axis], a bit per lane

    /// Lane `l` holds `r`.
    void set(size_t l, const TraversalRay& r) {
        for (int a = 0; a < 3; ++a) {
            org[a][l] = axisComponent(r.org, a);
            inv_dir[a][l] = axisComponent(r.inv_dir, a);
            t_margin[a][l] = axisComponent(r.t_margin, a);
            parallel[a][l] = r.parallel_axis[a] ? ~0u : 0u;
            negative[a][l] = r.dir_negative[a] ? ~0u : 0u;
            const uint64_t bit = uint64_t(1) << l;
            negative_bits[a] = r.dir_negative[a] ? negative_bits[a] | bit : negative_bits[a] & ~bit;
        }
        space_margin[l] = r.space_margin;
    }
};

#if RTSIM_KD_TRAVERSAL_LANES

/// The outcome of kdTraversalStepLanes for four lanes: each lane's interval in the left and in
/// the right child (written whether the lane visits or not), and the visits as masks (all ones
/// in a lane that visits).
struct KdStepLanes4 {
    __m128 left_tnear, left_tfar;
    __m128 right_tnear, right_tfar;
    __m128 visit_left, visit_right;
};

/// The step of four lanes inside [tn, tf] at an inner node splitting `axis` at `split`, from
/// lanes l0 .. l0 + 3 (l0 a multiple of 4) of `r`: the four-lane form of kdTraversalStep.
template <size_t N>
RTSIM_FORCE_INLINE KdStepLanes4 kdTraversalStepLanes(const KdLaneRays<N>& r, int axis,
                                                     float split_value, size_t l0, __m128 tn,
                                                     __m128 tf) {
    const int a = axis;
    const __m128 split = _mm_set1_ps(split_value);
    const __m128 o = _mm_load_ps(&r.org[a][l0]);
    const __m128 inv = _mm_load_ps(&r.inv_dir[a][l0]);
    const __m128 margin = _mm_load_ps(&r.t_margin[a][l0]);
    const __m128 space = _mm_load_ps(&r.space_margin[l0]);
    auto mask = [](const uint32_t* m) {  // four all-ones / all-zeros lanes
        return _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(m)));
    };
    const __m128 par = mask(&r.parallel[a][l0]);
    const __m128 neg = mask(&r.negative[a][l0]);
    const __m128 all = _mm_castsi128_ps(_mm_set1_epi32(-1));
    auto select = [](__m128 m, __m128 x, __m128 y) {  // m ? x : y, per lane
        return _mm_or_ps(_mm_and_ps(m, x), _mm_andnot_ps(m, y));
    };

    // A lane parallel to the axis: its origin against the plane, with the space margin.
    const __m128 visit_left_par = _mm_cmple_ps(o, _mm_add_ps(split, space));
    const __m128 visit_right_par = _mm_cmpge_ps(o, _mm_sub_ps(split, space));
    // Otherwise the plane crossing in [lo, hi].
    const __m128 t_split = _mm_mul_ps(_mm_sub_ps(split, o), inv);
    const __m128 lo = _mm_sub_ps(t_split, margin);
    const __m128 hi = _mm_add_ps(t_split, margin);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 max_float = _mm_set1_ps(FLT_MAX);
    const __m128 finite = _mm_and_ps(_mm_cmple_ps(_mm_and_ps(lo, abs_mask), max_float),
                                     _mm_cmple_ps(_mm_and_ps(hi, abs_mask), max_float));
    const __m128 visit_first = _mm_cmple_ps(tn, hi);   // tnear <= hi
    const __m128 visit_second = _mm_cmple_ps(lo, tf);  // lo <= tfar
    const __m128 first_tfar = _mm_min_ps(hi, tf);      // std::min(tfar, hi)
    const __m128 second_tnear = _mm_max_ps(lo, tn);    // std::max(tnear, lo)

    // The first child is the right one on a negative direction.
    const __m128 split_lane = _mm_andnot_ps(par, finite);  // crosses the plane at a finite t
    KdStepLanes4 s;
    s.visit_left =
        select(par, visit_left_par, select(finite, select(neg, visit_second, visit_first), all));
    s.visit_right =
        select(par, visit_right_par, select(finite, select(neg, visit_first, visit_second), all));
    const __m128 cut_left_near = _mm_and_ps(split_lane, neg);      // left is the second child
    const __m128 cut_right_near = _mm_andnot_ps(neg, split_lane);  // right is the second child
    s.left_tnear = select(cut_left_near, second_tnear, tn);
    s.left_tfar = select(cut_right_near, first_tfar, tf);
    s.right_tnear = select(cut_right_near, second_tnear, tn);
    s.right_tfar = select(cut_left_near, first_tfar, tf);
    return s;
}

/// The general step (kdTraversalStepLanes) in the packet walk's terms, of each group g < G
/// (lanes 4g .. 4g + 3) that has a lane in `odd` (datapath/kd_traversal_packet.h: a lane
/// parallel to the axis or whose plane distance overflows), on arrays of the groups'
/// registers: the first and the second child's visits (bit l for lane l) and intervals, the
/// first child the right one when `right_first`. The other groups' bits and intervals are left
/// as they are.
template <int G, size_t N>
RTSIM_FORCE_INLINE void kdGeneralStepGroups(const KdLaneRays<N>& r, int axis, float split,
                                            bool right_first, uint32_t odd, const __m128* tn,
                                            const __m128* tf, uint32_t& f, uint32_t& s,
                                            __m128* first_tnear, __m128* first_tfar,
                                            __m128* second_tnear, __m128* second_tfar) {
    for (int i = 0; i < G; ++i) {
        if (!((odd >> (4 * i)) & 15u)) continue;
        const KdStepLanes4 st = kdTraversalStepLanes(r, axis, split, size_t(4 * i), tn[i], tf[i]);
        const uint32_t left = uint32_t(_mm_movemask_ps(st.visit_left));
        const uint32_t right = uint32_t(_mm_movemask_ps(st.visit_right));
        const uint32_t keep = ~(15u << (4 * i));
        f = (f & keep) | ((right_first ? right : left) << (4 * i));
        s = (s & keep) | ((right_first ? left : right) << (4 * i));
        first_tnear[i] = right_first ? st.right_tnear : st.left_tnear;
        first_tfar[i] = right_first ? st.right_tfar : st.left_tfar;
        second_tnear[i] = right_first ? st.left_tnear : st.right_tnear;
        second_tfar[i] = right_first ? st.left_tfar : st.right_tfar;
    }
}

/// The step of lanes l0 .. l0 + 3 (l0 a multiple of 4) inside [tnear[l], tfar[l]] at the inner
/// node `node`: writes each lane's interval in the left child (left_tnear / left_tfar) and in
/// the right child, and returns the visits, bit i for lane l0 + i: the left child's in bits
/// 0-3, the right child's in bits 4-7. A lane's intervals are written whether it visits or not.
template <size_t N>
RTSIM_FORCE_INLINE unsigned kdTraversalStep4(const KdLaneRays<N>& r, const KdNode& node,
                                             size_t l0, const float* tnear, const float* tfar,
                                             float* left_tnear, float* left_tfar,
                                             float* right_tnear, float* right_tfar) {
    const KdStepLanes4 s = kdTraversalStepLanes(r, node.axis(), node.split(), l0,
                                                _mm_loadu_ps(tnear + l0), _mm_loadu_ps(tfar + l0));
    _mm_storeu_ps(left_tnear + l0, s.left_tnear);
    _mm_storeu_ps(left_tfar + l0, s.left_tfar);
    _mm_storeu_ps(right_tnear + l0, s.right_tnear);
    _mm_storeu_ps(right_tfar + l0, s.right_tfar);
    return unsigned(_mm_movemask_ps(s.visit_left)) |
           (unsigned(_mm_movemask_ps(s.visit_right)) << 4);
}

#endif  // RTSIM_KD_TRAVERSAL_LANES

}  // namespace rtsim
