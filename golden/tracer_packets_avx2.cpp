// The packet kernel with eight lanes in one AVX register (golden/tracer_packets_kernel.h with
// Avx2Lanes): the same operations per lane as SseLanes<2>, in the same order and rounding (no
// fused multiply-add: AVX2, BMI1/2 and POPCNT, not FMA), so the same hits and counts bit for
// bit; the tracer takes it when the processor has them (golden/tracer_packets.cpp). Compiled
// for them by a target pragma on this file's own code only: every header with inline
// functions shared with the rest of the program is included before the switch, so no
// out-of-line copy that another translation unit could link to is built for AVX2 (templates
// take the target of their definition; scripts/check_isa.py checks the object). The general
// step of a lane parallel to the axis stays SSE2, four lanes at a time.
#include "golden/packet_lanes.h"

#if RTSIM_AVX2_KERNEL
#include <immintrin.h>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_packet_work.h"
#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_lanes.h"
#include "datapath/triangle_test_watertight_lanes.h"

#pragma GCC push_options
#pragma GCC target("avx2,bmi,bmi2,popcnt")

#define RTSIM_LANES_ISA avx2
#include "datapath/triangle_test_watertight_lanes_body.h"
#undef RTSIM_LANES_ISA

#include "datapath/kd_traversal_packet.h"
#include "golden/tracer_packets_kernel.h"

namespace rtsim::packet_kernel {
namespace {

/// AVX's lanes arithmetic for the watertight test's body (intersectWatertightLanes): the
/// predicates of SSE's cmpeqps, cmpltps, cmpgtps (lt with the operands exchanged) and
/// cmpunordps.
struct WatertightAvx8Ops {
    static constexpr uint32_t kAllLanes = 255u;
    static RTSIM_FORCE_INLINE __m256 set1(float x) { return _mm256_set1_ps(x); }
    static RTSIM_FORCE_INLINE __m256 sub(__m256 a, __m256 b) { return _mm256_sub_ps(a, b); }
    static RTSIM_FORCE_INLINE __m256 mul(__m256 a, __m256 b) { return _mm256_mul_ps(a, b); }
    static RTSIM_FORCE_INLINE __m256 add(__m256 a, __m256 b) { return _mm256_add_ps(a, b); }
    static RTSIM_FORCE_INLINE __m256 div(__m256 a, __m256 b) { return _mm256_div_ps(a, b); }
    static RTSIM_FORCE_INLINE __m256 eq(__m256 a, __m256 b) {
        return _mm256_cmp_ps(a, b, _CMP_EQ_OQ);
    }
    static RTSIM_FORCE_INLINE __m256 lt(__m256 a, __m256 b) {
        return _mm256_cmp_ps(a, b, _CMP_LT_OS);
    }
    static RTSIM_FORCE_INLINE __m256 gt(__m256 a, __m256 b) {
        return _mm256_cmp_ps(b, a, _CMP_LT_OS);
    }
    static RTSIM_FORCE_INLINE __m256 unord(__m256 a, __m256 b) {
        return _mm256_cmp_ps(a, b, _CMP_UNORD_Q);
    }
    static RTSIM_FORCE_INLINE __m256 or_(__m256 a, __m256 b) { return _mm256_or_ps(a, b); }
    static RTSIM_FORCE_INLINE __m256 and_(__m256 a, __m256 b) { return _mm256_and_ps(a, b); }
    static RTSIM_FORCE_INLINE uint32_t bits(__m256 m) {
        return uint32_t(_mm256_movemask_ps(m));
    }
};

/// Eight lanes in one AVX register: the lanes type of traverseKdTreePacket (see SseLanes).
struct Avx2Lanes {
    static constexpr int kGroups = 2;
    static constexpr int kLanes = 8;
    static constexpr bool kWideWatertight = true;
    /// The two groups' shear constants as eight lanes, and their shared permutation.
    struct WideRay {
        __m256 sx, sy, sz, ox, oy, oz;
        int kx, ky, kz;
    };
    static RTSIM_FORCE_INLINE bool sharePermutation(const WatertightLanes4 (&wt)[2]) {
        return wt[0].kx == wt[1].kx && wt[0].ky == wt[1].ky && wt[0].kz == wt[1].kz;
    }
    static RTSIM_FORCE_INLINE WideRay wideRay(const WatertightLanes4 (&wt)[2]) {
        auto both = [&](const float* lo, const float* hi) {
            return _mm256_set_m128(_mm_load_ps(hi), _mm_load_ps(lo));
        };
        return WideRay{both(wt[0].sx, wt[1].sx), both(wt[0].sy, wt[1].sy),
                       both(wt[0].sz, wt[1].sz), both(wt[0].ox, wt[1].ox),
                       both(wt[0].oy, wt[1].oy), both(wt[0].oz, wt[1].oz),
                       wt[0].kx,                 wt[0].ky,
                       wt[0].kz};
    }
    /// The watertight test of `tri` in all eight lanes: t, u, v stored, the crossing and
    /// exact-zero lanes as bits.
    static RTSIM_FORCE_INLINE void intersectWide(const WideRay& w, const TriangleRecord& tri,
                                                 float* t, float* u, float* v,
                                                 uint32_t& crossed, uint32_t& exact_zero) {
        __m256 tt, uu, vv;
        avx2::intersectWatertightLanes<WatertightAvx8Ops>(w.sx, w.sy, w.sz, w.ox, w.oy, w.oz,
                                                          w.kx, w.ky, w.kz, tri, tt, uu, vv,
                                                          crossed, exact_zero);
        _mm256_store_ps(t, tt);
        _mm256_store_ps(u, uu);
        _mm256_store_ps(v, vv);
    }
    using V = __m256;
    static RTSIM_FORCE_INLINE V load(const float* p) { return _mm256_loadu_ps(p); }
    static RTSIM_FORCE_INLINE V rsub(V a, float s) { return _mm256_sub_ps(_mm256_set1_ps(s), a); }
    static RTSIM_FORCE_INLINE V sub(V a, V b) { return _mm256_sub_ps(a, b); }
    static RTSIM_FORCE_INLINE V add(V a, V b) { return _mm256_add_ps(a, b); }
    static RTSIM_FORCE_INLINE V mul(V a, V b) { return _mm256_mul_ps(a, b); }
    static RTSIM_FORCE_INLINE V min(V a, V b) { return _mm256_min_ps(a, b); }
    static RTSIM_FORCE_INLINE V max(V a, V b) { return _mm256_max_ps(a, b); }
    // cmpleps / cmpltps / cmpunordps are the ordered signalling and unordered quiet predicates.
    static RTSIM_FORCE_INLINE uint32_t le(V a, V b) {
        return uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_LE_OS)));
    }
    static RTSIM_FORCE_INLINE uint32_t lt(V a, V b) {
        return uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_LT_OS)));
    }
    static RTSIM_FORCE_INLINE uint32_t unordered(V a, V b) {
        return uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_UNORD_Q)));
    }
    static RTSIM_FORCE_INLINE V hitT(const Hit* h) {
        return _mm256_setr_ps(h[0].t, h[1].t, h[2].t, h[3].t, h[4].t, h[5].t, h[6].t, h[7].t);
    }
    template <size_t N>
    static RTSIM_FORCE_INLINE void generalStep(const KdLaneRays<N>& r, int axis, float split,
                                               bool right_first, uint32_t odd, const V& tn,
                                               const V& tf, KdPacketStep<Avx2Lanes>& st) {
        const __m128 tn4[2] = {half(tn, 0), half(tn, 1)}, tf4[2] = {half(tf, 0), half(tf, 1)};
        __m128 ftn[2] = {half(st.first_tnear, 0), half(st.first_tnear, 1)};
        __m128 ftf[2] = {half(st.first_tfar, 0), half(st.first_tfar, 1)};
        __m128 stn[2] = {half(st.second_tnear, 0), half(st.second_tnear, 1)};
        __m128 stf[2] = {half(st.second_tfar, 0), half(st.second_tfar, 1)};
        kdGeneralStepGroups<2>(r, axis, split, right_first, odd, tn4, tf4, st.first, st.second,
                               ftn, ftf, stn, stf);
        st.first_tnear = _mm256_set_m128(ftn[1], ftn[0]);
        st.first_tfar = _mm256_set_m128(ftf[1], ftf[0]);
        st.second_tnear = _mm256_set_m128(stn[1], stn[0]);
        st.second_tfar = _mm256_set_m128(stf[1], stf[0]);
    }

private:
    static RTSIM_FORCE_INLINE __m128 half(V v, int i) {
        return i == 0 ? _mm256_castps256_ps128(v) : _mm256_extractf128_ps(v, 1);
    }
};

}  // namespace

template <bool kAnyHit, TriangleTestKind kKind>
void tracePacketAvx2(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work, bool count) {
    tracePacketWith<kAnyHit, kKind, Avx2Lanes>(tree, vr, ur, p, packet, hits, work, count);
}

#define RTSIM_AVX2_KERNEL_FOR(any_hit, kind)                                                 \
    template void tracePacketAvx2<any_hit, TriangleTestKind::kind>(                          \
        const KdTree&, const TriangleRecord*, const UnitTriangleRecord*, PacketLanes&, \
        uint32_t, Hit*, KdPacketWork<kPacketGroups>&, bool);
RTSIM_AVX2_KERNEL_FOR(false, Watertight)
RTSIM_AVX2_KERNEL_FOR(true, Watertight)
RTSIM_AVX2_KERNEL_FOR(false, MollerTrumbore)
RTSIM_AVX2_KERNEL_FOR(true, MollerTrumbore)
RTSIM_AVX2_KERNEL_FOR(false, UnitTriangle)
RTSIM_AVX2_KERNEL_FOR(true, UnitTriangle)
#undef RTSIM_AVX2_KERNEL_FOR

}  // namespace rtsim::packet_kernel

#pragma GCC pop_options

#endif
