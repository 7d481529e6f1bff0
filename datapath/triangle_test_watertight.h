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
    float ox = 0.0f, oy = 0.0f, oz = 0.0f;  ///< org[kx], org[ky], org[kz]
};

/// Precompute the shear of a traceable ray (non-zero direction).
/// The shear's other two axes once kz is chosen: kx = kz + 1 and ky = kz + 2 (mod 3),
/// exchanged where dir[kz] < 0 (`swapped`) so that the triangle's winding is kept.
RTSIM_FORCE_INLINE void watertightShearAxes(int kz, bool swapped, int& kx, int& ky) {
    kx = (kz + 1) % 3;
    ky = (kx + 1) % 3;
    if (swapped) std::swap(kx, ky);
}

RTSIM_FORCE_INLINE WatertightRay makeWatertightRay(const Ray& ray) {
    WatertightRay w;
    w.org = ray.org;
    glm::vec3 a = glm::abs(ray.dir);
    // The axis of largest |dir| component; ties go to the lower axis, deterministically.
    w.kz = (a.x >= a.y) ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    watertightShearAxes(w.kz, ray.dir[w.kz] < 0.0f, w.kx, w.ky);
    w.sx = ray.dir[w.kx] / ray.dir[w.kz];
    w.sy = ray.dir[w.ky] / ray.dir[w.kz];
    w.sz = 1.0f / ray.dir[w.kz];
    w.ox = ray.org[w.kx];
    w.oy = ray.org[w.ky];
    w.oz = ray.org[w.kz];
    return w;
}

/// The two-sided watertight test. Returns true, with t and the barycentrics of vertices 1
/// and 2, if the ray's line crosses the triangle with t >= 0 (either winding); the caller
/// applies [tmin, tmax]. Edge functions that are exactly 0 in float are recomputed in
/// double, as in the paper, so that the sign on an edge is decided exactly.
RTSIM_FORCE_INLINE bool intersectWatertight(const WatertightRay& r, const TriangleRecord& tri,
                                            TriangleCandidate& out) {
    // The vertices relative to the origin, in the sheared frame; only the three permuted
    // components are formed (each is the same difference v[k] - org[k] a vector would hold).
    const float a_kz = axisComponent(tri.v0, r.kz) - r.oz;
    const float b_kz = axisComponent(tri.v1, r.kz) - r.oz;
    const float c_kz = axisComponent(tri.v2, r.kz) - r.oz;
    const float ax = (axisComponent(tri.v0, r.kx) - r.ox) - r.sx * a_kz;
    const float ay = (axisComponent(tri.v0, r.ky) - r.oy) - r.sy * a_kz;
    const float bx = (axisComponent(tri.v1, r.kx) - r.ox) - r.sx * b_kz;
    const float by = (axisComponent(tri.v1, r.ky) - r.oy) - r.sy * b_kz;
    const float cx = (axisComponent(tri.v2, r.kx) - r.ox) - r.sx * c_kz;
    const float cy = (axisComponent(tri.v2, r.ky) - r.oy) - r.sy * c_kz;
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
    const float az = r.sz * a_kz;
    const float bz = r.sz * b_kz;
    const float cz = r.sz * c_kz;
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
