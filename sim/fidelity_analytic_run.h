// `rtsim run --fidelity analytic|tlm`: the frame estimated from the functional packet model
// (sim/fidelity_analytic.h) instead of simulated by the clocked chip, written in the stats.json
// schema of every mode. analytic: the tightest of its bounds; tlm: the approximately-timed
// event model (sim/fidelity_tlm.h), whose per-resource occupancy is under fidelity.occupancy.
// Fields the modes cannot know are null: "units" (busy / stall breakdown per unit) and "tiles"
// (cycles per tile) and "simulator" (fidelity.wall_seconds is the model's time); caches'
// "merged" counts reads of a line before the model's fill of it arrives. The image is the
// golden model's (golden.png / golden.exr); "comparison" says whether every lane's hit of the
// packet model equals the golden model's (the exit status: 0 all equal, 1 not). tlm samples
// as the cycle mode does (--sample: the plan, the estimate and stats.json "sampling" of
// sim/sampling.h, the mode named tlm-sampled); analytic does not sample.
#pragma once

#include <string>
#include <vector>

#include "sim/sampled_run.h"
#include "sim/scene_setup.h"

namespace rtsim {

/// The options of `rtsim run` the analytic mode uses.
struct AnalyticRunArgs {
    SceneArgs scene;                ///< scene and resolution
    std::string config;             ///< --config FILE|PRESET ("" = built-in defaults)
    std::vector<std::string> sets;  ///< --set key=value, in order
    std::string out;                ///< output directory
    int max_depth = 5;              ///< ray tree depth bound
    int golden_threads = 1;         ///< threads of the golden render
    std::string mode = "analytic";  ///< analytic | tlm
    SampleArgs sample;              ///< tlm: --sample (sampled like the cycle mode)
};

/// Run the analytic or tlm mode and write DIR/stats.json, summary.txt, config.toml, golden.png/.exr.
/// Returns the exit status (0: every lane's hit equals the golden model's; 1: some differ).
int runModelFidelity(const AnalyticRunArgs& args);

}  // namespace rtsim
