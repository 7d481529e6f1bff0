// Replacement policies of a set-associative cache (as gem5's replacement_policies/): which way
// of a full set a fill replaces.
//
// Contract: the cache calls insert(set, way) when a fill writes a way, touch(set, way) when a
// read hits it, and victim(set) only when every way of the set holds a valid line (an invalid
// way is always filled first, by the cache). victim() returns a way in [0, ways) and does not
// change the policy's state except to advance the random generator. Everything is
// deterministic: the same calls give the same victims.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "memory/cache_config.h"

namespace rtsim::mem {

class ReplacementPolicy {
public:
    virtual ~ReplacementPolicy() = default;
    /// A fill wrote `way` of `set`.
    virtual void insert(uint32_t set, uint32_t way) = 0;
    /// A read hit `way` of `set`.
    virtual void touch(uint32_t set, uint32_t way) = 0;
    /// The way of the full set `set` to replace.
    virtual uint32_t victim(uint32_t set) = 0;
};

/// Least recently used: a per-line stamp of the last insert or touch; the oldest stamp loses.
class LruPolicy : public ReplacementPolicy {
public:
    LruPolicy(uint32_t sets, uint32_t ways);
    void insert(uint32_t set, uint32_t way) override { stamp_[set * ways_ + way] = ++clock_; }
    void touch(uint32_t set, uint32_t way) override { stamp_[set * ways_ + way] = ++clock_; }
    uint32_t victim(uint32_t set) override;

private:
    uint32_t ways_;
    uint64_t clock_ = 0;
    std::vector<uint64_t> stamp_;
};

/// First in, first out: a per-line stamp of the insert only; hits do not change it.
class FifoPolicy : public ReplacementPolicy {
public:
    FifoPolicy(uint32_t sets, uint32_t ways);
    void insert(uint32_t set, uint32_t way) override { stamp_[set * ways_ + way] = ++clock_; }
    void touch(uint32_t, uint32_t) override {}
    uint32_t victim(uint32_t set) override;

private:
    uint32_t ways_;
    uint64_t clock_ = 0;
    std::vector<uint64_t> stamp_;
};

/// Random: victim = (next output of a 32-bit Mersenne Twister seeded with `seed`) mod ways.
/// std::mt19937's output sequence is fixed by the C++ standard, so victims are the same on
/// every platform.
class RandomPolicy : public ReplacementPolicy {
public:
    RandomPolicy(uint32_t ways, uint32_t seed) : ways_(ways), rng_(seed) {}
    void insert(uint32_t, uint32_t) override {}
    void touch(uint32_t, uint32_t) override {}
    uint32_t victim(uint32_t) override { return uint32_t(rng_() % ways_); }

private:
    uint32_t ways_;
    std::mt19937 rng_;
};

/// The policy `cfg.replacement` names, sized for `cfg` (validated).
std::unique_ptr<ReplacementPolicy> makeReplacementPolicy(const CacheConfig& cfg);

}  // namespace rtsim::mem
