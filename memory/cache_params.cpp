// CacheConfig's declaration to the parameter registry (kept apart from validation so that the
// cache itself does not depend on the registry's implementation).
#include <string>
#include <utility>
#include <vector>

#include "memory/cache_config.h"
#include "rtl_model/params.h"
#include "rtl_model/payloads.h"

namespace rtsim::mem {

void CacheConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                CacheConfig& cfg) {
    const CacheConfig def;
    const std::string p = prefix + ".";
    reg.addUInt(p + "size_kib", cfg.size_kib, def.size_kib, 1, 65536, "KiB",
                "capacity; size / line_bytes / ways must be a power-of-two set count");
    reg.addUInt(p + "line_bytes", cfg.line_bytes, def.line_bytes, rtl::kMinLineBytes,
                rtl::kMaxLineBytes, "bytes",
                "line size, a power of two; fills are one aligned line", rtl::powerOfTwo());
    reg.addUInt(p + "ways", cfg.ways, def.ways, 1, 64, "",
                "associativity (1 = direct mapped)");
    reg.addEnum<ReplacementKind>(p + "replacement", cfg.replacement, def.replacement,
                                 {{"lru", ReplacementKind::Lru},
                                  {"fifo", ReplacementKind::Fifo},
                                  {"random", ReplacementKind::Random}},
                                 "replacement policy of a full set");
    reg.addUInt(p + "random_seed", cfg.random_seed, def.random_seed, 0, 0xFFFFFFFFu, "",
                "seed of the random replacement generator");
    reg.addUInt(p + "hit_latency", cfg.hit_latency, def.hit_latency, 1, 64, "cycles",
                "accept to response visible, on a hit; also fill to response of its waiters");
    reg.addUInt(p + "mshrs", cfg.mshrs, def.mshrs, 0, 64, "",
                "outstanding line misses (MSHRs); 0 = blocking cache");
    reg.addUInt(p + "mshr_targets", cfg.mshr_targets, def.mshr_targets, 1, 64, "requests",
                "requests held per MSHR, the primary miss included (1 = no merging)");
    reg.addUInt(p + "ports", cfg.ports, def.ports, 1, 8, "requests/cycle",
                "requests accepted and responses delivered per cycle");
    reg.addEnum<WritePolicy>(p + "write_policy", cfg.write_policy, def.write_policy,
                             {{"write_through", WritePolicy::WriteThroughNoAllocate}},
                             "write-through, no write allocation (the chip writes only the "
                             "framebuffer)");
}

}  // namespace rtsim::mem
