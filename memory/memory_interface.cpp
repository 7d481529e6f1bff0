#include "memory/memory_interface.h"

#include <stdexcept>

namespace rtsim::mem {

void MemoryInterfaceConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                          MemoryInterfaceConfig& c) {
    const MemoryInterfaceConfig def;
    const std::string p = prefix + ".";
    reg.addEnum<rtl::ArbiterPolicy>(
        p + "arbitration", c.arbitration, def.arbitration,
        {{"round_robin", rtl::ArbiterPolicy::RoundRobin},
         {"fixed_priority", rtl::ArbiterPolicy::FixedPriority}},
        "grant order among caches competing for a DRAM channel (fixed: lowest index first)");
    reg.addUInt(p + "cdc_depth", c.cdc_depth, def.cdc_depth, 1, 256, "items",
                "depth of each clock-crossing FIFO between the interface and a DRAM channel");
}

MemoryInterface::MemoryInterface(const sc_core::sc_module_name& name,
                                 const MemoryInterfaceConfig& cfg, const DramConfig& dram_cfg,
                                 std::vector<rtl::Channel<rtl::MemRequest>*> requests,
                                 std::vector<rtl::Channel<rtl::MemResponse>*> responses,
                                 DramPorts& dram)
    : sc_core::sc_module(name),
      clk("clk"),
      cfg_(cfg),
      map_(dram_cfg),
      requests_(std::move(requests)),
      responses_(std::move(responses)),
      dram_(dram) {
    const std::string me = this->name();
    if (requests_.empty() || requests_.size() != responses_.size())
        throw std::invalid_argument(me + ": need as many response as request channels (>= 1)");
    if (requests_.size() > 64 || dram_.channels() > 64)
        throw std::invalid_argument(me + ": at most 64 requesters and 64 DRAM channels");
    if (dram_.channels() != dram_cfg.channels)
        throw std::invalid_argument(me + ": DRAM ports do not match dram.channels");
    for (size_t r = 0; r < requests_.size(); ++r)
        if (!requests_[r] || !responses_[r])
            throw std::invalid_argument(me + ": null channel for requester " + std::to_string(r));
    for (uint32_t c = 0; c < dram_.channels(); ++c)
        request_arbiters_.emplace_back(unsigned(requests_.size()), cfg_.arbitration);
    for (size_t r = 0; r < requests_.size(); ++r)
        response_arbiters_.emplace_back(dram_.channels(), rtl::ArbiterPolicy::RoundRobin);
    channel_stats_.resize(dram_.channels());
    requester_stats_.resize(requests_.size());
    front_channel_.resize(requests_.size());
    for (size_t r = 0; r < requests_.size(); ++r)
        requests_[r]->trackItemsIn(&requests_with_items_, uint64_t(1) << r);
    perCycle(&cycle_);  // the stall and full-crossing counts repeat in repeatOwn()
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

void MemoryInterface::tick() {
    forwardRequests();
    returnResponses();
    ++cycle_;
}

void MemoryInterface::forwardRequests() {
    const uint32_t n = uint32_t(requests_.size());
    std::vector<uint64_t>& want = want_;  // per DRAM channel: requesters' bits
    want.assign(dram_.channels(), 0);
    uint64_t waiting = 0, full = 0;
    // The requesters with a request (the first edge looks at every channel, which makes the
    // interface their consumer: rtl_model/channel.h).
    const uint64_t candidates =
        looked_at_all_ ? requests_with_items_ : (n == 64 ? ~uint64_t(0) : (uint64_t(1) << n) - 1);
    looked_at_all_ = true;
    for (uint64_t cm = candidates; cm; cm &= cm - 1) {
        const uint32_t r = uint32_t(__builtin_ctzll(cm));
        if (!requests_[r]->canPop()) continue;
        const uint64_t bit = uint64_t(1) << r;
        if (!(front_known_ & bit)) {  // a new front: check it once
            const rtl::MemRequest& q = requests_[r]->front();
            if (q.size == 0 || q.size > rtl::kMaxLineBytes || !map_.withinBlock(q.addr, q.size))
                throw std::logic_error(std::string(name()) + ": requester " + std::to_string(r) +
                                       " sent " + std::to_string(q.size) + " bytes at " +
                                       std::to_string(q.addr) +
                                       ", which is empty or crosses a DRAM interleave block");
            front_channel_[r] = map_.channelOf(q.addr);
            front_known_ |= bit;
        }
        want[front_channel_[r]] |= bit;
        waiting |= bit;
    }
    for (uint32_t c = 0; c < dram_.channels(); ++c) {
        if (want[c] == 0) continue;
        rtl::Channel<rtl::MemRequest>& out = *dram_.requests[c];
        if (!out.canPush()) {
            ++channel_stats_[c].full_cycles;
            full |= uint64_t(1) << c;
            continue;
        }
        int g = request_arbiters_[c].grant(want[c]);
        rtl::MemRequest q = requests_[g]->pop();
        front_known_ &= ~(uint64_t(1) << g);
        q.source = uint16_t(g);
        out.push(q);
        if (observer_) observer_(cycle_, uint32_t(g), q);
        waiting &= ~(uint64_t(1) << g);
        ++requester_stats_[g].requests;
        MemIfChannelStats& s = channel_stats_[c];
        if (q.write) {
            ++s.write_requests;
            s.bytes_to_dram += q.size;
        } else {
            ++s.read_requests;
        }
    }
    for (uint64_t m = waiting; m; m &= m - 1) ++requester_stats_[__builtin_ctzll(m)].stall_cycles;
    last_waiting_ = waiting;
    last_full_ = full;
}

void MemoryInterface::repeatOwn(uint64_t n) {
    for (uint64_t m = last_waiting_; m; m &= m - 1) requester_stats_[__builtin_ctzll(m)].stall_cycles += n;
    for (uint64_t m = last_full_; m; m &= m - 1) channel_stats_[__builtin_ctzll(m)].full_cycles += n;
}

void MemoryInterface::returnResponses() {
    const uint32_t n = uint32_t(responses_.size());
    std::vector<uint64_t>& offers = offers_;  // per requester: DRAM channels with a response for it
    if (offers.size() != n) offers.assign(n, 0);  // all zero between edges
    uint64_t offered = 0;                         // requesters with an offer
    for (uint32_t c = 0; c < dram_.channels(); ++c) {
        if (!dram_.responses[c]->canPop()) continue;
        uint32_t s = dram_.responses[c]->front().source;
        if (s >= n)
            throw std::logic_error(std::string(name()) + ": response from DRAM channel " +
                                   std::to_string(c) + " for source " + std::to_string(s) +
                                   " but only " + std::to_string(n) + " requesters");
        offers[s] |= uint64_t(1) << c;
        offered |= uint64_t(1) << s;
    }
    for (uint64_t m = offered; m; m &= m - 1) {
        const uint32_t r = uint32_t(__builtin_ctzll(m));
        const uint64_t offer = offers[r];
        offers[r] = 0;
        if (!responses_[r]->canPush()) continue;
        int c = response_arbiters_[r].grant(offer);
        rtl::MemResponse resp = dram_.responses[c]->pop();
        responses_[r]->push(resp);
        ++requester_stats_[r].responses;
        MemIfChannelStats& s = channel_stats_[c];
        ++s.responses;
        if (!resp.write) s.bytes_from_dram += resp.size;
    }
}

uint64_t MemoryInterface::quietCycles() const {
    // Every change of state comes with a channel operation, and no condition depends on the
    // cycle number.
    return rtl::Clocked::kForever;
}

void registerMemoryInterfaceStats(rtl::StatsRegistry& stats, const std::string& prefix,
                                  const uint64_t* cycles,
                                  const std::vector<MemIfChannelStats>& channels,
                                  const std::vector<MemIfRequesterStats>& requesters) {
    stats.addCounter(prefix + ".cycles", cycles, "cycles", "chip cycles simulated");
    for (uint32_t c = 0; c < channels.size(); ++c) {
        const MemIfChannelStats& s = channels[c];
        std::string p = prefix + ".channel" + std::to_string(c) + ".";
        stats.addCounter(p + "read_requests", &s.read_requests, "requests",
                         "read requests sent to this DRAM channel");
        stats.addCounter(p + "write_requests", &s.write_requests, "requests",
                         "write requests sent to this DRAM channel");
        stats.addCounter(p + "bytes_to_dram", &s.bytes_to_dram, "bytes",
                         "write data bytes sent towards this DRAM channel");
        stats.addCounter(p + "bytes_from_dram", &s.bytes_from_dram, "bytes",
                         "read data bytes returned by this DRAM channel");
        stats.addCounter(p + "responses", &s.responses, "responses",
                         "responses taken from this DRAM channel");
        stats.addCounter(p + "full_cycles", &s.full_cycles, "cycles",
                         "chip cycles a request waited for this channel's full crossing FIFO");
    }
    for (uint32_t r = 0; r < requesters.size(); ++r) {
        const MemIfRequesterStats& s = requesters[r];
        std::string p = prefix + ".requester" + std::to_string(r) + ".";
        stats.addCounter(p + "requests", &s.requests, "requests", "requests granted");
        stats.addCounter(p + "responses", &s.responses, "responses", "responses delivered");
        stats.addCounter(p + "stall_cycles", &s.stall_cycles, "cycles",
                         "chip cycles with a request waiting and not granted");
    }
}

void MemoryInterface::registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const {
    registerMemoryInterfaceStats(stats, prefix, &cycle_, channel_stats_, requester_stats_);
}

}  // namespace rtsim::mem
