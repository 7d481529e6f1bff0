// ChipConfig: the declaration of every key, the cross-unit checks, and presets.
#include "sim/config/chip_config.h"

#include "intersection_unit/intersection_unit.h"

#include <cstdlib>
#include <filesystem>

namespace rtsim {

const char* cacheKindName(CacheKind k) {
    switch (k) {
        case CacheKind::Node: return "node";
        case CacheKind::List: return "list";
        case CacheKind::Triangle: return "triangle";
        case CacheKind::Shading: return "shading";
        case CacheKind::Texture: return "texture";
    }
    return "?";
}

void ChipConfig::declare(rtl::ParamRegistry& reg) {
    const ChipConfig def;
    reg.addUInt("pipelines", pipelines, def.pipelines, 1, 64, "pipelines",
                "ray tracing pipelines (RGS, TU, LU, IU) sharing the memory interface");
    reg.addFloat("chip.clock_mhz", clock_mhz, def.clock_mhz, 1.0, 10000.0, "MHz", "chip clock");
    reg.addUInt("chip.channel_depth", channel_depth, def.channel_depth, 2, 64, "items",
                "depth of every inter-unit channel (2 sustains one item per cycle)");
    reg.addInt("chip.watchdog_idle_cycles", watchdog_idle_cycles, def.watchdog_idle_cycles, 100,
               int64_t(1) << 40, "cycles",
               "cycles without progress of any unit after which the run stops as a deadlock");
    rgs::ShadingUnitConfig::declareParams(reg, "shading", shading);
    tu::TraversalUnitConfig::declareParams(reg, "traversal", traversal);
    tu::ListUnitConfig::declareParams(reg, "list", list);
    iu::IntersectionUnitConfig::declareParams(reg, "intersection", intersection);
    xu::TransformationUnitConfig::declareParams(reg, "transformation", transformation);
    reg.addEnum<CacheSharing>(
        "caches.sharing", cache_sharing, def.cache_sharing,
        {{"per_pipeline", CacheSharing::PerPipeline}, {"shared", CacheSharing::Shared}},
        "one cache of each kind per pipeline, or one shared by all");
    for (int k = 0; k < kCacheKinds; ++k)
        mem::CacheConfig::declareParams(reg, std::string("caches.") + cacheKindName(CacheKind(k)),
                                        caches[k]);
    mem::MemoryInterfaceConfig::declareParams(reg, "memory_interface", memory_interface);
    mem::DramConfig::declareParams(reg, "dram", dram);
}

void ChipConfig::validate() const {
    // Every key's own range is checked by the registry as it is set; here the rules that relate
    // keys (each unit's, and a cache line against the DRAM's interleaving).
    shading.validate("shading");
    traversal.validate("traversal");
    list.validate("list");
    intersection.validate("intersection");
    for (int k = 0; k < kCacheKinds; ++k) {
        const std::string key = std::string("caches.") + cacheKindName(CacheKind(k));
        caches[k].validate(key);
        if (caches[k].line_bytes > dram.interleave_bytes)
            rtl::throwFieldError(key, "line_bytes",
                                 std::to_string(caches[k].line_bytes) +
                                     " exceeds dram.interleave_bytes (" +
                                     std::to_string(dram.interleave_bytes) +
                                     "): a line fill must not span two DRAM channels");
    }
    dram.validate("dram");
    // The intersection unit pushes a record's line pieces in one cycle: the channel to the
    // triangle cache must hold them all (3 on 16-byte lines), or no job is ever accepted.
    const uint32_t tri_line = caches[int(CacheKind::Triangle)].line_bytes;
    const int pieces = iu::IntersectionUnit::recordPieces(tri_line);
    if (uint32_t(pieces) > channel_depth)
        rtl::throwFieldError("chip", "channel_depth",
                             std::to_string(channel_depth) + " items cannot hold the " + std::to_string(pieces) +
                                 " line pieces of a 48-byte triangle record on caches.triangle.line_bytes = " +
                                 std::to_string(tri_line) + " (at least " + std::to_string(pieces) + ")");
}

namespace {

/// Where the preset files live: $RTSIM_CONFIG_DIR, else the source tree's configs/.
std::string presetDir() {
    if (const char* env = std::getenv("RTSIM_CONFIG_DIR"); env && *env) return env;
    return RTSIM_CONFIG_DIR;
}

}  // namespace

std::vector<std::string> chipPresetNames() { return {"saarcor", "saarcor-fpga", "rpu"}; }

std::string chipPresetPath(const std::string& name) {
    for (const std::string& n : chipPresetNames())
        if (n == name) return presetDir() + "/" + n + ".toml";
    return "";
}

void configureChip(ConfiguredChip& c, const std::string& config,
                   const std::vector<std::string>& sets) {
    if (!config.empty()) {
        std::string path = chipPresetPath(config);
        if (path.empty()) path = config;
        if (!std::filesystem::exists(path)) {
            std::string names;
            for (const std::string& n : chipPresetNames()) names += (names.empty() ? "" : ", ") + n;
            throw rtl::ConfigError("--config " + config +
                                   ": no such file, and not a preset (presets: " + names + ")");
        }
        c.registry.loadTomlFile(path);
        c.sources.push_back(path);
    }
    for (const std::string& s : sets) {
        c.registry.set(s);
        c.sources.push_back("--set " + s);
    }
    c.chip.validate();
}

}  // namespace rtsim
