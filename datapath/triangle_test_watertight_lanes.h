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

#endif  // RTSIM_WATERTIGHT_LANES

}  // namespace rtsim
