// A fixed latency, fixed bandwidth DRAM for quick studies (gem5 SimpleMemory style): each
// channel serves its requests in arrival order; a request occupies the channel's bus for
// size / bandwidth_gbps and is answered latency_ns after its transfer ends.
//
// Timing on channel c, in DRAM cycles (clock_mhz): a request first visible in requests[c] at
// cycle A starts its transfer at S = max(A, end of the previous transfer) and its response is
// pushed at the first cycle >= S + size / bytes_per_cycle + latency_cycles, with
// bytes_per_cycle = bandwidth_gbps * 1000 / clock_mhz and latency_cycles = latency_ns *
// clock_mhz / 1000 (fractions carry over from one transfer to the next, so a long stream
// reaches exactly bandwidth_gbps). Responses of a channel return in arrival order. Banks,
// rows, ranks and the DDR timing fields are ignored; channels, interleave_bytes, queue_depth,
// clock_mhz, latency_ns and bandwidth_gbps are used.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "memory/dram.h"
#include "memory/dram_address_map.h"

namespace rtsim::mem {

/// Counters of one simple-model channel.
struct SimpleChannelStats : DramTrafficStats {
    uint64_t bus_busy_ps = 0;  ///< time the bus spent transferring (picoseconds, rounded)
};

/// Register the model's counters as "<prefix>.cycles" and "<prefix>.channel<c>.<counter>"
/// (with the derived figures): the one declaration, used by DramSimple and by the schema of the
/// modes that do not simulate the DRAM (declareDramStats). The counters must outlive the
/// registry's use.
void registerSimpleDramStats(rtl::StatsRegistry& stats, const std::string& prefix,
                             const DramConfig& cfg, const uint64_t* cycles,
                             const std::vector<const SimpleChannelStats*>& channels);

class DramSimple : public Dram {
  public:
    SC_HAS_PROCESS(DramSimple);
    DramSimple(const sc_core::sc_module_name& name, const DramConfig& cfg, MemoryBackdoor& memory,
               DramPorts& ports);

    void registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const override;
    uint64_t cycles() const override { return cycle_; }
    // Under the activity-driven scheduler (rtl_model/clocked.h).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const SimpleChannelStats& channelStats(uint32_t c) const { return channels_.at(c).stats; }

  private:
    struct InFlight {
        rtl::MemResponse resp;
        uint64_t ready = 0;  ///< cycle the response may be pushed
    };
    struct ChannelState {
        std::deque<InFlight> queue;  ///< arrival order
        double bus_free = 0.0;       ///< cycle (fractional) the bus becomes free
        SimpleChannelStats stats;
    };
    void tick();

    DramConfig cfg_;
    DramAddressMap map_;
    MemoryBackdoor& memory_;
    DramPorts& ports_;
    std::vector<ChannelState> channels_;
    double bytes_per_cycle_;
    double latency_cycles_;
    uint64_t cycle_ = 0;
};

}  // namespace rtsim::mem
