// The table of `rtsim fidelity`: every fidelity mode's estimate of one frame beside the clocked
// model's, with the price (wall time) and the error of each. Built from the stats.json each
// mode's `rtsim run` wrote (one schema for every mode, sim/run/stats_json.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rtsim {

/// A mode of `rtsim fidelity` and the `rtsim run` arguments that select it.
struct FidelityMode {
    std::string name;               ///< cycle, cycle-sampled, tlm, analytic
    std::vector<std::string> args;  ///< added to the common `rtsim run` arguments
    bool calibrated = false;        ///< a cycle-sampled run: calibrated by the tlm model
};

/// The modes named in `list` (comma-separated: cycle, cycle-sampled, tlm, tlm-sampled,
/// analytic), with the sample fraction of the sampled modes and their seeds: `seeds` runs of
/// each, with seeds seed .. seed + seeds - 1 (named "cycle-sampled.s<seed>" when seeds > 1),
/// and `design` (the sample's --sample-chunk, --sample-warmup, ... options) added to theirs.
/// `cycle` (the reference) must be among them. Throws std::invalid_argument naming an unknown
/// mode.
std::vector<FidelityMode> fidelityModes(const std::string& list, const std::string& sample,
                                        uint64_t seed, uint32_t seeds = 1,
                                        const std::vector<std::string>& design = {});



/// One estimate beside the reference's: value, relative (or, for hit rates, absolute) error,
/// and the 95% interval where the mode gives one (null otherwise).
struct FidelityFigure {
    double value = 0.0;
    double error = 0.0;            ///< fps, GB/s: value / reference - 1; hit rate: value - ref
    nlohmann::json ci95;           ///< [low, high] or null
};

/// One mode's row.
struct FidelityRow {
    std::string mode;
    bool ok = false;               ///< the mode ran and wrote its stats.json
    int exit_status = -1;          ///< of its `rtsim run`
    std::string error;             ///< why it failed (from its log), "" if ok
    double wall_seconds = 0.0;     ///< the mode's own time (simulation or estimation proper)
    double process_seconds = 0.0;  ///< the whole `rtsim run` (scene setup, golden, outputs)
    double speedup = 0.0;          ///< reference wall_seconds / wall_seconds
    FidelityFigure fps;
    FidelityFigure dram_gbps;      ///< read + write
    std::vector<std::pair<std::string, FidelityFigure>> hit_rates;  ///< per cache kind
    nlohmann::json image_exact;    ///< true / false, null if the mode makes no image
    std::string image_note;        ///< "frame", "rendered tiles", ...
    std::string bound;             ///< analytic: the bounding unit; tlm: the busiest resource
};

/// The row of mode `mode` from its stats.json `j` (null if it wrote none), against the
/// reference row (null for the reference itself).
FidelityRow fidelityRow(const std::string& mode, const nlohmann::json& j, int exit_status,
                        double process_seconds, const FidelityRow* reference);

/// A sampled mode over its seeds: how far its runs missed the reference and how often their
/// intervals held it.
struct FidelitySeedSummary {
    std::string mode;               ///< cycle-sampled, tlm-sampled
    uint32_t runs = 0;              ///< rows that ran
    std::vector<double> fps_errors; ///< per run, in seed order
    double median_abs_error = 0.0;  ///< of fps
    double worst_error = 0.0;       ///< the signed error of largest magnitude
    uint32_t covered = 0;           ///< runs whose fps interval holds the reference's fps
    double median_speedup = 0.0;
};

/// The summaries of the sampled modes of `rows` (the reference first), one per base mode.
std::vector<FidelitySeedSummary> fidelitySeedSummaries(const std::vector<FidelityRow>& rows);

/// The table as text (also printed), JSON (with `context`: scene, resolution, configuration)
/// and CSV (one row per mode; the columns of scripts/rtsim_fidelity_plot.py).
std::string fidelityText(const std::vector<FidelityRow>& rows, const std::string& title);
/// The seed summaries as text lines and JSON.
std::string fidelitySeedText(const std::vector<FidelitySeedSummary>& s);
nlohmann::json fidelitySeedJson(const std::vector<FidelitySeedSummary>& s);
nlohmann::json fidelityJson(const std::vector<FidelityRow>& rows, const nlohmann::json& context);
std::string fidelityCsv(const std::vector<FidelityRow>& rows);

}  // namespace rtsim
