// The traversal unit's statistics (contract in traversal_unit_stats.h).
#include "traversal_unit/traversal_unit_stats.h"

namespace rtsim::tu {

void registerTraversalUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                const TraversalUnitStats& s, uint32_t lanes,
                                bool two_level) {
    const std::string p = prefix + ".";
    rtl::registerActivity(reg, p, s,
                          "cycles in which the step datapath held a step or a result was pushed");
    reg.addCounter(p + "packets", &s.packets, "packets", "packets accepted");
    reg.addCounter(p + "results", &s.results, "packets", "packet results pushed");
    reg.addCounter(p + "rays", &s.rays, "rays", "lanes holding a ray, over accepted packets");
    reg.addCounter(p + "traversal_steps", &s.traversal_steps, "steps",
                   "packet steps at inner nodes");
    reg.addCounter(p + "lane_steps", &s.lane_steps, "steps",
                   "active lanes summed over packet steps");
    reg.addCounter(p + "leaves_visited", &s.leaves_visited, "leaves",
                   "packet visits of non-empty leaves (one leaf request each)");
    reg.addCounter(p + "empty_leaves_visited", &s.empty_leaves_visited, "leaves",
                   "packet visits of empty leaves (no leaf request)");
    reg.addCounter(p + "lane_leaf_visits", &s.lane_leaf_visits, "visits",
                   "active lanes summed over non-empty leaf visits");
    reg.addCounter(p + "intersection_results", &s.intersection_results, "results",
                   "intersection results taken");
    reg.addCounter(p + "node_requests", &s.node_requests, "requests",
                   "node reads sent to the node cache");
    reg.addCounter(p + "node_bytes_requested", &s.node_bytes_requested, "bytes",
                   "bytes requested from the node cache (8 per node)");
    reg.addCounter(p + "stack_pushes", &s.stack_pushes, "entries", "stack entries pushed");
    reg.addCounter(p + "stack_pops", &s.stack_pops, "entries",
                   "stack entries popped (skipped ones included)");
    reg.addCounter(p + "max_stack_depth", &s.max_stack_depth, "entries",
                   "deepest stack of any thread");
    reg.addCounter(p + "early_terminated_lanes", &s.early_terminated_lanes, "lanes",
                   "lane entries dropped at a pop because a hit lies before the cell");
    if (two_level) {
        reg.addCounter(p + "top_level_steps", &s.top_level_steps, "steps",
                       "packet steps at inner nodes of the top-level tree");
        reg.addCounter(p + "top_level_leaves", &s.top_level_leaves, "leaves",
                       "packet visits of non-empty top-level leaves");
        reg.addCounter(p + "top_level_empty_leaves", &s.top_level_empty_leaves, "leaves",
                       "packet visits of empty top-level leaves");
        reg.addCounter(p + "instance_visits", &s.instance_visits, "visits",
                       "instances entered by a packet (one transform job each)");
        reg.addCounter(p + "lane_instance_visits", &s.lane_instance_visits, "visits",
                       "lanes summed over instance visits");
    }
    reg.addFormula(
        p + "packet_occupancy",
        [&s, lanes]() {
            return s.traversal_steps == 0
                       ? 0.0
                       : double(s.lane_steps) / (double(s.traversal_steps) * double(lanes));
        },
        "ratio", "lane_steps / (traversal_steps * lanes)");
}

}  // namespace rtsim::tu
