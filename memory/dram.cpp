#include "memory/dram.h"

#include "memory/dram_ddr.h"
#include "memory/dram_simple.h"

namespace rtsim::mem {

void registerTrafficStats(rtl::StatsRegistry& stats, const std::string& p,
                          const DramTrafficStats& s, const uint64_t* cyc, double period_ns) {
    stats.addCounter(p + "reads", &s.reads, "requests", "read requests served");
    stats.addCounter(p + "writes", &s.writes, "requests", "write requests served");
    stats.addCounter(p + "bytes_read", &s.bytes_read, "bytes", "bytes returned by reads");
    stats.addCounter(p + "bytes_written", &s.bytes_written, "bytes", "bytes stored by writes");
    stats.addCounter(p + "queue_occupancy_sum", &s.queue_occupancy_sum, "request-cycles",
                     "sum over DRAM cycles of requests held by the channel");
    stats.addFormula(
        p + "bandwidth_gbps",
        [&s, cyc, period_ns]() {
            return *cyc ? double(s.bytes_read + s.bytes_written) / (double(*cyc) * period_ns) : 0.0;
        },
        "GB/s", "(bytes_read + bytes_written) / simulated time");
    stats.addFormula(
        p + "mean_queue_occupancy",
        [&s, cyc]() { return *cyc ? double(s.queue_occupancy_sum) / double(*cyc) : 0.0; },
        "requests", "queue_occupancy_sum / cycles");
}

DramPorts::DramPorts(const std::string& name, uint32_t channels, size_t request_depth,
                     size_t response_depth) {
    for (uint32_t c = 0; c < channels; ++c) {
        std::string req = name + "_req" + std::to_string(c);
        std::string resp = name + "_resp" + std::to_string(c);
        requests.push_back(
            std::make_unique<rtl::Channel<rtl::MemRequest>>(req.c_str(), request_depth));
        responses.push_back(
            std::make_unique<rtl::Channel<rtl::MemResponse>>(resp.c_str(), response_depth));
    }
}

void declareDramStats(rtl::StatsRegistry& stats, const std::string& prefix, const DramConfig& cfg) {
    rtl::StatsRegistry::MeasuredScope none(stats, rtl::Measured::None);
    const uint64_t cycles = 0;
    if (cfg.model == DramModel::Simple) {
        const SimpleChannelStats zero;
        registerSimpleDramStats(stats, prefix, cfg, &cycles,
                                std::vector<const SimpleChannelStats*>(cfg.channels, &zero));
    } else {
        const DdrChannelStats zero;
        registerDdrStats(stats, prefix, cfg, &cycles,
                         std::vector<const DdrChannelStats*>(cfg.channels, &zero));
    }
}

std::unique_ptr<Dram> makeDram(const char* name, const DramConfig& cfg, MemoryBackdoor& memory,
                               DramPorts& ports) {
    cfg.validate();
    if (cfg.model == DramModel::Simple)
        return std::make_unique<DramSimple>(name, cfg, memory, ports);
    return std::make_unique<DramDdr>(name, cfg, memory, ports);
}

}  // namespace rtsim::mem
