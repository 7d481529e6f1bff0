// One frame end to end, in every fidelity mode: the one entry point behind `rtsim run` and
// `rtsim replay` (sim/cli/ only translates options into a RunRequest and the RunResult into an
// exit status).
//
//   cycle     the clocked chip (sim/chip/), its image compared with the golden image bit for bit
//   tlm       the approximately-timed event model (sim/fidelity/tlm/)
//   analytic  the functional packet model and its bounds (sim/fidelity/analytic/)
//   sampled   cycle or tlm on a planned subset of the tiles, extrapolated (sim/fidelity/sampling/)
//   replay    a recorded ray trace fed into the chip's traversal side (no shading, no golden)
//
// Each writes into RunRequest::out: config.toml, stats.json (one schema: sim/run/stats_json.h),
// the images (cycle: chip, golden, diff; tlm and analytic: golden; replay: none)
// and the traces asked for; every file is written atomically, so a failed run never leaves a
// result that looks complete. The caller writes summary.txt from the stats.json document
// (sim/report/summary_text.h), after it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/chip/chip.h"
#include "sim/run/sampled_run.h"
#include "sim/run/scene_setup.h"

namespace rtsim {

/// What to run.
struct RunRequest {
    SceneArgs scene;                 ///< scene and resolution (a replay takes the recording's)
    std::string config;              ///< --config FILE|PRESET ("" = built-in defaults)
    std::vector<std::string> sets;   ///< --set key=value, in order
    std::string out;                 ///< output directory
    int max_depth = 5;               ///< ray tree depth bound
    int golden_threads = 1;          ///< threads of the golden render
    int model_threads = 0;           ///< threads of the tlm / analytic packet model (0: all)
    std::string fidelity = "cycle";  ///< cycle | tlm | analytic
    SampleArgs sample;               ///< --sample (cycle and tlm)
    /// The cycle model's traces (time series, memory trace, VCD, ray recording); the other
    /// modes take none but the time series' default, which they ignore.
    ChipTraceOptions traces;
    /// A replay: the ray trace file ("" = not a replay) and its pace (asap | recorded).
    std::string replay_file;
    std::string replay_pace = "asap";
};

/// What a run produced.
struct RunResult {
    /// 0: the chip's image equals the golden image bit for bit (tlm, analytic: every lane's
    /// hit equals the golden model's; replay: completed); 1: they differ; 3: the simulation
    /// failed (deadlock, unit error).
    int status = 0;
    nlohmann::json stats;  ///< the stats.json document (written as OUT/stats.json)
    std::string error;     ///< why the simulation failed (status 3), or ""
};

/// Run the frame (or the replay) of `request`. Throws std::invalid_argument,
/// rtl::ConfigError or a loader's error on bad input, before anything is simulated.
RunResult runFrame(const RunRequest& request);

}  // namespace rtsim
