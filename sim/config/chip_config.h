// The whole chip's configuration: one struct holding every unit's configuration, declared to
// one ParamRegistry under keys that mirror the module hierarchy (DESIGN.md). Presets and
// `--set` go through the registry; `rtsim config --explain` prints it. A key's default is its
// member initialiser (here or in its unit's config struct); its type, unit, range and
// description are its declaration (declare(), the units' declareParams), and the registry
// refuses a value outside the range; validate() holds only the rules that relate keys.
#pragma once

#include <algorithm>

#include <cstdint>
#include <string>
#include <vector>

#include "intersection_unit/iu_config.h"
#include "memory/cache_config.h"
#include "memory/dram_config.h"
#include "memory/memory_interface.h"
#include "rtl_model/params.h"
#include "shading_unit/shading_unit_config.h"
#include "transformation_unit/transformation_unit_config.h"
#include "traversal_unit/list_unit_config.h"
#include "traversal_unit/traversal_unit_config.h"

namespace rtsim {

/// Where the chip's caches sit.
enum class CacheSharing {
    PerPipeline,  ///< every pipeline has its own node, list, triangle, shading (texture) cache
    Shared,       ///< one cache of each kind, shared by all pipelines through an arbiter
};

/// The cache kinds of a pipeline, in the order of ChipConfig::caches.
enum class CacheKind { Node = 0, List = 1, Triangle = 2, Shading = 3, Texture = 4 };
inline constexpr int kCacheKinds = 5;
const char* cacheKindName(CacheKind k);  ///< "node", "list", "triangle", "shading", "texture"

struct ChipConfig {
    /// Ray tracing pipelines (RGS + TU + LU + IU each) sharing the memory interface.
    uint32_t pipelines = 1;
    /// Chip clock (MHz).
    double clock_mhz = 400.0;
    /// Depth of every inter-unit channel (items; 2 sustains one item per cycle).
    uint32_t channel_depth = 4;
    /// Cycles without progress of any unit after which the run is stopped as a deadlock.
    int64_t watchdog_idle_cycles = 200000;

    rgs::ShadingUnitConfig shading;              ///< "packet.*", "shading.*"
    tu::TraversalUnitConfig traversal;           ///< "traversal.*"
    tu::ListUnitConfig list;                     ///< "list.*"
    iu::IntersectionUnitConfig intersection;     ///< "intersection.*"
    /// "transformation.*": the transformation unit, built only for two-level scenes.
    xu::TransformationUnitConfig transformation;
    mem::CacheConfig caches[kCacheKinds];        ///< "caches.<kind>.*"
    CacheSharing cache_sharing = CacheSharing::PerPipeline;  ///< "caches.sharing"
    mem::MemoryInterfaceConfig memory_interface;  ///< "memory_interface.*"
    mem::DramConfig dram;                         ///< "dram.*"

    mem::CacheConfig& cache(CacheKind k) { return caches[int(k)]; }
    const mem::CacheConfig& cache(CacheKind k) const { return caches[int(k)]; }
    /// Bytes of one framebuffer write of the RGS: a line of 64 bytes, or the DRAM interleave
    /// block when it is smaller (a write must not cross one).
    uint32_t framebufferWriteBytes() const { return std::min<uint32_t>(64, dram.interleave_bytes); }

    /// Declare every key to `reg`, bound to this struct's fields (which get their defaults, the
    /// member initialisers). The struct must not move afterwards (the registry keeps
    /// references).
    void declare(rtl::ParamRegistry& reg);
    /// The rules that relate keys (each unit's validate, cache lines vs DRAM interleaving; the
    /// registry checks each key's own range as it is set); throws rtl::ConfigError naming the
    /// keys.
    void validate() const;
};

/// A configuration with its registry: the registry holds references into `chip`.
struct ConfiguredChip {
    ChipConfig chip;
    rtl::ParamRegistry registry;
    std::vector<std::string> sources;  ///< preset / files / --set applied, in order

    ConfiguredChip() { chip.declare(registry); }
    ConfiguredChip(const ConfiguredChip&) = delete;
    ConfiguredChip& operator=(const ConfiguredChip&) = delete;
};

/// The presets shipped in configs/ (names without ".toml").
std::vector<std::string> chipPresetNames();
/// Path of a preset's TOML file, or "" if `name` is not a preset.
std::string chipPresetPath(const std::string& name);

/// Apply `--config FILE|PRESET` (empty: the built-in defaults) and then every `--set k=v`,
/// then validate. Errors are rtl::ConfigError naming the file:line or key.
void configureChip(ConfiguredChip& c, const std::string& config,
                   const std::vector<std::string>& sets);

}  // namespace rtsim
