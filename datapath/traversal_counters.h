// Work counters of kd-tree traversal, shared by the golden model and the chip's statistics.
#pragma once

#include <cstdint>

namespace rtsim {

struct TraversalCounters {
    uint64_t traversal_steps = 0;     ///< inner nodes visited
    uint64_t leaves_visited = 0;      ///< leaves visited (including empty ones)
    uint64_t intersection_tests = 0;  ///< ray-triangle tests
    /// Rays stopped by a work cap before their traversal ended (the emulated reduced-precision
    /// datapaths only, datapath/kd_traversal_format.h; never the chip's).
    uint64_t capped_rays = 0;
    /// Two-level scenes only (zero in a single-level one): inner nodes and leaves of the
    /// top-level tree visited, and instances entered (rays taken into an object's space, one
    /// per instance listed in a visited top-level leaf). The steps, leaves and tests above
    /// then count the objects' trees.
    uint64_t top_level_steps = 0;
    uint64_t top_level_leaves = 0;
    uint64_t instance_visits = 0;
    TraversalCounters& operator+=(const TraversalCounters& o) {
        traversal_steps += o.traversal_steps;
        leaves_visited += o.leaves_visited;
        intersection_tests += o.intersection_tests;
        capped_rays += o.capped_rays;
        top_level_steps += o.top_level_steps;
        top_level_leaves += o.top_level_leaves;
        instance_visits += o.instance_visits;
        return *this;
    }
    /// The per-pixel work measure (GoldenImage::work): steps + leaves + tests, of both levels
    /// in a two-level scene (top-level steps and leaves, instances entered).
    uint64_t work() const {
        return traversal_steps + leaves_visited + intersection_tests + top_level_steps +
               top_level_leaves + instance_visits;
    }
    bool operator==(const TraversalCounters& o) const {
        return traversal_steps == o.traversal_steps && leaves_visited == o.leaves_visited &&
               intersection_tests == o.intersection_tests && capped_rays == o.capped_rays &&
               top_level_steps == o.top_level_steps && top_level_leaves == o.top_level_leaves &&
               instance_visits == o.instance_visits;
    }
    bool operator!=(const TraversalCounters& o) const { return !(*this == o); }
};

}  // namespace rtsim
