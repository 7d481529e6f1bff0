// The chip's statistics, declared once (contract in chip_stats.h).
#include "sim/config/chip_stats.h"

#include <algorithm>

#include "rtl_model/params.h"

namespace rtsim {

void registerChipStats(rtl::StatsRegistry& reg, const ChipConfig& cfg,
                       const std::vector<CacheKind>& kinds, const ChipCounters& c) {
    registerFrameTotals(reg, *c.frame, cfg.clock_mhz, cfg.shading.packet_rays, c.cycles_description,
                        c.dram_description);
    {
        static const uint64_t unmeasured = 0;
        rtl::StatsRegistry::MeasuredScope scope(
            reg, c.dram_cycles ? reg.measured() : rtl::Measured::None);
        reg.addCounter("chip.dram_cycles", c.dram_cycles ? c.dram_cycles : &unmeasured, "cycles",
                       "DRAM clock cycles simulated", true);
    }
    const std::string busy[4] = {c.front_busy, "summed over pipelines: traversal unit busy",
                                 "summed over pipelines: list unit busy",
                                 "summed over pipelines: intersection unit busy"};
    const std::string names[4] = {c.front, "tu", "lu", "iu"};
    for (int u = 0; u < 4; ++u)
        rtl::registerActivity(reg, "units." + names[u] + ".", *c.activity[size_t(u)], busy[u]);
    if (c.xu_activity)
        rtl::registerActivity(reg, "units.xu.", *c.xu_activity,
                              "summed over pipelines: transformation unit busy");
    for (CacheKind k : kinds)
        c.caches[size_t(k)]->registerStats(reg, std::string("caches.") + cacheKindName(k));
    for (size_t p = 0; p < c.pipelines.size(); ++p) {
        const PipelineCounters& pl = c.pipelines[p];
        const std::string n = "pipeline" + std::to_string(p) + ".";
        if (pl.rgs)
            rgs::registerShadingUnitStats(reg, n + c.front, *pl.rgs);
        else
            c.front_stats(reg, uint32_t(p), n + c.front);
        tu::registerTraversalUnitStats(reg, n + "tu", *pl.tu, cfg.shading.packet_rays,
                                       pl.xu != nullptr);
        tu::registerListUnitStats(reg, n + "lu", *pl.lu);
        iu::registerIntersectionUnitStats(reg, n + "iu", *pl.iu, cfg.intersection.lanes,
                                          pl.xu && cfg.transformation.shared);
        if (pl.xu)
            xu::registerTransformationUnitStats(reg, n + "xu", *pl.xu, cfg.transformation.lanes);
    }
    if (cfg.cache_sharing == CacheSharing::PerPipeline && c.pipelines.size() > 1)
        for (CacheKind k : kinds)
            for (size_t p = 0; p < c.pipeline_caches.size(); ++p)
                c.pipeline_caches[p][size_t(k)]->registerStats(
                    reg, "pipeline" + std::to_string(p) + ".caches." + cacheKindName(k));
    c.memory(reg);
}

uint32_t memoryRequesters(const ChipConfig& cfg, size_t cache_kinds, bool framebuffer) {
    const uint32_t instances = cfg.cache_sharing == CacheSharing::Shared ? 1 : cfg.pipelines;
    return uint32_t(cache_kinds) * instances + (framebuffer ? cfg.pipelines : 0);
}

void checkMemoryRequesters(const ChipConfig& cfg, size_t cache_kinds, bool framebuffer) {
    const uint32_t n = memoryRequesters(cfg, cache_kinds, framebuffer);
    if (n <= kMaxMemoryRequesters) return;
    const bool shared = cfg.cache_sharing == CacheSharing::Shared;
    const uint32_t per_pipeline = (shared ? 0 : uint32_t(cache_kinds)) + (framebuffer ? 1 : 0);
    const uint32_t fixed = shared ? uint32_t(cache_kinds) : 0;
    const uint32_t most = (kMaxMemoryRequesters - std::min(fixed, kMaxMemoryRequesters)) / std::max(1u, per_pipeline);
    throw rtl::ConfigError(
        "pipelines: " + std::to_string(cfg.pipelines) + " pipelines with caches.sharing = \"" +
        (shared ? "shared" : "per_pipeline") + "\" need " + std::to_string(n) +
        " memory-interface requesters (" + std::to_string(cache_kinds) + " caches" +
        (shared ? " shared" : " per pipeline") + (framebuffer ? ", a framebuffer port per pipeline" : "") +
        "), at most " + std::to_string(kMaxMemoryRequesters) + ": use at most " + std::to_string(most) +
        " pipelines" + (shared ? "" : " or share the caches (caches.sharing = \"shared\")"));
}

}  // namespace rtsim
