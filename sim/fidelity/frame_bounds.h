// The lower bounds on a frame's cycles that its work counters give (a roofline): DRAM
// bandwidth, traversal steps, intersection tests and ray generation. Every mode reports them
// in stats.json "bounds"; the analytic mode adds its own and takes the tightest as its
// estimate (sim/fidelity/analytic/analytic_model.h).
#pragma once

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "sim/config/chip_config.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim {

/// The lower bounds on the frame's cycles that the registry's counters give, by name:
/// dram_bandwidth (bytes read and written / peak bytes per cycle), traversal_steps (inner-node
/// steps per pipeline, one per cycle), intersection_tests (lane tests per pipeline / iu.lanes)
/// and ray_generation (primary rays per pipeline / rays_per_cycle).
nlohmann::json frameCycleBounds(const rtl::StatsRegistry& stats, const ChipConfig& cfg);

/// The largest of `bounds` (name -> cycles): its name and value ("dram_bandwidth", 0 if all
/// are 0).
std::pair<std::string, double> tightestBound(const nlohmann::json& bounds);

/// Peak DRAM bandwidth of the configuration (bytes/s, all channels).
double dramPeakBytesPerSecond(const mem::DramConfig& dram);

}  // namespace rtsim
