// The configuration of one cache (node, list, triangle or shading cache, or a shared level):
// geometry, replacement policy, latency, miss handling and write policy. Every field is
// declared to the parameter registry by CacheConfig::declareParams, the one place of its range,
// unit and description; the defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::mem {

/// Which line of a full set a fill replaces.
enum class ReplacementKind {
    Lru,     ///< least recently used (reads that hit and fills count as a use)
    Fifo,    ///< the line filled longest ago, whatever its use since
    Random,  ///< a way drawn from a seeded generator (deterministic for a seed)
};

/// What a write does. The chip writes only the framebuffer, which it never reads back, so
/// write-through without write allocation is the only policy modelled: a write is forwarded to
/// the next level at once; if the line is present (or being filled) its bytes are updated too;
/// a write that misses allocates nothing. Lines are therefore never dirty and an eviction
/// never writes back.
enum class WritePolicy {
    WriteThroughNoAllocate,
};

struct CacheConfig {
    /// Capacity in KiB (1 KiB = 1024 bytes). size / line_bytes / ways must be a power-of-two
    /// number of sets.
    uint32_t size_kib = 16;
    /// Line (block) size in bytes, a power of two. Fills are one line, line-aligned.
    uint32_t line_bytes = 64;
    /// Associativity (ways per set); 1 = direct mapped.
    uint32_t ways = 4;
    /// Replacement policy of a full set.
    ReplacementKind replacement = ReplacementKind::Lru;
    /// Seed of the random replacement generator (used only by random).
    uint32_t random_seed = 1;
    /// Cycles from accepting a request to its response being visible on the response channel
    /// when it hits. A fill's waiting requests take the same latency after the fill.
    uint32_t hit_latency = 2;
    /// Miss status holding registers: distinct lines that may be outstanding.
    /// 0 = blocking cache: one miss at a time and no request accepted while it is outstanding.
    uint32_t mshrs = 4;
    /// Requests one MSHR holds, the primary miss included (so 1 = no merging).
    /// A blocking cache holds exactly one.
    uint32_t mshr_targets = 4;
    /// Requests accepted (looked up) per cycle, and responses delivered per cycle.
    uint32_t ports = 1;
    /// Write policy; only write_through (no write allocation) exists, see WritePolicy.
    WritePolicy write_policy = WritePolicy::WriteThroughNoAllocate;

    /// Number of sets (valid only after validate()).
    uint32_t sets() const { return uint32_t(uint64_t(size_kib) * 1024 / line_bytes / ways); }
    /// Entries of the response buffer (data pipeline and output queue): a request is accepted
    /// only while it has room, and a fill only if it has room for all the fill's reads.
    uint32_t responseBufferEntries() const {
        return ports * hit_latency + (mshr_targets > 0 ? mshr_targets : 1);
    }

    /// The cross-key check (the registry checks each key's range): throws rtl::ConfigError
    /// naming `prefix` and the fields if size_kib, line_bytes and ways give a set count that is
    /// not a power of two.
    void validate(const std::string& prefix) const;

    /// Declare every field above under `prefix` (e.g. "caches.node") to the registry, bound to
    /// the fields of `cfg`, which receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              CacheConfig& cfg);
};

}  // namespace rtsim::mem
