// The text summary of a run (summary.txt, printed by rtsim run and rtsim replay), made from
// its stats.json document alone: the chip's figures, a sampled run's intervals, and each
// mode's own lines (the cycle model's simulator and image comparison, the tlm and analytic
// modes' estimate and hit check, a replay's ray trace).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rtsim {

/// The chip's figures of a stats.json document, one line each: frame, DRAM, caches, units
/// (those the mode knows), rays, per-ray work and the tightest bound.
std::string chipFiguresText(const nlohmann::json& j);

/// The lines of a sampled run's "sampling" section: what was measured and the 95% intervals.
std::string sampledFiguresText(const nlohmann::json& sampling);

/// The text summary of a run or replay (from its stats.json document).
std::string runSummaryText(const nlohmann::json& j);

}  // namespace rtsim
