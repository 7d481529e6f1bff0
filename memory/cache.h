// A set-associative, non-blocking, write-through cache carrying the memory image's real bytes:
// the node, list, triangle and shading caches of the chip, and any shared level behind them.
//
// Contract (cycle numbers are the clock's rising edges, counted from 0 by every module alike;
// the channels are registered, see rtl_model/channel.h, so an item pushed at cycle c is seen by
// its consumer from cycle c + 1):
//  - Requests are accepted in order, at most `ports` per cycle; the first that cannot be taken
//    stops acceptance for the cycle (it stays in req_in: back-pressure) and the cycle is counted
//    under one stall reason (MSHRs full, MSHR targets full, response buffer full, downstream
//    full). A request must satisfy 1 <= size <= line_bytes and lie within one line.
//  - Hit: a read accepted at cycle A whose line is present has its response visible on resp_out
//    at cycle A + hit_latency (pushed at A + hit_latency - 1), unless older responses still hold
//    the response port (`ports` responses leave per cycle) or resp_out is full.
//  - Primary miss: a read accepted at A whose line is neither present nor being filled takes a
//    free MSHR and pushes one line fill (addr = the line's address, size = line_bytes, tag = the
//    MSHR's index) to mem_req_out at A, which the next level sees at A + 1. A fill that is
//    visible on mem_resp_in at cycle F is taken at F (one fill per cycle, if the response buffer
//    has room for all its reads), written into the array (replacing an invalid way, else the
//    policy's victim), and every request waiting in the MSHR is answered, in acceptance order,
//    at F + hit_latency: the waiting requests are replayed through the data pipeline like hits.
//    The MSHR is free again at F (a request accepted at F may take it). With a next level that
//    answers M cycles after it takes the fill request at A + 1, F = A + 1 + M and the miss's
//    response is visible at A + 1 + M + hit_latency.
//  - Secondary miss: a read to a line whose fill is outstanding joins that MSHR (no second fill)
//    if it has fewer than mshr_targets requests; else the input stalls (targets full).
//  - Blocking cache (mshrs = 0): one MSHR of one request, and no request at all (hit or miss) is
//    accepted while it is outstanding: accesses are served strictly one miss at a time.
//  - Writes (write-through, no write allocation): a write accepted at A is pushed to mem_req_out
//    at A (tag and source as received) and acknowledged upstream (write = true, no data) at
//    A + hit_latency, like a hit (a posted write). If the line is present its bytes are updated
//    at A; if its fill is outstanding the write joins the MSHR (taking a target: if none is
//    free the input stalls) and patches the filled line in order, so later reads see it and
//    earlier ones do not. The next level must perform requests to overlapping bytes in the
//    order it receives them (memory/dram.h promises this); its write acknowledgements
//    (responses with write = true) are consumed and dropped.
//  - Ordering: responses leave in the order the cache completed them (a hit or a write at
//    acceptance, a miss at its fill), so reads of the same line are answered in acceptance
//    order; a write's (posted) acknowledgement may overtake older reads of its line that wait
//    for a fill, and requests to different lines may be answered out of order (a hit passes an
//    older miss, fills complete in the next level's order). The tag (and source) of the
//    request identify its response.
//  - Every read's response carries the `size` bytes at `addr` of the data the line was filled
//    with (the next level's bytes), updated by the writes accepted before the read.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "memory/cache_config.h"
#include "memory/cache_stats.h"
#include "memory/memory_backdoor.h"
#include "memory/replacement.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/fifo.h"
#include "rtl_model/payloads.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::mem {

/// How the cache took one request (for Cache::AccessObserver).
enum class CacheAccessKind {
    ReadHit,     ///< a read whose line was present
    ReadMiss,    ///< a read that took an MSHR and sent a line fill
    ReadMerged,  ///< a read that joined an outstanding fill
    WriteHit,    ///< a write whose line was present or being filled
    WriteMiss,   ///< a write whose line was absent (written through only)
};

class Cache : public sc_core::sc_module, public rtl::Clocked {
public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (Cache::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Called for every request the cache accepts: (cycle from 0, the request, how it was
    /// taken). Unset (the default) costs one test per accepted request.
    using AccessObserver = std::function<void(uint64_t cycle, const rtl::MemRequest& request,
                                              CacheAccessKind kind)>;

    /// Functional (untimed) read of the next level: `size` bytes at `addr` into `out`.
    using FunctionalRead = std::function<void(uint64_t addr, uint32_t size, uint8_t* out)>;

    /// Clock; the cache acts on its rising edge.
    sc_core::sc_in<bool> clk;

    /// Upstream requests (from a unit or an arbiter): reads and writes within one line.
    rtl::Channel<rtl::MemRequest>* req_in = nullptr;
    /// Upstream responses: read data (write = false) and write acknowledgements (write = true).
    rtl::Channel<rtl::MemResponse>* resp_out = nullptr;
    /// Downstream requests: line fills (line-sized, line-aligned, tag = MSHR index) and
    /// write-throughs (the upstream write as received).
    rtl::Channel<rtl::MemRequest>* mem_req_out = nullptr;
    /// Downstream responses: line fills (the line's bytes, tag of the fill request) and write
    /// acknowledgements (ignored).
    rtl::Channel<rtl::MemResponse>* mem_resp_in = nullptr;

    SC_HAS_PROCESS(Cache);
    /// Validates `cfg` (rtl::ConfigError naming this module's name and the fields).
    Cache(sc_core::sc_module_name name, const CacheConfig& cfg);
    ~Cache() override;

    /// Bind the four channels; must be called before simulation starts.
    void bind(rtl::Channel<rtl::MemRequest>& upstream_req,
              rtl::Channel<rtl::MemResponse>& upstream_resp,
              rtl::Channel<rtl::MemRequest>& downstream_req,
              rtl::Channel<rtl::MemResponse>& downstream_resp);
    /// Bind the next level's functional read (needed by readBackdoor and verifyAgainstBelow).
    void bindFunctional(FunctionalRead read_below) { read_below_ = std::move(read_below); }
    /// Bind the DRAM contents as the next level's functional read (a cache in front of DRAM).
    void bindFunctional(const MemoryBackdoor& memory) {
        read_below_ = [&memory](uint64_t addr, uint32_t size, uint8_t* out) {
            memory.read(addr, size, out);
        };
    }

    // ---- functional backdoor (gem5's recvFunctional): no timing, no state change ----
    /// The current value of `size` bytes at `addr` (any range, lines may be crossed): the
    /// cache's copy where the line is present, else the next level's bytes overlaid with the
    /// writes still waiting in mem_req_out. Exact whenever mem_req_out leads straight to the
    /// level read by the functional read (or nothing is in flight between them).
    void readBackdoor(uint64_t addr, uint32_t size, uint8_t* out) const;
    /// Number of present lines whose bytes differ from the next level's (read as in
    /// readBackdoor); the first difference is described in `first_mismatch` if given.
    size_t verifyAgainstBelow(std::string* first_mismatch = nullptr) const;
    /// Whether the line holding `addr` is present (valid) in the array.
    bool contains(uint64_t addr) const;
    /// Functional warming (sampled simulation): the line holding `addr` becomes present and
    /// most recently used, as a read would leave it, at once and without a cycle, a request
    /// or a counter. Its data comes from the next level (bindFunctional). A line being filled
    /// is left to its fill.
    void warm(uint64_t addr);
    /// No miss outstanding and no response waiting to leave.
    bool idle() const { return mshrs_active_ == 0 && responses_.empty(); }
    /// Misses (MSHRs) outstanding now.
    size_t outstandingMisses() const { return mshrs_active_; }

    /// Install (or, with an empty function, remove) the access observer.
    void setAccessObserver(AccessObserver observer) { observer_ = std::move(observer); }

    const CacheConfig& config() const { return cfg_; }
    const CacheStats& stats() const { return stats_; }
    /// Rising edges seen so far (the number of the cycle about to be simulated).
    uint64_t cycle() const { return cycle_; }
    /// Register the statistics of CacheStats under `prefix` (e.g. "caches.node").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
        stats_.registerStats(reg, prefix);
    }

private:
    enum class Stall { None, MshrFull, TargetsFull, OutputFull, DownstreamFull };
    struct Line {
        bool valid = false;
        uint64_t line_addr = 0;
    };
    struct Mshr {
        bool valid = false;
        uint64_t line_addr = 0;
        std::vector<rtl::MemRequest> targets;  ///< reads and writes, in acceptance order
    };
    struct PendingResponse {
        uint64_t ready = 0;  ///< cycle from which it may be pushed to resp_out
        rtl::MemResponse resp;
    };

    void end_of_elaboration() override;
    void tick();
    void receiveFills();
    void acceptRequests();
    void deliverResponses();
    Stall tryAccept(const rtl::MemRequest& q);
    void installFill(Mshr& m, const rtl::MemResponse& fill);
    void respond(const rtl::MemRequest& q, const uint8_t* line_data);

    uint64_t lineAddr(uint64_t addr) const { return addr & ~uint64_t(cfg_.line_bytes - 1); }
    uint32_t setOf(uint64_t line_addr) const {
        return uint32_t((line_addr / cfg_.line_bytes) & (cfg_.sets() - 1));
    }
    /// Index into lines_ of the present line `line_addr`, or -1.
    long findLine(uint64_t line_addr) const;
    Mshr* findMshr(uint64_t line_addr);
    /// The way a new line of `set` takes: the first invalid one, else the policy's victim
    /// (`evicts` set then).
    uint32_t allocateWay(uint32_t set, bool& evicts);
    uint8_t* lineData(size_t index) { return &data_[index * cfg_.line_bytes]; }
    const uint8_t* lineData(size_t index) const { return &data_[index * cfg_.line_bytes]; }
    /// The next level's bytes overlaid with the writes waiting in mem_req_out.
    void readBelow(uint64_t addr, uint32_t size, uint8_t* out) const;

    CacheConfig cfg_;
    bool blocking_ = false;
    uint32_t targets_max_ = 1;
    uint32_t response_capacity_ = 1;
    std::unique_ptr<ReplacementPolicy> policy_;
    std::vector<Line> lines_;    ///< sets x ways
    std::vector<uint8_t> data_;  ///< sets x ways x line_bytes
    std::vector<Mshr> mshrs_;
    size_t mshrs_active_ = 0;
    /// Response buffer (the data pipeline and output queue), completion order. Not an
    /// rtl::DelayLine: a fill completes up to mshr_targets requests in one cycle, more than a
    /// delay line's fixed width, and each entry only needs its ready cycle.
    rtl::Fifo<PendingResponse> responses_;
    bool fill_waiting_ = false;              ///< a fill waits for response-buffer room
    uint64_t cycle_ = 0;
    FunctionalRead read_below_;
    CacheStats stats_;
    AccessObserver observer_;
};

}  // namespace rtsim::mem
