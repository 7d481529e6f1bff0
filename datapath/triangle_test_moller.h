// Möller & Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", JGT 1997. Two-sided;
// no epsilon culling beyond a zero determinant (so it is not watertight: rays through shared
// edges can slip between triangles; tests/triangle_test_test.cpp counts how often).
#pragma once

#include <glm/glm.hpp>

#include "datapath/ray.h"
#include "datapath/triangle_candidate.h"
#include "datapath/triangle_record.h"

namespace rtsim {

/// Returns true, with t >= 0 and the barycentrics of vertices 1 and 2, if the ray's line
/// crosses the triangle (either winding); the caller applies [tmin, tmax]. Comparisons are
/// written so that NaN intermediates reject.
inline bool intersectMollerTrumbore(const Ray& ray, const TriangleRecord& tri,
                                    TriangleCandidate& out) {
    const glm::vec3 e1 = tri.v1 - tri.v0;
    const glm::vec3 e2 = tri.v2 - tri.v0;
    const glm::vec3 p = glm::cross(ray.dir, e2);
    const float det = glm::dot(e1, p);
    if (!(det != 0.0f)) return false;
    const float inv_det = 1.0f / det;
    const glm::vec3 s = ray.org - tri.v0;
    const float u = glm::dot(s, p) * inv_det;
    if (!(u >= 0.0f && u <= 1.0f)) return false;
    const glm::vec3 q = glm::cross(s, e1);
    const float v = glm::dot(ray.dir, q) * inv_det;
    if (!(v >= 0.0f && u + v <= 1.0f)) return false;
    const float t = glm::dot(e2, q) * inv_det;
    if (!(t >= 0.0f)) return false;
    out.t = t;
    out.u = u;
    out.v = v;
    return true;
}

}  // namespace rtsim
