#include "memory/dram_ddr.h"

#include <algorithm>
#include <stdexcept>

namespace rtsim::mem {

namespace {
bool overlaps(const rtl::MemRequest& a, const rtl::MemRequest& b) {
    return a.addr < b.addr + b.size && b.addr < a.addr + a.size;
}
}  // namespace

DramDdr::DramDdr(const sc_core::sc_module_name& name, const DramConfig& cfg, MemoryBackdoor& memory,
                 DramPorts& ports)
    : Dram(name), cfg_(cfg), map_(cfg), memory_(memory), ports_(ports) {
    cfg_.validate();
    if (ports.channels() != cfg_.channels)
        throw std::invalid_argument(std::string(this->name()) + ": " +
                                    std::to_string(ports.channels()) + " port pairs for " +
                                    std::to_string(cfg_.channels) + " DRAM channels");
    channels_.resize(cfg_.channels);
    for (ChannelState& ch : channels_) {
        ch.banks.resize(size_t(cfg_.ranks) * cfg_.banks);
        ch.next_act_rank.assign(cfg_.ranks, 0);
        ch.bank_pending.resize(ch.banks.size());
        ch.bank_head.assign(ch.banks.size(), UINT64_MAX);
        ch.bank_head_slot.assign(ch.banks.size(), 0);
        ch.slots.resize(cfg_.queue_depth);
        for (uint32_t k = cfg_.queue_depth; k > 0; --k) ch.free_slots.push_back(k - 1);
        ch.queue.reserve(cfg_.queue_depth);
        ch.completed.reserve(cfg_.queue_depth);
    }
    eligible_.reserve(cfg_.queue_depth);
    perCycle(&cycle_);
    for (ChannelState& ch : channels_) perCycle(&ch.stats.queue_occupancy_sum);
    SC_METHOD(tick);
    sensitive << dram_clk.pos();
    dont_initialize();
}

void DramDdr::tick() {
    acted_ = false;
    for (uint32_t c = 0; c < cfg_.channels; ++c) {
        accept(c);
        respond(c);
        schedule(c);
        channels_[c].stats.queue_occupancy_sum += channels_[c].queue.size();
    }
    ++cycle_;
}

void DramDdr::accept(uint32_t c) {
    ChannelState& ch = channels_[c];
    rtl::Channel<rtl::MemRequest>& in = *ports_.requests[c];
    if (!in.canPop() || ch.queue.size() >= cfg_.queue_depth) return;
    rtl::MemRequest req = in.pop();
    if (req.size == 0 || req.size > rtl::kMaxLineBytes || !map_.withinBlock(req.addr, req.size) ||
        map_.channelOf(req.addr) != c)
        throw std::logic_error(std::string(name()) + ": request of " + std::to_string(req.size) +
                               " bytes at " + std::to_string(req.addr) + " on channel " +
                               std::to_string(c) + " does not fit one interleave block of it");
    DramLocation loc = map_.decode(req.addr);
    const uint32_t slot = ch.free_slots.back();
    Request& r = ch.slots[slot];
    r = Request{};
    r.req = req;
    r.seq = next_seq_++;
    r.rank = loc.rank;
    r.bank = loc.rank * cfg_.banks + loc.bank;
    r.row = loc.row;
    uint64_t bb = cfg_.burstBytes();
    uint64_t first = req.addr & ~(bb - 1);
    uint64_t last = (req.addr + req.size - 1) & ~(bb - 1);
    r.bursts_left = uint32_t((last - first) / bb + 1);
    r.next_burst_addr = first;
    r.resp.addr = req.addr;
    r.resp.size = req.size;
    r.resp.tag = req.tag;
    r.resp.source = req.source;
    r.resp.write = req.write;
    for (const uint32_t k : ch.queue) {
        const Request& o = ch.slots[k];
        if (!o.performed && overlaps(o.req, r.req)) ++r.blockers;
    }
    std::deque<ChannelState::Pending>& pending = ch.bank_pending[r.bank];
    pending.push_back({r.seq, slot});
    ch.bank_head[r.bank] = pending.front().seq;
    ch.bank_head_slot[r.bank] = pending.front().slot;
    ch.free_slots.pop_back();
    ch.queue.push_back(slot);
}

void DramDdr::respond(uint32_t c) {
    ChannelState& ch = channels_[c];
    rtl::Channel<rtl::MemResponse>& out = *ports_.responses[c];
    if (ch.completed.empty() || cycle_ < ch.next_done || !out.canPush()) return;
    // The earliest data end among the complete requests (the oldest of equal ones: the first
    // in queue order), and the next one after it (next_done: no answer is due before it).
    const Request* best = nullptr;
    size_t best_at = 0;
    uint64_t second = UINT64_MAX;
    for (size_t i = 0; i < ch.completed.size(); ++i) {
        const Request& q = ch.slots[ch.completed[i]];
        if (!best || q.done < best->done || (q.done == best->done && q.seq < best->seq)) {
            if (best) second = best->done;
            best = &q;
            best_at = i;
        } else {
            second = std::min(second, q.done);
        }
    }
    if (!best || best->done > cycle_) {
        ch.next_done = best ? best->done : UINT64_MAX;
        return;
    }
    ch.next_done = second;
    const Request& r = *best;
    out.push(r.resp);
    if (r.req.write) {
        ++ch.stats.writes;
        ch.stats.bytes_written += r.req.size;
    } else {
        ++ch.stats.reads;
        ch.stats.bytes_read += r.req.size;
    }
    const uint32_t slot = ch.completed[best_at];
    ch.free_slots.push_back(slot);
    ch.queue.erase(std::find(ch.queue.begin(), ch.queue.end(), slot));
    ch.completed.erase(ch.completed.begin() + std::ptrdiff_t(best_at));
}

bool DramDdr::rowWanted(const ChannelState& ch, uint32_t bank, uint64_t row) const {
    for (const uint32_t k : ch.queue) {
        const Request& r = ch.slots[k];
        if (r.bursts_left != 0 && r.bank == bank && r.row == row) return true;
    }
    return false;
}

bool DramDdr::colReady(const ChannelState& ch, const Request& r) const {
    const Bank& b = ch.banks[r.bank];
    if (!b.open || b.row != r.row) return false;
    uint64_t lat = r.req.write ? cfg_.tCWL : cfg_.tCL;
    return cycle_ >= b.next_col && cycle_ >= ch.next_col_cmd && cycle_ + lat >= ch.data_bus_free;
}

void DramDdr::issueCol(ChannelState& ch, Request& r) {
    Bank& b = ch.banks[r.bank];
    bool write = r.req.write;
    uint64_t start = cycle_ + (write ? cfg_.tCWL : cfg_.tCL);
    uint64_t end = start + cfg_.burstCycles();
    acted_ = true;
    ch.data_bus_free = end;
    ch.next_col_cmd = cycle_ + cfg_.tCCD;
    b.next_pre = std::max(b.next_pre, write ? end + cfg_.tWR : cycle_ + cfg_.tRTP);
    ch.stats.data_bus_busy_cycles += cfg_.burstCycles();
    if (write)
        ++ch.stats.write_bursts;
    else
        ++ch.stats.read_bursts;
    if (!r.served) {
        r.served = true;
        ++ch.stats.row_hits;
    }
    if (!r.performed) {
        r.performed = true;
        for (const uint32_t k : ch.queue) {
            Request& y = ch.slots[k];
            if (y.seq > r.seq && overlaps(r.req, y.req)) --y.blockers;
        }
        if (write)
            memory_.write(r.req.addr, r.req.size, r.req.data.data());
        else
            memory_.read(r.req.addr, r.req.size, r.resp.data.data());
    }
    r.next_burst_addr += cfg_.burstBytes();
    if (--r.bursts_left == 0) {
        r.done = end;
        ch.next_done = std::min(ch.next_done, end);
        std::deque<ChannelState::Pending>& pending = ch.bank_pending[r.bank];
        auto at = std::find_if(pending.begin(), pending.end(),
                               [&](const ChannelState::Pending& e) { return e.seq == r.seq; });
        ch.completed.push_back(at->slot);
        pending.erase(at);
        ch.bank_head[r.bank] = pending.empty() ? UINT64_MAX : pending.front().seq;
        if (!pending.empty()) ch.bank_head_slot[r.bank] = pending.front().slot;
    }
}

void DramDdr::issueAct(ChannelState& ch, Request& r) {
    Bank& b = ch.banks[r.bank];
    acted_ = true;
    b.open = true;
    b.row = r.row;
    b.next_col = cycle_ + cfg_.tRCD;
    b.next_pre = std::max(b.next_pre, cycle_ + cfg_.tRAS);
    ch.next_act_rank[r.rank] = cycle_ + cfg_.tRRD;
    ++ch.stats.activates;
    if (!r.served) {
        r.served = true;
        ++ch.stats.row_misses;
    }
}

void DramDdr::issuePre(ChannelState& ch, uint32_t bank) {
    Bank& b = ch.banks[bank];
    acted_ = true;
    b.open = false;
    b.next_act = cycle_ + cfg_.tRP;
    ++ch.stats.precharges;
}

void DramDdr::findEligible(const ChannelState& ch) {
    // A request may be served if it has bursts left, waits for no older request to the same
    // bytes and, under FCFS, is its bank's oldest one with bursts left.
    eligible_.clear();
    if (cfg_.scheduler == DramScheduler::Fcfs) {
        // Only the banks' heads can be: at most one a bank, put in arrival order.
        for (size_t b = 0; b < ch.bank_head.size(); ++b) {
            const Eligible e{ch.bank_head[b], ch.bank_head_slot[b]};
            if (e.seq == UINT64_MAX || ch.slots[e.slot].blockers != 0) continue;
            size_t at = eligible_.size();
            eligible_.push_back(e);
            for (; at > 0 && eligible_[at - 1].seq > e.seq; --at) eligible_[at] = eligible_[at - 1];
            eligible_[at] = e;
        }
        return;
    }
    for (const uint32_t k : ch.queue) {
        const Request& r = ch.slots[k];
        if (r.bursts_left != 0 && r.blockers == 0) eligible_.push_back({r.seq, k});
    }
}

void DramDdr::schedule(uint32_t c) {
    ChannelState& ch = channels_[c];
    const bool fcfs = cfg_.scheduler == DramScheduler::Fcfs;
    // One pass over the eligible requests, oldest first, finds both what rule 1 issues (the
    // oldest eligible request whose column command can issue now) and what rule 2 would (the
    // oldest eligible request whose ACT or PRE can issue now); rule 1 wins. No column command
    // can issue while the channel's tCCD or its data bus forbids every request's.
    const bool col_possible =
        cycle_ >= ch.next_col_cmd &&
        cycle_ + std::max(cfg_.tCL, cfg_.tCWL) >= ch.data_bus_free;
    Request* act_pre = nullptr;
    findEligible(ch);
    for (const Eligible& e : eligible_) {
        Request& r = ch.slots[e.slot];
        if (col_possible && colReady(ch, r)) {
            issueCol(ch, r);
            return;
        }
        if (act_pre) continue;
        const Bank& b = ch.banks[r.bank];
        if (!b.open) {
            if (cycle_ >= b.next_act && cycle_ >= ch.next_act_rank[r.rank]) act_pre = &r;
        } else if (b.row != r.row && cycle_ >= b.next_pre) {
            if (fcfs || !rowWanted(ch, r.bank, b.row)) act_pre = &r;
        }
        if (act_pre && !col_possible) break;  // nothing later can take rule 1's place
    }
    // 2. The ACT or PRE the oldest eligible request needs, if it can issue now.
    if (act_pre) {
        Request& r = *act_pre;
        if (!ch.banks[r.bank].open) {
            issueAct(ch, r);
        } else {
            issuePre(ch, r.bank);
            if (!r.served) {
                r.served = true;
                ++ch.stats.row_conflicts;
            }
        }
        return;
    }
    // 3. Closed-row policy: precharge a bank whose open row nobody queued wants.
    if (cfg_.row_policy == DramRowPolicy::Closed) {
        for (uint32_t k = 0; k < ch.banks.size(); ++k) {
            const Bank& b = ch.banks[k];
            if (b.open && cycle_ >= b.next_pre && !rowWanted(ch, k, b.row)) {
                issuePre(ch, k);
                return;
            }
        }
    }
}

uint64_t DramDdr::quietCycles() const {
    // Requests taken and responses pushed are channel operations; commands are the other
    // changes. Every other condition is "cycle_ >= a timing threshold" (a bank's next ACT,
    // column command or PRE, a rank's tRRD, the channel's tCCD and data bus, a request's data
    // end): after an edge that issued nothing, the next edges repeat it until the first
    // threshold still ahead.
    if (acted_) return 0;
    rtl::NextFlip flip(cycle_);
    auto minus = [](uint64_t a, uint64_t b) { return a > b ? a - b : 0; };
    for (const ChannelState& ch : channels_) {
        if (ch.queue.empty() && cfg_.row_policy != DramRowPolicy::Closed) continue;
        for (const Bank& b : ch.banks) {
            flip.at(b.next_act);
            flip.at(b.next_col);
            flip.at(b.next_pre);
        }
        for (uint64_t t : ch.next_act_rank) flip.at(t);
        flip.at(ch.next_col_cmd);
        flip.at(minus(ch.data_bus_free, cfg_.tCL));   // cycle_ + tCL >= data_bus_free
        flip.at(minus(ch.data_bus_free, cfg_.tCWL));  // cycle_ + tCWL >= data_bus_free
        // A complete request is answered once its done <= cycle_.
        for (const uint32_t k : ch.completed) flip.at(ch.slots[k].done);
    }
    return flip.quietCycles();
}

void registerDdrStats(rtl::StatsRegistry& stats, const std::string& prefix, const DramConfig& cfg,
                      const uint64_t* cycles, const std::vector<const DdrChannelStats*>& channels) {
    stats.addCounter(prefix + ".cycles", cycles, "cycles", "DRAM clock cycles simulated");
    double period_ns = 1000.0 / cfg.clock_mhz;
    for (uint32_t c = 0; c < uint32_t(channels.size()); ++c) {
        const DdrChannelStats& s = *channels[c];
        std::string p = prefix + ".channel" + std::to_string(c) + ".";
        const uint64_t* cyc = cycles;
        registerTrafficStats(stats, p, s, cyc, period_ns);
        stats.addCounter(p + "row_hits", &s.row_hits, "requests",
                         "requests served from an open row");
        stats.addCounter(p + "row_misses", &s.row_misses, "requests",
                         "requests that found their bank precharged (ACT needed)");
        stats.addCounter(p + "row_conflicts", &s.row_conflicts, "requests",
                         "requests that found another row open (PRE and ACT needed)");
        stats.addCounter(p + "activates", &s.activates, "commands", "ACT commands issued");
        stats.addCounter(p + "precharges", &s.precharges, "commands", "PRE commands issued");
        stats.addCounter(p + "read_bursts", &s.read_bursts, "commands", "RD commands issued");
        stats.addCounter(p + "write_bursts", &s.write_bursts, "commands", "WR commands issued");
        stats.addCounter(p + "data_bus_busy_cycles", &s.data_bus_busy_cycles, "cycles",
                         "DRAM cycles the data bus carried a burst");
        stats.addFormula(
            p + "row_hit_rate",
            [&s]() {
                uint64_t n = s.row_hits + s.row_misses + s.row_conflicts;
                return n ? double(s.row_hits) / double(n) : 0.0;
            },
            "ratio", "row_hits / (row_hits + row_misses + row_conflicts)");
        stats.addFormula(
            p + "data_bus_utilisation",
            [&s, cyc]() { return *cyc ? double(s.data_bus_busy_cycles) / double(*cyc) : 0.0; },
            "ratio", "data_bus_busy_cycles / cycles");
    }
}

void DramDdr::registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const {
    std::vector<const DdrChannelStats*> channels;
    for (const ChannelState& c : channels_) channels.push_back(&c.stats);
    registerDdrStats(stats, prefix, cfg_, &cycle_, channels);
}

}  // namespace rtsim::mem
