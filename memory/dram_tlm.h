// The DRAM as a transaction-level target for the tlm fidelity mode (sim/fidelity/tlm/tlm_model.h): each
// request is answered at once with the chip time of its response, computed from resource
// occupancy instead of a clocked controller. Same address map (memory/dram_address_map.h) and
// timing fields as memory/dram_ddr.h and memory/dram_simple.h.
//
// DDR (per request, in DRAM cycles, A = arrival): a bank serves its requests in the order they
// are made (the tlm event order: arrival order up to the few cycles a request is booked ahead).
//   row hit:      RD at max(A, bank free)
//   row closed:   ACT at max(A, bank free, PRE + tRP), RD at ACT + tRCD
//   row conflict: PRE at max(A, bank free, ACT + tRAS, RD + tRTP, write data end + tWR),
//                 ACT at PRE + tRP, RD at ACT + tRCD
// with every ACT booked for tRRD on its rank's activate calendar (ACT >= previous + tRRD), every
// column command for tCCD on its channel's column calendar, and the burst's data (tCL after RD,
// tCWL after WR) for BL/2 cycles on the channel's data bus calendar; the response is at the end
// of the last burst. The closed-row policy precharges right after each access. The queue: a
// request holds one of its channel's queue_depth entries from its arrival to its response (as
// the clocked models hold a slot), so a request arriving while all are held waits for the
// earliest to free (`waited` says how long, so that an in-order requester can hold its next
// request as long). Not modelled: FR-FCFS reordering (row hits are not served ahead of older
// requests), refresh, read/write turnaround (as in dram_ddr.h) — the tlm mode's documented
// simplifications.
// Simple: each channel's bus is a calendar; a request holds it size / bandwidth and is answered
// latency_ns after its transfer.
#pragma once

#include <cstdint>
#include <vector>

#include "memory/dram_address_map.h"
#include "memory/dram_config.h"
#include "rtl_model/occupancy.h"

namespace rtsim::mem {

/// Counters of the transaction-level DRAM.
struct DramTlmStats {
    uint64_t reads = 0;          ///< read requests
    uint64_t writes = 0;         ///< write requests
    uint64_t row_hits = 0;       ///< DDR: requests to the open row
    uint64_t row_misses = 0;     ///< DDR: requests to a precharged bank
    uint64_t row_conflicts = 0;  ///< DDR: requests to a bank with another row open
    double read_latency = 0;     ///< summed arrival-to-response of reads (chip cycles)
};

class DramTlm {
public:
    /// A DRAM of `cfg` (validated by the caller) behind a chip clocked at chip_mhz.
    DramTlm(const DramConfig& cfg, double chip_mhz);

    /// A request of `size` bytes at `addr` (within one interleave block) pushed towards the
    /// DRAM at chip time `t` (first seen at the DRAM edge strictly after t); returns the chip
    /// time the DRAM pushes its response (read data, write acknowledgement); `waited` (if
    /// given): the chip cycles it waited for an entry of its channel's queue.
    double access(uint64_t addr, uint32_t size, bool write, double t, double* waited = nullptr);

    /// Data bus cycles booked per channel, in chip cycles.
    std::vector<double> busBusyChipCycles() const;
    const DramTlmStats& stats() const { return stats_; }
    /// Drop bookings that end before chip time t (no request arrives before t afterwards).
    void forget(double t);

private:
    struct Bank {
        int64_t open_row = -1;  ///< the open row, -1 when precharged
        double free = 0;        ///< earliest command for the next request (in order)
        double act_ok = 0;      ///< earliest ACT (after PRE + tRP)
        double pre_ok = 0;      ///< earliest PRE (tRAS, tRTP, tWR)
    };
    double toDram(double chip) const { return chip * dram_per_chip_; }
    double toChip(double dram) const { return dram / dram_per_chip_; }
    double ddr(const DramLocation& loc, uint64_t addr, uint32_t size, bool write, double a);

    DramConfig cfg_;
    DramAddressMap map_;
    double dram_per_chip_ = 1;                  ///< DRAM cycles per chip cycle
    std::vector<Bank> banks_;                   ///< channel, rank, bank
    std::vector<tlm::Calendar> activates_;      ///< per channel and rank: tRRD spacing
    std::vector<tlm::Calendar> columns_;        ///< per channel: tCCD spacing
    std::vector<tlm::Calendar> bus_;            ///< per channel: data bursts
    std::vector<tlm::Slots> queue_;             ///< per channel: queue_depth request entries
    DramTlmStats stats_;
};

}  // namespace rtsim::mem
