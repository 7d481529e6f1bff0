// kd-tree traversal and ray/box clipping in a NumberFormat: every operation's result rounded
// to the format (datapath/format_arith.h), beside the chip's float datapath
// (datapath/ray_box.h, datapath/kd_traversal.h), which stays as it is.
//
// Two roundings (TraversalPrecision::conservative):
//  - exact (false): every operation rounded with the format's own mode, in the order of the
//    float datapath. For fp32 this is the float datapath bit for bit (every float operation
//    is one correctly rounded IEEE operation, which the emulation reproduces exactly);
//    tests/kd_traversal_format_test.cpp checks it on random rays.
//  - conservative (true, the default): interval arithmetic with outward rounding, following
//    the reduced-precision traversal of Keely (HPG 2014) and Vaidyanathan et al. (HPG 2016).
//    Each input (origin, split plane, box face, reciprocal direction) becomes the interval
//    of the two format values around it, every plane distance is computed as an interval
//    whose lower end is rounded down and upper end up, and the margins are added outward
//    (tnear down, tfar up). The cell intervals therefore always contain the exact ones: a
//    cell the exact ray enters is never skipped (no hit is lost), and rounding only adds
//    visits. A plane distance or reciprocal beyond the format's range (inf, or a saturated
//    fixed-point value) is treated as unknown: both children are visited with the whole
//    interval; so is a direction component whose reciprocal is out of range (only an exactly
//    zero component makes the ray parallel to an axis, decided by its origin).
//
// The margins (space, t and hit margins of ray_box.h) are computed in the format from
// `slack` (relative to the distance from the origin to the farthest root-box face); a
// caller whose triangle test rounds coarser than fp32 widens `slack` so that a hit the test
// reports just outside a cell is still found (see traversalSlackFor).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "datapath/aabb.h"
#include "datapath/format_arith.h"
#include "datapath/kd_traversal.h"
#include "datapath/ray.h"
#include "datapath/ray_box.h"

namespace rtsim {

/// The number format of the traversal datapath and how its interval ends are rounded.
struct TraversalPrecision {
    NumberFormat format = NumberFormat::fp32();
    bool conservative = true;      ///< outward-rounded intervals (see the file comment)
    double slack = kTraversalSlack;  ///< relative margin of every visiting decision
};

/// The traversal slack for a triangle test in `intersection`: the float datapath's slack,
/// or, for a format coarser than fp32, 8 unit roundoffs of it (for fixed point 2^-10): hits
/// the coarser test reports just outside a cell are still found. (The hard-case suite,
/// golden/hard_cases.h, passes the same with 8 as with 64 unit roundoffs, at a fraction of
/// the extra visits.)
inline double traversalSlackFor(const NumberFormat& intersection) {
    if (intersection.kind == NumberFormat::Kind::Fixed) return 1.0 / 1024.0;
    return std::max<double>(kTraversalSlack, 8.0 * intersection.unitRoundoff());
}

/// A format value known only as an interval [lo, hi] (lo == hi for exact rounding).
struct FormatInterval {
    double lo = 0.0, hi = 0.0;
};

/// A ray prepared for traversal in a format: TraversalRay's per-ray constants, as intervals.
struct FormatTraversalRay {
    FormatArith arith{NumberFormat::fp32()};  ///< the traversal datapath's format
    bool conservative = true;    ///< outward-rounded intervals (else exact rounding, lo == hi)
    FormatInterval org[3];       ///< the origin, per axis
    FormatInterval inv_dir[3];   ///< 1 / dir, per axis
    double t_margin[3] = {0, 0, 0};  ///< slack in t of a plane crossing per axis (inf if none)
    double space_margin = 0.0;   ///< slack in world units for the planes of parallel axes
    double hit_margin = 0.0;     ///< slack in t between a hit and a cell entry
    double tmin = 0.0, tmax = HUGE_VAL;  ///< the ray's interval (rounded outward)
    bool parallel_axis[3] = {false, false, false};  ///< see parallel()
    /// Conservative only: a non-zero direction component whose reciprocal the format cannot
    /// bound (it underflows, or 1 / dir overflows): the axis decides nothing, every cell along
    /// it is visited.
    bool unknown_axis[3] = {false, false, false};
    bool dir_negative[3] = {false, false, false};  ///< signbit(dir[axis])
    /// The work cap: the traversal stops the ray before the step or intersection test that
    /// would make its steps plus tests exceed work_budget (counted in
    /// TraversalCounters::capped_rays). UINT64_MAX: no cap.
    uint64_t work_budget = UINT64_MAX;

    /// The ray never crosses planes of this axis: a zero direction component (and, with exact
    /// rounding, a reciprocal out of range, as in the float datapath).
    bool parallel(int axis) const { return parallel_axis[axis]; }
    /// Rounding mode of lower interval ends (down if conservative).
    RoundingMode down() const {
        return conservative ? RoundingMode::TowardNegative : arith.mode();
    }
    /// Rounding mode of upper interval ends (up if conservative).
    RoundingMode up() const { return conservative ? RoundingMode::TowardPositive : arith.mode(); }
    /// `x` as an interval of the format.
    FormatInterval interval(double x) const {
        return conservative ? FormatInterval{arith.in(x, down()), arith.in(x, up())}
                            : FormatInterval{arith.in(x), arith.in(x)};
    }
    /// A value the format cannot bound: inf or NaN, or a saturated fixed-point value.
    bool unbounded(double x) const {
        if (!std::isfinite(x)) return true;
        return arith.format().kind == NumberFormat::Kind::Fixed &&
               std::fabs(x) >= arith.format().maxFinite();
    }
    /// Enclosure of a - b.
    FormatInterval sub(const FormatInterval& a, const FormatInterval& b) const {
        return {arith.sub(a.lo, b.hi, down()), arith.sub(a.hi, b.lo, up())};
    }
    /// Enclosure of a * b.
    FormatInterval mul(const FormatInterval& a, const FormatInterval& b) const {
        if (!conservative) return {arith.mul(a.lo, b.lo), arith.mul(a.lo, b.lo)};
        if (arith.fastIntervalProducts()) {
            // The four end products are exact in double and rounding is monotonic, so the
            // extreme rounded product is the rounded extreme product: two roundings, not
            // eight. Equal bit for bit where no product is NaN or inf and neither end is
            // zero (a zero's sign depends on which product gave it): else the general way.
            const double p0 = a.lo * b.lo, p1 = a.lo * b.hi, p2 = a.hi * b.lo, p3 = a.hi * b.hi;
            if (std::isfinite(p0) && std::isfinite(p1) && std::isfinite(p2) &&
                std::isfinite(p3)) {
                const double lo = arith.in(std::min(std::min(p0, p1), std::min(p2, p3)), down());
                const double hi = arith.in(std::max(std::max(p0, p1), std::max(p2, p3)), up());
                if (lo != 0.0 && hi != 0.0) return {lo, hi};
            }
        }
        // The extreme of the four end products, each rounded outward.
        auto end = [&](RoundingMode m, auto pick) {
            return pick(pick(arith.mul(a.lo, b.lo, m), arith.mul(a.lo, b.hi, m)),
                        pick(arith.mul(a.hi, b.lo, m), arith.mul(a.hi, b.hi, m)));
        };
        return {end(down(), FormatArith::min), end(up(), FormatArith::max)};
    }
};

/// Prepare a traceable ray for traversal in `p.format` of a tree with root cell `bounds`
/// (makeTraversalRay's computation, operation by operation, in the format).
inline FormatTraversalRay makeFormatTraversalRay(const Ray& ray, const Aabb& bounds,
                                                 const TraversalPrecision& p) {
    FormatTraversalRay r;
    r.arith = FormatArith(p.format);
    r.conservative = p.conservative;
    const FormatArith& A = r.arith;
    // A ray end beyond the format's range stays infinite (hardware: a saturation flag).
    r.tmin = A.in(ray.tmin, r.down());
    r.tmax = A.in(ray.tmax, r.up());
    if (r.unbounded(r.tmin)) r.tmin = ray.tmin;
    if (r.unbounded(r.tmax)) r.tmax = ray.tmax;
    double dist = 0.0, max_dir = 0.0;
    for (int a = 0; a < 3; ++a) {
        r.org[a] = r.interval(ray.org[a]);
        const FormatInterval d = r.interval(ray.dir[a]);
        // 1 / d: the reciprocal of an interval of one sign (a zero end gives ±inf, parallel).
        r.inv_dir[a] = {A.div(1.0, d.hi, r.down()), A.div(1.0, d.lo, r.up())};
        if (!r.conservative) r.inv_dir[a].hi = r.inv_dir[a].lo;
        const bool out_of_range = r.unbounded(r.inv_dir[a].lo) ||
                                  r.unbounded(r.inv_dir[a].hi) ||
                                  std::signbit(d.lo) != std::signbit(d.hi);
        r.parallel_axis[a] = ray.dir[a] == 0.0f || (out_of_range && !r.conservative);
        r.unknown_axis[a] = out_of_range && !r.parallel_axis[a];
        r.dir_negative[a] = std::signbit(ray.dir[a]);
        if (!bounds.empty()) {
            const FormatInterval lo = r.interval(bounds.lo[a]), hi = r.interval(bounds.hi[a]);
            dist = std::max(dist, std::fabs(A.sub(lo.lo, r.org[a].hi, r.down())));
            dist = std::max(dist, std::fabs(A.sub(lo.hi, r.org[a].lo, r.up())));
            dist = std::max(dist, std::fabs(A.sub(hi.lo, r.org[a].hi, r.down())));
            dist = std::max(dist, std::fabs(A.sub(hi.hi, r.org[a].lo, r.up())));
        }
        max_dir = std::max(max_dir, std::fabs(d.lo));
    }
    r.space_margin = A.mul(dist, A.in(p.slack, r.up()), r.up());
    r.hit_margin = max_dir > 0.0 ? A.div(r.space_margin, max_dir, r.up()) : HUGE_VAL;
    for (int a = 0; a < 3; ++a) {
        const double inv = std::max(std::fabs(r.inv_dir[a].lo), std::fabs(r.inv_dir[a].hi));
        r.t_margin[a] = (r.parallel(a) || r.unknown_axis[a]) ? HUGE_VAL
                                                              : A.mul(r.space_margin, inv, r.up());
    }
    return r;
}

/// clipRayToBox in the format: [tmin, tmax] clipped to `box` widened by the margins; false if
/// the ray misses. The interval contains the exact one when r.conservative.
inline bool clipRayToBox(const FormatTraversalRay& r, const Aabb& box, double& tnear,
                         double& tfar) {
    if (box.empty()) return false;
    const FormatArith& A = r.arith;
    tnear = r.tmin;
    tfar = r.tmax;
    for (int a = 0; a < 3; ++a) {
        const FormatInterval lo = r.interval(box.lo[a]), hi = r.interval(box.hi[a]);
        if (r.parallel(a)) {
            if (r.org[a].hi < A.sub(lo.lo, r.space_margin, r.down()) ||
                r.org[a].lo > A.add(hi.hi, r.space_margin, r.up()))
                return false;
            continue;
        }
        if (r.unknown_axis[a]) continue;  // no bound from this axis
        const FormatInterval t_lo = r.mul(r.sub(lo, r.org[a]), r.inv_dir[a]);
        const FormatInterval t_hi = r.mul(r.sub(hi, r.org[a]), r.inv_dir[a]);
        // Entry and exit of the slab: the smaller and the larger plane distance (enclosed
        // by the outer ends of both intervals when conservative).
        double t0 = t_lo.lo, t1 = t_hi.lo;
        if (r.conservative) {
            t0 = std::min(t_lo.lo, t_hi.lo);
            t1 = std::max(t_lo.hi, t_hi.hi);
        } else if (t0 > t1) {
            std::swap(t0, t1);
        }
        t0 = A.sub(t0, r.t_margin[a], r.down());
        t1 = A.add(t1, r.t_margin[a], r.up());
        if (!r.unbounded(t0)) tnear = std::max(tnear, t0);
        if (!r.unbounded(t1)) tfar = std::min(tfar, t1);
    }
    return tnear <= tfar;
}

/// kdTraversalStep in the format (the same decisions as the float step, datapath/kd_traversal.h).
inline KdStepT<double> kdTraversalStep(const FormatTraversalRay& r, const KdNode& node,
                                       double tnear, double tfar) {
    const FormatArith& A = r.arith;
    const int a = node.axis();
    const FormatInterval split = r.interval(node.split());
    const uint32_t left = node.leftChild();
    const FormatInterval o = r.org[a];
    const bool left_first = !r.dir_negative[a];
    KdStepT<double> s = beginKdStep(left, r.dir_negative[a], tnear, tfar);
    if (r.parallel_axis[a]) {
        // Written so that a NaN bound (a format overflow) visits: !(x > y), not x <= y.
        const bool visit_left = !(o.lo > A.add(split.hi, r.space_margin, r.up()));
        const bool visit_right = !(o.hi < A.sub(split.lo, r.space_margin, r.down()));
        s.visit_first = left_first ? visit_left : visit_right;
        s.visit_second = left_first ? visit_right : visit_left;
        return s;
    }
    if (r.unknown_axis[a]) {
        s.visit_first = s.visit_second = true;
        return s;
    }
    const FormatInterval t_split = r.mul(r.sub(split, o), r.inv_dir[a]);
    const double lo = A.sub(t_split.lo, r.t_margin[a], r.down());
    const double hi = A.add(t_split.hi, r.t_margin[a], r.up());
    if (r.unbounded(lo) || r.unbounded(hi)) {
        s.visit_first = s.visit_second = true;
        return s;
    }
    splitKdStep(s, tnear, tfar, lo, hi);
    return s;
}

/// traverseKdTree (datapath/kd_traversal.h) with the traversal datapath in `precision`; the
/// triangle test is `intersect_tri`'s. Untraceable rays miss. `work_budget`: the work cap of
/// this ray (FormatTraversalRay::work_budget); a ray stopped by it keeps the best hit found so
/// far and counts in counters->capped_rays.
template <bool kAnyHit, class IntersectTri>
void traverseKdTreeInFormat(const KdNode* nodes, const uint32_t* tri_ids, const Aabb& bounds,
                            const Ray& ray, const TraversalPrecision& precision, Hit& hit,
                            IntersectTri&& intersect_tri, TraversalCounters* counters,
                            uint64_t work_budget = UINT64_MAX) {
    if (!isTraceable(ray)) return;
    TraversalCounters c;
    FormatTraversalRay r = makeFormatTraversalRay(ray, bounds, precision);
    r.work_budget = work_budget;
    double tnear, tfar;
    if (clipRayToBox(r, bounds, tnear, tfar))
        detail::traverseKdTreeLoop<kAnyHit>(nodes, tri_ids, r, tnear, tfar, ray, hit,
                                            intersect_tri, c);
    if (counters) *counters += c;
}

}  // namespace rtsim
