// Rays and hit records: the values that flow between ray generation, traversal and
// intersection, in the golden model and in the chip alike.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

/// For the few small per-ray and per-node functions of the datapath's hot loops that the
/// compiler's size heuristics would otherwise keep out of line (a call, and a struct returned
/// through memory, per ray or per triangle). Inlining changes no float result: the operations
/// and their order stay as written.
#if defined(__GNUC__) || defined(__clang__)
#define RTSIM_FORCE_INLINE inline __attribute__((always_inline))
#else
#define RTSIM_FORCE_INLINE inline
#endif

namespace rtsim {

/// Component `axis` (0 = x, 1 = y, 2 = z) of a vector. glm's operator[] is a switch; the
/// datapath indexes by axis in its inner loops, so it reads the component by offset instead.
inline float axisComponent(const glm::vec3& v, int axis) { return (&v.x)[axis]; }
static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 is three packed floats");

/// Triangle id meaning "no hit" (also the `primid` AOV value of a miss).
inline constexpr uint32_t kNoHit = 0xFFFFFFFFu;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

/// A ray segment org + t * dir for t in [tmin, tmax]. `dir` need not be normalised.
struct Ray {
    glm::vec3 org{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};
    float tmin = 0.0f;
    float tmax = kInfinity;
};

/// Closest hit found so far: distance t along the ray, barycentrics (u, v) of vertices 1 and
/// 2, and the triangle id. `prim == kNoHit` means no hit.
struct Hit {
    float t = kInfinity;
    float u = 0.0f;
    float v = 0.0f;
    uint32_t prim = kNoHit;

    bool valid() const { return prim != kNoHit; }
};

/// The deterministic tie-break used everywhere: the smaller t wins, and among equal t the
/// smaller triangle id. Returns true if the candidate (t, prim) should replace `best`.
inline bool closerHit(float t, uint32_t prim, const Hit& best) {
    return t < best.t || (t == best.t && prim < best.prim);
}

/// The ray segment org + t dir, t in [tmin, tmax].
inline Ray makeRay(const glm::vec3& org, const glm::vec3& dir, float tmin = 0.0f,
                   float tmax = kInfinity) {
    Ray r;
    r.org = org;
    r.dir = dir;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

/// A ray is traceable if origin and direction are finite and the direction is non-zero.
/// NaN/Inf or zero-length rays are rejected (they miss) without entering traversal.
inline bool isTraceable(const Ray& r) {
    auto finite3 = [](const glm::vec3& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    return finite3(r.org) && finite3(r.dir) && (r.dir.x != 0.0f || r.dir.y != 0.0f || r.dir.z != 0.0f) &&
           !std::isnan(r.tmin) && !std::isnan(r.tmax) && r.tmin <= r.tmax;
}

}  // namespace rtsim
