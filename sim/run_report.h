// The results of `rtsim run`: the headline figures computed from the chip's statistics (one
// schema, stats.json) and the text summary printed beside it.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/chip_config.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim {

/// The headline section of stats.json, derived from the registry's counters only: frame
/// (cycles, fps), dram (bytes, GB/s, peak), caches (per kind), units (activity per unit),
/// rays and packets by kind, traversal ratios, and the lower bounds on the frame's cycles
/// (DRAM bandwidth, traversal steps, intersection tests, ray generation) with the tightest.
nlohmann::json headlineJson(const rtl::StatsRegistry& stats, const ChipConfig& cfg,
                            const std::vector<CacheKind>& caches);

/// Peak DRAM bandwidth of the configuration (bytes/s, all channels).
double dramPeakBytesPerSecond(const mem::DramConfig& dram);

/// The text summary of a run (from the stats.json document).
std::string runSummaryText(const nlohmann::json& j);

}  // namespace rtsim
