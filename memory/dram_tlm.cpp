// The transaction-level DRAM (contract in dram_tlm.h).
#include "memory/dram_tlm.h"

#include <algorithm>
#include <cmath>

namespace rtsim::mem {

DramTlm::DramTlm(const DramConfig& cfg, double chip_mhz)
    : cfg_(cfg), map_(cfg), dram_per_chip_(cfg.clock_mhz / chip_mhz) {
    banks_.resize(size_t(cfg.channels) * cfg.ranks * cfg.banks);
    activates_.resize(size_t(cfg.channels) * cfg.ranks);
    columns_.resize(cfg.channels);
    bus_.resize(cfg.channels);
    queue_.assign(cfg.channels, tlm::Slots(cfg.queue_depth));
}

double DramTlm::ddr(const DramLocation& loc, uint64_t addr, uint32_t size, bool write, double a) {
    Bank& b = banks_[(size_t(loc.channel) * cfg_.ranks + loc.rank) * cfg_.banks + loc.bank];
    tlm::Calendar& acts = activates_[size_t(loc.channel) * cfg_.ranks + loc.rank];
    const double start = std::max(a, b.free);
    double col = start;
    const int64_t row = int64_t(loc.row);
    if (b.open_row == row) {
        ++stats_.row_hits;
    } else {
        double act;
        if (b.open_row < 0) {
            ++stats_.row_misses;
            act = std::max(start, b.act_ok);
        } else {
            ++stats_.row_conflicts;
            act = std::max(start, b.pre_ok) + cfg_.tRP;
        }
        act = acts.reserve(act, cfg_.tRRD);
        b.pre_ok = act + cfg_.tRAS;
        b.open_row = row;
        col = act + cfg_.tRCD;
    }
    // One column command and one burst per burst-sized aligned piece.
    const uint64_t bb = cfg_.burstBytes();
    const uint64_t first = addr / bb, last = (addr + std::max<uint32_t>(size, 1) - 1) / bb;
    double end = col;
    for (uint64_t k = first; k <= last; ++k) {
        col = columns_[loc.channel].reserve(col, cfg_.tCCD);
        const double data =
            bus_[loc.channel].reserve(col + (write ? cfg_.tCWL : cfg_.tCL), cfg_.burstCycles());
        // The command moves with its data when the bus pushes the burst back.
        col = std::max(col, data - (write ? cfg_.tCWL : cfg_.tCL));
        end = data + cfg_.burstCycles();
        b.pre_ok = std::max(b.pre_ok, write ? end + cfg_.tWR : col + cfg_.tRTP);
        col += cfg_.tCCD;
    }
    b.free = col - cfg_.tCCD + 1;
    if (cfg_.row_policy == DramRowPolicy::Closed) {
        b.act_ok = b.pre_ok + cfg_.tRP;
        b.open_row = -1;
    }
    return end;
}

double DramTlm::access(uint64_t addr, uint32_t size, bool write, double t, double* waited) {
    ++(write ? stats_.writes : stats_.reads);
    const DramLocation loc = map_.decode(addr);
    // Commands issue on DRAM clock edges: the first edge strictly after the request was
    // pushed into the crossing at chip time t (memory/memory_interface.h).
    // It enters the queue then, or when an entry frees if all are held.
    tlm::Slots& queue = queue_[loc.channel];
    const double edge = std::floor(toDram(t) + 1e-9) + 1;
    const double a = queue.acquire(edge);
    if (waited) *waited = toChip(a - edge);
    double done;
    if (cfg_.model == DramModel::Simple) {
        const double bytes_per_cycle = cfg_.bandwidth_gbps * 1000.0 / cfg_.clock_mhz;
        const double transfer = double(size) / bytes_per_cycle;
        const double start = bus_[loc.channel].reserve(a, transfer);
        done = std::ceil(start + transfer + cfg_.latency_ns * cfg_.clock_mhz / 1000.0 - 1e-6);
    } else {
        done = ddr(loc, addr, size, write, a);
    }
    queue.release(done);  // held until the response
    const double back = toChip(done);
    if (!write) stats_.read_latency += back - t;
    return back;
}

std::vector<double> DramTlm::busBusyChipCycles() const {
    std::vector<double> v;
    for (const tlm::Calendar& c : bus_) v.push_back(toChip(c.busy()));
    return v;
}

void DramTlm::forget(double t) {
    const double d = std::floor(toDram(t)) - 64;  // margin: bookings just behind the arrival
    for (tlm::Calendar& c : activates_) c.forget(d);
    for (tlm::Calendar& c : columns_) c.forget(d);
    for (tlm::Calendar& c : bus_) c.forget(d);
}

}  // namespace rtsim::mem
