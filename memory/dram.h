// What every DRAM model presents to the memory interface: one request and one response
// channel per DRAM channel, clocked by the DRAM clock, and a factory choosing the model from
// DramConfig::model.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "memory/dram_config.h"
#include "memory/memory_backdoor.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"

namespace rtsim::mem {

/// The traffic counters every DRAM model keeps per channel.
struct DramTrafficStats {
    uint64_t reads = 0;                ///< read requests served (responses sent)
    uint64_t writes = 0;               ///< write requests served (responses sent)
    uint64_t bytes_read = 0;           ///< bytes returned by reads
    uint64_t bytes_written = 0;        ///< bytes stored by writes
    uint64_t queue_occupancy_sum = 0;  ///< sum over DRAM cycles of requests held (÷ cycles = mean)
};

/// Register one channel's traffic counters under `p` ("dram.channel0.") with the derived
/// bandwidth_gbps and mean_queue_occupancy; `cycles` is the model's DRAM cycle counter and
/// `period_ns` its clock period.
void registerTrafficStats(rtl::StatsRegistry& stats, const std::string& p,
                          const DramTrafficStats& s, const uint64_t* cycles, double period_ns);

/// The channels between the memory interface and the DRAM: requests[c] and responses[c] serve
/// DRAM channel c. The memory interface pushes requests on the chip clock and pops responses on
/// the chip clock; the DRAM pops and pushes on the DRAM clock, so these channels are the clock
/// domain crossing (see memory_interface.h).
struct DramPorts {
    /// `name` prefixes the channels' names ("<name>_req0", "<name>_resp0", ...).
    DramPorts(const std::string& name, uint32_t channels, size_t request_depth,
              size_t response_depth);

    uint32_t channels() const { return uint32_t(requests.size()); }

    std::vector<std::unique_ptr<rtl::Channel<rtl::MemRequest>>> requests;
    std::vector<std::unique_ptr<rtl::Channel<rtl::MemResponse>>> responses;
};

// Contract of every DRAM model:
//  - On each rising edge of dram_clk, channel c pops at most one request from requests[c]
//    (when it has room) and pushes at most one response to responses[c] (when it has room).
//  - A request must lie in one interleave block of the address map and map to channel c
//    (DramAddressMap::channelOf); others are a std::logic_error naming the address.
//  - Every request gets exactly one response, reads and writes alike, with addr, size, tag,
//    source and write copied from the request; a read's data holds the `size` bytes at `addr`
//    as they are after every earlier write to those bytes on the same channel (writes take
//    effect in the backdoor when the DRAM performs them).
//  - Responses of one channel may return out of order (tag identifies them); two requests to
//    overlapping bytes are performed in arrival order.
class Dram : public sc_core::sc_module, public rtl::Clocked {
  public:
    /// DRAM command clock (rising edge = one DRAM cycle).
    sc_core::sc_in<bool> dram_clk;

    /// Register this model's counters as "<prefix>.channel<c>.<counter>" (and derived figures).
    virtual void registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const = 0;
    /// DRAM cycles elapsed (rising edges seen).
    virtual uint64_t cycles() const = 0;
    const char* processName() const override { return name(); }

  protected:
    explicit Dram(const sc_core::sc_module_name& name)
        : sc_core::sc_module(name), dram_clk("dram_clk") {}
};

/// Declare, unmeasured, every statistic the DRAM model of `cfg` registers under `prefix` (the
/// stats.json schema of the modes that do not simulate the DRAM).
void declareDramStats(rtl::StatsRegistry& stats, const std::string& prefix, const DramConfig& cfg);

/// The model named by cfg.model (validated first), bound to `ports` and `memory`; both must
/// outlive it. Its dram_clk is left for the caller to bind.
std::unique_ptr<Dram> makeDram(const char* name, const DramConfig& cfg, MemoryBackdoor& memory,
                               DramPorts& ports);

}  // namespace rtsim::mem
