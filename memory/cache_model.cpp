#include "memory/cache_model.h"

namespace rtsim::mem {

CacheModel::CacheModel(const CacheConfig& cfg) : cfg_(cfg) {
    cfg_.validate("cache model");
    tags_.assign(size_t(cfg_.sets()) * cfg_.ways, 0);
    ready_.assign(tags_.size(), 0.0);
    policy_ = makeReplacementPolicy(cfg_);
    set_mask_ = cfg_.sets() - 1;
}

bool CacheModel::read(uint64_t addr) {
    bool hit = false;
    lookup(addr, hit);
    if (hit) ++stats_.hits;
    return hit;
}

CacheModel::TimedRead CacheModel::timedRead(uint64_t addr, double now, double fill_latency) {
    bool hit = false;
    const size_t i = lookup(addr, hit);
    TimedRead r;
    if (!hit) {
        r.outcome = Outcome::Miss;
        r.ready = ready_[i] = now + fill_latency;
    } else if (ready_[i] > now) {
        r.outcome = Outcome::Merged;
        r.ready = ready_[i];
        ++stats_.merged;
    } else {
        ++stats_.hits;
    }
    return r;
}

void CacheModel::warm(uint64_t addr) {
    const CacheStats counted = stats_;
    bool hit = false;
    lookup(addr, hit);
    stats_ = counted;
}

size_t CacheModel::lookup(uint64_t addr, bool& hit) {
    const uint64_t line = addr & ~uint64_t(cfg_.line_bytes - 1);
    const uint32_t set = uint32_t((line / cfg_.line_bytes) & set_mask_);
    const size_t base = size_t(set) * cfg_.ways;
    ++stats_.accesses;
    uint32_t free_way = cfg_.ways;
    for (uint32_t w = 0; w < cfg_.ways; ++w) {
        const uint64_t t = tags_[base + w];
        if (t == line + 1) {
            hit = true;
            policy_->touch(set, w);
            return base + w;
        }
        if (t == 0 && free_way == cfg_.ways) free_way = w;
    }
    ++stats_.misses;
    ++stats_.fills;
    stats_.bytes_read_below += cfg_.line_bytes;
    uint32_t way = free_way;
    if (way == cfg_.ways) {
        way = policy_->victim(set);
        ++stats_.evictions;
    }
    tags_[base + way] = line + 1;
    ready_[base + way] = 0.0;
    policy_->insert(set, way);
    hit = false;
    return base + way;
}

bool CacheModel::holds(uint64_t addr) const {
    const uint64_t line = addr & ~uint64_t(cfg_.line_bytes - 1);
    const size_t base = size_t(uint32_t((line / cfg_.line_bytes) & set_mask_)) * cfg_.ways;
    for (uint32_t w = 0; w < cfg_.ways; ++w)
        if (tags_[base + w] == line + 1) return true;
    return false;
}

void CacheModel::setFillArrival(uint64_t addr, double ready) {
    const uint64_t line = addr & ~uint64_t(cfg_.line_bytes - 1);
    const size_t base = size_t(uint32_t((line / cfg_.line_bytes) & set_mask_)) * cfg_.ways;
    for (uint32_t w = 0; w < cfg_.ways; ++w)
        if (tags_[base + w] == line + 1) ready_[base + w] = ready;
}

void CacheModel::write(uint64_t addr, uint32_t size) {
    const uint64_t line = addr & ~uint64_t(cfg_.line_bytes - 1);
    const uint32_t set = uint32_t((line / cfg_.line_bytes) & set_mask_);
    const size_t base = size_t(set) * cfg_.ways;
    ++stats_.writes;
    stats_.bytes_written_below += size;
    for (uint32_t w = 0; w < cfg_.ways; ++w)
        if (tags_[base + w] == line + 1) {
            ++stats_.write_hits;
            return;
        }
}

}  // namespace rtsim::mem
