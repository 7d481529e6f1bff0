// The watertight test (datapath/triangle_test_watertight.h) of one triangle against four rays
// at once, in SSE2, bit for bit intersectWatertight's result in every lane: the same
// differences, products and sums in the same order and rounding (no fused operations), the
// same rejections, the same division. The four rays must share the axis permutation (kx, ky,
// kz) of their shear, which coherent rays do; the caller tests rays that do not one by one.
// A lane whose float edge functions hold an exact zero is not decided here: the scalar test
// recomputes those in double, and so must the caller (the `exact_zero` lanes below).
// Tests: tests/datapath/triangle_test_watertight_lanes_test.cpp.
#pragma once

#include <cstdint>

#include "datapath/triangle_record.h"
#include "datapath/triangle_test_watertight.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define RTSIM_WATERTIGHT_LANES 1
#else
#define RTSIM_WATERTIGHT_LANES 0
#endif

namespace rtsim {

#if RTSIM_WATERTIGHT_LANES

/// The shear constants of four rays with one axis permutation, structure of arrays.
struct WatertightLanes4 {
    int kx = 0, ky = 1, kz = 2;  ///< the permutation every lane shares
    alignas(16) float sx[4] = {};
    alignas(16) float sy[4] = {};
    alignas(16) float sz[4] = {};
    alignas(16) float ox[4] = {};
    alignas(16) float oy[4] = {};
    alignas(16) float oz[4] = {};

    /// Lane `l` holds `w`; its permutation must be this one's (sharesPermutation).
    void set(int l, const WatertightRay& w) {
        sx[l] = w.sx;
        sy[l] = w.sy;
        sz[l] = w.sz;
        ox[l] = w.ox;
        oy[l] = w.oy;
        oz[l] = w.oz;
    }
    /// Whether `w` has this one's axis permutation.
    bool sharesPermutation(const WatertightRay& w) const {
        return w.kx == kx && w.ky == ky && w.kz == kz;
    }
};

/// What intersectWatertight4 found: the candidates of the lanes that cross (bit l of
/// `crossed`), and the lanes the float test cannot decide (an exact-zero edge function; bit l
/// of `exact_zero`, never also in `crossed`).
struct WatertightLanesResult {
    __m128 t, u, v;
    unsigned crossed = 0;
    unsigned exact_zero = 0;
};

/// SSE2's lanes arithmetic for the watertight test's body (intersectWatertightLanes).
struct WatertightSse4Ops {
    static constexpr uint32_t kAllLanes = 15u;
    static RTSIM_FORCE_INLINE __m128 set1(float x) { return _mm_set1_ps(x); }
    static RTSIM_FORCE_INLINE __m128 sub(__m128 a, __m128 b) { return _mm_sub_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 mul(__m128 a, __m128 b) { return _mm_mul_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 add(__m128 a, __m128 b) { return _mm_add_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 div(__m128 a, __m128 b) { return _mm_div_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 eq(__m128 a, __m128 b) { return _mm_cmpeq_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 lt(__m128 a, __m128 b) { return _mm_cmplt_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 gt(__m128 a, __m128 b) { return _mm_cmpgt_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 unord(__m128 a, __m128 b) { return _mm_cmpunord_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 or_(__m128 a, __m128 b) { return _mm_or_ps(a, b); }
    static RTSIM_FORCE_INLINE __m128 and_(__m128 a, __m128 b) { return _mm_and_ps(a, b); }
    static RTSIM_FORCE_INLINE uint32_t bits(__m128 m) { return uint32_t(_mm_movemask_ps(m)); }
};

}  // namespace rtsim

#define RTSIM_LANES_ISA sse2
#include "datapath/triangle_test_watertight_lanes_body.h"
#undef RTSIM_LANES_ISA

namespace rtsim {

/// The two-sided watertight test of `tri` in the four lanes of `r`.
RTSIM_FORCE_INLINE WatertightLanesResult intersectWatertight4(const WatertightLanes4& r,
                                                              const TriangleRecord& tri) {
    WatertightLanesResult out;
    sse2::intersectWatertightLanes<WatertightSse4Ops>(
        _mm_load_ps(r.sx), _mm_load_ps(r.sy), _mm_load_ps(r.sz), _mm_load_ps(r.ox),
        _mm_load_ps(r.oy), _mm_load_ps(r.oz), r.kx, r.ky, r.kz, tri, out.t, out.u, out.v,
        out.crossed, out.exact_zero);
    return out;
}

/// Each lane k of `crossed` (bit k) as the candidate (t[k], u[k], v[k]): take(k, candidate)
/// -> bool, whether the lane took it. Returns the lanes that did.
template <class Take>
RTSIM_FORCE_INLINE uint32_t forEachCandidate(const float* t, const float* u, const float* v,
                                             uint32_t crossed, Take&& take) {
    uint32_t taken = 0;
    for (uint32_t c = crossed; c; c &= c - 1) {
        const int k = __builtin_ctz(c);
        TriangleCandidate cand;
        cand.t = t[k];
        cand.u = u[k];
        cand.v = v[k];
        if (take(k, cand)) taken |= 1u << k;
    }
    return taken;
}

/// The four-lane test of `tri` in a packet's groups of four lanes (group g: lanes 4g .. 4g + 3,
/// with the constants wt[g], g < groups): each group with a lane in `active` that is in
/// `shared` (its lanes share the permutation) is tested at once, and each of its active lanes
/// that crosses goes to take(lane, candidate) -> bool, whether it took it (those lanes are
/// added to `taken`). Returns the active lanes left to the scalar test: those of the other
/// groups and those with an exact-zero edge function. Mask: an unsigned integer of at least
/// 4 * groups bits.
template <class Mask, class Take>
RTSIM_FORCE_INLINE Mask testWatertightGroups(const WatertightLanes4* wt, int groups, Mask shared,
                                             const TriangleRecord& tri, Mask active, Mask& taken,
                                             Take&& take) {
    Mask alone = 0;
    for (int g = 0; g < groups; ++g) {
        const uint32_t in = uint32_t(active >> (4 * g)) & 15u;
        if (!in) continue;
        if (!(shared >> g & 1u)) {
            alone |= Mask(in) << (4 * g);
            continue;
        }
        const WatertightLanesResult res = intersectWatertight4(wt[g], tri);
        if (const uint32_t crossed = res.crossed & in) {
            alignas(16) float t[4], u[4], v[4];
            _mm_store_ps(t, res.t);
            _mm_store_ps(u, res.u);
            _mm_store_ps(v, res.v);
            taken |= Mask(forEachCandidate(t, u, v, crossed,
                                           [&](int k, const TriangleCandidate& c) {
                                               return take(4 * g + k, c);
                                           }))
                     << (4 * g);
        }
        alone |= Mask(res.exact_zero & in) << (4 * g);  // decided in double, alone
    }
    return alone;
}

#endif  // RTSIM_WATERTIGHT_LANES

}  // namespace rtsim
