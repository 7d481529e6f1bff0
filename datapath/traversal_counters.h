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
    TraversalCounters& operator+=(const TraversalCounters& o) {
        traversal_steps += o.traversal_steps;
        leaves_visited += o.leaves_visited;
        intersection_tests += o.intersection_tests;
        capped_rays += o.capped_rays;
        return *this;
    }
};

}  // namespace rtsim
