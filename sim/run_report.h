// The results of `rtsim run`: the headline figures computed from the chip's statistics (one
// schema, stats.json) and the text summary printed beside it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/chip_config.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim {

class Chip;

/// The last parts of a run's stats.json, shared by rtsim run and replay: "timeseries" (and
/// DIR/timeseries.csv) when the chip sampled one, "stats", "files" (`files`, then
/// timeseries.csv, stats.json, summary.txt) and "exit_status".
void addRunResults(nlohmann::json& j, const std::string& dir, const Chip& chip,
                   const rtl::StatsRegistry& stats, std::vector<std::string> files, int status);

/// Write DIR/stats.json (j) and DIR/summary.txt (text), each atomically, and print text.
void writeRunResults(const std::string& dir, const nlohmann::json& j, const std::string& text);

/// The headline section of stats.json, derived from the registry's counters only: frame
/// (cycles, fps), dram (bytes, GB/s, peak), caches (per kind), units (activity per unit),
/// rays and packets by kind, traversal ratios, and the lower bounds on the frame's cycles
/// (DRAM bandwidth, traversal steps, intersection tests, ray generation) with the tightest.
nlohmann::json headlineJson(const rtl::StatsRegistry& stats, const ChipConfig& cfg,
                            const std::vector<CacheKind>& caches);

/// Peak DRAM bandwidth of the configuration (bytes/s, all channels).
double dramPeakBytesPerSecond(const mem::DramConfig& dram);

/// The chip's figures of a stats.json document, one line each: frame, DRAM, caches, units,
/// rays, per-ray work and the tightest bound (part of runSummaryText).
std::string chipFiguresText(const nlohmann::json& j);

/// The lines of a sampled run's "sampling" section: what was measured and the 95% intervals.
std::string sampledFiguresText(const nlohmann::json& sampling);

/// The text summary of a run (from the stats.json document).
std::string runSummaryText(const nlohmann::json& j);

}  // namespace rtsim
