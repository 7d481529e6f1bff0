// The phase one of a calibrated sampled run (two-phase sampling, sim/fidelity/sampling/
// sampling.h): the tlm model's totals over the whole frame and every tile's occupancy share of
// its cycles (the sample design's auxiliary: the plan is drawn from them), kept in a file so
// that later sampled runs of the same frame reuse them instead of running the model again. The
// phase one depends on the frame only, not on the sample: `rtsim fidelity --seeds N` runs it
// for its first seed and `rtsim run --sample-ci` for its first attempt, and pass the file to
// the others (`rtsim run --sample-phase-one FILE`).
//
// The file (`phase_one.json` in a calibrated run's output directory) names the frame by a key:
// FNV-1a 64 over the memory image's sections (every one but the framebuffer), the chip
// configuration, camera, effects and number formats as stats.json states them, the kd-tree's
// figures, and the size and modification time of the rtsim executable that ran it. A file whose
// key is not the frame's is refused (another frame, configuration or build of rtsim).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/memory_image.h"
#include "traces/time_series.h"

namespace rtsim {

/// The file a calibrated run writes its phase one to, in its output directory.
inline constexpr const char* kPhaseOneFile = "phase_one.json";

/// The phase one a run stored in its output directory `run_dir` (its path), or "" if none.
std::string storedPhaseOne(const std::string& run_dir);

/// A stored phase one.
struct PhaseOne {
    std::string model = "tlm";       ///< the model that ran it
    std::string key;                 ///< phaseOneKey of its frame (16 hex digits)
    double seconds = 0.0;            ///< the model run's wall time when it ran
    traces::SeriesSnapshot totals;   ///< the model's totals over the whole frame
    /// Every tile's occupancy share of the model's cycles over the whole frame, by walk
    /// position (traces/tile_shares.h): the sample design's auxiliary.
    std::vector<double> tile_cycles;
};

/// The key of the frame described by `header` (a run's stats.json header: config, camera,
/// effects, formats, kdtree) over `image` (its sections before the chip writes the framebuffer).
std::string phaseOneKey(const nlohmann::json& header, const MemoryImage& image);

/// Write `p` to `path` (atomically).
void writePhaseOne(const std::string& path, const PhaseOne& p);

/// Read the phase one in `path` for the frame whose key is `key`. Throws std::invalid_argument
/// naming the file when it cannot be read, is not a phase one, or belongs to another frame.
PhaseOne readPhaseOne(const std::string& path, const std::string& key);

}  // namespace rtsim
