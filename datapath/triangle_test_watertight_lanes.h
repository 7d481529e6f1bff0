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

/// The two-sided watertight test of `tri` in the four lanes of `r`.
RTSIM_FORCE_INLINE WatertightLanesResult intersectWatertight4(const WatertightLanes4& r,
                                                              const TriangleRecord& tri) {
    const __m128 ox = _mm_load_ps(r.ox), oy = _mm_load_ps(r.oy), oz = _mm_load_ps(r.oz);
    const __m128 sx = _mm_load_ps(r.sx), sy = _mm_load_ps(r.sy);
    auto component = [](const glm::vec3& p, int axis) {
        return _mm_set1_ps(axisComponent(p, axis));
    };
    const __m128 a_kz = _mm_sub_ps(component(tri.v0, r.kz), oz);
    const __m128 b_kz = _mm_sub_ps(component(tri.v1, r.kz), oz);
    const __m128 c_kz = _mm_sub_ps(component(tri.v2, r.kz), oz);
    // (v[k] - o[k]) - s * v_kz, as the scalar test forms them.
    auto sheared = [](__m128 v, __m128 o, __m128 s, __m128 vz) {
        return _mm_sub_ps(_mm_sub_ps(v, o), _mm_mul_ps(s, vz));
    };
    const __m128 ax = sheared(component(tri.v0, r.kx), ox, sx, a_kz);
    const __m128 ay = sheared(component(tri.v0, r.ky), oy, sy, a_kz);
    const __m128 bx = sheared(component(tri.v1, r.kx), ox, sx, b_kz);
    const __m128 by = sheared(component(tri.v1, r.ky), oy, sy, b_kz);
    const __m128 cx = sheared(component(tri.v2, r.kx), ox, sx, c_kz);
    const __m128 cy = sheared(component(tri.v2, r.ky), oy, sy, c_kz);
    const __m128 u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
    const __m128 v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
    const __m128 w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
    const __m128 zero = _mm_setzero_ps();
    const __m128 exact_zero = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)),
                                        _mm_cmpeq_ps(w, zero));
    const __m128 any_negative = _mm_or_ps(
        _mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
    const __m128 any_positive = _mm_or_ps(
        _mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
    const __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
    // !(det != 0) || isnan(det)
    const __m128 bad_det = _mm_or_ps(_mm_cmpeq_ps(det, zero), _mm_cmpunord_ps(det, det));
    const __m128 sz = _mm_load_ps(r.sz);
    const __m128 az = _mm_mul_ps(sz, a_kz);
    const __m128 bz = _mm_mul_ps(sz, b_kz);
    const __m128 cz = _mm_mul_ps(sz, c_kz);
    const __m128 t_scaled =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)), _mm_mul_ps(w, cz));
    // (det > 0 && t_scaled < 0) || (det < 0 && t_scaled > 0)
    const __m128 behind =
        _mm_or_ps(_mm_and_ps(_mm_cmpgt_ps(det, zero), _mm_cmplt_ps(t_scaled, zero)),
                  _mm_and_ps(_mm_cmplt_ps(det, zero), _mm_cmpgt_ps(t_scaled, zero)));
    const __m128 rcp_det = _mm_div_ps(_mm_set1_ps(1.0f), det);
    WatertightLanesResult out;
    out.t = _mm_mul_ps(t_scaled, rcp_det);
    out.u = _mm_mul_ps(v, rcp_det);
    out.v = _mm_mul_ps(w, rcp_det);
    const __m128 rejected = _mm_or_ps(_mm_or_ps(_mm_and_ps(any_negative, any_positive), bad_det),
                                      _mm_or_ps(behind, _mm_cmpunord_ps(out.t, out.t)));
    out.exact_zero = unsigned(_mm_movemask_ps(exact_zero));
    out.crossed = unsigned(_mm_movemask_ps(rejected)) ^ 15u;
    out.crossed &= ~out.exact_zero;
    return out;
}

#endif  // RTSIM_WATERTIGHT_LANES

}  // namespace rtsim
