// The per-ray setup of a packet, four rays at once in SSE2: isTraceable, makeTraversalRay and
// clipRayToBox (datapath/ray_box.h) and makeWatertightRay (datapath/triangle_test_watertight.h)
// of each ray, bit for bit, written straight into the packet's lanes (KdLaneRays,
// WatertightLanes4) instead of one ray's structs at a time. Every lane does the scalar
// functions' operations in their order and rounding: the same divisions, differences and
// products; the scalar selects and swaps as per-lane selects; std::max(x, y) as maxps(y, x)
// and std::min(x, y) as minps(y, x), which return the same operand the scalar comparison does
// (signed zeros included). Lanes of untraceable rays get values the caller must not use.
// Tests: tests/datapath/ray_setup_lanes_test.cpp (every output against the scalar functions).
#pragma once

#include <cstddef>
#include <cstdint>

#include "datapath/aabb.h"
#include "datapath/kd_traversal_lanes.h"
#include "datapath/ray.h"
#include "datapath/ray_box.h"
#include "datapath/triangle_test_watertight_lanes.h"

namespace rtsim {

#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

/// What setupRayLanes4 found, bit i for the i-th of the four rays.
struct RaySetupLanes4 {
    uint32_t traceable = 0;    ///< isTraceable(ray)
    uint32_t inside = 0;       ///< traceable and clipRayToBox(bounds) holds: tnear / tfar set
    uint32_t negative[3] = {};  ///< signbit(dir[axis]) (TraversalRay::dir_negative)
    /// The watertight shear's axis permutation (WatertightRay::kx, ky, kz): kz = 0 (`kz_x`),
    /// kz = 1 (`kz_y`), else 2; kx and ky exchanged where dir[kz] < 0 (`swapped`).
    uint32_t kz_x = 0, kz_y = 0, swapped = 0;
};

/// The watertight permutation of a lane with the masks of RaySetupLanes4.
inline void watertightPermutation(bool kz_x, bool kz_y, bool swapped, int& kx, int& ky,
                                  int& kz) {
    kz = kz_x ? 0 : (kz_y ? 1 : 2);
    watertightShearAxes(kz, swapped, kx, ky);
}

/// The setup of rays[0 .. 3] into lanes l0 .. l0 + 3 (l0 a multiple of 4) of `lanes`, of
/// tnear / tfar / hit_margin (arrays of N), and of the four lanes of `wt` (its shear constants;
/// the permutation, which the lanes may not share, is the caller's: RaySetupLanes4).
template <size_t N>
RTSIM_FORCE_INLINE RaySetupLanes4 setupRayLanes4(const Ray* rays, const Aabb& bounds, size_t l0,
                                                 KdLaneRays<N>& lanes, float* tnear,
                                                 float* tfar, float* hit_margin,
                                                 WatertightLanes4& wt) {
    // The four rays as columns: org x y z, dir x y z, tmin, tmax (Ray is eight floats).
    static_assert(sizeof(Ray) == 8 * sizeof(float), "Ray is eight packed floats");
    const float* f = &rays[0].org.x;
    __m128 r0 = _mm_loadu_ps(f), r1 = _mm_loadu_ps(f + 8), r2 = _mm_loadu_ps(f + 16),
           r3 = _mm_loadu_ps(f + 24);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    const __m128 o[3] = {r0, r1, r2};
    __m128 s0 = _mm_loadu_ps(f + 4), s1 = _mm_loadu_ps(f + 12), s2 = _mm_loadu_ps(f + 20),
           s3 = _mm_loadu_ps(f + 28);
    _MM_TRANSPOSE4_PS(s0, s1, s2, s3);
    const __m128 d[3] = {r3, s0, s1};
    const __m128 tmin = s2, tmax = s3;

    const __m128 zero = _mm_setzero_ps();
    const __m128 inf = _mm_set1_ps(kInfinity);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    auto abs = [&](__m128 x) { return _mm_and_ps(x, abs_mask); };
    auto finite = [](__m128 x) { return _mm_cmpord_ps(_mm_sub_ps(x, x), _mm_sub_ps(x, x)); };
    auto select = [](__m128 m, __m128 x, __m128 y) {  // m ? x : y, per lane
        return _mm_or_ps(_mm_and_ps(m, x), _mm_andnot_ps(m, y));
    };
    auto bits = [](__m128 m) { return uint32_t(_mm_movemask_ps(m)); };

    RaySetupLanes4 out;
    // isTraceable: finite origin and direction, a non-zero direction, tmin <= tmax (not NaN).
    __m128 ok = _mm_cmple_ps(tmin, tmax);
    __m128 nonzero = zero;
    for (int a = 0; a < 3; ++a) {
        ok = _mm_and_ps(ok, _mm_and_ps(finite(o[a]), finite(d[a])));
        nonzero = _mm_or_ps(nonzero, _mm_cmpneq_ps(d[a], zero));
    }
    out.traceable = bits(_mm_and_ps(ok, nonzero));

    // makeTraversalRay.
    __m128 inv[3], parallel[3];
    __m128 dist = zero, max_dir = zero;
    const bool has_bounds = !bounds.empty();
    for (int a = 0; a < 3; ++a) {
        inv[a] = _mm_div_ps(_mm_set1_ps(1.0f), d[a]);
        parallel[a] = _mm_cmpunord_ps(_mm_sub_ps(inv[a], inv[a]), _mm_sub_ps(inv[a], inv[a]));
        out.negative[a] = bits(d[a]);
        if (has_bounds) {
            dist = _mm_max_ps(abs(_mm_sub_ps(_mm_set1_ps(bounds.lo[a]), o[a])), dist);
            dist = _mm_max_ps(abs(_mm_sub_ps(_mm_set1_ps(bounds.hi[a]), o[a])), dist);
        }
        max_dir = _mm_max_ps(abs(d[a]), max_dir);
    }
    const __m128 space = _mm_mul_ps(dist, _mm_set1_ps(kTraversalSlack));
    _mm_storeu_ps(hit_margin + l0,
                  select(_mm_cmpgt_ps(max_dir, zero), _mm_div_ps(space, max_dir), inf));
    _mm_store_ps(&lanes.space_margin[l0], space);
    __m128 t_margin[3];
    for (int a = 0; a < 3; ++a) {
        t_margin[a] = select(parallel[a], inf, _mm_mul_ps(space, abs(inv[a])));
        _mm_store_ps(&lanes.org[a][l0], o[a]);
        _mm_store_ps(&lanes.inv_dir[a][l0], inv[a]);
        _mm_store_ps(&lanes.t_margin[a][l0], t_margin[a]);
        _mm_store_si128(reinterpret_cast<__m128i*>(&lanes.parallel[a][l0]),
                        _mm_castps_si128(parallel[a]));
        _mm_store_si128(reinterpret_cast<__m128i*>(&lanes.negative[a][l0]),
                        _mm_srai_epi32(_mm_castps_si128(d[a]), 31));
        const uint64_t group = uint64_t(15) << l0;
        lanes.negative_bits[a] =
            (lanes.negative_bits[a] & ~group) | (uint64_t(out.negative[a]) << l0);
    }

    // clipRayToBox.
    if (has_bounds) {
        __m128 tn = tmin, tf = tmax, missed = zero;
        for (int a = 0; a < 3; ++a) {
            const __m128 lo = _mm_set1_ps(bounds.lo[a]), hi = _mm_set1_ps(bounds.hi[a]);
            const __m128 outside = _mm_or_ps(_mm_cmplt_ps(o[a], _mm_sub_ps(lo, space)),
                                             _mm_cmpgt_ps(o[a], _mm_add_ps(hi, space)));
            missed = _mm_or_ps(missed, _mm_and_ps(parallel[a], outside));
            __m128 t0 = _mm_mul_ps(_mm_sub_ps(lo, o[a]), inv[a]);
            __m128 t1 = _mm_mul_ps(_mm_sub_ps(hi, o[a]), inv[a]);
            const __m128 swap = _mm_cmpgt_ps(t0, t1);
            const __m128 near = select(swap, t1, t0), far = select(swap, t0, t1);
            t0 = _mm_sub_ps(near, t_margin[a]);
            t1 = _mm_add_ps(far, t_margin[a]);
            tn = select(_mm_andnot_ps(parallel[a], finite(t0)), _mm_max_ps(t0, tn), tn);
            tf = select(_mm_andnot_ps(parallel[a], finite(t1)), _mm_min_ps(t1, tf), tf);
        }
        _mm_storeu_ps(tnear + l0, tn);
        _mm_storeu_ps(tfar + l0, tf);
        out.inside = bits(_mm_andnot_ps(missed, _mm_cmple_ps(tn, tf))) & out.traceable;
    }

    // makeWatertightRay: kz the axis of the largest |dir| (ties to the lower axis).
    const __m128 ax = abs(d[0]), ay = abs(d[1]), az = abs(d[2]);
    const __m128 x_ge_y = _mm_cmpge_ps(ax, ay);
    const __m128 kz_x = _mm_and_ps(x_ge_y, _mm_cmpge_ps(ax, az));
    const __m128 kz_y = _mm_andnot_ps(x_ge_y, _mm_cmpge_ps(ay, az));
    auto pick = [&](const __m128* v, int on_x, int on_y, int on_z) {  // v[k] per lane
        return select(kz_x, v[on_x], select(kz_y, v[on_y], v[on_z]));
    };
    const __m128 dz = pick(d, 0, 1, 2);
    const __m128 swapped = _mm_cmplt_ps(dz, zero);
    // kx = kz + 1 and ky = kz + 2 (mod 3), exchanged where dir[kz] < 0.
    const __m128 dx0 = pick(d, 1, 2, 0), dy0 = pick(d, 2, 0, 1);
    const __m128 ox0 = pick(o, 1, 2, 0), oy0 = pick(o, 2, 0, 1);
    _mm_store_ps(wt.sx, _mm_div_ps(select(swapped, dy0, dx0), dz));
    _mm_store_ps(wt.sy, _mm_div_ps(select(swapped, dx0, dy0), dz));
    _mm_store_ps(wt.sz, _mm_div_ps(_mm_set1_ps(1.0f), dz));
    _mm_store_ps(wt.ox, select(swapped, oy0, ox0));
    _mm_store_ps(wt.oy, select(swapped, ox0, oy0));
    _mm_store_ps(wt.oz, pick(o, 0, 1, 2));
    out.kz_x = bits(kz_x);
    out.kz_y = bits(kz_y);
    out.swapped = bits(swapped);
    return out;
}

#endif  // RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

}  // namespace rtsim
