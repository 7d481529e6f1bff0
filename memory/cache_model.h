// A trace-driven functional model of one cache: the same geometry (size, line, ways), set
// mapping and replacement policy (memory/replacement.h) as memory/cache.h, without a clock,
// data or MSHR limits. A read is a hit if its line is present, else a miss that allocates the
// line at once. With a time (timedRead), a miss records when its fill arrives, and a later
// read of the line before then is merged (a secondary miss waiting for that fill) instead of
// a hit. Writes are write-through without allocation and change nothing. Used by the
// analytic fidelity mode.
//
// Contract: reads and writes within one line; same calls, same results; times need not
// increase from call to call (a read "before" a fill's arrival is merged whatever the order).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "memory/cache_config.h"
#include "memory/cache_stats.h"
#include "memory/replacement.h"

namespace rtsim::mem {

class CacheModel {
public:
    /// A cache of configuration `cfg` (validated here), empty.
    explicit CacheModel(const CacheConfig& cfg);

    /// One read of the line holding `addr`: true on a hit. Updates the policy and the
    /// counters (accesses, hits, misses, fills, evictions, bytes_read_below).
    bool read(uint64_t addr);
    /// How a timed read was taken.
    enum class Outcome {
        Hit,     ///< the line is present and filled
        Miss,    ///< the line was absent: allocated, its fill arrives at ready
        Merged,  ///< the line is allocated but its fill arrives only at ready
    };
    struct TimedRead {
        Outcome outcome = Outcome::Hit;  ///< hit, primary miss or merged into a fill
        double ready = 0;  ///< Miss / Merged: when the fill arrives (the caller's time unit)
    };
    /// A read at time `now`; a miss's fill arrives at now + fill_latency. Counts as read()
    /// does, a merged read under `merged` (not hits).
    TimedRead timedRead(uint64_t addr, double now, double fill_latency);
    /// Set when the fill of the (present) line holding `addr` arrives, for a caller that learns
    /// it only after the miss (the tlm mode asks the DRAM after the lookup); no effect if the
    /// line is absent. Counts nothing.
    void setFillArrival(uint64_t addr, double ready);

    /// Whether the line holding `addr` is present (filled or being filled); counts nothing and
    /// changes no replacement state.
    bool holds(uint64_t addr) const;

    /// Functional warming: the line holding `addr` becomes present (filled) and most recently
    /// used, as a read leaves it; counts nothing.
    void warm(uint64_t addr);
    /// One write of `size` bytes (write-through, no allocation): counts writes, write_hits and
    /// bytes_written_below.
    void write(uint64_t addr, uint32_t size);

    const CacheConfig& config() const { return cfg_; }
    const CacheStats& stats() const { return stats_; }

private:
    CacheConfig cfg_;
    CacheStats stats_;
    /// Index of the way holding `addr`'s line after the lookup (allocating on a miss).
    size_t lookup(uint64_t addr, bool& hit);

    std::vector<uint64_t> tags_;  ///< per way: line address + 1 (0 = invalid)
    std::vector<double> ready_;   ///< per way: arrival time of its fill (timedRead)
    std::unique_ptr<ReplacementPolicy> policy_;
    uint32_t set_mask_ = 0;
};

}  // namespace rtsim::mem
