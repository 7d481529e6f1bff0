// The results table of a sweep: one row per run with its index, status, scene, every swept
// key and the headline statistics of its stats.json, written as results.csv and
// results.jsonl (atomically).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/study/sweep_runs.h"
#include "sim/study/sweep_spec.h"

namespace rtsim {

/// One row: column name -> value (null where a run has no such value).
using ResultRow = std::vector<std::pair<std::string, nlohmann::json>>;

/// The headline statistics of one stats.json as named columns: frame.cycles, frame.fps,
/// dram.read_gbps, dram.write_gbps, caches.<kind>.hit_rate, units.<unit>.utilisation,
/// area.cache_kib (size_kib x instances, summed), comparison.bit_exact,
/// simulator.wall_seconds.
ResultRow headlineColumns(const nlohmann::json& stats);

/// The rows of every run: index, status, exit_status, scene, width, height, combination (if
/// the sweep has one), the swept keys (their values in the run's resolved configuration), and
/// the headline columns read from the run directory's stats.json (for finished runs).
std::vector<ResultRow> sweepResultRows(const std::string& sweep_dir, const SweepSpec& spec,
                                       const std::vector<RunRecord>& records);

/// The CSV text (a header of the union of the columns, in first-seen order; RFC 4180 quoting).
std::string resultsCsv(const std::vector<ResultRow>& rows);
/// One JSON object per line.
std::string resultsJsonLines(const std::vector<ResultRow>& rows);

/// Write DIR/results.csv and DIR/results.jsonl atomically.
void writeSweepResults(const std::string& sweep_dir, const SweepSpec& spec,
                       const std::vector<RunRecord>& records);

}  // namespace rtsim
