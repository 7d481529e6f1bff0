// Affine transforms of two-level scenes: an instance places its object by a 3x4 matrix, and a
// ray entering the instance is taken into the object's space by the inverse. The golden tracer
// and the chip's transformation unit call these same functions, so both see the same float
// ray in object space, operation for operation.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "datapath/ray.h"

namespace rtsim {

/// An affine map x -> L x + t as three rows of four floats: row r is (L[r][0], L[r][1],
/// L[r][2], t[r]). The transformation unit holds one per instance (48 bytes).
struct AffineTransform {
    float m[3][4] = {{1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f, 0.0f}};

    /// Exactly the identity (every entry compared bit for bit, -0 counts as 0).
    bool isIdentity() const {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                if (m[r][c] != (r == c ? 1.0f : 0.0f)) return false;
        return true;
    }
    bool operator==(const AffineTransform& o) const {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                if (m[r][c] != o.m[r][c]) return false;
        return true;
    }
    bool operator!=(const AffineTransform& o) const { return !(*this == o); }
};

/// L v: row r is ((L[r][0] v.x + L[r][1] v.y) + L[r][2] v.z), summed in that order in float.
RTSIM_FORCE_INLINE glm::vec3 transformVector(const AffineTransform& a, const glm::vec3& v) {
    glm::vec3 out;
    for (int r = 0; r < 3; ++r) {
        const float* row = a.m[r];
        (&out.x)[r] = (row[0] * v.x + row[1] * v.y) + row[2] * v.z;
    }
    return out;
}

/// L p + t: transformVector's sum for row r, then + t[r].
RTSIM_FORCE_INLINE glm::vec3 transformPoint(const AffineTransform& a, const glm::vec3& p) {
    glm::vec3 out;
    for (int r = 0; r < 3; ++r) {
        const float* row = a.m[r];
        (&out.x)[r] = ((row[0] * p.x + row[1] * p.y) + row[2] * p.z) + row[3];
    }
    return out;
}

/// A normal of the object's surface taken to world space by the inverse transpose: given
/// `to_object` (the inverse of the instance's transform), Lᵀ n with L its linear part, summed
/// column by column in the order of transformVector. Not normalised (a scale changes the
/// length).
RTSIM_FORCE_INLINE glm::vec3 transformNormal(const AffineTransform& to_object,
                                             const glm::vec3& n) {
    glm::vec3 out;
    for (int c = 0; c < 3; ++c)
        (&out.x)[c] = (to_object.m[0][c] * n.x + to_object.m[1][c] * n.y) + to_object.m[2][c] * n.z;
    return out;
}

/// The ray in the object's space: origin by transformPoint, direction by transformVector of
/// `to_object`, and the same [tmin, tmax]. The direction is not renormalised, so a point at
/// parameter t in object space is the point at t in world space (up to rounding): hit
/// distances of different instances compare as they are. The identity gives the ray back
/// unchanged (no sign of zero lost to a sum with +0).
RTSIM_FORCE_INLINE Ray transformRay(const AffineTransform& to_object, bool identity,
                                    const Ray& ray) {
    if (identity) return ray;
    Ray r = ray;
    r.org = transformPoint(to_object, ray.org);
    r.dir = transformVector(to_object, ray.dir);
    return r;
}

}  // namespace rtsim
