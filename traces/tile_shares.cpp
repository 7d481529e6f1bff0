// Occupancy shares (contract in tile_shares.h).
#include "traces/tile_shares.h"

#include <stdexcept>
#include <string>

namespace rtsim::traces {

std::vector<uint64_t> shareCounters(const SeriesSnapshot& s) {
    std::vector<uint64_t> c = {s.dram_bytes_read, s.dram_bytes_written};
    c.insert(c.end(), s.cache_reads.begin(), s.cache_reads.end());
    c.insert(c.end(), s.cache_hits.begin(), s.cache_hits.end());
    return c;
}

TileShares::TileShares(uint32_t tiles, uint32_t pipelines, size_t counters)
    : pipes_(pipelines),
      counter_acc_(counters, 0.0),
      last_counters_(counters, 0),
      pipe_of_(tiles, UINT32_MAX),
      start_share_(tiles, 0.0),
      start_counter_(size_t(tiles) * counters, 0.0),
      cycles_(tiles, 0.0),
      counter_shares_(counters, std::vector<double>(tiles, 0.0)) {
    if (pipelines == 0) throw std::logic_error("TileShares: no pipelines");
    chip_unstarted_ = tiles;
    for (uint32_t p = 0; p < pipelines; ++p)
        pipes_[p].unstarted = tiles > p ? (tiles - p + pipelines - 1) / pipelines : 0;
}

void TileShares::advance(uint32_t pipe, double t, const std::vector<uint64_t>& counters) {
    if (counters.size() != counter_acc_.size())
        throw std::logic_error("TileShares: " + std::to_string(counters.size()) + " counters, " +
                               std::to_string(counter_acc_.size()) + " declared");
    Pipe& p = pipes_.at(pipe);
    if (p.in_flight > 0 && p.unstarted > 0) p.share += (t - p.last) / double(p.in_flight);
    p.last = t;
    // Counters move chip-wide: what moved since the last event is shared by every tile in
    // flight then (nothing is in flight before the first start: those counts are no tile's).
    for (size_t c = 0; c < counters.size(); ++c) {
        if (chip_in_flight_ > 0 && chip_unstarted_ > 0)
            counter_acc_[c] += double(counters[c] - last_counters_[c]) / double(chip_in_flight_);
        last_counters_[c] = counters[c];
    }
}

void TileShares::start(uint32_t index, uint32_t pipe, double t,
                       const std::vector<uint64_t>& counters) {
    if (index >= pipe_of_.size() || pipe_of_[index] != UINT32_MAX)
        throw std::logic_error("TileShares: tile " + std::to_string(index) +
                               " started twice or beyond the frame");
    advance(pipe, t, counters);
    pipe_of_[index] = pipe;
    start_share_[index] = pipes_[pipe].share;
    const size_t n = counter_acc_.size();
    for (size_t c = 0; c < n; ++c) start_counter_[size_t(index) * n + c] = counter_acc_[c];
    ++pipes_[pipe].in_flight;
    ++chip_in_flight_;
    if (pipes_[pipe].unstarted == 0 || chip_unstarted_ == 0)
        throw std::logic_error("TileShares: pipeline " + std::to_string(pipe) +
                               " started more tiles than it has");
    --pipes_[pipe].unstarted;
    --chip_unstarted_;
}

void TileShares::finish(uint32_t index, double t, const std::vector<uint64_t>& counters) {
    if (index >= pipe_of_.size() || pipe_of_[index] == UINT32_MAX)
        throw std::logic_error("TileShares: tile " + std::to_string(index) +
                               " finished without starting");
    const uint32_t pipe = pipe_of_[index];
    advance(pipe, t, counters);
    cycles_[index] = pipes_[pipe].share - start_share_[index];
    const size_t n = counter_acc_.size();
    for (size_t c = 0; c < n; ++c)
        counter_shares_[c][index] = counter_acc_[c] - start_counter_[size_t(index) * n + c];
    --pipes_[pipe].in_flight;
    --chip_in_flight_;
    ++finished_;
}

}  // namespace rtsim::traces
