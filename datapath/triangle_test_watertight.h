// Watertight ray/triangle intersection: Woop, Benthin, Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2(1), 2013. The ray is sheared so that it runs along +z through the
// origin; the 2D edge functions of the sheared triangle then decide containment. Edges
// shared by two triangles evaluate to bit-identical edge functions of opposite sign, so a
// ray through a shared edge or vertex is never lost between the triangles (no holes).
#pragma once

#include <cmath>
#include <utility>

#include <glm/glm.hpp>

#include "datapath/ray.h"
#include "datapath/triangle_candidate.h"
#include "datapath/triangle_record.h"

namespace rtsim {

/// Per-ray constants of the watertight test (computed once per ray, kept in the chip's ray
/// registers): the dominant axis kz of the direction, the two others kx, ky (swapped when
/// dir[kz] < 0 so that the winding of the projected triangle is preserved), and the shear
/// coefficients.
struct WatertightRay {
    glm::vec3 org{0.0f};
    int kx = 0, ky = 1, kz = 2;
    float sx = 0.0f;  ///< dir[kx] / dir[kz]
    float sy = 0.0f;  ///< dir[ky] / dir[kz]
    float sz = 1.0f;  ///< 1 / dir[kz]
};

/// Precompute the shear of a traceable ray (non-zero direction).
inline WatertightRay makeWatertightRay(const Ray& ray) {
    WatertightRay w;
    w.org = ray.org;
    glm::vec3 a = glm::abs(ray.dir);
    // The axis of largest |dir| component; ties go to the lower axis, deterministically.
    w.kz = (a.x >= a.y) ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    w.kx = (w.kz + 1) % 3;
    w.ky = (w.kx + 1) % 3;
    if (ray.dir[w.kz] < 0.0f) std::swap(w.kx, w.ky);
    w.sx = ray.dir[w.kx] / ray.dir[w.kz];
    w.sy = ray.dir[w.ky] / ray.dir[w.kz];
    w.sz = 1.0f / ray.dir[w.kz];
    return w;
}

/// The two-sided watertight test. Returns true, with t and the barycentrics of vertices 1
/// and 2, if the ray's line crosses the triangle with t >= 0 (either winding); the caller
/// applies [tmin, tmax]. Edge functions that are exactly 0 in float are recomputed in
/// double, as in the paper, so that the sign on an edge is decided exactly.
inline bool intersectWatertight(const WatertightRay& r, const TriangleRecord& tri,
                                TriangleCandidate& out) {
    const glm::vec3 a = tri.v0 - r.org;
    const glm::vec3 b = tri.v1 - r.org;
    const glm::vec3 c = tri.v2 - r.org;
    const float ax = a[r.kx] - r.sx * a[r.kz];
    const float ay = a[r.ky] - r.sy * a[r.kz];
    const float bx = b[r.kx] - r.sx * b[r.kz];
    const float by = b[r.ky] - r.sy * b[r.kz];
    const float cx = c[r.kx] - r.sx * c[r.kz];
    const float cy = c[r.ky] - r.sy * c[r.kz];
    float u = cx * by - cy * bx;  // edge v1-v2: weight of v0
    float v = ax * cy - ay * cx;  // edge v2-v0: weight of v1
    float w = bx * ay - by * ax;  // edge v0-v1: weight of v2
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
        u = float(double(cx) * double(by) - double(cy) * double(bx));
        v = float(double(ax) * double(cy) - double(ay) * double(cx));
        w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    // Two-sided: all edge functions of one sign (zeros allowed on edges and vertices).
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    const float det = u + v + w;
    if (!(det != 0.0f) || std::isnan(det)) return false;
    const float az = r.sz * a[r.kz];
    const float bz = r.sz * b[r.kz];
    const float cz = r.sz * c[r.kz];
    const float t_scaled = u * az + v * bz + w * cz;
    // t = t_scaled / det must not be negative: the signs must agree (or t_scaled be 0).
    if ((det > 0.0f && t_scaled < 0.0f) || (det < 0.0f && t_scaled > 0.0f)) return false;
    const float rcp_det = 1.0f / det;
    out.t = t_scaled * rcp_det;
    out.u = v * rcp_det;
    out.v = w * rcp_det;
    return !std::isnan(out.t);
}

}  // namespace rtsim
