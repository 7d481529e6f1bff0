#include "memory/replacement.h"

namespace rtsim::mem {

namespace {

/// The way with the smallest stamp (the lowest way on a tie, which only unused ways can have).
uint32_t oldestWay(const std::vector<uint64_t>& stamp, uint32_t set, uint32_t ways) {
    uint32_t best = 0;
    for (uint32_t w = 1; w < ways; ++w)
        if (stamp[set * ways + w] < stamp[set * ways + best]) best = w;
    return best;
}

}  // namespace

LruPolicy::LruPolicy(uint32_t sets, uint32_t ways)
    : ways_(ways), stamp_(size_t(sets) * ways, 0) {}

uint32_t LruPolicy::victim(uint32_t set) { return oldestWay(stamp_, set, ways_); }

FifoPolicy::FifoPolicy(uint32_t sets, uint32_t ways)
    : ways_(ways), stamp_(size_t(sets) * ways, 0) {}

uint32_t FifoPolicy::victim(uint32_t set) { return oldestWay(stamp_, set, ways_); }

std::unique_ptr<ReplacementPolicy> makeReplacementPolicy(const CacheConfig& cfg) {
    switch (cfg.replacement) {
    case ReplacementKind::Lru: return std::make_unique<LruPolicy>(cfg.sets(), cfg.ways);
    case ReplacementKind::Fifo: return std::make_unique<FifoPolicy>(cfg.sets(), cfg.ways);
    case ReplacementKind::Random: return std::make_unique<RandomPolicy>(cfg.ways, cfg.random_seed);
    }
    return std::make_unique<LruPolicy>(cfg.sets(), cfg.ways);
}

}  // namespace rtsim::mem
