// Single-ray kd-tree traversal over the chip's 8-byte nodes (datapath/kd_node.h). The golden
// model calls traverseKdTree; the chip's traversal unit calls the same kdTraversalStep and
// clipRayToBox (datapath/ray_box.h) per lane, and models the stack and the memory accesses
// around them.
//
// Robustness rules (see ray_box.h for the margins):
//  - untraceable rays (NaN/Inf, zero direction, tmin > tmax) miss without entering the tree;
//  - cells are closed intervals and every visiting decision is widened by the ray's margins,
//    so a hit on a cell boundary (a triangle in a split plane belongs to one side only) is
//    found from either side;
//  - a ray parallel to a split plane (direction component +0/-0) is decided by its origin:
//    it visits the side its origin is on, and both sides when the origin is on the plane;
//  - a ray crossing a plane visits the side it is on for t < t_split first (by the sign of its
//    direction), which also covers an origin exactly on the plane;
//  - closest hit drops every deferred cell that starts beyond the best hit (a hit ends the
//    traversal only once it lies before the far end of every cell still to visit); any-hit
//    ends at the first hit.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "datapath/aabb.h"
#include "datapath/kd_node.h"
#include "datapath/kd_packet_work.h"
#include "datapath/ray.h"
#include "datapath/ray_box.h"
#include "datapath/traversal_counters.h"

namespace rtsim {

/// Entries of the traversal stack. The builder bounds tree depth by 60 (KdBuildParams), and a
/// single ray pushes at most one entry per level.
inline constexpr int kKdStackSize = 64;

/// A deferred far child: the node and the part of the ray inside its cell, with t values of
/// type Scalar (float on the chip; double holding values of a NumberFormat in the
/// reduced-precision emulation, datapath/kd_traversal_format.h). No default member
/// initialisers: the traversal stack is scratch space, not cleared for every ray.
template <class Scalar>
struct KdStackEntryT {
    uint32_t node;
    Scalar tnear;
    Scalar tfar;
};
/// The chip's stack entry (float t values).
using KdStackEntry = KdStackEntryT<float>;

/// The outcome of one traversal step at an inner node: which children the ray visits, in
/// which order, and the (conservative) t interval of the ray inside each.
template <class Scalar>
struct KdStepT {
    uint32_t first = 0;          ///< child to descend into now
    uint32_t second = 0;         ///< child to visit after `first` (pushed on the stack)
    bool visit_first = false;
    bool visit_second = false;
    Scalar first_tnear = 0, first_tfar = 0;
    Scalar second_tnear = 0, second_tfar = 0;
};
/// The chip's traversal step (float t values).
using KdStep = KdStepT<float>;

/// The start of every traversal step at the inner node with left child `left`: children in
/// the order of the direction's sign on the node's axis (`dir_negative`), both with the whole
/// interval [tnear, tfar], neither visited yet. As integer arithmetic: the order depends on
/// the axis, which a branch cannot predict.
template <class Scalar>
RTSIM_FORCE_INLINE KdStepT<Scalar> beginKdStep(uint32_t left, bool dir_negative, Scalar tnear,
                                               Scalar tfar) {
    KdStepT<Scalar> s;
    const uint32_t right_first = uint32_t(dir_negative);
    s.first = left + right_first;
    s.second = left + (1u - right_first);
    s.first_tnear = s.second_tnear = tnear;
    s.first_tfar = s.second_tfar = tfar;
    return s;
}

/// The end of a step for a ray crossing the plane somewhere in [lo, hi] of t: for t below the
/// plane the ray is on the side it moves away from, so the first child keeps
/// [tnear, min(tfar, hi)] and the second [max(tnear, lo), tfar].
template <class Scalar>
RTSIM_FORCE_INLINE void splitKdStep(KdStepT<Scalar>& s, Scalar tnear, Scalar tfar, Scalar lo,
                                    Scalar hi) {
    s.visit_first = tnear <= hi;
    s.first_tfar = std::min(tfar, hi);
    s.visit_second = lo <= tfar;
    s.second_tnear = std::max(tnear, lo);
}

/// One traversal step: the ray inside [tnear, tfar] meets the inner node `node`.
/// Reads only per-ray constants prepared by makeTraversalRay (no divisions, no NaN checks of
/// the ray), so it is a handful of operations per node.
RTSIM_FORCE_INLINE KdStep kdTraversalStep(const TraversalRay& r, const KdNode& node, float tnear,
                                           float tfar) {
    const int a = node.axis();
    const float split = node.split();
    const uint32_t left = node.leftChild();
    const float o = axisComponent(r.org, a);
    const bool left_first = !r.dir_negative[a];
    KdStep s = beginKdStep(left, r.dir_negative[a], tnear, tfar);
    if (r.parallel_axis[a]) {
        bool visit_left = o <= split + r.space_margin;
        bool visit_right = o >= split - r.space_margin;
        s.visit_first = left_first ? visit_left : visit_right;
        s.visit_second = left_first ? visit_right : visit_left;
        return s;
    }
    const float t_split = (split - o) * axisComponent(r.inv_dir, a);
    const float margin = axisComponent(r.t_margin, a);
    const float lo = t_split - margin;
    const float hi = t_split + margin;
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
        // Plane distance beyond float range: visit both with the whole interval.
        s.visit_first = s.visit_second = true;
        return s;
    }
    splitKdStep(s, tnear, tfar, lo, hi);
    return s;
}

namespace detail {

/// Prepared rays with a bound on the work of the ray, traversal steps plus intersection tests
/// (a member `work_budget`): the work cap of the emulated datapaths (FormatTraversalRay). The
/// chip's TraversalRay has none, and its loop has no check.
template <class R, class = void>
struct HasWorkBudget : std::false_type {};
template <class R>
struct HasWorkBudget<R, std::void_t<decltype(std::declval<const R&>().work_budget)>>
    : std::true_type {};

/// With a work budget: true (and the ray counted as capped) when the next step or test
/// would exceed it.
template <class PreparedRay>
RTSIM_FORCE_INLINE bool workBudgetSpent(const PreparedRay& r, TraversalCounters& c) {
    if constexpr (HasWorkBudget<PreparedRay>::value) {
        if (c.traversal_steps + c.intersection_tests >= r.work_budget) {
            ++c.capped_rays;
            return true;
        }
    }
    return false;
}

/// Out of the hot loop: a tree deeper than the stack (the builder never makes one).
[[noreturn]] inline void throwKdStackOverflow() {
    throw std::length_error("kd-tree traversal: tree deeper than the " +
                            std::to_string(kKdStackSize) + "-entry stack");
}

/// The traversal loop from the root, for the ray `r` prepared for traversal and already
/// clipped to the root cell ([tnear, tfar]). `PreparedRay` is TraversalRay (the chip's float
/// datapath) or FormatTraversalRay (datapath/kd_traversal_format.h); kdTraversalStep is
/// the overload for it. The loop itself does no arithmetic on t but the early-termination
/// comparison, so both datapaths share it. A PreparedRay with a work budget (HasWorkBudget)
/// stops the ray, with the best hit found so far and c.capped_rays incremented, before the
/// step or test that would exceed it; `c` must then count this ray's work only. kLog: append
/// each node visited to *visits (KdNodeVisit, lane 0; at a leaf the triangles tested).
template <bool kAnyHit, bool kLog = false, class PreparedRay, class Scalar, class IntersectTri>
void traverseKdTreeLoop(const KdNode* nodes, const uint32_t* tri_ids, const PreparedRay& r,
                        Scalar tnear, Scalar tfar, const Ray& ray, Hit& hit,
                        IntersectTri& intersect_tri, TraversalCounters& c,
                        [[maybe_unused]] std::vector<KdNodeVisit>* visits = nullptr) {
    // One spare entry: the descent below writes the deferred child before it knows whether
    // to keep it, and checks the depth after.
    KdStackEntryT<Scalar> stack[kKdStackSize + 1];
    int sp = 0;
    uint32_t index = 0;
    for (;;) {
        KdNode node = nodes[index];
        bool descended = true;
        while (!node.isLeaf()) {
            if (workBudgetSpent(r, c)) return;
            ++c.traversal_steps;
            if constexpr (kLog) visits->push_back({index, 1u, 0u, false});
            const KdStepT<Scalar> s = kdTraversalStep(r, node, tnear, tfar);
            // Bitwise, not short-circuit, tests of the visit flags: they are data-dependent,
            // and one predictable branch is cheaper than two unpredictable ones.
            if (!(s.visit_first | s.visit_second)) {
                descended = false;  // the margins make this unreachable; stay safe anyway
                break;
            }
            // Both children: defer the second. Written unconditionally and kept by bumping
            // sp, so the common one-child case costs no branch.
            stack[sp] = {s.second, s.second_tnear, s.second_tfar};
            sp += int(s.visit_first & s.visit_second);
            if (sp > kKdStackSize) throwKdStackOverflow();
            index = s.visit_first ? s.first : s.second;
            tnear = s.visit_first ? s.first_tnear : s.second_tnear;
            tfar = s.visit_first ? s.first_tfar : s.second_tfar;
            node = nodes[index];
        }
        if (descended) {
            ++c.leaves_visited;
            const uint32_t count = node.triangleCount();
            const uint32_t first = node.firstTriangle();
            for (uint32_t i = 0; i < count; ++i) {
                if (workBudgetSpent(r, c)) return;
                ++c.intersection_tests;
                if (intersect_tri(tri_ids[first + i], ray, hit) && kAnyHit) {
                    if constexpr (kLog) visits->push_back({index, 1u, i + 1, true});
                    return;
                }
            }
            if constexpr (kLog) visits->push_back({index, 1u, count, true});
        }
        // Next deferred cell that can still hold a closer hit. A cell starting (with slack)
        // beyond the best hit is dropped. The stack is not sorted by distance in general:
        // a ray parallel to a split plane and on it defers the far side with the whole
        // interval, so entries pushed later may start farther; hence skip, do not stop.
        for (;;) {
            if (sp == 0) return;
            const KdStackEntryT<Scalar> e = stack[--sp];
            if (hit.t + r.hit_margin < e.tnear) continue;
            index = e.node;
            tnear = e.tnear;
            tfar = e.tfar;
            break;
        }
    }
}

/// The traversal proper; `ray` must be traceable (the callers check). kLog: as for
/// traverseKdTreeLoop.
template <bool kAnyHit, bool kLog = false, class IntersectTri>
void traverseKdTreeImpl(const KdNode* nodes, const uint32_t* tri_ids, const Aabb& bounds,
                        const Ray& ray, Hit& hit, IntersectTri& intersect_tri,
                        TraversalCounters& c, std::vector<KdNodeVisit>* visits = nullptr) {
    const TraversalRay r = makeTraversalRay(ray, bounds);
    float tnear, tfar;
    if (!clipRayToBox(r, bounds, tnear, tfar)) return;
    traverseKdTreeLoop<kAnyHit, kLog>(nodes, tri_ids, r, tnear, tfar, ray, hit, intersect_tri, c,
                                      visits);
}

}  // namespace detail

/// Trace one ray through the tree. `intersect_tri(triangle_index, ray, hit) -> bool` tests one
/// triangle and returns true if it updated `hit`; it applies [ray.tmin, ray.tmax] and the
/// closerHit tie-break itself. kAnyHit: stop at the first hit (shadow rays). `counters` may
/// be null. `hit` comes in as the best hit so far (normally a default Hit).
template <bool kAnyHit, class IntersectTri>
void traverseKdTree(const KdNode* nodes, const uint32_t* tri_ids, const Aabb& bounds,
                    const Ray& ray, Hit& hit, IntersectTri&& intersect_tri,
                    TraversalCounters* counters) {
    if (!isTraceable(ray)) return;
    TraversalCounters c;
    detail::traverseKdTreeImpl<kAnyHit>(nodes, tri_ids, bounds, ray, hit, intersect_tri, c);
    if (counters) *counters += c;
}

/// traverseKdTree for a caller that has already checked isTraceable(ray) (the golden tracer
/// checks it once per ray before preparing the ray's constants); identical otherwise. kLog:
/// each node the ray visits is appended to *visits (KdNodeVisit, lane 0).
template <bool kAnyHit, bool kLog = false, class IntersectTri>
void traverseKdTreeTraceable(const KdNode* nodes, const uint32_t* tri_ids, const Aabb& bounds,
                             const Ray& ray, Hit& hit, IntersectTri&& intersect_tri,
                             TraversalCounters* counters,
                             std::vector<KdNodeVisit>* visits = nullptr) {
    TraversalCounters c;
    detail::traverseKdTreeImpl<kAnyHit, kLog>(nodes, tri_ids, bounds, ray, hit, intersect_tri, c,
                                              visits);
    if (counters) *counters += c;
}

}  // namespace rtsim
