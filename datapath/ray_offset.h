// Spawning secondary rays without self-intersection: Wächter & Binder, "A Fast and Robust
// Method for Avoiding Self-Intersection", Ray Tracing Gems, ch. 6 (2019). The hit point is
// moved off the surface along the geometric normal by a number of float ulps proportional
// to the normal component (so the offset scales with the magnitude of the coordinate, as
// the rounding error of the hit point does); for coordinates near zero, where ulps become
// tiny, a fixed offset is used instead (raised here when other coordinates are large, see
// offsetRayOrigin). No scene-dependent epsilon is needed.
//
// In a reduced number format (intersection.format coarser than binary32) the triangle test
// rounds in that format's step, so the float offsets are too small: each component i moves by
// at least kRayOffsetFormatSteps x |n_i| steps of the format at the point's largest coordinate
// (the absolute step for fixed point). Binary32 and finer formats keep
// the float offsets bit for bit.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <glm/glm.hpp>

#include "datapath/number_format.h"

namespace rtsim {

/// Below this |coordinate| the fixed offset is used (the ulp offset would be too small).
inline constexpr float kRayOffsetOrigin = 1.0f / 32.0f;
/// Fixed offset (world units per unit normal component) near the origin.
inline constexpr float kRayOffsetFloatScale = 1.0f / 65536.0f;
/// Ulps per unit normal component away from the origin.
inline constexpr float kRayOffsetIntScale = 256.0f;

/// Steps of a coarser intersection format per unit normal component.
inline constexpr float kRayOffsetFormatSteps = 8.0f;

/// The step of the test format `f` at magnitude `largest` when it is coarser than binary32
/// (0 otherwise: the float offsets hold). Float: 2^(exponent of largest - mantissa bits), at
/// least the smallest normal step; fixed point: 2^-fraction bits.
inline float rayOffsetFormatStep(const NumberFormat* f, float largest) {
    if (!f) return 0.0f;
    if (f->kind == NumberFormat::Kind::Fixed) return std::ldexp(1.0f, -f->fraction_bits);
    if (f->exponent_bits >= 8 && f->mantissa_bits >= 23) return 0.0f;
    const int emin = 2 - (1 << (f->exponent_bits - 1));
    const int e = largest > 0.0f && std::isfinite(largest) ? std::max(std::ilogb(largest), emin)
                                                           : emin;
    return std::ldexp(1.0f, e - f->mantissa_bits);
}

/// Move the value of the float `p` by `ulps` units in the last place toward +infinity if
/// ulps > 0 (toward -infinity if ulps < 0), by integer arithmetic on the bit pattern; for
/// negative p the magnitude bits run the other way. Meant for |p| well away from 0.
inline float offsetFloatUlps(float p, int32_t ulps) {
    int32_t bits;
    std::memcpy(&bits, &p, 4);
    bits += (p < 0.0f) ? -ulps : ulps;
    float out;
    std::memcpy(&out, &bits, 4);
    return out;
}

/// The origin of a ray leaving the surface at `p` on the side `n` points to. `p` should be
/// computed from the barycentrics (not org + t dir), `n` is the unit geometric normal of the
/// side the new ray leaves from (flip it for refraction into the surface).
///
/// Components with |p_i| >= kRayOffsetOrigin move by int(256 n_i) ulps, as in the paper.
/// Components near zero move by a fixed n_i * kRayOffsetFloatScale in the paper; here that
/// offset is raised to the ulp offset of the point's largest coordinate. Reason: the next
/// intersection test rounds in proportion to the largest coordinates it handles, so a point
/// such as (0, 260, 520) on the plane x = 0 (a Cornell box wall) moved by only 1.5e-5 along
/// x re-hit its own wall in about 1% of shadow rays; with the raised offset it never does
/// (tests/hard_cases_test.cpp, SecondaryRaysNoSelfHit).
///
/// `test_format`: the intersection test's number format (null: the float datapath); coarser
/// than binary32, every component moves by at least kRayOffsetFormatSteps of its steps.
inline glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n,
                                 const NumberFormat* test_format = nullptr) {
    const float largest = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    float near_scale = kRayOffsetFloatScale;
    if (largest >= kRayOffsetOrigin && std::isfinite(largest)) {
        const float ulp = std::nextafter(largest, std::numeric_limits<float>::infinity()) - largest;
        near_scale = std::max(near_scale, kRayOffsetIntScale * ulp);
    }
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) {
        if (std::fabs(p[i]) < kRayOffsetOrigin)
            out[i] = p[i] + near_scale * n[i];
        else
            out[i] = offsetFloatUlps(p[i], int32_t(kRayOffsetIntScale * n[i]));
    }
    const float step = rayOffsetFormatStep(test_format, largest);
    if (step > 0.0f)
        for (int i = 0; i < 3; ++i) {
            const float d = kRayOffsetFormatSteps * step * n[i];
            if (std::fabs(d) > std::fabs(out[i] - p[i])) out[i] = p[i] + d;
        }
    return out;
}

}  // namespace rtsim
