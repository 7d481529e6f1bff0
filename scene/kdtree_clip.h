// Clipping a triangle to an axis-aligned box: the "perfect splits" of Wald & Havran (2006),
// where a triangle straddling a split plane is re-bounded by the part of it inside each child.
#pragma once

#include <glm/glm.hpp>

#include "datapath/aabb.h"

namespace rtsim {

/// Bounds of the part of triangle (v0, v1, v2) inside the closed box `box`, or an empty Aabb
/// if the triangle misses the box. Clipping runs in double (Sutherland-Hodgman against the
/// six planes) and the result is rounded outward to float and then limited to `box`, so the
/// bounds contain the exact intersection up to double rounding: a triangle is never lost
/// from a cell it touches. Points on the box's faces count as inside (closed cells).
/// Works for degenerate (collinear or point) triangles too.
Aabb clipTriangleToBox(const glm::vec3& v0, const glm::vec3& v1, const glm::vec3& v2,
                       const Aabb& box);

}  // namespace rtsim
