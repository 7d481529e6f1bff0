// The state of each run of a sweep on disk: DIR/runs/NNNN/ holds run.json (the run's
// parameters), log.txt (the child's stdout and stderr), config.toml and stats.json (written by
// `rtsim run`) and status.json (what the sweep recorded when the child ended). A run counts as
// complete only if its stats.json parses, says outcome.completed, and its resolved
// configuration and parameters equal the run's: verified, not assumed.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/study/sweep_spec.h"

namespace rtsim {

/// What the sweep knows about one run.
struct RunRecord {
    /// "pending" (not run), "running", "ok" (bit-exact), "differs" (completed, image differs),
    /// "failed" (non-zero exit other than 1, or a signal), "interrupted" (stopped by Ctrl-C),
    /// "missing" (--collect: no result in its directory).
    std::string status = "pending";
    int exit_status = -1;      ///< the child's exit status; 128 + N if killed by signal N
    std::string error;         ///< one line: why it failed ("" if it did not)
    std::string log_tail;      ///< the last lines of its log, for failed runs
    int attempts = 0;          ///< how many times a child was started for this run, ever
    bool resumed = false;      ///< --resume found it complete and did not start it again
    double wall_seconds = 0;   ///< the child's wall time (last attempt)
    bool finished() const { return status == "ok" || status == "differs"; }
};

/// DIR/runs/NNNN for run `index`.
std::string runDirectory(const std::string& sweep_dir, int index);
/// The run's parameters as written to run.json.
nlohmann::json runParametersJson(const SweepSpec& spec, const SweepRun& run);
/// The resolved configuration (registry JSON) the run must report in stats.json.
nlohmann::json expectedRunConfig(const SweepRun& run);
/// Parse a JSON file, or null if it is missing or malformed.
nlohmann::json readJsonOrNull(const std::string& path);
/// True if the run's directory holds a complete, verified result (see the file comment);
/// `why` gets the reason when not.
bool runResultComplete(const std::string& run_dir, const SweepSpec& spec, const SweepRun& run,
                       std::string* why);
/// Read back what the directory says about the run: status.json's record, with the status
/// ok/differs if the result is complete, "failed" if status.json says so, else "missing".
RunRecord inspectRunDirectory(const std::string& run_dir, const SweepSpec& spec,
                              const SweepRun& run);
/// The last `lines` lines of a file (at most 4000 characters), "" if unreadable.
std::string fileTail(const std::string& path, int lines);

nlohmann::json toJson(const RunRecord& r);
/// The inverse of toJson (missing fields keep their defaults).
RunRecord runRecordFromJson(const nlohmann::json& j);

/// runs.json: the sweep file, the swept keys and every run's parameters and record.
nlohmann::json sweepManifestJson(const SweepSpec& spec, const std::vector<RunRecord>& records);

}  // namespace rtsim
