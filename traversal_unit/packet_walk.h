// The function of lock-step packet traversal, without a clock: what a packet does at each node
// it meets, at each leaf result and at each stack pop. The traversal unit (traversal_unit.h)
// wraps these rules in its timing; the analytic fidelity mode (sim/fidelity/analytic/analytic_model.h) walks
// packets with them directly. Both therefore visit the same nodes with the same lanes and
// find the same hits.
//
// The rules (see the contract in traversal_unit.h):
//  - begin: each traceable lane is prepared with makeTraversalRay and clipped to the root cell;
//    lanes that miss it are inactive from the start.
//  - step at an inner node: every active lane runs kdTraversalStep; the packet visits a child
//    if any lane does. When both are visited it descends into the one the majority of its
//    visiting lanes visit first (ties: left) and defers the other (PacketStep::push).
//  - result: closest-hit lanes keep the closerHit candidate; any-hit lanes retire at their
//    first hit.
//  - pop: entries are popped until one keeps a lane; a lane is dropped from an entry when its
//    hit lies before the entry's cell (hit.t + hit_margin < tnear); any-hit packets with every
//    lane occluded finish at once.
//  - in a format (beginInFormat / stepInFormat / pop with the FormatLanes): the same rules
//    with each lane's preparation, clip and step in the traversal format
//    (datapath/kd_traversal_format.h, the golden model's format path), the t values kept as
//    floats exactly (datapath/chip_formats.h: floatHoldsFormat).
// Contract: SystemC-free, deterministic, no allocation; the stack is the caller's.
#pragma once

#include <array>
#include <cstdint>

#include "datapath/aabb.h"
#include "datapath/intersect_triangle.h"
#include "datapath/kd_node.h"
#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_format.h"
#include "datapath/kd_traversal_lanes.h"
#include "datapath/ray.h"
#include "datapath/ray_box.h"
#include "rtl_model/payloads.h"

namespace rtsim::tu {

/// A cell a packet visits: the node, the lanes that visit it and their intervals inside it
/// (the traversal stack's entry). Only the lanes of `mask` have meaningful intervals; the
/// others are not initialised (the arrays are scratch, written per lane).
struct PacketCell {
    uint32_t node = 0;                              ///< node index
    uint64_t mask = 0;                              ///< lanes visiting the cell
    std::array<float, rtl::kMaxPacketLanes> tnear;  ///< per lane of mask: entry t
    std::array<float, rtl::kMaxPacketLanes> tfar;   ///< per lane of mask: exit t

    /// Become `src` restricted to the lanes of `lanes` (a subset of src.mask).
    void assign(const PacketCell& src, uint64_t lanes) {
        node = src.node;
        mask = lanes;
        for (uint64_t m = lanes; m; m &= m - 1) {
            const size_t l = size_t(__builtin_ctzll(m));
            tnear[l] = src.tnear[l];
            tfar[l] = src.tfar[l];
        }
    }
};

/// What a packet step at an inner node decided.
struct PacketStep {
    bool descend = false;  ///< a child is visited: `at` now holds it (else: pop)
    bool push = false;     ///< both children are visited: `deferred` goes on the stack
    PacketCell deferred;   ///< the child visited later (valid when push)
};

/// The lanes of a packet whose traversal datapath computes in a number format
/// (traversal.format, datapath/chip_formats.h): the precision and each lane's ray prepared in
/// it. Kept beside the PacketWalk (the TU holds one per thread, only when a format is
/// configured), so that the float walk carries none of it.
struct FormatLanes {
    TraversalPrecision precision;  ///< format, conservative rounding and slack of every lane
    std::array<FormatTraversalRay, rtl::kMaxPacketLanes> ray{};  ///< per lane: prepared ray
};

/// The traversal state of one packet (a TU thread's function state).
struct PacketWalk {
    bool any_hit = false;  ///< shadow packet: lanes retire at their first hit
    uint64_t lane_mask = 0;  ///< lanes holding a ray
    uint64_t active = 0;     ///< lanes still traversing (any-hit: not yet occluded)
    std::array<TraversalRay, rtl::kMaxPacketLanes> ray{};  ///< per lane: prepared ray
    std::array<Hit, rtl::kMaxPacketLanes> best{};          ///< per lane: best hit so far

    /// The current cell (node, lanes at it, their intervals).
    PacketCell& at() { return cells_[at_]; }
    const PacketCell& at() const { return cells_[at_]; }

    /// Load `packet`, every lane of `packet.lane_mask` inside the lanes of the unit. Returns
    /// the traceable lanes (isTraceable; the TU writes them to its ray buffer). at().node =
    /// root (0, or an object's root node in a two-level image), at().mask = active = the lanes
    /// that enter the root cell.
    uint64_t begin(const rtl::RayPacket& packet, const Aabb& root_bounds, uint32_t root = 0) {
        return beginWith(packet, root, [&](size_t l, const Ray& r) {
            ray[l] = makeTraversalRay(r, root_bounds);
            lanes_.set(l, ray[l]);
            return clipRayToBox(ray[l], root_bounds, at().tnear[l], at().tfar[l]);
        });
    }
    /// begin with the traversal datapath in `f.precision`: each lane prepared with
    /// makeFormatTraversalRay into `f` (which the walk's later *InFormat calls must get) and
    /// clipped in the format. The t values are kept as floats, exactly (floatHoldsFormat).
    uint64_t beginInFormat(const rtl::RayPacket& packet, const Aabb& root_bounds,
                           FormatLanes& f) {
        return beginWith(packet, 0, [&](size_t l, const Ray& r) {
            f.ray[l] = makeFormatTraversalRay(r, root_bounds, f.precision);
            double tnear = 0.0, tfar = 0.0;
            const bool enters = clipRayToBox(f.ray[l], root_bounds, tnear, tfar);
            at().tnear[l] = float(tnear);
            at().tfar[l] = float(tfar);
            return enters;
        });
    }

    /// The packet step at the inner node `n` (the node of at()); lane steps = popcount of
    /// at().mask before the call.
    PacketStep step(const KdNode& n) {
        const PacketCell& cur = at();
#if RTSIM_KD_TRAVERSAL_LANES
        // Four lanes at a time where the active lanes fill the groups of four they touch to
        // two or more on average (a group costs about what one lane stepped alone costs).
        const uint64_t m = cur.mask;
        const uint64_t groups = (m | (m >> 1) | (m >> 2) | (m >> 3)) & 0x1111111111111111ull;
        if (rtl::laneCount(m) >= 2 * rtl::laneCount(groups)) return stepLanes(n);
#endif
        return stepWith(n, [&](size_t l) {
            return kdTraversalStep(ray[l], n, cur.tnear[l], cur.tfar[l]);
        });
    }
    /// step with every lane's kdTraversalStep in the format of `f` (given to beginInFormat).
    PacketStep stepInFormat(const KdNode& n, const FormatLanes& f) {
        const PacketCell& cur = at();
        return stepWith(n, [&](size_t l) {
            const KdStepT<double> d =
                kdTraversalStep(f.ray[l], n, double(cur.tnear[l]), double(cur.tfar[l]));
            KdStep s;  // format values: exact as floats (floatHoldsFormat)
            s.first = d.first;
            s.second = d.second;
            s.visit_first = d.visit_first;
            s.visit_second = d.visit_second;
            s.first_tnear = float(d.first_tnear);
            s.first_tfar = float(d.first_tfar);
            s.second_tnear = float(d.second_tnear);
            s.second_tfar = float(d.second_tfar);
            return s;
        });
    }

    /// One intersection result of the current leaf: candidate hits[lane] for each lane of
    /// hit_mask.
    void takeResult(uint64_t hit_mask, const std::array<Hit, rtl::kMaxPacketLanes>& hits) {
        for (uint64_t m = hit_mask; m; m &= m - 1) {
            const int l = __builtin_ctzll(m);
            const Hit& c = hits[size_t(l)];
            if (any_hit) {
                if (active & (uint64_t(1) << l)) {  // the first hit ends the lane
                    best[size_t(l)] = c;
                    active &= ~(uint64_t(1) << l);
                }
            } else if (closerHit(c.t, c.prim, best[size_t(l)])) {
                best[size_t(l)] = c;
            }
        }
    }

    /// The pop after a leaf or an empty step: `pop_entry()` returns the next stack entry while
    /// `has_entry()` is true. Returns true with `at` set to the next cell to visit, false when
    /// the packet is done (stack empty, or any-hit with every lane occluded). Adds the lane
    /// entries dropped by the hit rule to `early_terminated`. `f`: the format lanes of a walk
    /// begun with beginInFormat (their hit margins, compared in double as the golden model's
    /// format traversal does), else null.
    template <class HasEntry, class PopEntry>
    bool pop(HasEntry&& has_entry, PopEntry&& pop_entry, uint64_t& early_terminated,
             const FormatLanes* f = nullptr) {
        if (f)
            return popWith(has_entry, pop_entry, early_terminated, [&](size_t l, float tnear) {
                return double(best[l].t) + f->ray[l].hit_margin < double(tnear);
            });
        return popWith(has_entry, pop_entry, early_terminated, [&](size_t l, float tnear) {
            return best[l].t + ray[l].hit_margin < tnear;
        });
    }

    /// The packet's result: per lane of lane_mask with a valid best hit.
    rtl::PacketResult result(uint32_t id, rtl::RayKind kind) const {
        rtl::PacketResult r;
        r.id = id;
        r.kind = kind;
        r.lane_mask = lane_mask;
        for (uint64_t m = lane_mask; m; m &= m - 1) {
            const int l = __builtin_ctzll(m);
            if (best[size_t(l)].valid()) {
                r.hit_mask |= uint64_t(1) << l;
                r.hits[size_t(l)] = best[size_t(l)];
            }
        }
        return r;
    }

  private:
    /// The current cell and, while step() builds them, the two children: the three cells
    /// rotate (the child descended into becomes the current cell, no lane copied).
    PacketCell cells_[3]{};
    uint8_t at_ = 0;  ///< index of the current cell in cells_
    /// The lanes' rays for the four-lane step (datapath/kd_traversal_lanes.h), set by begin().
    KdLaneRays<rtl::kMaxPacketLanes> lanes_;

    /// The cells step() builds: side[0] the left child, side[1] the right child, the two
    /// cells other than at(); `index` their places in cells_.
    void children(const KdNode& n, uint8_t index[2], PacketCell* side[2]) {
        index[0] = uint8_t(at_ == 0 ? 1 : 0);
        index[1] = uint8_t(at_ == 2 ? 1 : 2);
        side[0] = &cells_[index[0]];
        side[1] = &cells_[index[1]];
        side[0]->node = n.leftChild();
        side[1]->node = n.leftChild() + 1;
    }

    /// The end of a step whose children `side` (at `index`) hold their lanes: descend into
    /// the one the majority of the visiting lanes visit first (votes_left of votes; ties:
    /// left), deferring the other when both are visited.
    PacketStep descend(uint8_t index[2], PacketCell* side[2], int votes, int votes_left) {
        PacketStep out;
        int near = -1;
        if (side[0]->mask && side[1]->mask) {
            near = 2 * votes_left >= votes ? 0 : 1;
            out.push = true;
            out.deferred.assign(*side[1 - near], side[1 - near]->mask);
        } else if (side[0]->mask) {
            near = 0;
        } else if (side[1]->mask) {
            near = 1;
        }
        if (near < 0) return out;  // no lane visits a child (the margins make this unreachable)
        at_ = index[near];
        out.descend = true;
        return out;
    }

#if RTSIM_KD_TRAVERSAL_LANES
    /// step() four lanes at a time (kdTraversalStep4, the same result per lane): every group
    /// of four holding an active lane is stepped, and the children's masks keep the active
    /// lanes that visit them.
    PacketStep stepLanes(const KdNode& n) {
        const PacketCell& cur = at();
        uint8_t index[2];
        PacketCell* side[2];
        children(n, index, side);
        uint64_t visits_left = 0, visits_right = 0;
        for (uint64_t m = cur.mask; m;) {
            const unsigned l0 = unsigned(__builtin_ctzll(m)) & ~3u;
            const uint64_t bits =
                kdTraversalStep4(lanes_, n, l0, cur.tnear.data(), cur.tfar.data(),
                                 side[0]->tnear.data(), side[0]->tfar.data(),
                                 side[1]->tnear.data(), side[1]->tfar.data());
            visits_left |= (bits & 0xFu) << l0;
            visits_right |= (bits >> 4) << l0;
            m &= ~(uint64_t(0xF) << l0);
        }
        visits_left &= cur.mask;
        visits_right &= cur.mask;
        side[0]->mask = visits_left;
        side[1]->mask = visits_right;
        // A lane's first child is the right one on a negative direction; it votes for the
        // first child it visits.
        const uint64_t right_first = lanes_.negative_bits[n.axis()];
        const int votes = int(rtl::laneCount(visits_left | visits_right));
        const int votes_left = int(rtl::laneCount(visits_left & ~(right_first & visits_right)));
        return descend(index, side, votes, votes_left);
    }
#endif

    /// begin's rules with the lane preparation `prepare(lane, ray) -> enters the root cell`
    /// (which also writes at().tnear / at().tfar of the lane).
    template <class Prepare>
    uint64_t beginWith(const rtl::RayPacket& packet, uint32_t root, Prepare&& prepare) {
        any_hit = packet.kind == rtl::RayKind::Shadow;
        active = 0;
        at().node = root;
        for (Hit& hh : best) hh = Hit{};
        lane_mask = packet.lane_mask;
        uint64_t traceable = 0;
        for (uint64_t m = packet.lane_mask; m; m &= m - 1) {
            const size_t l = size_t(__builtin_ctzll(m));
            const Ray& r = packet.rays[l];
            if (!isTraceable(r)) continue;  // misses without entering the tree
            traceable |= uint64_t(1) << l;
            if (prepare(l, r)) active |= uint64_t(1) << l;
        }
        at().mask = active;
        return traceable;
    }

    /// step's rules with the lane step `lane_step(lane) -> KdStep` at the current cell.
    template <class LaneStep>
    PacketStep stepWith(const KdNode& n, LaneStep&& lane_step) {
        const uint32_t left = n.leftChild();
        const PacketCell& cur = at();
        uint8_t index[2];
        PacketCell* side[2];
        children(n, index, side);
        side[0]->mask = 0;
        side[1]->mask = 0;
        int votes = 0, votes_left = 0;
        for (uint64_t m = cur.mask; m; m &= m - 1) {
            const int l = __builtin_ctzll(m);
            const size_t li = size_t(l);
            const uint64_t bit = uint64_t(1) << l;
            const KdStep s = lane_step(li);
            const int first_side = s.first == left ? 0 : 1;
            if (s.visit_first) {
                PacketCell& e = *side[first_side];
                e.mask |= bit;
                e.tnear[li] = s.first_tnear;
                e.tfar[li] = s.first_tfar;
            }
            if (s.visit_second) {
                PacketCell& e = *side[1 - first_side];
                e.mask |= bit;
                e.tnear[li] = s.second_tnear;
                e.tfar[li] = s.second_tfar;
            }
            if (s.visit_first || s.visit_second) {
                ++votes;
                votes_left += (s.visit_first ? first_side : 1 - first_side) == 0;
            }
        }
        return descend(index, side, votes, votes_left);
    }

    /// pop's rules with the early-termination test `past(lane, entry tnear)`: the lane's best
    /// hit lies before the entry's cell.
    template <class HasEntry, class PopEntry, class Past>
    bool popWith(HasEntry& has_entry, PopEntry& pop_entry, uint64_t& early_terminated,
                 Past&& past) {
        if (any_hit && active == 0) return false;  // every lane occluded
        while (has_entry()) {
            const PacketCell e = pop_entry();
            uint64_t keep = e.mask & active;
            for (uint64_t m = keep; m; m &= m - 1) {
                const size_t l = size_t(__builtin_ctzll(m));
                if (past(l, e.tnear[l])) {  // early termination
                    keep &= ~(uint64_t(1) << l);
                    ++early_terminated;
                }
            }
            if (keep == 0) continue;
            at().assign(e, keep);
            return true;
        }
        return false;
    }
};

}  // namespace rtsim::tu
