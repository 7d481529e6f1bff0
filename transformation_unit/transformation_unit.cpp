// The transformation unit's clocked behaviour (see the contract in transformation_unit.h).
#include "transformation_unit/transformation_unit.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "datapath/affine_transform.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"

namespace rtsim::xu {

TransformationUnit::TransformationUnit(sc_core::sc_module_name name,
                                       const TransformationUnitConfig& cfg,
                                       rtl::SharedIssue* shared)
    : sc_core::sc_module(name),
      clk("clk"),
      cfg_(rtl::validated(cfg, std::string(basename()))),
      shared_(cfg.shared ? shared : nullptr),
      slots_(cfg_.jobs_in_flight) {
    if (cfg_.shared && !shared)
        throw std::invalid_argument(std::string(this->name()) +
                                    ": a shared unit needs the intersection unit's issue stage");
    rtl::perCycleActivity(*this, stats_);
    perCycle(&cycle_);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

bool TransformationUnit::idle() const {
    if (!pipe_.empty()) return false;
    for (const Slot& s : slots_)
        if (s.used) return false;
    return true;
}

void TransformationUnit::tick() {
    checkBound(name());
    ++stats_.cycles;
    beat_ = false;
    acted_ = false;
    output_blocked_ = false;
    takeResponses();
    issue();
    output();
    accept();
    sendRequests();
    // Shared: the next cycle's beat is claimed from the IU now (it reads the claim then).
    if (shared_ && nextBeat(cycle_ + 1) >= 0) shared_->claim(cycle_ + 1);
    account();
    ++cycle_;
}

void TransformationUnit::request(uint32_t slot, uint32_t piece, uint64_t addr, uint32_t size) {
    rtl::MemRequest q;
    q.addr = addr;
    q.size = size;
    q.tag = cfg_.tag_base + slot * kTags + piece;
    requests_.push_back(q);
}

void TransformationUnit::takeResponses() {
    while (mem_resp_in->canPop()) {
        const rtl::MemResponse r = mem_resp_in->pop();
        const uint32_t tag = r.tag - cfg_.tag_base;
        const uint32_t slot = tag / kTags, piece = tag % kTags;
        if (r.tag < cfg_.tag_base || slot >= slots_.size() || !slots_[slot].used)
            throw std::logic_error(std::string(name()) + ": response with unknown tag " +
                                   std::to_string(r.tag));
        Slot& s = slots_[slot];
        if (piece == kIdPiece) {
            if (s.have_id || r.size != 4 ||
                r.addr != cfg_.top_lists_base + 4 * uint64_t(s.job.list_index))
                throw std::logic_error(std::string(name()) + ": list entry does not match");
            std::memcpy(&s.instance, r.data.data(), 4);
            if (s.instance >= cfg_.instance_count)
                throw std::logic_error(std::string(name()) + ": instance " +
                                       std::to_string(s.instance) + " beyond the table");
            s.have_id = true;
            const uint64_t addr =
                cfg_.instances_base + sizeof(InstanceRecord) * uint64_t(s.instance);
            s.pieces = rtl::splitIntoLineAccesses(addr, uint32_t(sizeof(InstanceRecord)),
                                                  cfg_.line_bytes, s.piece, kRecordPieces);
            for (int k = 0; k < s.pieces; ++k)
                request(slot, uint32_t(k), s.piece[k].addr, s.piece[k].size);
            continue;
        }
        if (!s.have_id || int(piece) >= s.pieces || r.addr != s.piece[piece].addr ||
            r.size != s.piece[piece].size)
            throw std::logic_error(std::string(name()) + ": record piece does not match");
        std::memcpy(s.bytes + s.piece[piece].offset, r.data.data(), r.size);
        if (++s.arrived == s.pieces) {
            s.complete = true;
            s.complete_cycle = cycle_;
            std::memcpy(&s.result.record, s.bytes, sizeof(InstanceRecord));
            s.result.instance = s.instance;
            complete_order_.push_back(int(slot));
        }
    }
}

int TransformationUnit::nextBeat(uint64_t cycle) const {
    if (complete_order_.empty()) return -1;
    const int slot = complete_order_.front();
    return slots_[size_t(slot)].complete_cycle < cycle ? slot : -1;
}

void TransformationUnit::issue() {
    const int slot = nextBeat(cycle_);
    if (slot < 0) return;
    if (shared_ && !shared_->claimed(cycle_))
        throw std::logic_error(std::string(name()) + ": a beat without its claimed cycle");
    Slot& s = slots_[size_t(slot)];
    const InstanceRecord& rec = s.result.record;
    const bool identity = (rec.flags & kInstanceIdentity) != 0;
    for (uint32_t k = 0; k < cfg_.lanes && s.remaining; ++k) {
        const int l = __builtin_ctzll(s.remaining);
        s.remaining &= s.remaining - 1;
        s.result.rays[size_t(l)] = transformRay(rec.to_object, identity, s.job.rays[size_t(l)]);
        ++stats_.transforms;
        if (identity) ++stats_.identity_transforms;
    }
    ++stats_.beats;
    beat_ = true;
    acted_ = true;
    if (s.remaining) return;
    pipe_.push_back({cycle_ + cfg_.latency - 1, s.result});
    complete_order_.pop_front();
    s.used = false;  // (accept() resets the whole slot when it takes the next job)
}

void TransformationUnit::output() {
    if (pipe_.empty() || pipe_.front().push_cycle > cycle_) return;
    if (!result_out->canPush()) {
        output_blocked_ = true;
        return;
    }
    result_out->push(pipe_.front().result);
    pipe_.pop_front();
    ++stats_.results;
    acted_ = true;
}

void TransformationUnit::accept() {
    if (!job_in->canPop()) return;
    auto free_slot =
        std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return !s.used; });
    if (free_slot == slots_.end()) {
        ++stats_.slots_full_cycles;
        return;
    }
    Slot& s = *free_slot;
    s = Slot{};
    s.used = true;
    s.job = job_in->pop();
    s.remaining = s.job.lane_mask;
    s.result.thread = s.job.thread;
    s.result.lane_mask = s.job.lane_mask;
    const uint32_t slot = uint32_t(free_slot - slots_.begin());
    request(slot, kIdPiece, cfg_.top_lists_base + 4 * uint64_t(s.job.list_index), 4);
    ++stats_.jobs;
}

void TransformationUnit::sendRequests() {
    while (!requests_.empty()) {
        if (!mem_req_out->canPush()) {
            ++stats_.request_full_cycles;
            return;
        }
        const rtl::MemRequest& q = requests_.front();
        ++stats_.record_requests;
        stats_.record_bytes_requested += q.size;
        mem_req_out->push(q);
        requests_.pop_front();
    }
}

void TransformationUnit::account() {
    const bool in_flight = !pipe_.empty() && pipe_.front().push_cycle > cycle_;
    stats_.countCycle(beat_ || in_flight, output_blocked_, [this] { return !idle(); });
}

uint64_t TransformationUnit::quietCycles() const {
    // Beats and result pushes are the changes that are not channel operations waking the
    // unit; otherwise it waits for a known cycle: a complete job's first beat, or the oldest
    // result's push cycle (unless that result met a full result_out: then it waits for room).
    if (acted_) return 0;
    rtl::NextFlip flip(cycle_);
    if (!complete_order_.empty())
        flip.at(slots_[size_t(complete_order_.front())].complete_cycle + 1);
    if (!pipe_.empty() && !output_blocked_) flip.at(pipe_.front().push_cycle);
    return flip.quietCycles();
}

std::string TransformationUnit::describe() const {
    std::string out;
    for (size_t i = 0; i < slots_.size(); ++i) {
        const Slot& s = slots_[i];
        if (!s.used) continue;
        out += "slot " + std::to_string(i) + " thread " + std::to_string(s.job.thread) +
               " list entry " + std::to_string(s.job.list_index) + ": " +
               (!s.have_id ? "waiting for the list entry"
                : !s.complete
                    ? "waiting for " + std::to_string(s.pieces - s.arrived) + " record pieces"
                    : std::to_string(rtl::laneCount(s.remaining)) + " lanes to transform") +
               "\n";
    }
    if (!pipe_.empty()) out += std::to_string(pipe_.size()) + " results in the pipeline\n";
    return out;
}

void TransformationUnit::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    registerTransformationUnitStats(reg, prefix, stats_, cfg_.lanes);
}

}  // namespace rtsim::xu
