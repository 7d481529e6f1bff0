// The results of `rtsim run`: the headline figures computed from the chip's statistics (one
// schema, stats.json) and the text summary printed beside it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/chip_config.h"
#include "sim/scene_setup.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim {

class Chip;
struct RayCounts;

/// The first part of a run's stats.json: command ("run"), scene (name, source, triangles),
/// camera, camera_origin, effects, kdtree, memory_image (`image_json`, taken before the frame
/// writes the framebuffer), config, config_sources and formats (formatsJson).
nlohmann::json runHeaderJson(const PreparedScene& prepared, const Effects& effects,
                             const KdTree& tree, const nlohmann::json& image_json,
                             const ConfiguredChip& chip);

/// The "formats" section of stats.json: the configured traversal and intersection formats
/// ("float" = the chip's own float datapath), whether the traversal runs conservative
/// intervals and its slack (datapath/chip_formats.h). The golden model renders in the same
/// formats (DatapathFormats::chip).
nlohmann::json formatsJson(const ChipConfig& cfg);

/// True when the "rays" section of stats.json (primary, shadow, reflection, refraction)
/// equals the golden model's ray counts.
bool raysMatchGolden(const nlohmann::json& rays, const RayCounts& golden);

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

/// The lower bounds on the frame's cycles that the registry's counters give, by name:
/// dram_bandwidth (bytes read and written / peak bytes per cycle), traversal_steps (inner-node
/// steps per pipeline, one per cycle), intersection_tests (lane tests per pipeline / iu.lanes)
/// and ray_generation (primary rays per pipeline / rays_per_cycle).
nlohmann::json frameBounds(const rtl::StatsRegistry& stats, const ChipConfig& cfg);

/// The largest of `bounds` (name -> cycles): its name and value ("dram_bandwidth", 0 if all
/// are 0).
std::pair<std::string, double> tightestBound(const nlohmann::json& bounds);

/// The "bounds" section of stats.json: {"cycles": bounds, "tightest", "tightest_cycles",
/// "frame_over_bound" = cycles / tightest_cycles}.
nlohmann::json boundsJson(const nlohmann::json& bounds, double cycles);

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
