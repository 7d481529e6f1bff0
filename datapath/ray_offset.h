// Spawning secondary rays without self-intersection: Wächter & Binder, "A Fast and Robust
// Method for Avoiding Self-Intersection", Ray Tracing Gems, ch. 6 (2019). The hit point is
// moved off the surface along the geometric normal by a number of float ulps proportional
// to the normal component (so the offset scales with the magnitude of the coordinate, as
// the rounding error of the hit point does); for coordinates near zero, where ulps become
// tiny, a fixed offset is used instead (raised here when other coordinates are large, see
// offsetRayOrigin). No scene-dependent epsilon is needed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <glm/glm.hpp>

namespace rtsim {

/// Below this |coordinate| the fixed offset is used (the ulp offset would be too small).
inline constexpr float kRayOffsetOrigin = 1.0f / 32.0f;
/// Fixed offset (world units per unit normal component) near the origin.
inline constexpr float kRayOffsetFloatScale = 1.0f / 65536.0f;
/// Ulps per unit normal component away from the origin.
inline constexpr float kRayOffsetIntScale = 256.0f;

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
inline glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n) {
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
    return out;
}

}  // namespace rtsim
