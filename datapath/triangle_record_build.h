// Building the intersection records of datapath/triangle_record.h from a triangle's
// vertices. The memory image and the golden model both call these, so the chip and the
// reference intersect exactly the same bytes.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "datapath/triangle_record.h"

namespace rtsim {

/// TriangleRecord::pad[0] bit set on a degenerate triangle. Its vertices are then all v0, so
/// every test computes a zero determinant and rejects it: the flag is for inspection only,
/// the intersection tests do not need to read it.
inline constexpr uint32_t kTriangleFlagDegenerate = 1u;

/// True if the three vertices are exactly collinear (zero area, evaluated in double so that
/// the answer does not depend on float rounding of the cross product).
inline bool isDegenerateTriangle(const glm::vec3& v0, const glm::vec3& v1, const glm::vec3& v2) {
    glm::dvec3 e1 = glm::dvec3(v1) - glm::dvec3(v0);
    glm::dvec3 e2 = glm::dvec3(v2) - glm::dvec3(v0);
    glm::dvec3 n = glm::cross(e1, e2);
    return !(n.x != 0.0 || n.y != 0.0 || n.z != 0.0);
}

/// The vertex record of the watertight and Möller–Trumbore tests. A degenerate triangle is
/// stored collapsed to v0 (and flagged) because float shearing of exactly collinear vertices
/// can produce a tiny non-zero determinant, and a degenerate triangle must never be hit.
inline TriangleRecord makeTriangleRecord(const glm::vec3& v0, const glm::vec3& v1,
                                         const glm::vec3& v2, uint32_t id) {
    TriangleRecord r;
    r.id = id;
    if (isDegenerateTriangle(v0, v1, v2)) {
        r.v0 = r.v1 = r.v2 = v0;
        r.pad[0] = kTriangleFlagDegenerate;
    } else {
        r.v0 = v0;
        r.v1 = v1;
        r.v2 = v2;
    }
    return r;
}

/// The unit-triangle record: the affine map world -> unit space, the inverse of
/// x -> v0 + [e1 e2 n] x with e1 = v1 - v0, e2 = v2 - v0, n = e1 x e2. Unit coordinates (x, y) are
/// then the barycentrics of v1 and v2, and z is the signed distance from the plane in units
/// of |n|. The inverse is computed in double and rounded once to float. A triangle whose map
/// does not exist in float (zero area, or an inverse that overflows) gets the all-zero
/// matrix: every direction then maps to dz == 0, which the test rejects, so it is never hit.
inline UnitTriangleRecord makeUnitTriangleRecord(const glm::vec3& v0, const glm::vec3& v1,
                                                 const glm::vec3& v2) {
    UnitTriangleRecord r{};
    glm::dvec3 p0(v0);
    glm::dvec3 e1 = glm::dvec3(v1) - p0;
    glm::dvec3 e2 = glm::dvec3(v2) - p0;
    glm::dvec3 n = glm::cross(e1, e2);
    double n2 = glm::dot(n, n);
    if (!(n2 > 0.0) || !std::isfinite(n2)) return r;
    // Inverse of the matrix with columns (e1, e2, n): rows (e2 x n, n x e1, e1 x e2) / |n|^2.
    glm::dvec3 rows[3] = {glm::cross(e2, n) / n2, glm::cross(n, e1) / n2, n / n2};
    UnitTriangleRecord out{};
    for (int i = 0; i < 3; ++i) {
        double c[4] = {rows[i].x, rows[i].y, rows[i].z, -glm::dot(rows[i], p0)};
        for (int j = 0; j < 4; ++j) {
            float f = float(c[j]);
            if (!std::isfinite(f)) return r;
            out.m[i][j] = f;
        }
    }
    // A row that underflowed to zero would make the map singular: treat as degenerate.
    for (int i = 0; i < 3; ++i)
        if (out.m[i][0] == 0.0f && out.m[i][1] == 0.0f && out.m[i][2] == 0.0f) return r;
    return out;
}

/// True if a unit-triangle record is the degenerate (all-zero linear part) marker.
inline bool isDegenerateUnitRecord(const UnitTriangleRecord& r) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (r.m[i][j] != 0.0f) return false;
    return true;
}

}  // namespace rtsim
