// Configuration of the DRAM: which model (cycle-level DDR or fixed latency/bandwidth), its
// organisation, its timing in DRAM clock cycles and the controller's policies. Every field is
// declared in the parameter registry by DramConfig::declareParams (keys "<prefix>.<field>",
// normally prefix "dram": dram.model, dram.clock_mhz, dram.tRCD, ...), the one place of its
// range, unit and description; the defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <string>

#include "rtl_model/params.h"

namespace rtsim::mem {

/// Which DRAM model the chip uses.
enum class DramModel {
    Ddr,     ///< DramDdr: banks, row buffers, DDR command timing, a scheduler per channel
    Simple,  ///< DramSimple: fixed latency and bandwidth per channel, in order
};

/// Order in which a DDR channel's controller serves its queue.
enum class DramScheduler {
    Fcfs,    ///< each bank serves its requests in arrival order; banks proceed in parallel
    FrFcfs,  ///< ready row hits first (oldest first), then the oldest request
};

/// What a DDR bank does with its row after a column access.
enum class DramRowPolicy {
    Open,    ///< the row stays open until a request to another row needs the bank
    Closed,  ///< the row is precharged as soon as legal unless a queued request hits it
};

struct DramConfig {
    /// Which model simulates the DRAM.
    DramModel model = DramModel::Ddr;
    /// DRAM command clock frequency (MHz); data moves on both edges (DDR).
    double clock_mhz = 800.0;
    /// Independent channels, each with its own command and data bus.
    uint32_t channels = 2;
    /// Ranks per channel (they share the channel's buses; tRRD applies per rank).
    uint32_t ranks = 1;
    /// Banks per rank.
    uint32_t banks = 8;
    /// Bytes of one row (page) of one bank, across the channel's data bus.
    uint32_t row_bytes = 2048;
    /// Data bus width of one channel (bytes per transfer; two transfers per clock).
    uint32_t bus_bytes = 8;
    /// Transfers per burst (BL); one burst moves bus_bytes * burst_length bytes in BL/2 clocks.
    uint32_t burst_length = 8;
    /// Channel interleaving granularity (bytes, a power of two, >= one burst, <= row_bytes).
    uint32_t interleave_bytes = 64;
    /// ACT to RD/WR delay, same bank (DRAM cycles).
    uint32_t tRCD = 11;
    /// CAS latency: RD to first data (DRAM cycles).
    uint32_t tCL = 11;
    /// CAS write latency: WR to first data (DRAM cycles).
    uint32_t tCWL = 8;
    /// PRE to ACT delay, same bank (DRAM cycles).
    uint32_t tRP = 11;
    /// ACT to PRE delay, same bank (DRAM cycles).
    uint32_t tRAS = 28;
    /// Column command to column command, same channel (DRAM cycles).
    uint32_t tCCD = 4;
    /// ACT to ACT, different banks of one rank (DRAM cycles).
    uint32_t tRRD = 5;
    /// RD to PRE, same bank (DRAM cycles).
    uint32_t tRTP = 6;
    /// Write recovery: end of write data to PRE, same bank (DRAM cycles).
    uint32_t tWR = 12;
    /// Requests one channel's controller holds (queued, in service or awaiting return).
    uint32_t queue_depth = 32;
    /// Scheduling policy of every DDR channel.
    DramScheduler scheduler = DramScheduler::Fcfs;
    /// Row-buffer policy of every DDR bank.
    DramRowPolicy row_policy = DramRowPolicy::Open;
    /// Simple model: time from the start of a request's transfer to its response, beside the
    /// transfer itself (ns).
    double latency_ns = 50.0;
    /// Simple model: bandwidth of one channel (GB/s, 1 GB = 1e9 bytes).
    double bandwidth_gbps = 12.8;

    /// Bytes one burst moves.
    uint32_t burstBytes() const { return bus_bytes * burst_length; }
    /// DRAM clocks one burst occupies the data bus.
    uint32_t burstCycles() const { return burst_length / 2; }
    /// Clock period in picoseconds (rounded to the nearest ps).
    uint64_t periodPs() const { return uint64_t(1.0e6 / clock_mhz + 0.5); }

    /// Declare every field of `c` as "<prefix>.<field>" to `reg` (see the field comments for
    /// meaning); the fields receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix, DramConfig& c);
    /// The cross-key checks (interleave_bytes against one burst and row_bytes; the registry
    /// checks each key's range and powers of two): throws rtl::ConfigError naming the keys
    /// under `prefix`.
    void validate(const std::string& prefix = "dram") const;
};

}  // namespace rtsim::mem
