// The SaarCOR / Woop-style unit-triangle test (Woop, Schmittler, Slusallek, "RPU", 2005):
// a per-triangle affine map (datapath/triangle_record_build.h: makeUnitTriangleRecord)
// takes the ray into the space where the triangle is (0,0,0), (1,0,0), (0,1,0); there the
// test is one division and two multiply-adds. Cheap in hardware, but not watertight.
#pragma once

#include <glm/glm.hpp>

#include "datapath/ray.h"
#include "datapath/triangle_candidate.h"
#include "datapath/triangle_record.h"

namespace rtsim {

/// Returns true, with t >= 0 and the unit-space coordinates (the barycentrics of vertices 1
/// and 2), if the ray crosses the unit triangle (either side). dz == 0 (a ray parallel to
/// the plane, or the all-zero matrix of a degenerate triangle) rejects; NaN rejects.
inline bool intersectUnitTriangle(const Ray& ray, const UnitTriangleRecord& rec,
                                  TriangleCandidate& out) {
    const float(*m)[4] = rec.m;
    const float oz = m[2][0] * ray.org.x + m[2][1] * ray.org.y + m[2][2] * ray.org.z + m[2][3];
    const float dz = m[2][0] * ray.dir.x + m[2][1] * ray.dir.y + m[2][2] * ray.dir.z;
    if (!(dz != 0.0f)) return false;
    const float t = -oz / dz;
    if (!(t >= 0.0f)) return false;
    const float ox = m[0][0] * ray.org.x + m[0][1] * ray.org.y + m[0][2] * ray.org.z + m[0][3];
    const float dx = m[0][0] * ray.dir.x + m[0][1] * ray.dir.y + m[0][2] * ray.dir.z;
    const float u = ox + t * dx;
    if (!(u >= 0.0f)) return false;
    const float oy = m[1][0] * ray.org.x + m[1][1] * ray.org.y + m[1][2] * ray.org.z + m[1][3];
    const float dy = m[1][0] * ray.dir.x + m[1][1] * ray.dir.y + m[1][2] * ray.dir.z;
    const float v = oy + t * dy;
    if (!(v >= 0.0f && u + v <= 1.0f)) return false;
    out.t = t;
    out.u = u;
    out.v = v;
    return true;
}

}  // namespace rtsim
