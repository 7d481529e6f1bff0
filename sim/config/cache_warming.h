// Functional cache warming of a sampled frame (sim/fidelity/sampling/functional_warming.h):
// the lines the skipped tiles just before each rendered segment would have read, installed in
// the caches when the segment starts, without time or counters (mem::Cache::warm,
// mem::CacheModel::warm). The cycle chip and the tlm model both apply it.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/config/chip_config.h"

namespace rtsim {

/// One line to warm: in the cache of `kind` serving `pipeline` (the shared one when caches
/// are shared).
struct WarmAccess {
    uint32_t pipeline = 0;
    CacheKind kind = CacheKind::Node;
    uint64_t addr = 0;
};

/// The lines warmed when the rendered tile `start_index` (an index into the frame's walk, the
/// rendered list of a sampled frame) starts, in order.
struct WarmGroup {
    uint32_t start_index = 0;
    std::vector<WarmAccess> accesses;
};

/// Every group of a frame, by ascending start_index.
using CacheWarming = std::vector<WarmGroup>;

}  // namespace rtsim
