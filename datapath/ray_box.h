// Robust ray/box clipping and the per-ray constants of kd-tree traversal.
//
// Traversal decides which cells a ray visits by comparing floating-point plane distances;
// the triangle test decides hits with its own rounding. To make the tree give exactly the
// brute-force closest hit, every decision that could skip a cell is taken conservatively:
// a cell is visited when the ray comes within `space_margin` of it (in world units), and a
// cell boundary at distance t is treated as anywhere in [t - m, t + m] with m the margin of
// that axis in t. Extra visits only cost time; a skipped cell could lose a hit.
//
// Axes with a zero direction component (+0 or -0) or a reciprocal that overflows to ±inf are
// "parallel": the ray never crosses their planes, and they are decided by the origin
// coordinate alone, so no 0 * inf products (NaN) are ever formed.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "datapath/aabb.h"
#include "datapath/ray.h"

namespace rtsim {

/// Relative slack of traversal decisions, as a fraction of the distance from the ray origin
/// to the farthest face of the root box. Far above the rounding of the triangle tests
/// (a few ulps, 2^-22) and far below what would cost measurable extra visits.
inline constexpr float kTraversalSlack = 1.0f / 65536.0f;

/// A ray prepared for traversal: what the chip computes once per ray and keeps in registers.
struct TraversalRay {
    glm::vec3 org{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};
    glm::vec3 inv_dir{0.0f};   ///< 1 / dir per component (IEEE: ±0 gives ±inf)
    glm::vec3 t_margin{0.0f};  ///< slack in t of a plane crossing on each axis (inf if parallel)
    float space_margin = 0.0f; ///< slack in world units for the planes of parallel axes
    float hit_margin = 0.0f;   ///< slack in t between a hit and a cell entry (early termination)
    float tmin = 0.0f;         ///< the ray's own interval, copied from Ray
    float tmax = kInfinity;
    bool parallel_axis[3] = {false, false, false};  ///< !isfinite(inv_dir[axis]), per axis
    bool dir_negative[3] = {false, false, false};   ///< signbit(dir[axis]), per axis

    /// The ray never crosses planes of this axis (direction 0 or reciprocal overflow).
    bool parallel(int axis) const { return parallel_axis[axis]; }
};

/// Prepare a traceable ray (see isTraceable) for traversal of a tree whose root cell is
/// `bounds`. The margins scale with the distance from the origin to the box, which bounds
/// the magnitude of every coordinate difference the triangle tests form.
RTSIM_FORCE_INLINE TraversalRay makeTraversalRay(const Ray& ray, const Aabb& bounds) {
    TraversalRay r;
    r.org = ray.org;
    r.dir = ray.dir;
    r.tmin = ray.tmin;
    r.tmax = ray.tmax;
    float dist = 0.0f;
    float max_dir = 0.0f;
    const bool has_bounds = !bounds.empty();
    for (int a = 0; a < 3; ++a) {
        r.inv_dir[a] = 1.0f / ray.dir[a];
        r.parallel_axis[a] = !std::isfinite(r.inv_dir[a]);
        r.dir_negative[a] = std::signbit(ray.dir[a]);
        if (has_bounds) {
            dist = std::max(dist, std::fabs(bounds.lo[a] - ray.org[a]));
            dist = std::max(dist, std::fabs(bounds.hi[a] - ray.org[a]));
        }
        max_dir = std::max(max_dir, std::fabs(ray.dir[a]));
    }
    r.space_margin = dist * kTraversalSlack;
    // max_dir > 0 for traceable rays; a denormal max_dir gives inf (no early termination).
    r.hit_margin = max_dir > 0.0f ? r.space_margin / max_dir : kInfinity;
    for (int a = 0; a < 3; ++a)
        r.t_margin[a] = r.parallel(a) ? kInfinity : r.space_margin * std::fabs(r.inv_dir[a]);
    return r;
}

/// Clip the ray's [tmin, tmax] to `box`, conservatively widened by the ray's margins. Returns
/// false if the ray misses the box (then tnear/tfar are unspecified). Never produces NaN:
/// parallel axes test the origin against the slab, and a slab whose distances overflow is
/// treated as no constraint.
RTSIM_FORCE_INLINE bool clipRayToBox(const TraversalRay& r, const Aabb& box, float& tnear,
                                     float& tfar) {
    if (box.empty()) return false;
    tnear = r.tmin;
    tfar = r.tmax;
    for (int a = 0; a < 3; ++a) {
        if (r.parallel(a)) {
            if (r.org[a] < box.lo[a] - r.space_margin || r.org[a] > box.hi[a] + r.space_margin)
                return false;
            continue;
        }
        float t0 = (box.lo[a] - r.org[a]) * r.inv_dir[a];
        float t1 = (box.hi[a] - r.org[a]) * r.inv_dir[a];
        if (t0 > t1) std::swap(t0, t1);
        t0 -= r.t_margin[a];
        t1 += r.t_margin[a];
        if (std::isfinite(t0)) tnear = std::max(tnear, t0);
        if (std::isfinite(t1)) tfar = std::min(tfar, t1);
    }
    return tnear <= tfar;
}

}  // namespace rtsim
