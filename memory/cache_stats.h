// The statistics one cache keeps. Read counters obey, at every cycle boundary:
//   hits + misses + merged == accesses,   bytes_read_below == misses * line_bytes.
// hit_rate is a formula over them (registered by registerStats), never counted.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::mem {

struct CacheStats {
    /// Read requests accepted (requests).
    uint64_t accesses = 0;
    /// Reads that found their line present (requests).
    uint64_t hits = 0;
    /// Primary misses: reads that allocated an MSHR and sent one line fill below (requests).
    uint64_t misses = 0;
    /// Secondary misses: reads merged into the MSHR of a line already being filled (requests).
    uint64_t merged = 0;
    /// Write requests accepted and forwarded below (requests).
    uint64_t writes = 0;
    /// Writes whose line was present or being filled, whose bytes the cache updated (requests).
    uint64_t write_hits = 0;
    /// Bytes requested from the next level by line fills (bytes).
    uint64_t bytes_read_below = 0;
    /// Bytes written to the next level by write-throughs (bytes).
    uint64_t bytes_written_below = 0;
    /// Bytes of read data returned upstream (bytes).
    uint64_t bytes_returned = 0;
    /// Line fills received from the next level (lines).
    uint64_t fills = 0;
    /// Valid lines replaced by a fill (lines; never written back: lines are never dirty).
    uint64_t evictions = 0;
    /// Cycles the input stalled because no MSHR was free (or, blocking, the one miss was
    /// outstanding) (cycles).
    uint64_t stall_mshr_full = 0;
    /// Cycles the input stalled because the line's MSHR held mshr_targets requests (cycles).
    uint64_t stall_targets_full = 0;
    /// Cycles the input stalled because the response buffer was full (upstream back-pressure)
    /// or a fill was waiting for room in it (cycles).
    uint64_t stall_output_full = 0;
    /// Cycles the input stalled because the downstream request channel was full (cycles).
    uint64_t stall_downstream_full = 0;

    /// Add every counter of `o` (sums over instances and pipelines).
    CacheStats& operator+=(const CacheStats& o);

    /// hits / accesses (0 without accesses).
    double hitRate() const { return accesses ? double(hits) / double(accesses) : 0.0; }

    /// Register every counter as `prefix`.name and the formula `prefix`.hit_rate. The counters
    /// must outlive the registry's use.
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;
};

}  // namespace rtsim::mem
