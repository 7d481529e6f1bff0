// Sampled simulation: the chip simulates a stratified random sample of the frame's blocks of
// tiles, and the frame's cycles, DRAM traffic and cache hit rates are estimated from them, each
// with a 95% confidence interval.
//
// Units. The frame's walk (its N tiles in tile order) is cut into blocks of L consecutive
// tiles, L the tiles the chip holds in flight; a block is the unit that is measured. The chip
// renders the measured blocks, each between W warm-up tiles before it and C cool-down tiles
// after it (its neighbours, so that the block's tiles are in flight with the tiles they share
// the chip with in the full frame), in walk order (rgs::ShadingFrame::sample_positions), and
// measures every rendered tile's occupancy share of the cycles and counters
// (traces/tile_shares.h). A tile's share is its cost in a full pipeline.
//
// Design (planSample). Each block's auxiliary x is a per-tile measure its cost follows: in a
// calibrated run the tlm model's occupancy share of its tiles in the whole frame (the phase
// one's, which sees the DRAM and cache behaviour), else the lock-step work of its tiles'
// packets of the chip's size (GoldenImage::chip_packet_work: each distinct node a packet of
// each kind of ray visits once, each triangle test in the intersection unit's beats; the
// golden render records it). The frame's head and tail (the blocks of its first and last packets_in_flight x
// pipelines tiles: those in flight while the chip's schedule settles, and while the pipelines
// drain, whose shares the drain truncates) and every block too expensive for any stratum (x
// above a stratum's share of the total) are measured with certainty, so the sampled run starts
// and ends as the frame does (the schedule a chip settles into depends on its start: a run
// that starts elsewhere can settle into another one). A drawn sample that would render more
// than half the frame is replaced by the whole frame. The other blocks are sorted by x and
// cut into H strata of equal total x' = x + mean x / 4 (a block with no work still costs its
// generation and writes); each stratum gets two measured blocks, drawn at random (seeded)
// without replacement, and at least 8 are drawn. Equal x'-totals with equal allocation is the
// optimal (Neyman) allocation when a block's cost spread grows with its work, and sorting by x
// makes the strata as homogeneous as x can.
//
// Estimator (estimateFrame). A quantity's total over the blocks is the combined regression
// estimate sum_h N_h (ybar_h + b (Xbar_h - xbar_h)) + the certain blocks' sum, b the
// design-weighted (N_h / n_h) least-squares slope of y on x across the drawn blocks (the strata
// are cut along x, so within them x hardly varies); below 8 residual degrees of freedom, too
// few to fit it, the combined ratio b = Y^ / X^ of the strata's expansions, which makes the
// estimate Y^ X / X^. With the footprint reads of each tile (a second auxiliary z: the DRAM
// bytes its footprint reads through the caches, sim/fidelity/sampling/footprint_reads.h) and
// 8 residual degrees of freedom left after two slopes, the work's quantities fit two slopes,
// sum_h N_h (ybar_h + b (Xbar_h - xbar_h) + c (Zbar_h - zbar_h)): the work predicts a tile's
// cost where the datapaths bound it, the reads where the DRAM does, and the sample weighs them
// (bench/sample_design: the DRAM-bound frames gain, README "Fidelity modes").
// Its variance is
// sum_h N_h^2 (1 - f_h) / n_h s_e,h^2 over the residuals e = y - ybar_h - b (x - xbar_h)
// (with two slopes the larger of that and the same over e - c (z - zbar_h), their own b: the
// second slope is the sample's choice, and its narrower interval alone held less often), and
// its 95% interval uses Student's t with n - H - 1 (n - H - 2) degrees of freedom (n measured
// sampled blocks). The sampled run's own total is then corrected: frame = sampled run - the unmeasured
// rendered tiles' shares + (estimated blocks' total - the measured blocks' shares), the cycle
// shares divided by the pipelines. So the drain, the start and the pipelines' imbalance are the
// sampled run's (measured once at its end, on the frame's own tail). Ratios (hit rates, GB/s)
// use the linearised ratio estimator. The framebuffer writes are estimated against the tiles'
// pixels instead of their work.
//
// Two-phase estimator (estimateCalibrated, the cycle mode's default). Occupancy shares carry
// the context a tile ran in (a tile waiting behind a DRAM backlog gets part of its cycles), so
// the shares of the same tiles differ between a sampled run and the full frame. A cheaper model
// of the chip (the tlm model) run on the whole frame (phase one) and on the sampled run's own
// tiles in the same order (phase two) sees the same contexts: a quantity's frame total is
// estimated as the sampled run's total scaled as the model's scales from the sample to the
// frame, S x F / M. Its interval is the stratified variance, over the measured blocks, of the
// residuals y - (S / M) x of the run's shares y against the model's shares x on the sample
// (the blocks' variation of the chip against the model), with the design's Student t; ratios
// are linearised as above. What it does not cover: a context effect the model does not share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "traces/tile_shares.h"
#include "traces/time_series.h"

namespace rtsim {

/// What to sample (`--sample`, `--seed`, `--sample-chunk`, `--sample-warmup`).
struct SampleSpec {
    double fraction = 0.0;  ///< share of the frame's tiles measured (0: use `tiles`)
    uint32_t tiles = 0;     ///< tiles measured (when fraction is 0)
    uint64_t seed = 1;      ///< seed of the draw
    uint32_t chunk = 0;     ///< L: tiles per block (0: defaultBlockTiles)
    int32_t warmup = -1;    ///< W: warm-up tiles before a measured block (-1: defaultWarmupTiles)
    int32_t cooldown = -1;  ///< C: tiles rendered after a measured block, unmeasured
                            ///< (-1: defaultCooldownTiles)
    /// Skipped tiles before each rendered segment whose reads warm the caches functionally
    /// (sim/fidelity/sampling/functional_warming.h; kWarmTheGap: every one since the segment
    /// before; 0 or -1: none, the default: measured in README "Fidelity modes").
    int32_t warming = -1;
    bool enabled() const { return fraction > 0.0 || tiles > 0; }
};

/// SampleSpec::warming: every skipped tile of the gap before a segment.
constexpr int32_t kWarmTheGap = 1 << 24;

/// "1/16", "0.0625" (a fraction in (0, 1]) or "256" (a tile count >= 1); throws
/// std::invalid_argument naming the expected forms.
SampleSpec parseSampleSpec(const std::string& text);

/// The default block: the tiles the chip holds in flight (`in_flight`, packets_in_flight x
/// pipelines), at least two per pipeline: a tile's cost depends on the tiles in flight with it,
/// so a block smaller than that is measured among strangers (README, "Fidelity modes": how it
/// was chosen and measured).
uint32_t defaultBlockTiles(uint32_t pipelines, uint32_t in_flight);
/// The default warm-up before a measured block, and cool-down after it: half a block each, so
/// that the block's first and last tiles are in flight with their neighbours.
uint32_t defaultWarmupTiles(uint32_t block_tiles);
uint32_t defaultCooldownTiles(uint32_t block_tiles);

/// A stratum of blocks.
struct SampleStratum {
    uint32_t blocks = 0;    ///< N_h
    uint32_t sampled = 0;   ///< n_h (= N_h for the certainty stratum)
    double aux = 0.0;       ///< X_h: the blocks' auxiliary total
    bool certain = false;   ///< every block measured
};

/// One measured block.
struct SampleBlock {
    uint32_t block = 0;    ///< its index: tiles [block x L, min((block + 1) x L, N))
    uint32_t first = 0;    ///< its first tile's walk position
    uint32_t tiles = 0;    ///< its tiles
    uint32_t stratum = 0;  ///< index into SamplePlan::strata
    double aux = 0.0;      ///< x: its tiles' auxiliary
};

/// Which tiles to render and how to read the result.
struct SamplePlan {
    uint32_t frame_tiles = 0;  ///< N
    uint32_t chunk = 0;        ///< L
    uint32_t warmup = 0;       ///< W
    uint32_t cooldown = 0;     ///< C
    /// The functional warming's skipped tiles before each segment (SampleSpec::warming; 0: none)
    uint32_t warming = 0;
    uint32_t tail_tiles = 0;   ///< the frame's last tiles, always measured (the drain's)
    uint32_t head_tiles = 0;   ///< the frame's first tiles, always measured (the start's)
    /// Tiles the drawn sample would render; more than half the frame and the plan is the whole
    /// frame instead (positions then holds every tile).
    uint32_t drawn_rendered = 0;
    uint64_t seed = 1;
    /// What the auxiliary x is: "chip_packet_work" (the lock-step work of each tile's packets
    /// of the chip's size, from the golden render: golden/packet_footprint.h),
    /// "tlm_share_cycles" (the tlm model's occupancy share of each tile in the whole frame), or
    /// for studies "golden_packet_work" (the golden model's own 4 x 2 packets' work) and
    /// "golden_work" (every ray's own work).
    std::string auxiliary = "chip_packet_work";
    std::vector<uint32_t> positions;     ///< walk positions rendered, ascending
    std::vector<SampleStratum> strata;   ///< the certainty stratum first
    std::vector<SampleBlock> measured;   ///< in walk order
    std::vector<uint32_t> block_stratum; ///< per block of the frame: its stratum (0: certain)
    uint32_t measuredTiles() const;
    /// Whether walk position k is a tile of a measured block.
    std::vector<char> measuredMask() const;
};

/// Draw the plan for a frame whose tiles (by walk position) have auxiliary `tile_aux` (the
/// golden model's packet work or the tlm model's shares; its size is the frame's tile count; the
/// caller names it in SamplePlan::auxiliary) on a chip of `pipelines`
/// pipelines holding `in_flight` ray trees in all. Throws std::invalid_argument when the
/// sample is larger than the frame.
SamplePlan planSample(const std::vector<double>& tile_aux, const SampleSpec& spec,
                      uint32_t pipelines, uint32_t in_flight);

/// One estimate: value and 95% interval (finite; low = high when nothing is extrapolated).
struct Estimate {
    double value = 0.0;
    double low = 0.0, high = 0.0;
    nlohmann::json toJson() const;  ///< {"value", "ci95_low", "ci95_high"}
    /// Half the interval's width relative to the value (0 when the value is 0).
    double relativeHalfWidth() const;
};

/// What the sampled run measured.
struct SampledRun {
    const traces::TileShares* shares = nullptr;  ///< per rendered tile (index into positions)
    traces::SeriesSnapshot final_snapshot;       ///< the run's totals (cycle = its cycles)
    uint32_t pipelines = 1;
    double clock_mhz = 1.0;
    std::vector<std::string> cache_names;  ///< kinds, as in the snapshots' layout
};

/// The calibration of a sampled run (two-phase sampling): a cheaper model of the chip run on
/// the whole frame (phase one) and on the sampled run's own tiles, in the same order (phase
/// two, beside the sampled run).
struct Calibration {
    std::string model;                   ///< the model's name ("tlm")
    SampledRun sample;                   ///< the model on the sample: shares and totals
    traces::SeriesSnapshot frame;        ///< the model on the whole frame: its totals
    double seconds = 0.0;                ///< the two runs' wall time
};

/// The extrapolated frame.
struct SampleEstimate {
    Estimate cycles;
    Estimate fps;
    Estimate dram_read_gbps, dram_write_gbps;
    Estimate dram_gbps;  ///< read + write
    Estimate dram_bytes_read, dram_bytes_written;
    std::vector<std::string> cache_names;  ///< kinds
    std::vector<Estimate> hit_rate;        ///< per kind (NaN value: never read)
    std::vector<Estimate> cache_reads;     ///< per kind: read accesses of the frame
    uint64_t simulated_cycles = 0;         ///< cycles of the sampled run
    double drain_cycles = 0.0;             ///< the sampled run's cycles no tile's share holds
    uint32_t degrees_of_freedom = 0;       ///< of the intervals' t quantile (0: none needed)
    std::string estimator = "shares";      ///< "shares" (estimateFrame) or "ratio" (estimateCalibrated)
    /// estimateFrame's slope of the work's quantities: "ratio" (the combined ratio, too few
    /// degrees of freedom to fit one), "auxiliary" (one slope, on the design's auxiliary) or
    /// "auxiliary+footprint_reads" (two slopes: the auxiliary and the footprint reads);
    /// estimateCalibrated: "ratio" (the model's).
    std::string slopes = "ratio";
    nlohmann::json calibration;            ///< estimateCalibrated: the model's figures (else null)
    nlohmann::json toJson(const SamplePlan& plan) const;
};

/// Extrapolate the frame from a sampled run of `plan`. `tile_aux` and `tile_pixels` are per
/// walk position of the frame (the design's auxiliary and each tile's pixels); `tile_reads`,
/// when given (per walk position: sim/fidelity/sampling/footprint_reads.h), is a second
/// regressor of the work's quantities once the sample leaves enough degrees of freedom for two
/// slopes. Throws std::logic_error when the run's shares do not cover the plan's tiles or an
/// auxiliary is not the frame's.
SampleEstimate estimateFrame(const SamplePlan& plan, const SampledRun& run,
                             const std::vector<double>& tile_aux,
                             const std::vector<double>& tile_pixels,
                             const std::vector<double>& tile_reads = {});

/// Extrapolate the frame from a sampled run of `plan` and its calibration `cal` (the ratio
/// estimator of two-phase sampling; see the file comment). `tile_aux` and `tile_pixels` as for
/// estimateFrame (they define the design's strata and degrees of freedom). Throws
/// std::logic_error when either run's shares do not cover the plan's tiles or their counters
/// differ in layout.
SampleEstimate estimateCalibrated(const SamplePlan& plan, const SampledRun& run,
                                  const Calibration& cal, const std::vector<double>& tile_aux,
                                  const std::vector<double>& tile_pixels);

/// Two-sided 95% Student t quantile for `dof` degrees of freedom (dof >= 1).
double studentT95(uint32_t dof);

}  // namespace rtsim
