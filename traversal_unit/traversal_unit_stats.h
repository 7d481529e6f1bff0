// The traversal unit's statistics: the counters the unit keeps and their one declaration (names,
// units, descriptions), used by the unit itself and by every fidelity mode, which fills the same
// counters from its own model (sim/fidelity/). SystemC-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::tu {

/// The unit's counters; every one is declared by registerTraversalUnitStats.
struct TraversalUnitStats : rtl::UnitActivity {
    uint64_t packets = 0;                 ///< packets accepted
    uint64_t results = 0;                 ///< packet results pushed
    uint64_t rays = 0;                    ///< lanes holding a ray, over accepted packets
    uint64_t traversal_steps = 0;         ///< packet steps at inner nodes
    uint64_t lane_steps = 0;              ///< active lanes summed over packet steps
    uint64_t leaves_visited = 0;          ///< packet visits of non-empty leaves
    uint64_t empty_leaves_visited = 0;    ///< packet visits of empty leaves
    uint64_t lane_leaf_visits = 0;        ///< active lanes summed over non-empty leaf visits
    uint64_t intersection_results = 0;    ///< IntersectionResults taken
    uint64_t node_requests = 0;           ///< node reads sent to the node cache
    uint64_t node_bytes_requested = 0;    ///< bytes requested from the node cache (8 per node)
    uint64_t stack_pushes = 0;            ///< stack entries pushed
    uint64_t stack_pops = 0;              ///< stack entries popped (skipped ones included)
    uint64_t max_stack_depth = 0;         ///< deepest stack of any thread, in entries
    uint64_t early_terminated_lanes = 0;  ///< lane entries dropped at a pop by the hit rule
    // Two-level scenes only (registered with two_level):
    uint64_t top_level_steps = 0;         ///< packet steps at inner top-level nodes
    uint64_t top_level_leaves = 0;        ///< packet visits of non-empty top-level leaves
    uint64_t top_level_empty_leaves = 0;  ///< packet visits of empty top-level leaves
    uint64_t instance_visits = 0;         ///< transform jobs sent (packet enters an instance)
    uint64_t lane_instance_visits = 0;    ///< lanes summed over them

    /// Add `o` (sums over packets or pipelines; max_stack_depth: the larger).
    TraversalUnitStats& operator+=(const TraversalUnitStats& o) {
        rtl::UnitActivity::operator+=(o);
        packets += o.packets;
        results += o.results;
        rays += o.rays;
        traversal_steps += o.traversal_steps;
        lane_steps += o.lane_steps;
        leaves_visited += o.leaves_visited;
        empty_leaves_visited += o.empty_leaves_visited;
        lane_leaf_visits += o.lane_leaf_visits;
        intersection_results += o.intersection_results;
        node_requests += o.node_requests;
        node_bytes_requested += o.node_bytes_requested;
        stack_pushes += o.stack_pushes;
        stack_pops += o.stack_pops;
        early_terminated_lanes += o.early_terminated_lanes;
        top_level_steps += o.top_level_steps;
        top_level_leaves += o.top_level_leaves;
        top_level_empty_leaves += o.top_level_empty_leaves;
        instance_visits += o.instance_visits;
        lane_instance_visits += o.lane_instance_visits;
        if (o.max_stack_depth > max_stack_depth) max_stack_depth = o.max_stack_depth;
        return *this;
    }
};

/// Register `s` under `prefix` (e.g. "pipeline0.tu"); the counters must outlive the
/// registry's use. The activity counters (rtl::registerActivity) and the figures derived from
/// them are clocked: a registration with rtl::Measured::Unclocked declares them unmeasured.
/// `two_level`: the top-level and instance counters are registered too.
void registerTraversalUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                const TraversalUnitStats& s, uint32_t lanes,
                                bool two_level = false);

}  // namespace rtsim::tu
