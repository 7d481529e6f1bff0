// The stats.json schema, written once for every mode of `rtsim run` and for `rtsim replay`:
// the header (scene, camera, effects, kd-tree, memory image, configuration, formats), the
// golden model's and the simulator's figures, and the headline figures computed from the
// statistics registry (frame, dram, caches, units, rays, packets, traversal, bounds). The text
// summary printed beside it is made from the same document (sim/report/summary_text.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/config/chip_config.h"
#include "sim/fidelity/frame_bounds.h"
#include "sim/run/scene_setup.h"

namespace rtsim::rtl {
class StatsRegistry;
}
namespace rtsim::traces {
class TimeSeries;
}

namespace rtsim {

struct ChipOutcome;

struct GoldenImage;
struct RayCounts;

/// The first part of a run's stats.json: command (`command`: "run" or "replay"), scene (name,
/// source, triangles), camera, camera_origin, effects, kdtree, memory_image (`image_json`,
/// taken before the frame writes the framebuffer), config, config_sources and formats
/// (formatsJson).
nlohmann::json runHeaderJson(const std::string& command, const PreparedScene& prepared,
                             const Effects& effects, const KdTree& tree,
                             const nlohmann::json& image_json, const ConfiguredChip& chip);

/// The "formats" section of stats.json: the configured traversal and intersection formats
/// ("float" = the chip's own float datapath), whether the traversal runs conservative
/// intervals and its slack (datapath/chip_formats.h). The golden model renders in the same
/// formats (DatapathFormats::chip).
nlohmann::json formatsJson(const ChipConfig& cfg);

/// The "golden" section: the golden render's wall time, threads, rays by kind, rays per second
/// and frames per second on this host.
nlohmann::json goldenJson(const GoldenImage& golden);

/// The "simulator" section of a clocked run: its wall time, simulated cycles and rays per
/// second, (golden_seconds >= 0) wall time over the golden render's, and the scheduler's work:
/// unit edges evaluated and skipped (rtl_model/scheduler.h), evaluations per chip cycle.
nlohmann::json simulatorJson(const ChipOutcome& outcome, uint64_t rays, double golden_seconds);

/// True when the "rays" section of stats.json (primary, shadow, reflection, refraction)
/// equals the golden model's ray counts.
bool raysMatchGolden(const nlohmann::json& rays, const RayCounts& golden);

/// Write DIR/config.toml (the resolved configuration of `chip`), creating DIR: the first
/// file of every run's results.
void startRunResults(const std::string& dir, const ConfiguredChip& chip);

/// Finish a run's stats.json and write it as DIR/stats.json (atomically): "timeseries" (and
/// DIR/timeseries.csv) when `series` is not null, "stats", "files" (`files`, then
/// timeseries.csv, stats.json, summary.txt) and "exit_status".
void writeRunResults(nlohmann::json& j, const std::string& dir,
                     const traces::TimeSeries* series, const rtl::StatsRegistry& stats,
                     std::vector<std::string> files, int status);

/// The headline section of stats.json, derived from the registry's counters only: frame
/// (cycles, fps), dram (bytes, GB/s, peak), caches (per kind), units (activity per unit),
/// rays and packets by kind, traversal ratios, and the lower bounds on the frame's cycles
/// (frameCycleBounds) with the tightest.
nlohmann::json headlineJson(const rtl::StatsRegistry& stats, const ChipConfig& cfg,
                            const std::vector<CacheKind>& caches);

/// The "bounds" section of stats.json: {"cycles": bounds, "tightest", "tightest_cycles",
/// "frame_over_bound" = cycles / tightest_cycles}.
nlohmann::json boundsJson(const nlohmann::json& bounds, double cycles);

}  // namespace rtsim
