// Work counters of kd-tree traversal, shared by the golden model and the chip's statistics.
#pragma once

#include <cstdint>

namespace rtsim {

struct TraversalCounters {
    uint64_t traversal_steps = 0;     ///< inner nodes visited
    uint64_t leaves_visited = 0;      ///< leaves visited (including empty ones)
    uint64_t intersection_tests = 0;  ///< ray-triangle tests
    TraversalCounters& operator+=(const TraversalCounters& o) {
        traversal_steps += o.traversal_steps;
        leaves_visited += o.leaves_visited;
        intersection_tests += o.intersection_tests;
        return *this;
    }
};

}  // namespace rtsim
