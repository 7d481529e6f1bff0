// The result every ray/triangle test hands to the dispatch (datapath/intersect_triangle.h),
// before the [tmin, tmax] range and the closest-hit tie-break are applied.
#pragma once

namespace rtsim {

/// A ray/plane crossing inside the triangle: distance t along the (unnormalised) ray
/// direction and the barycentric weights (u, v) of vertices 1 and 2.
struct TriangleCandidate {
    float t = 0.0f;
    float u = 0.0f;
    float v = 0.0f;
};

}  // namespace rtsim
