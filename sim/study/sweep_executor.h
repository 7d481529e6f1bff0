// Running the runs of a sweep: each is a child process of the rtsim binary (`rtsim run ...
// --out DIR/runs/NNNN`, stdout and stderr to its log.txt), up to `jobs` at a time. A failing
// or crashing child is recorded as failed and does not stop the others; SIGINT stops
// launching, stops the running children and keeps every finished result; runs.json is
// rewritten (atomically) whenever a run ends.
#pragma once

#include <string>
#include <vector>

#include "sim/study/sweep_runs.h"
#include "sim/study/sweep_spec.h"

namespace rtsim {

struct SweepOptions {
    std::string out;          ///< the sweep's directory
    int jobs = 1;             ///< runs in parallel (>= 1)
    bool resume = false;      ///< skip runs whose verified result is complete
    int task = -1;            ///< >= 0: run only this run (a Slurm array task); no runs.json
    std::string executable;   ///< the rtsim binary the children run
    bool progress = false;    ///< draw the progress line on stderr
};

/// What executeSweep did.
struct SweepOutcome {
    std::vector<RunRecord> records;  ///< one per run of the spec
    int started = 0;                 ///< children started by this call
    bool interrupted = false;        ///< SIGINT (or SIGTERM) stopped it
};

/// Run the sweep (or its task) as described above; writes runs.json, results.csv and
/// results.jsonl at the end (not for a task). Throws std::runtime_error on I/O errors.
SweepOutcome executeSweep(const SweepSpec& spec, const SweepOptions& options);

}  // namespace rtsim
