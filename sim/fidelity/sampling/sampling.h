// Sampled simulation: simulate a stratified random subset of a frame's tiles on the chip, warm
// up on the tiles just before each sampled chunk, and extrapolate the frame's cycles, DRAM
// bandwidth and cache hit rates, each with a 95% confidence interval.
//
// Plan (planSample): the frame's walk (its N tiles in tile order) is cut into H strata of
// consecutive tiles; from each stratum one chunk of L consecutive tiles is drawn at random
// (seeded) and the W tiles before it are rendered first as warm-up (they fill the caches and
// the ray-tree slots with the chunk's neighbours). H is the sample size (fraction x N, or a
// tile count) divided by L. The chip renders only those tiles (rgs::ShadingFrame::
// sample_positions), in walk order.
//
// Measurement: the chip snapshots its counters when every tile before a chunk has started
// (its warm-up is in flight) and when every tile of the chunk has started
// (ChipTraceOptions::phase_starts). A chunk's window is the difference: in steady state the
// RGS starts a tile whenever one finishes, so the window measures the chunk's throughput cost
// with the pipeline full. The frame's drain (after its last tile started) is measured once at
// the end of the sampled run.
//
// Estimates: a total (cycles, bytes, accesses, hits) is sum_h (M_h / L_h) x window_h + drain,
// M_h the stratum's tiles and L_h the chunk's; its 95% interval is +- t(H-1) x
// sqrt((1 - f) x H / (H - 1) x sum_h (y_h - mean y)^2) over the strata's scaled windows y_h
// (the between-strata variance: conservative for a stratified sample). Ratios (hit rate,
// bytes per cycle) use the linearised ratio estimator. fps = clock / cycles, its interval from
// the cycles' interval. With H = 1 no interval is given (null).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "traces/time_series.h"

namespace rtsim {

/// What to sample (`--sample`, `--seed`, `--sample-chunk`, `--sample-warmup`).
struct SampleSpec {
    double fraction = 0.0;  ///< share of the frame's tiles measured (0: use `tiles`)
    uint32_t tiles = 0;     ///< tiles measured (when fraction is 0)
    uint64_t seed = 1;      ///< seed of the chunk draw
    uint32_t chunk = 0;     ///< L: tiles per measured chunk (0: 4 x tiles in flight)
    int32_t warmup = -1;    ///< W: warm-up tiles before a chunk (-1: 2 x tiles in flight)
    bool enabled() const { return fraction > 0.0 || tiles > 0; }
};

/// "1/16", "0.0625" (a fraction in (0, 1]) or "256" (a tile count >= 1); throws
/// std::invalid_argument naming the expected forms.
SampleSpec parseSampleSpec(const std::string& text);

/// One measured chunk.
struct SampleChunk {
    uint32_t first = 0;          ///< its first tile's position in the frame's walk
    uint32_t tiles = 0;          ///< L_h
    uint32_t stratum_first = 0;  ///< first walk position of its stratum
    uint32_t stratum_tiles = 0;  ///< M_h
    uint32_t warmup = 0;         ///< warm-up tiles rendered just before it (not yet rendered)
    uint32_t start_index = 0;    ///< index into SamplePlan::positions of its first tile
    uint32_t end_index = 0;      ///< index one past its last tile
};

/// Which tiles to render and how to read the result.
struct SamplePlan {
    uint32_t frame_tiles = 0;             ///< N
    uint32_t chunk = 0;                   ///< L
    uint32_t warmup = 0;                  ///< W
    uint64_t seed = 1;
    std::vector<uint32_t> positions;      ///< walk positions rendered, ascending
    std::vector<SampleChunk> chunks;      ///< one per stratum, in walk order
    uint32_t measuredTiles() const;
    /// Phase starts for the chip: every chunk's start_index and end_index, ascending (a chunk's
    /// end may equal the next one's start: given once).
    std::vector<uint32_t> phaseStarts() const;
};

/// Draw the plan for a frame of `frame_tiles` tiles; `in_flight` is the chip's ray-tree
/// capacity (packets_in_flight x pipelines), which sets the default chunk and warm-up.
/// Throws std::invalid_argument when the sample is larger than the frame.
SamplePlan planSample(uint32_t frame_tiles, const SampleSpec& spec, uint32_t in_flight);

/// One estimate: value and 95% interval (low = high = value when H = 1: no interval).
struct Estimate {
    double value = 0.0;
    double low = 0.0, high = 0.0;
    bool has_interval = false;
    nlohmann::json toJson() const;  ///< {"value", "ci95_low", "ci95_high"} (nulls: no interval)
};

/// The extrapolated frame.
struct SampleEstimate {
    Estimate cycles;
    Estimate fps;
    Estimate dram_read_gbps, dram_write_gbps;
    Estimate dram_gbps;  ///< read + write
    Estimate dram_bytes_read, dram_bytes_written;
    std::vector<std::string> cache_names;  ///< kinds, as in the snapshots' layout
    std::vector<Estimate> hit_rate;        ///< per kind
    std::vector<Estimate> cache_reads;     ///< per kind: read accesses of the frame
    uint64_t simulated_cycles = 0;         ///< cycles of the sampled run
    std::vector<uint64_t> chunk_cycles;    ///< each chunk's window, in cycles
    uint64_t drain_cycles = 0;             ///< after its last tile started
    nlohmann::json toJson(const SamplePlan& plan) const;
};

/// Extrapolate from the chip's phase snapshots (one per SamplePlan::phaseStarts entry) and
/// its final snapshot, at chip clock `clock_mhz`. `tile_work` (per walk position, or empty)
/// is the golden model's work of each tile (GoldenImage::work summed): totals are then ratio
/// estimates against it. `tile_pixels` (per walk position, or empty) are the pixels of each
/// tile: the DRAM bytes written (the framebuffer, a fixed number of bytes per pixel) are then
/// a ratio estimate against them instead (write GB/s: those bytes over the cycles' estimate,
/// read + write GB/s the sum). Throws std::logic_error when snapshots are missing (the run did
/// not reach every phase) or tile_work or tile_pixels does not cover the frame.
SampleEstimate estimateFrame(const SamplePlan& plan,
                             const std::vector<traces::SeriesSnapshot>& phases,
                             const traces::SeriesSnapshot& final_snapshot, double clock_mhz,
                             const std::vector<std::string>& cache_names,
                             const std::vector<double>& tile_work = {},
                             const std::vector<double>& tile_pixels = {});

/// Two-sided 95% Student t quantile for `dof` degrees of freedom (dof >= 1).
double studentT95(uint32_t dof);

}  // namespace rtsim
