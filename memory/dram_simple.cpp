#include "memory/dram_simple.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rtsim::mem {

DramSimple::DramSimple(const sc_core::sc_module_name& name, const DramConfig& cfg,
                       MemoryBackdoor& memory, DramPorts& ports)
    : Dram(name), cfg_(cfg), map_(cfg), memory_(memory), ports_(ports) {
    cfg_.validate();
    if (ports.channels() != cfg_.channels)
        throw std::invalid_argument(std::string(this->name()) + ": " +
                                    std::to_string(ports.channels()) + " port pairs for " +
                                    std::to_string(cfg_.channels) + " DRAM channels");
    channels_.resize(cfg_.channels);
    bytes_per_cycle_ = cfg_.bandwidth_gbps * 1000.0 / cfg_.clock_mhz;
    latency_cycles_ = cfg_.latency_ns * cfg_.clock_mhz / 1000.0;
    perCycle(&cycle_);
    for (ChannelState& ch : channels_) perCycle(&ch.stats.queue_occupancy_sum);
    SC_METHOD(tick);
    sensitive << dram_clk.pos();
    dont_initialize();
}

void DramSimple::tick() {
    const double now = double(cycle_);
    for (uint32_t c = 0; c < cfg_.channels; ++c) {
        ChannelState& ch = channels_[c];
        // Respond first: a slot freed now is reused from the next cycle on.
        if (!ch.queue.empty() && ch.queue.front().ready <= cycle_ &&
            ports_.responses[c]->canPush()) {
            const rtl::MemResponse& r = ch.queue.front().resp;
            if (r.write) {
                ++ch.stats.writes;
                ch.stats.bytes_written += r.size;
            } else {
                ++ch.stats.reads;
                ch.stats.bytes_read += r.size;
            }
            ports_.responses[c]->push(r);
            ch.queue.pop_front();
        }
        rtl::Channel<rtl::MemRequest>& in = *ports_.requests[c];
        if (in.canPop() && ch.queue.size() < cfg_.queue_depth) {
            rtl::MemRequest req = in.pop();
            if (req.size == 0 || req.size > rtl::kMaxLineBytes ||
                !map_.withinBlock(req.addr, req.size) || map_.channelOf(req.addr) != c)
                throw std::logic_error(
                    std::string(name()) + ": request of " + std::to_string(req.size) +
                    " bytes at " + std::to_string(req.addr) + " on channel " + std::to_string(c) +
                    " does not fit one interleave block of it");
            InFlight f;
            f.resp.addr = req.addr;
            f.resp.size = req.size;
            f.resp.tag = req.tag;
            f.resp.source = req.source;
            f.resp.write = req.write;
            if (req.write)
                memory_.write(req.addr, req.size, req.data.data());
            else
                memory_.read(req.addr, req.size, f.resp.data.data());
            double start = std::max(now, ch.bus_free);
            double transfer = double(req.size) / bytes_per_cycle_;
            ch.bus_free = start + transfer;
            // The tolerance absorbs rounding in the cycle arithmetic (1e-6 of a cycle).
            f.ready = uint64_t(std::ceil(start + transfer + latency_cycles_ - 1e-6));
            ch.stats.bus_busy_ps += uint64_t(transfer * 1.0e6 / cfg_.clock_mhz + 0.5);
            ch.queue.push_back(f);
        }
        ch.stats.queue_occupancy_sum += ch.queue.size();
    }
    ++cycle_;
}

uint64_t DramSimple::quietCycles() const {
    // Requests taken and responses pushed are channel operations; the one condition on the
    // cycle number is each queue's oldest request's ready cycle (answered once ready <= cycle_).
    rtl::NextFlip flip(cycle_);
    for (const ChannelState& ch : channels_)
        if (!ch.queue.empty()) flip.at(ch.queue.front().ready);
    return flip.quietCycles();
}

void registerSimpleDramStats(rtl::StatsRegistry& stats, const std::string& prefix,
                             const DramConfig& cfg, const uint64_t* cycles,
                             const std::vector<const SimpleChannelStats*>& channels) {
    stats.addCounter(prefix + ".cycles", cycles, "cycles", "DRAM clock cycles simulated");
    double period_ns = 1000.0 / cfg.clock_mhz;
    const uint64_t* cyc = cycles;
    for (uint32_t c = 0; c < uint32_t(channels.size()); ++c) {
        const SimpleChannelStats& s = *channels[c];
        std::string p = prefix + ".channel" + std::to_string(c) + ".";
        registerTrafficStats(stats, p, s, cyc, period_ns);
        stats.addCounter(p + "bus_busy_ps", &s.bus_busy_ps, "ps",
                         "time the channel's bus spent transferring");
        stats.addFormula(
            p + "data_bus_utilisation",
            [&s, cyc, period_ns]() {
                return *cyc ? double(s.bus_busy_ps) / (double(*cyc) * period_ns * 1000.0) : 0.0;
            },
            "ratio", "bus_busy_ps / simulated time");
    }
}

void DramSimple::registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const {
    std::vector<const SimpleChannelStats*> channels;
    for (const ChannelState& c : channels_) channels.push_back(&c.stats);
    registerSimpleDramStats(stats, prefix, cfg_, &cycle_, channels);
}

}  // namespace rtsim::mem
