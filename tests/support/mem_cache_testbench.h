// Test bench parts for the cache tests (mem_cache_test.cpp, mem_cache_backpressure_test.cpp):
// a simple next-level memory over a byte vector, a scripted request source, a response sink
// and a harness that wires them to one rtsim::mem::Cache. Cycle numbers are rising edges
// counted from 0 by every module alike, so they are comparable across modules.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <systemc>

#include "memory/cache.h"
#include "rtl_model/channel.h"
#include "rtl_model/payloads.h"

namespace rtsim::mem::testbench {

/// The next level: a memory over `image` that takes at most one request per cycle (with
/// probability accept_permille / 1000 when a request waits), performs it at once (a read copies
/// the bytes then, a write changes them then: requests take effect in arrival order) and makes
/// its response visible `latency` cycles after taking it, latency drawn uniformly from
/// [latency_min, latency_max] (fixed when they are equal; responses may then overtake each
/// other). Writes are acknowledged too (write = true).
class TestMemory : public sc_core::sc_module {
public:
    /// Clock.
    sc_core::sc_in<bool> clk;
    /// Requests from the cache.
    rtl::Channel<rtl::MemRequest>* req_in = nullptr;
    /// Responses to the cache.
    rtl::Channel<rtl::MemResponse>* resp_out = nullptr;

    struct Taken {
        uint64_t cycle;
        rtl::MemRequest req;
    };

    SC_HAS_PROCESS(TestMemory);
    TestMemory(sc_core::sc_module_name name, std::vector<uint8_t>& image, uint32_t latency_min,
               uint32_t latency_max, uint32_t seed = 1, uint32_t accept_permille = 1000)
        : sc_core::sc_module(name),
          clk("clk"),
          image_(image),
          latency_min_(latency_min),
          latency_max_(latency_max),
          accept_permille_(accept_permille),
          rng_(seed) {
        SC_METHOD(tick);
        sensitive << clk.pos();
        dont_initialize();
    }

    /// Every request taken, with the cycle it was taken in.
    const std::vector<Taken>& taken() const { return taken_; }
    bool idle() const { return pending_.empty(); }
    void read(uint64_t addr, uint32_t size, uint8_t* out) const {
        std::memcpy(out, image_.data() + addr, size);
    }

private:
    struct Pending {
        uint64_t ready;  ///< push cycle
        uint64_t seq;
        rtl::MemResponse resp;
    };

    void tick() {
        if (req_in->canPop() && (accept_permille_ >= 1000 || rng_() % 1000 < accept_permille_)) {
            rtl::MemRequest q = req_in->pop();
            taken_.push_back({cycle_, q});
            rtl::MemResponse r;
            r.addr = q.addr;
            r.size = q.size;
            r.tag = q.tag;
            r.source = q.source;
            r.write = q.write;
            if (q.write)
                std::memcpy(image_.data() + q.addr, q.data.data(), q.size);
            else
                std::memcpy(r.data.data(), image_.data() + q.addr, q.size);
            uint32_t lat = latency_min_;
            if (latency_max_ > latency_min_) lat += rng_() % (latency_max_ - latency_min_ + 1);
            pending_.push_back({cycle_ + lat - 1, seq_++, r});
            std::stable_sort(pending_.begin(), pending_.end(),
                             [](const Pending& a, const Pending& b) { return a.ready < b.ready; });
        }
        while (!pending_.empty() && pending_.front().ready <= cycle_ && resp_out->canPush()) {
            resp_out->push(pending_.front().resp);
            pending_.erase(pending_.begin());
        }
        ++cycle_;
    }

    std::vector<uint8_t>& image_;
    uint32_t latency_min_, latency_max_, accept_permille_;
    std::mt19937 rng_;
    std::vector<Pending> pending_;
    std::vector<Taken> taken_;
    uint64_t cycle_ = 0;
    uint64_t seq_ = 0;
};

/// A scripted request source: item i is pushed in the first cycle >= its `at` in which the
/// channel has room, after every earlier item, and (serial mode) only once every earlier item
/// has been answered (as counted by `answered`). One push per cycle.
class ScriptedSource : public sc_core::sc_module {
public:
    /// Clock.
    sc_core::sc_in<bool> clk;
    /// Requests to the cache.
    rtl::Channel<rtl::MemRequest>* out = nullptr;

    struct Item {
        uint64_t at;
        rtl::MemRequest req;
    };

    SC_HAS_PROCESS(ScriptedSource);
    ScriptedSource(sc_core::sc_module_name name, std::function<size_t()> answered)
        : sc_core::sc_module(name), clk("clk"), answered_(std::move(answered)) {
        SC_METHOD(tick);
        sensitive << clk.pos();
        dont_initialize();
    }

    /// Append a read of `size` bytes at `addr` (tag = its index), pushed at `at` or later.
    void read(uint64_t at, uint64_t addr, uint32_t size) {
        rtl::MemRequest q;
        q.addr = addr;
        q.size = size;
        q.tag = uint32_t(items_.size());
        items_.push_back({at, q});
    }
    /// Append a write of `bytes` at `addr`.
    void write(uint64_t at, uint64_t addr, const std::vector<uint8_t>& bytes) {
        rtl::MemRequest q;
        q.addr = addr;
        q.size = uint32_t(bytes.size());
        q.write = true;
        q.tag = uint32_t(items_.size());
        std::copy(bytes.begin(), bytes.end(), q.data.begin());
        items_.push_back({at, q});
    }
    void setSerial(bool serial) { serial_ = serial; }
    size_t size() const { return items_.size(); }
    bool done() const { return next_ == items_.size(); }
    /// The cycle item i was pushed in (valid once pushed).
    uint64_t pushedAt(size_t i) const { return pushed_at_[i]; }

private:
    void tick() {
        if (next_ < items_.size() && items_[next_].at <= cycle_ && out->canPush() &&
            (!serial_ || answered_() == next_)) {
            out->push(items_[next_].req);
            pushed_at_.push_back(cycle_);
            ++next_;
        }
        ++cycle_;
    }

    std::function<size_t()> answered_;
    std::vector<Item> items_;
    std::vector<uint64_t> pushed_at_;
    size_t next_ = 0;
    bool serial_ = false;
    uint64_t cycle_ = 0;
};

/// A response sink: pops every visible response each cycle (or, with stall_permille > 0, refuses
/// to pop in a cycle with that probability, or while `blocked` says so) and records it with the
/// cycle it was popped in, which for an always-ready sink is the first cycle it was visible.
class ResponseSink : public sc_core::sc_module {
public:
    /// Clock.
    sc_core::sc_in<bool> clk;
    /// Responses from the cache.
    rtl::Channel<rtl::MemResponse>* in = nullptr;

    struct Got {
        uint64_t cycle;
        rtl::MemResponse resp;
    };

    SC_HAS_PROCESS(ResponseSink);
    explicit ResponseSink(sc_core::sc_module_name name, uint32_t stall_permille = 0,
                          uint32_t seed = 1)
        : sc_core::sc_module(name), clk("clk"), stall_permille_(stall_permille), rng_(seed) {
        SC_METHOD(tick);
        sensitive << clk.pos();
        dont_initialize();
    }

    /// Refuse to pop while this returns true (given the cycle).
    void setBlocked(std::function<bool(uint64_t)> blocked) { blocked_ = std::move(blocked); }
    /// Called for every response popped.
    void setOnResponse(std::function<void(uint64_t, const rtl::MemResponse&)> f) {
        on_response_ = std::move(f);
    }
    const std::vector<Got>& got() const { return got_; }

private:
    void tick() {
        const bool stall = (blocked_ && blocked_(cycle_)) ||
                           (stall_permille_ > 0 && rng_() % 1000 < stall_permille_);
        while (!stall && in->canPop()) {
            rtl::MemResponse r = in->pop();
            got_.push_back({cycle_, r});
            if (on_response_) on_response_(cycle_, r);
        }
        ++cycle_;
    }

    uint32_t stall_permille_;
    std::mt19937 rng_;
    std::function<bool(uint64_t)> blocked_;
    std::function<void(uint64_t, const rtl::MemResponse&)> on_response_;
    std::vector<Got> got_;
    uint64_t cycle_ = 0;
};

/// An image of `size` bytes whose byte i is a fixed hash of i (no two neighbouring lines alike).
inline std::vector<uint8_t> patternImage(size_t size, uint32_t salt = 0) {
    std::vector<uint8_t> image(size);
    for (size_t i = 0; i < size; ++i) {
        uint32_t x = uint32_t(i) * 2654435761u + salt * 40503u + 12345u;
        x ^= x >> 15;
        image[i] = uint8_t(x ^ (x >> 8));
    }
    return image;
}

/// One cache with a fixed-latency TestMemory below it, a ScriptedSource and a ResponseSink.
/// Channel depths: upstream request 4, upstream response 2, downstream request 4, downstream
/// response 4.
struct CacheBench {
    CacheBench(const std::string& name, const CacheConfig& cfg, std::vector<uint8_t>& image,
               uint32_t memory_latency, sc_core::sc_clock& clock)
        : req((name + "_req").c_str(), 4),
          resp((name + "_resp").c_str(), 2),
          mem_req((name + "_mem_req").c_str(), 4),
          mem_resp((name + "_mem_resp").c_str(), 4),
          cache((name + "_cache").c_str(), cfg),
          memory((name + "_memory").c_str(), image, memory_latency, memory_latency),
          sink((name + "_sink").c_str()),
          source((name + "_source").c_str(), [this] { return sink.got().size(); }) {
        cache.clk(clock);
        memory.clk(clock);
        sink.clk(clock);
        source.clk(clock);
        cache.bind(req, resp, mem_req, mem_resp);
        cache.bindFunctional([this](uint64_t a, uint32_t s, uint8_t* o) { memory.read(a, s, o); });
        memory.req_in = &mem_req;
        memory.resp_out = &mem_resp;
        sink.in = &resp;
        source.out = &req;
    }

    bool finished() const { return source.done() && sink.got().size() == source.size(); }
    /// The cycle the response with `tag` was popped by the sink; ~0 if none.
    uint64_t answeredAt(uint32_t tag) const {
        for (const auto& g : sink.got())
            if (g.resp.tag == tag) return g.cycle;
        return ~uint64_t(0);
    }

    rtl::Channel<rtl::MemRequest> req;
    rtl::Channel<rtl::MemResponse> resp;
    rtl::Channel<rtl::MemRequest> mem_req;
    rtl::Channel<rtl::MemResponse> mem_resp;
    Cache cache;
    TestMemory memory;
    ResponseSink sink;
    ScriptedSource source;
};

/// Run the simulation cycle by cycle until `done()` or `max_cycles` cycles; then `extra` more.
inline void runUntil(const std::function<bool()>& done, uint64_t max_cycles, uint64_t extra = 0) {
    for (uint64_t c = 0; c < max_cycles && !done(); ++c) sc_core::sc_start(1, sc_core::SC_NS);
    if (extra) sc_core::sc_start(double(extra), sc_core::SC_NS);
}

}  // namespace rtsim::mem::testbench
