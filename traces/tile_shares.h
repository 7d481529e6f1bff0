// Occupancy shares: each tile's part of the frame's cycles and counters, measured while tiles
// overlap in the pipelines. Sampled simulation (sim/fidelity/sampling/sampling.h) adds up the
// shares of the tiles it measured and extrapolates them to the tiles it did not render.
//
// A pipeline holds up to packets_in_flight ray trees (tiles) at once. Every chip cycle in
// which k >= 1 of a pipeline's tiles are in flight gives each of them 1/k of the cycle: a
// tile's cycle share is the sum over its lifetime (from the start of its primary packet's
// generation to the acknowledgement of its last framebuffer write) of 1/k. The shares of a
// pipeline's tiles add up to the cycles in which the pipeline held a tile, whatever else was in
// flight with them, so a tile's share is its cost in a full pipeline, the quantity a frame's
// time is the sum of. Counters (DRAM bytes, cache reads and hits) are shared the same way among
// all the chip's tiles in flight when they move, so their shares add up to the counter's
// total over the cycles in which any tile was in flight.
//
// The frame's drain is no tile's: a pipeline's shares stop growing when its last tile starts
// (the counters' when the frame's last tile starts), so what follows, the pipelines emptying,
// is left to the frame as a whole (a sampled run measures it once, at its end).
//
// The accounting is O(1) per event: an accumulator per pipeline (and one per counter) grows by
// elapsed / k between events, and a tile's share is the accumulator's growth over its life.
#pragma once

#include <cstdint>
#include <vector>

#include "traces/time_series.h"

namespace rtsim::traces {

/// The counters shared among the tiles, in this order: DRAM bytes read, DRAM bytes written,
/// then each cache kind's reads, then each kind's hits (the layout of `s`).
std::vector<uint64_t> shareCounters(const SeriesSnapshot& s);

/// Every tile's share of its pipeline's cycles and of the chip's counters.
class TileShares {
public:
    /// `tiles` tiles (indexed by their position in the frame's walk, i.e. the rendered list of
    /// a sampled frame), on `pipelines` pipelines, sharing `counters` counters.
    TileShares(uint32_t tiles, uint32_t pipelines, size_t counters);

    /// Tile `index` (which belongs to pipeline index % pipelines) takes a slot of pipeline `pipe` at chip time `t`, the counters being
    /// `counters` (shareCounters) then. Times and counters never decrease.
    void start(uint32_t index, uint32_t pipe, double t, const std::vector<uint64_t>& counters);
    /// Tile `index` leaves its pipeline at `t`.
    void finish(uint32_t index, double t, const std::vector<uint64_t>& counters);

    /// Per tile: its share of its pipeline's cycles (0 until it finished).
    const std::vector<double>& cycles() const { return cycles_; }
    /// Per counter, per tile: its share of the counter.
    const std::vector<std::vector<double>>& counters() const { return counter_shares_; }
    /// Tiles finished.
    uint32_t finished() const { return finished_; }

private:
    void advance(uint32_t pipe, double t, const std::vector<uint64_t>& counters);

    struct Pipe {
        double share = 0.0;  ///< sum of elapsed / in_flight so far
        double last = 0.0;   ///< time of its last event
        uint32_t in_flight = 0;
        uint32_t unstarted = 0;  ///< its tiles not started yet (0: its shares are frozen)
    };
    std::vector<Pipe> pipes_;
    uint32_t chip_in_flight_ = 0;
    uint32_t chip_unstarted_ = 0;
    std::vector<double> counter_acc_;     ///< per counter: sum of delta / chip_in_flight
    std::vector<uint64_t> last_counters_;
    std::vector<uint32_t> pipe_of_;       ///< per tile
    std::vector<double> start_share_;     ///< per tile: its pipeline's accumulator at start
    std::vector<double> start_counter_;   ///< per tile x counter: the accumulators at start
    std::vector<double> cycles_;
    std::vector<std::vector<double>> counter_shares_;
    uint32_t finished_ = 0;
};

}  // namespace rtsim::traces
