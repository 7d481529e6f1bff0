// The memory interface: the chip's caches on one side (chip clock), the DRAM channels on the
// other (DRAM clock). It arbitrates the caches' miss requests onto the DRAM channels, crosses
// the clock domains and routes every response back to the cache that asked, by `source`.
//
//   cache 0 miss ─┐                    ┌─► DramPorts::requests[0] ─► DRAM channel 0
//   cache 1 miss ─┼─ arbiter per DRAM ─┤
//   cache N miss ─┘   channel          └─► DramPorts::requests[C-1] ─► DRAM channel C-1
//   cache r resp ◄── arbiter per cache ◄── DramPorts::responses[c]  (by response.source == r)
//
// Clock-domain crossing: DramPorts' channels are registered FIFOs written on one clock and
// read on the other. A request the interface pushes at the chip edge at time t is committed in
// the update phase after t, so the DRAM first sees it at its first rising edge strictly after t
// (an edge at the very same time t still sees the channel as it was before). The same holds
// for responses towards the chip, and for the slot a pop frees. So a crossing costs at most one
// cycle of the receiving clock beyond the sender's edge, and no item is seen twice or lost
// whatever the two clocks' ratio and phase (a synchroniser's extra cycles are not modelled).
//
// Arbitration (an rtl::Arbiter per DRAM channel; rtl::ChannelArbiter shares one output, here
// each requester's oldest request picks its output by address): per DRAM channel, among the
// requesters whose oldest request maps to that channel (DramAddressMap::channelOf), one grant
// per chip cycle when the channel's FIFO has room: round robin (the requester after the last
// one granted goes first) or fixed priority (the lowest index). Each requester is served in
// order: only its oldest request competes, so a request waiting for a full DRAM channel holds
// back the requester's later ones. Responses: per requester, among the DRAM channels whose
// oldest response is for it, one per chip cycle when its response channel has room, round
// robin over the DRAM channels.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <systemc>

#include "memory/dram.h"
#include "memory/dram_address_map.h"
#include "memory/dram_config.h"
#include "rtl_model/arbiter.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/params.h"
#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"

namespace rtsim::mem {

struct MemoryInterfaceConfig {
    /// Grant order of the request arbiters (round robin or fixed priority, lowest index first).
    rtl::ArbiterPolicy arbitration = rtl::ArbiterPolicy::RoundRobin;
    /// Depth of each clock-crossing FIFO between the interface and a DRAM channel (items);
    /// whoever builds the DramPorts passes it as both depths.
    uint32_t cdc_depth = 4;

    /// Declare every field of `c` as "<prefix>.<field>" to `reg` (e.g. prefix
    /// "memory_interface"); the fields receive their defaults (the initialisers above) now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              MemoryInterfaceConfig& c);
};

/// Counters of one DRAM channel's side of the interface.
struct MemIfChannelStats {
    uint64_t read_requests = 0;    ///< read requests sent to the DRAM channel
    uint64_t write_requests = 0;   ///< write requests sent to the DRAM channel
    uint64_t bytes_to_dram = 0;    ///< write data bytes sent towards DRAM
    uint64_t bytes_from_dram = 0;  ///< read data bytes returned from DRAM
    uint64_t responses = 0;        ///< responses taken from the DRAM channel
    uint64_t full_cycles = 0;      ///< chip cycles a request waited because the FIFO was full
};

/// Counters of one requester (cache) port.
struct MemIfRequesterStats {
    uint64_t requests = 0;      ///< requests granted
    uint64_t responses = 0;     ///< responses delivered
    uint64_t stall_cycles = 0;  ///< chip cycles with a request waiting but not granted
};

/// Register the interface's counters: "<prefix>.cycles", "<prefix>.channel<c>.<counter>" and
/// "<prefix>.requester<r>.<counter>" (the one declaration, used by MemoryInterface and by the
/// fidelity modes, which declare them unmeasured). The counters must outlive the registry's use.
void registerMemoryInterfaceStats(rtl::StatsRegistry& stats, const std::string& prefix,
                                  const uint64_t* cycles,
                                  const std::vector<MemIfChannelStats>& channels,
                                  const std::vector<MemIfRequesterStats>& requesters);

// Contract:
//  - requests[r] / responses[r] are requester r's miss and fill channels (chip clock); the
//    interface pops requests[r] and pushes responses[r], at most one of each per chip cycle.
//  - It sets `source` = r on every request it forwards and delivers the response whose source
//    is r to responses[r]; every other field passes through unchanged. A response whose source
//    names no requester is a std::logic_error.
//  - A request must not cross an interleave block of the DRAM (a cache line never does when
//    dram.interleave_bytes >= the line size); one that does is a std::logic_error.
//  - Requests of one requester reach each DRAM channel in the order the requester sent them.
class MemoryInterface : public sc_core::sc_module, public rtl::Clocked {
  public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (MemoryInterface::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Chip clock (the caches' clock).
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(MemoryInterface);
    MemoryInterface(const sc_core::sc_module_name& name, const MemoryInterfaceConfig& cfg,
                    const DramConfig& dram_cfg,
                    std::vector<rtl::Channel<rtl::MemRequest>*> requests,
                    std::vector<rtl::Channel<rtl::MemResponse>*> responses, DramPorts& dram);

    /// "<prefix>.channel<c>.<counter>", "<prefix>.requester<r>.<counter>".
    void registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const;
    const MemIfChannelStats& channelStats(uint32_t c) const { return channel_stats_.at(c); }
    const MemIfRequesterStats& requesterStats(uint32_t r) const { return requester_stats_.at(r); }
    uint64_t cycles() const { return cycle_; }

    /// Called for every request forwarded to DRAM: (chip cycle from 0, requester, the request
    /// with source set). Unset (the default) costs one test per forwarded request.
    using RequestObserver =
        std::function<void(uint64_t cycle, uint32_t requester, const rtl::MemRequest& request)>;
    /// Install (or, with an empty function, remove) the request observer.
    void setRequestObserver(RequestObserver observer) { observer_ = std::move(observer); }

  private:
    void tick();
    void forwardRequests();
    void returnResponses();

    MemoryInterfaceConfig cfg_;
    DramAddressMap map_;
    std::vector<rtl::Channel<rtl::MemRequest>*> requests_;
    std::vector<rtl::Channel<rtl::MemResponse>*> responses_;
    DramPorts& dram_;
    std::vector<rtl::Arbiter> request_arbiters_;   ///< per DRAM channel, over requesters
    std::vector<rtl::Arbiter> response_arbiters_;  ///< per requester, over DRAM channels (RR)
    std::vector<MemIfChannelStats> channel_stats_;
    std::vector<MemIfRequesterStats> requester_stats_;
    uint64_t cycle_ = 0;
    std::vector<uint64_t> want_, offers_;  ///< scratch of forwardRequests / returnResponses
    uint64_t requests_with_items_ = 0;  ///< bit r: requests[r] holds committed items
    bool looked_at_all_ = false;        ///< the first edge looked at every request channel
    /// Bit r: the request at requests[r]'s front was checked and its DRAM channel is
    /// front_channel_[r] (a front changes only when this interface pops it).
    uint64_t front_known_ = 0;
    std::vector<uint32_t> front_channel_;
    uint64_t last_waiting_ = 0;  ///< requesters that waited at the last edge (stall_cycles)
    uint64_t last_full_ = 0;     ///< DRAM channels whose crossing was full at the last edge
    void repeatOwn(uint64_t n) override;
    RequestObserver observer_;
};

}  // namespace rtsim::mem
