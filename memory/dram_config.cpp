// DramConfig: the declaration of every key to the parameter registry (type, default, unit,
// range, description) and the rules that relate keys.
#include "memory/dram_config.h"

namespace rtsim::mem {

void DramConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix, DramConfig& c) {
    const DramConfig def;
    const std::string p = prefix + ".";
    reg.addEnum<DramModel>(p + "model", c.model, def.model,
                           {{"ddr", DramModel::Ddr}, {"simple", DramModel::Simple}},
                           "DRAM model: ddr (banks, rows, DDR timing) or simple (fixed latency "
                           "and bandwidth)");
    reg.addFloat(p + "clock_mhz", c.clock_mhz, def.clock_mhz, 1.0, 10000.0, "MHz",
                 "DRAM command clock (data moves on both edges)");
    reg.addUInt(p + "channels", c.channels, def.channels, 1, 64, "channels",
                "independent DRAM channels (own command and data bus each)");
    reg.addUInt(p + "ranks", c.ranks, def.ranks, 1, 16, "ranks", "ranks per channel (ddr)");
    reg.addUInt(p + "banks", c.banks, def.banks, 1, 64, "banks", "banks per rank (ddr)");
    reg.addUInt(p + "row_bytes", c.row_bytes, def.row_bytes, 64, 65536, "bytes",
                "bytes of one row of one bank, a power of two (ddr)", rtl::powerOfTwo());
    reg.addUInt(p + "bus_bytes", c.bus_bytes, def.bus_bytes, 1, 64, "bytes",
                "data bus width of one channel, a power of two (two transfers per clock)",
                rtl::powerOfTwo());
    reg.addUInt(p + "burst_length", c.burst_length, def.burst_length, 2, 32, "transfers",
                "transfers per burst (BL), a power of two; a burst holds the bus BL/2 clocks",
                rtl::powerOfTwo());
    reg.addUInt(p + "interleave_bytes", c.interleave_bytes, def.interleave_bytes, 8, 65536, "bytes",
                "channel interleaving granularity, a power of two, >= one burst, <= row_bytes",
                rtl::powerOfTwo());
    reg.addUInt(p + "tRCD", c.tRCD, def.tRCD, 1, 200, "DRAM cycles", "ACT to RD/WR, same bank");
    reg.addUInt(p + "tCL", c.tCL, def.tCL, 1, 200, "DRAM cycles", "CAS latency: RD to first data");
    reg.addUInt(p + "tCWL", c.tCWL, def.tCWL, 1, 200, "DRAM cycles",
                "CAS write latency: WR to data");
    reg.addUInt(p + "tRP", c.tRP, def.tRP, 1, 200, "DRAM cycles", "PRE to ACT, same bank");
    reg.addUInt(p + "tRAS", c.tRAS, def.tRAS, 1, 400, "DRAM cycles", "ACT to PRE, same bank");
    reg.addUInt(p + "tCCD", c.tCCD, def.tCCD, 1, 64, "DRAM cycles",
                "column command to column command, same channel");
    reg.addUInt(p + "tRRD", c.tRRD, def.tRRD, 1, 64, "DRAM cycles", "ACT to ACT, same rank");
    reg.addUInt(p + "tRTP", c.tRTP, def.tRTP, 1, 64, "DRAM cycles", "RD to PRE, same bank");
    reg.addUInt(p + "tWR", c.tWR, def.tWR, 1, 64, "DRAM cycles",
                "write recovery: end of write data to PRE, same bank");
    reg.addUInt(p + "queue_depth", c.queue_depth, def.queue_depth, 1, 1024, "requests",
                "requests one channel's controller holds (queued, in service, returning)");
    reg.addEnum<DramScheduler>(p + "scheduler", c.scheduler, def.scheduler,
                               {{"fcfs", DramScheduler::Fcfs}, {"fr-fcfs", DramScheduler::FrFcfs}},
                               "request scheduling per channel (ddr): fcfs or fr-fcfs (row hits "
                               "first)");
    reg.addEnum<DramRowPolicy>(p + "row_policy", c.row_policy, def.row_policy,
                               {{"open", DramRowPolicy::Open}, {"closed", DramRowPolicy::Closed}},
                               "row buffer policy (ddr): open page or closed page");
    reg.addFloat(p + "latency_ns", c.latency_ns, def.latency_ns, 0.0, 100000.0, "ns",
                 "simple model: latency of a request beside its transfer time");
    reg.addFloat(p + "bandwidth_gbps", c.bandwidth_gbps, def.bandwidth_gbps, 0.001, 10000.0, "GB/s",
                 "simple model: bandwidth of one channel (1 GB = 1e9 bytes)");
}

void DramConfig::validate(const std::string& prefix) const {
    // Each key's own range (and the powers of two) is checked by the registry; here only the
    // rules that relate keys.
    const std::string p = prefix + ".";
    if (interleave_bytes < burstBytes())
        rtl::throwFieldError(prefix, "interleave_bytes",
                             std::to_string(interleave_bytes) + " is smaller than one burst (" + p +
                                 "bus_bytes * " + p +
                                 "burst_length = " + std::to_string(burstBytes()) + ")");
    if (interleave_bytes > row_bytes)
        rtl::throwFieldError(prefix, "interleave_bytes",
                             std::to_string(interleave_bytes) + " exceeds " + p + "row_bytes (" +
                                 std::to_string(row_bytes) + ")");
}

}  // namespace rtsim::mem
