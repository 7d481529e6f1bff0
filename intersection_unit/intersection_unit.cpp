// The intersection unit's clocked behaviour (see the contract in intersection_unit.h).
#include "intersection_unit/intersection_unit.h"
#include "intersection_unit/intersection_timing.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "datapath/chip_formats.h"
#include "datapath/intersect_triangle.h"
#include "datapath/intersect_triangle_format.h"
#include "intersection_unit/lane_test.h"
#include "rtl_model/stats.h"

namespace rtsim::iu {

IntersectionUnit::IntersectionUnit(sc_core::sc_module_name name,
                                   const IntersectionUnitConfig& cfg, const rtl::RayBuffer& rays)
    : sc_core::sc_module(name), clk("clk"), cfg_(cfg), rays_(rays) {
    cfg_.validate(std::string(basename()));
    format_ = parseChipFormat(cfg_.format);
    slots_.resize(cfg_.jobs_in_flight);
    rtl::perCycleActivity(*this, stats_);
    perCycle(&pipe_clock_);  // advances by one in a quiet cycle unless the pipe is frozen
    perCycle(&cycle_);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

bool IntersectionUnit::idle() const {
    if (!pipe_.empty()) return false;
    for (const Slot& s : slots_)
        if (s.used) return false;
    return true;
}

void IntersectionUnit::tick() {
    checkBound(name());
    ++stats_.cycles;
    acted_ = false;
    takeResponses();
    // The result due this cycle (pushed now, visible next cycle) leaves, or the pipe freezes.
    bool stalled = false;
    if (!pipe_.empty() && pipe_.front().exit - pipe_clock_ == 1) {
        if (result_out->canPush()) {
            result_out->push(pipe_.front().result);
            ++stats_.results;
            pipe_.pop_front();
        } else {
            stalled = true;
        }
    }
    frozen_ = stalled;
    if (stalled) {
        ++stats_.stall_output_cycles;
    } else {
        ++pipe_clock_;  // every result in the pipe moves one stage on
        if (!issue()) ++stats_.stall_output_cycles;
    }
    accept();
    ++cycle_;
}

void IntersectionUnit::takeResponses() {
    while (mem_resp_in->canPop()) {
        rtl::MemResponse r = mem_resp_in->pop();
        uint32_t slot = r.tag / kMaxRecordPieces, piece = r.tag % kMaxRecordPieces;
        if (slot >= slots_.size() || !slots_[slot].used || int(piece) >= slots_[slot].pieces)
            throw std::logic_error(std::string(name()) + ": response with unknown tag " +
                                   std::to_string(r.tag));
        Slot& s = slots_[slot];
        const rtl::LineAccess& a = s.piece[piece];
        if (r.addr != a.addr || r.size != a.size)
            throw std::logic_error(std::string(name()) + ": response does not match its request");
        std::memcpy(s.bytes + a.offset, r.data.data(), a.size);
        if (++s.arrived == s.pieces) {
            s.complete = true;
            complete_order_.push_back(int(slot));
        }
    }
}

bool IntersectionUnit::issue() {
    if (complete_order_.empty()) {
        bool any = std::any_of(slots_.begin(), slots_.end(), [](const Slot& s) { return s.used; });
        if (any)
            ++stats_.stall_memory_cycles;
        else
            ++stats_.idle_cycles;
        return true;
    }
    if (shared_ && shared_->claimed(cycle_)) {  // the transformation unit's beat
        ++stats_.shared_cycles;
        ++stats_.busy_cycles;
        acted_ = true;
        return true;
    }
    Slot& s = slots_[complete_order_.front()];
    int left = int(rtl::laneCount(s.remaining));
    int count = std::min<int>(left, int(testsPerBeat(cfg_)));
    bool last = left <= int(testsPerBeat(cfg_));
    // With latency 1 the result is pushed in its last issue cycle: hold the beat if it cannot.
    if (last && cfg_.latency == 1 && !result_out->canPush()) return false;
    runTests(s, count);
    acted_ = true;
    ++stats_.busy_cycles;
    if (last) {
        pipe_.push_back({pipe_clock_ + cfg_.latency - 1, s.result});
        s.used = false;
        s.complete = false;
        complete_order_.pop_front();
        if (cfg_.latency == 1) {
            result_out->push(pipe_.back().result);
            ++stats_.results;
            pipe_.pop_back();
        }
    }
    return true;
}

void IntersectionUnit::runTests(Slot& s, int count) {
    // `test(ray, hit)`: one lane's test; chosen once per beat.
    auto run = [&](auto&& test) {
        for (int i = 0; i < count; ++i) {
            int lane = __builtin_ctzll(s.remaining);
            s.remaining &= s.remaining - 1;
            Hit hit;  // empty: the result is the raw crossing inside the ray's interval
            const bool crossed = test(rays_.ray(s.job.thread, lane), hit);
            ++stats_.lane_tests;
            if (crossed) {
                ++stats_.hits;
                s.result.hit_mask |= uint64_t(1) << lane;
                s.result.candidates[lane] = hit;
            }
        }
    };
    if (format_)
        run([&](const PreparedRay& ray, Hit& hit) {
            return testTriangleLaneInFormat(cfg_.test, prepareRayInFormat(ray.ray, *format_),
                                            s.bytes, s.job.id_base + s.job.tri_id, hit);
        });
    else
        run([&](const PreparedRay& ray, Hit& hit) {
            return testTriangleLane(cfg_.test, ray, s.bytes, s.job.id_base + s.job.tri_id, hit);
        });
}

void IntersectionUnit::accept() {
    if (!job_in->canPop()) return;
    auto free_slot =
        std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return !s.used; });
    if (free_slot == slots_.end()) {
        ++stats_.slots_full_cycles;
        return;
    }
    const rtl::IntersectionJob& job = job_in->front();
    if (rays_.lanes() < rtl::kMaxPacketLanes && (job.lane_mask >> rays_.lanes()) != 0)
        throw std::logic_error(std::string(name()) + ": job lane mask exceeds the ray buffer");
    rtl::LineAccess pieces[kMaxRecordPieces];
    uint64_t addr = cfg_.triangles_base +
                    uint64_t(kTriangleRecordBytes) * (uint64_t(job.record_base) + job.tri_id);
    int n = rtl::splitIntoLineAccesses(addr, kTriangleRecordBytes, cfg_.line_bytes, pieces, kMaxRecordPieces);
    if (mem_req_out->depth() - mem_req_out->size() < size_t(n)) {
        ++stats_.request_full_cycles;
        return;
    }
    Slot& s = *free_slot;
    s = Slot{};
    s.used = true;
    s.job = job_in->pop();
    s.pieces = n;
    s.remaining = s.job.lane_mask;
    s.result.thread = s.job.thread;
    s.result.tri_id = s.job.id_base + s.job.tri_id;
    s.result.lane_mask = s.job.lane_mask;
    s.result.tag = s.job.tag;
    uint32_t slot = uint32_t(free_slot - slots_.begin());
    for (int i = 0; i < n; ++i) {
        s.piece[i] = pieces[i];
        rtl::MemRequest q;
        q.addr = pieces[i].addr;
        q.size = pieces[i].size;
        q.tag = slot * kMaxRecordPieces + uint32_t(i);
        mem_req_out->push(q);
        ++stats_.record_requests;
        stats_.record_bytes_requested += pieces[i].size;
    }
    ++stats_.jobs;
}

uint64_t IntersectionUnit::quietCycles() const {
    // Besides channel operations only the tests change state, and the pipe's advance is a
    // per-cycle count (pipe_clock_): an edge without tests repeats until a channel changes or
    // the oldest result reaches its push cycle (exit - pipe_clock_ == 1 at an edge's start).
    if (acted_) return 0;
    if (!pipe_.empty()) {
        const uint64_t left = pipe_.front().exit - pipe_clock_;  // >= 1
        if (left > 1) return left - 1;
        // left == 1: pushed at the next edge, unless this edge found result_out full (the pipe
        // froze): then it waits for room, a channel change.
        if (!frozen_) return 0;
    }
    return rtl::Clocked::kForever;
}

void IntersectionUnit::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    registerIntersectionUnitStats(reg, prefix, stats_, cfg_.lanes, shared_ != nullptr);
}

}  // namespace rtsim::iu
