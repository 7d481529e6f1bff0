// The sweep file (TOML) of `rtsim sweep`: a base configuration, scenes and axes over
// configuration keys, expanded into the list of runs and validated against the chip's
// configuration registry before any run starts.
//
// Format (every field; see the README's "Sweeps"):
//   base = "saarcor"                       # preset or TOML file (relative to the sweep file)
//   scenes = ["cornell", { scene = "terrain:64", width = 32, height = 24 }]
//   width = 32  height = 24                # default resolution of every scene (optional)
//   max_depth = 5                          # ray tree bound passed to `rtsim run` (optional)
//   combine = ["base", "small-caches + fast-dram"]   # delta combinations (optional)
//   sample = { count = 20, seed = 1 }      # seeded random subset of the product (optional)
//   [axes]
//   "caches.node.size_kib" = [4, 8, 16]
//   "dram.clock_mhz" = { from = 100, to = 800, steps = 4, scale = "log" }   # or "linear"
//   [[zip]]                                # keys that step together (equal lengths)
//   "traversal.threads" = [4, 8, 16]
//   "packet.rays" = [16, 32, 64]
//   [deltas.small-caches]                  # a named set of key = value
//   "caches.node.size_kib" = 4
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rtsim {

/// A key and its value as TOML text ("16", "2.5", "true", "\"lru\"").
using SweepSetting = std::pair<std::string, std::string>;

/// One scene of the sweep with its resolution (0 = the scene's own).
struct SweepScene {
    std::string scene;  ///< as passed to `rtsim run` (file path made absolute, or built-in)
    int width = 0;      ///< image width, 0 = the scene's
    int height = 0;     ///< image height, 0 = the scene's
};

/// One run of the sweep: everything `rtsim run` needs.
struct SweepRun {
    int index = 0;                      ///< position in the run list (0 ..)
    uint64_t product_index = 0;         ///< position in the full cross product
    SweepScene scene;                   ///< scene and resolution
    std::string base;                   ///< --config value (preset or absolute file), "" none
    std::string combination;            ///< the `combine` entry of this run, "" if none
    std::vector<SweepSetting> settings; ///< --set key=value, in application order, keys unique
    /// The value of `key` in settings, or "" if the run does not set it.
    std::string value(const std::string& key) const;
};

/// A parsed, expanded and validated sweep file.
struct SweepSpec {
    std::string path;                    ///< the sweep file ("" for text)
    std::string base;                    ///< --config of every run without a preset term
    std::vector<SweepScene> scenes;      ///< at least one
    int max_depth = 0;                   ///< --max-depth, 0 = rtsim run's default
    bool has_combine = false;            ///< the file has a `combine` list
    std::vector<std::string> swept_keys; ///< every key some axis, zip or delta sets (sorted)
    uint64_t product_size = 0;           ///< runs of the full cross product
    std::vector<SweepRun> runs;          ///< the runs (the product or its sample)
};

/// Parse, expand and validate a sweep file. Throws rtl::ConfigError naming the file, the key
/// (and the line where known) and what was expected.
SweepSpec loadSweepFile(const std::string& path);
/// The same from text; `source_name` names it in errors and `base_dir` resolves relative
/// paths (base configuration, scene files).
SweepSpec parseSweepText(const std::string& text, const std::string& source_name,
                         const std::string& base_dir);

/// Every key and value of the run as `--set` arguments, plus --config/--width/--height:
/// the arguments of `rtsim run` after the scene, without --out.
std::vector<std::string> sweepRunArguments(const SweepSpec& spec, const SweepRun& run);

}  // namespace rtsim
