// The list unit's clocked behaviour (see the contract in list_unit.h).
#include "traversal_unit/list_unit.h"
#include "traversal_unit/traversal_timing.h"

#include <cstring>
#include <stdexcept>

#include "rtl_model/stats.h"

namespace rtsim::tu {

ListUnit::ListUnit(sc_core::sc_module_name name, const ListUnitConfig& cfg)
    : sc_core::sc_module(name), clk("clk"), cfg_(cfg) {
    cfg_.validate(std::string(basename()));
    slots_.resize(cfg_.requests_in_flight);
    rtl::perCycleActivity(*this, stats_);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

void ListUnit::bind(rtl::Channel<rtl::LeafRequest>& leaves,
                    rtl::Channel<rtl::IntersectionJob>& jobs,
                    rtl::Channel<rtl::MemRequest>& mem_req,
                    rtl::Channel<rtl::MemResponse>& mem_resp) {
    leaf_in = &leaves;
    job_out = &jobs;
    mem_req_out = &mem_req;
    mem_resp_in = &mem_resp;
}

void ListUnit::tick() {
    if (!leaf_in || !job_out || !mem_req_out || !mem_resp_in)
        throw std::logic_error(std::string(name()) + ": channels not bound");
    ++stats_.cycles;
    takeResponses();
    emit();
    accept();
    sendRequests();
}

void ListUnit::takeResponses() {
    while (mem_resp_in->canPop()) {
        rtl::MemResponse r = mem_resp_in->pop();
        uint32_t slot = r.tag % 64, piece = r.tag / 64;
        if (slot >= slots_.size() || !slots_[slot].used || piece >= slots_[slot].sent ||
            slots_[slot].arrived[piece])
            throw std::logic_error(std::string(name()) + ": response with unknown tag " +
                                   std::to_string(r.tag));
        Slot& s = slots_[slot];
        const rtl::LineAccess& a = s.pieces[piece];
        if (r.write || r.addr != a.addr || r.size != a.size)
            throw std::logic_error(std::string(name()) + ": response does not match its request");
        std::memcpy(s.bytes.data() + a.offset, r.data.data(), a.size);
        s.arrived[piece] = 1;
    }
}

void ListUnit::emit() {
    if (order_.empty()) {
        ++stats_.idle_cycles;
        return;
    }
    uint32_t pushed = 0;
    bool blocked_by_output = false;
    while (pushed < jobsPerCycle(cfg_) && !order_.empty()) {
        Slot& s = slots_[order_.front()];
        uint32_t piece = (s.first_offset + 4 * s.emitted) / cfg_.line_bytes;
        if (!s.arrived[piece]) break;
        if (!job_out->canPush()) {
            blocked_by_output = true;
            break;
        }
        rtl::IntersectionJob j;
        j.thread = s.leaf.thread;
        j.lane_mask = s.leaf.lane_mask;
        j.tag = s.leaf.tag;
        j.record_base = s.leaf.record_base;
        j.id_base = s.leaf.id_base;
        std::memcpy(&j.tri_id, s.bytes.data() + 4 * size_t(s.emitted), 4);
        job_out->push(j);
        ++pushed;
        ++stats_.ids;
        if (++s.emitted == s.leaf.count) {
            s = Slot{};
            order_.pop_front();
        }
    }
    if (pushed > 0)
        ++stats_.busy_cycles;
    else if (blocked_by_output)
        ++stats_.stall_output_cycles;
    else
        ++stats_.stall_memory_cycles;
}

void ListUnit::accept() {
    if (!leaf_in->canPop()) return;
    int free_slot = -1;
    for (size_t i = 0; i < slots_.size(); ++i)
        if (!slots_[i].used) {
            free_slot = int(i);
            break;
        }
    if (free_slot < 0) {
        ++stats_.slots_full_cycles;
        return;
    }
    const rtl::LeafRequest& leaf = leaf_in->front();
    if (leaf.count == 0)
        throw std::logic_error(std::string(name()) + ": leaf request with no triangles");
    uint64_t addr = cfg_.lists_base + 4 * uint64_t(leaf.first);
    uint64_t bytes = 4 * uint64_t(leaf.count);
    uint64_t max_pieces = bytes / cfg_.line_bytes + 2;
    if (bytes > UINT32_MAX || max_pieces > kMaxPieces)
        throw std::logic_error(std::string(name()) + ": leaf list too long");
    Slot& s = slots_[size_t(free_slot)];
    s = Slot{};
    s.used = true;
    s.leaf = leaf_in->pop();
    s.pieces.resize(size_t(max_pieces));
    int n = rtl::splitIntoLineAccesses(addr, uint32_t(bytes), cfg_.line_bytes, s.pieces.data(),
                                       int(max_pieces));
    s.pieces.resize(size_t(n));
    s.arrived.assign(size_t(n), 0);
    s.bytes.assign(size_t(bytes), 0);
    s.first_offset = uint32_t(addr & (cfg_.line_bytes - 1));
    order_.push_back(free_slot);
    ++stats_.leaf_requests;
}

void ListUnit::sendRequests() {
    for (int slot : order_) {
        Slot& s = slots_[size_t(slot)];
        while (s.sent < s.pieces.size()) {
            if (!mem_req_out->canPush()) {
                ++stats_.request_full_cycles;
                return;
            }
            const rtl::LineAccess& a = s.pieces[s.sent];
            rtl::MemRequest q;
            q.addr = a.addr;
            q.size = a.size;
            q.tag = uint32_t(slot) + 64 * s.sent;
            mem_req_out->push(q);
            ++s.sent;
            ++stats_.line_requests;
            stats_.list_bytes_requested += a.size;
        }
    }
}

uint64_t ListUnit::quietCycles() const {
    // Every change of state comes with a channel operation (responses and leaves taken, jobs
    // and requests pushed), and no condition depends on the cycle number.
    return rtl::Clocked::kForever;
}

void ListUnit::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    registerListUnitStats(reg, prefix, stats_);
}

}  // namespace rtsim::tu
