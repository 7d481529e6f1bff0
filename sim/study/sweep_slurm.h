// Running a sweep on a Slurm cluster: a job-array script with one array task per run, each
// task running `rtsim sweep SWEEP.toml --out DIR --task $SLURM_ARRAY_TASK_ID`; `rtsim sweep
// --collect` gathers the results afterwards.
#pragma once

#include <string>

namespace rtsim {

struct SlurmOptions {
    std::string executable;   ///< absolute path of the rtsim binary the tasks run
    std::string sweep_file;   ///< absolute path of the sweep file
    std::string out;          ///< absolute path of the sweep's directory
    int runs = 0;             ///< array tasks 0 .. runs-1 (>= 1)
    std::string partition;    ///< #SBATCH --partition ("" = the cluster's default)
    std::string time;         ///< #SBATCH --time per task ("" = the partition's default)
    int array_throttle = 0;   ///< at most this many tasks at once (%N), 0 = no limit
    bool resume = false;      ///< tasks skip runs already complete
};

/// The sbatch script's text.
std::string slurmScript(const SlurmOptions& o);

/// What Slurm said of array task `task` in the newest of its output files under `slurm_dir`
/// (SLURMDIR/JOB_TASK.out, where slurmstepd writes its verdict): "cancelled by Slurm (time
/// limit)", "cancelled by Slurm", "killed by Slurm (out of memory)", or "" when it said
/// nothing (or there is no such file). --collect puts it before the reason a run is missing.
std::string slurmTaskVerdict(const std::string& slurm_dir, int task);

/// A word quoted for bash (single quotes).
std::string shellQuote(const std::string& s);

}  // namespace rtsim
