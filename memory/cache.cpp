#include "memory/cache.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace rtsim::mem {

Cache::Cache(sc_core::sc_module_name name, const CacheConfig& cfg)
    : sc_core::sc_module(name), clk("clk"), cfg_(cfg) {
    cfg_.validate(this->name());
    blocking_ = cfg_.mshrs == 0;
    targets_max_ = blocking_ ? 1 : cfg_.mshr_targets;
    response_capacity_ = cfg_.responseBufferEntries();
    policy_ = makeReplacementPolicy(cfg_);
    const size_t line_count = size_t(cfg_.sets()) * cfg_.ways;
    lines_.resize(line_count);
    data_.assign(line_count * cfg_.line_bytes, 0);
    mshrs_.resize(blocking_ ? 1 : cfg_.mshrs);
    perCycle(&cycle_);
    for (uint64_t* c : {&stats_.stall_mshr_full, &stats_.stall_targets_full,
                        &stats_.stall_output_full, &stats_.stall_downstream_full})
        perCycle(c);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

Cache::~Cache() = default;

void Cache::bind(rtl::Channel<rtl::MemRequest>& upstream_req,
                 rtl::Channel<rtl::MemResponse>& upstream_resp,
                 rtl::Channel<rtl::MemRequest>& downstream_req,
                 rtl::Channel<rtl::MemResponse>& downstream_resp) {
    req_in = &upstream_req;
    resp_out = &upstream_resp;
    mem_req_out = &downstream_req;
    mem_resp_in = &downstream_resp;
}

void Cache::end_of_elaboration() {
    if (!req_in || !resp_out || !mem_req_out || !mem_resp_in)
        throw std::logic_error(std::string(name()) + ": channels not bound (call bind())");
}

void Cache::tick() {
    // Order within a cycle: a fill first (so a request to the filled line hits at once), then
    // acceptance (a hit of latency 1 is pushed in its acceptance cycle), then the response port.
    fill_waiting_ = false;
    receiveFills();
    acceptRequests();
    deliverResponses();
    ++cycle_;
}

long Cache::findLine(uint64_t line_addr) const {
    const size_t base = size_t(setOf(line_addr)) * cfg_.ways;
    for (uint32_t w = 0; w < cfg_.ways; ++w) {
        const Line& l = lines_[base + w];
        if (l.valid && l.line_addr == line_addr) return long(base + w);
    }
    return -1;
}

uint32_t Cache::allocateWay(uint32_t set, bool& evicts) {
    const size_t base = size_t(set) * cfg_.ways;
    for (uint32_t w = 0; w < cfg_.ways; ++w)
        if (!lines_[base + w].valid) {
            evicts = false;
            return w;
        }
    evicts = true;
    return policy_->victim(set);
}

void Cache::warm(uint64_t addr) {
    const uint64_t la = lineAddr(addr);
    const uint32_t set = setOf(la);
    const long present = findLine(la);
    if (present >= 0) {
        policy_->touch(set, uint32_t(size_t(present) % cfg_.ways));
        return;
    }
    if (findMshr(la)) return;
    const size_t base = size_t(set) * cfg_.ways;
    bool evicts = false;
    const uint32_t way = allocateWay(set, evicts);
    lines_[base + way] = {true, la};
    readBelow(la, cfg_.line_bytes, lineData(base + way));
    policy_->insert(set, way);
}

Cache::Mshr* Cache::findMshr(uint64_t line_addr) {
    for (Mshr& m : mshrs_)
        if (m.valid && m.line_addr == line_addr) return &m;
    return nullptr;
}

void Cache::receiveFills() {
    bool filled = false;
    while (mem_resp_in->canPop()) {
        const rtl::MemResponse& r = mem_resp_in->front();
        if (r.write) {  // a write acknowledgement: nothing waits for it
            mem_resp_in->pop();
            continue;
        }
        if (filled) break;  // one fill per cycle (one array write port)
        if (r.tag >= mshrs_.size() || !mshrs_[r.tag].valid ||
            mshrs_[r.tag].line_addr != r.addr || r.size != cfg_.line_bytes)
            throw std::logic_error(std::string(name()) + ": fill response (addr " +
                                   std::to_string(r.addr) + ", size " + std::to_string(r.size) +
                                   ", tag " + std::to_string(r.tag) +
                                   ") matches no outstanding line fill");
        Mshr& m = mshrs_[r.tag];
        const size_t reads = size_t(std::count_if(
            m.targets.begin(), m.targets.end(), [](const rtl::MemRequest& t) { return !t.write; }));
        if (responses_.size() + reads > response_capacity_) {
            fill_waiting_ = true;  // leave it in the channel; inputs wait until it is taken
            break;
        }
        const rtl::MemResponse fill = mem_resp_in->pop();
        installFill(m, fill);
        filled = true;
    }
}

void Cache::installFill(Mshr& m, const rtl::MemResponse& fill) {
    const uint32_t set = setOf(m.line_addr);
    const size_t base = size_t(set) * cfg_.ways;
    bool evicts = false;
    const uint32_t way = allocateWay(set, evicts);
    if (evicts) ++stats_.evictions;
    Line& line = lines_[base + way];
    line.valid = true;
    line.line_addr = m.line_addr;
    uint8_t* bytes = lineData(base + way);
    std::memcpy(bytes, fill.data.data(), cfg_.line_bytes);
    policy_->insert(set, way);
    ++stats_.fills;
    for (const rtl::MemRequest& t : m.targets) {
        const uint32_t off = uint32_t(t.addr - m.line_addr);
        if (t.write)
            std::memcpy(bytes + off, t.data.data(), t.size);
        else
            respond(t, bytes);
    }
    m.valid = false;
    m.targets.clear();
    --mshrs_active_;
}

void Cache::respond(const rtl::MemRequest& q, const uint8_t* line_data) {
    PendingResponse p;
    p.ready = cycle_ + cfg_.hit_latency - 1;
    p.resp.addr = q.addr;
    p.resp.size = q.size;
    p.resp.tag = q.tag;
    p.resp.source = q.source;
    p.resp.write = q.write;
    if (!q.write) std::memcpy(p.resp.data.data(), line_data + (q.addr - lineAddr(q.addr)), q.size);
    responses_.push_back(p);
}

void Cache::acceptRequests() {
    for (uint32_t n = 0; n < cfg_.ports && req_in->canPop(); ++n) {
        const rtl::MemRequest& q = req_in->front();
        if (q.size == 0 || q.size > cfg_.line_bytes ||
            lineAddr(q.addr) != lineAddr(q.addr + q.size - 1))
            throw std::logic_error(std::string(name()) + ": request (addr " +
                                   std::to_string(q.addr) + ", size " + std::to_string(q.size) +
                                   ") is empty or crosses a " + std::to_string(cfg_.line_bytes) +
                                   "-byte line boundary");
        const Stall why = tryAccept(q);
        switch (why) {
        case Stall::None: break;
        case Stall::MshrFull: ++stats_.stall_mshr_full; break;
        case Stall::TargetsFull: ++stats_.stall_targets_full; break;
        case Stall::OutputFull: ++stats_.stall_output_full; break;
        case Stall::DownstreamFull: ++stats_.stall_downstream_full; break;
        }
        if (why != Stall::None) return;
        req_in->pop();
    }
}

Cache::Stall Cache::tryAccept(const rtl::MemRequest& q) {
    if (fill_waiting_) return Stall::OutputFull;
    if (blocking_ && mshrs_active_ > 0) return Stall::MshrFull;
    const uint64_t la = lineAddr(q.addr);
    const long index = findLine(la);
    Mshr* m = index < 0 ? findMshr(la) : nullptr;

    if (q.write) {
        if (!mem_req_out->canPush()) return Stall::DownstreamFull;
        if (responses_.size() >= response_capacity_) return Stall::OutputFull;
        if (m && m->targets.size() >= targets_max_) return Stall::TargetsFull;
        mem_req_out->push(q);
        if (index >= 0) {
            std::memcpy(lineData(size_t(index)) + (q.addr - la), q.data.data(), q.size);
            ++stats_.write_hits;
        } else if (m) {
            m->targets.push_back(q);
            ++stats_.write_hits;
        }
        if (observer_)
            observer_(cycle_, q,
                      index >= 0 || m ? CacheAccessKind::WriteHit : CacheAccessKind::WriteMiss);
        respond(q, nullptr);
        ++stats_.writes;
        stats_.bytes_written_below += q.size;
        return Stall::None;
    }

    if (index >= 0) {  // hit
        if (responses_.size() >= response_capacity_) return Stall::OutputFull;
        policy_->touch(setOf(la), uint32_t(size_t(index) % cfg_.ways));
        respond(q, lineData(size_t(index)));
        ++stats_.accesses;
        ++stats_.hits;
        if (observer_) observer_(cycle_, q, CacheAccessKind::ReadHit);
        return Stall::None;
    }
    if (m) {  // secondary miss
        if (m->targets.size() >= targets_max_) return Stall::TargetsFull;
        m->targets.push_back(q);
        ++stats_.accesses;
        ++stats_.merged;
        if (observer_) observer_(cycle_, q, CacheAccessKind::ReadMerged);
        return Stall::None;
    }
    // primary miss
    if (mshrs_active_ >= mshrs_.size()) return Stall::MshrFull;
    if (!mem_req_out->canPush()) return Stall::DownstreamFull;
    size_t slot = 0;
    while (mshrs_[slot].valid) ++slot;
    Mshr& fresh = mshrs_[slot];
    fresh.valid = true;
    fresh.line_addr = la;
    fresh.targets.clear();
    fresh.targets.push_back(q);
    ++mshrs_active_;
    rtl::MemRequest fill;
    fill.addr = la;
    fill.size = cfg_.line_bytes;
    fill.tag = uint32_t(slot);
    fill.source = 0;
    fill.write = false;
    mem_req_out->push(fill);
    ++stats_.accesses;
    ++stats_.misses;
    stats_.bytes_read_below += cfg_.line_bytes;
    if (observer_) observer_(cycle_, q, CacheAccessKind::ReadMiss);
    return Stall::None;
}

void Cache::deliverResponses() {
    for (uint32_t n = 0; n < cfg_.ports && !responses_.empty(); ++n) {
        const PendingResponse& p = responses_.front();
        if (p.ready > cycle_ || !resp_out->canPush()) return;
        resp_out->push(p.resp);
        if (!p.resp.write) stats_.bytes_returned += p.resp.size;
        responses_.pop_front();
    }
}

uint64_t Cache::quietCycles() const {
    // Every change of state comes with a channel operation (fills and requests taken,
    // responses pushed); the one condition on the cycle number is the oldest pending
    // response's ready cycle (delivered once ready <= cycle_).
    rtl::NextFlip flip(cycle_);
    if (!responses_.empty()) flip.at(responses_.front().ready);
    return flip.quietCycles();
}

void Cache::readBelow(uint64_t addr, uint32_t size, uint8_t* out) const {
    if (!read_below_)
        throw std::logic_error(std::string(name()) +
                               ": functional read of the next level is not bound "
                               "(call bindFunctional())");
    read_below_(addr, size, out);
    if (!mem_req_out) return;
    for (const rtl::MemRequest& w : mem_req_out->peekAll()) {
        if (!w.write) continue;
        const uint64_t lo = std::max(addr, w.addr);
        const uint64_t hi = std::min(addr + size, w.addr + w.size);
        if (lo < hi) std::memcpy(out + (lo - addr), w.data.data() + (lo - w.addr), hi - lo);
    }
}

void Cache::readBackdoor(uint64_t addr, uint32_t size, uint8_t* out) const {
    uint32_t done = 0;
    while (done < size) {
        const uint64_t a = addr + done;
        const uint64_t la = lineAddr(a);
        const uint32_t len = std::min<uint64_t>(size - done, la + cfg_.line_bytes - a);
        const long index = findLine(la);
        if (index >= 0)
            std::memcpy(out + done, lineData(size_t(index)) + (a - la), len);
        else
            readBelow(a, len, out + done);
        done += len;
    }
}

size_t Cache::verifyAgainstBelow(std::string* first_mismatch) const {
    size_t bad = 0;
    std::vector<uint8_t> below(cfg_.line_bytes);
    for (size_t i = 0; i < lines_.size(); ++i) {
        if (!lines_[i].valid) continue;
        readBelow(lines_[i].line_addr, cfg_.line_bytes, below.data());
        const uint8_t* mine = lineData(i);
        for (uint32_t b = 0; b < cfg_.line_bytes; ++b) {
            if (mine[b] == below[b]) continue;
            if (bad == 0 && first_mismatch)
                *first_mismatch = std::string(name()) + ": line " +
                                  std::to_string(lines_[i].line_addr) + " byte " +
                                  std::to_string(b) + ": cache " + std::to_string(mine[b]) +
                                  ", below " + std::to_string(below[b]);
            ++bad;
            break;
        }
    }
    return bad;
}

bool Cache::contains(uint64_t addr) const { return findLine(lineAddr(addr)) >= 0; }

}  // namespace rtsim::mem
