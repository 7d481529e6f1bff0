// The chip's statistics, declared once for every mode: the frame totals (chip.*, dram.*,
// rays.*, packets.*, traversal.*, intersection.*: sim/config/frame_totals.h), the units'
// activity summed over pipelines (units.<unit>.*), the caches summed over instances
// (caches.<kind>.*), each pipeline's units (pipeline<p>.<unit>.*, each unit's own
// declaration) and caches (pipeline<p>.caches.<kind>.*, per-pipeline caches of a chip of more
// than one pipeline), the memory interface (memory_interface.*) and the DRAM (dram.*). The
// clocked chip registers its modules' counters through it (sim/chip/chip.cpp), the tlm and
// analytic modes their models' (sim/fidelity/analytic/analytic_model.cpp), declaring what a
// model has no figure for unmeasured (rtl/stats.h), so that every mode's stats.json has the
// same keys.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "intersection_unit/intersection_unit_stats.h"
#include "memory/cache_stats.h"
#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"
#include "shading_unit/shading_unit_stats.h"
#include "sim/config/chip_config.h"
#include "sim/config/frame_totals.h"
#include "traversal_unit/list_unit_stats.h"
#include "transformation_unit/transformation_unit_stats.h"
#include "traversal_unit/traversal_unit_stats.h"

namespace rtsim {

/// The units of one pipeline.
struct PipelineCounters {
    /// The shading unit (null in a replay: ChipCounters::front_stats registers the ray source).
    const rgs::ShadingUnitStats* rgs = nullptr;
    const tu::TraversalUnitStats* tu = nullptr;     ///< the traversal unit
    const tu::ListUnitStats* lu = nullptr;          ///< the list unit
    const iu::IntersectionUnitStats* iu = nullptr;  ///< the intersection unit
    /// The transformation unit (two-level scenes only; null otherwise, and then nothing of
    /// the two level is registered).
    const xu::TransformationUnitStats* xu = nullptr;
};

/// Where a mode's counters are; every pointer must outlive the registry's use.
struct ChipCounters {
    const FrameTotals* frame = nullptr;     ///< the frame's totals
    std::string cycles_description;         ///< what chip.cycles is in this mode
    std::string dram_description;           ///< where dram.bytes_* come from in this mode
    const uint64_t* dram_cycles = nullptr;  ///< DRAM clock cycles simulated (null: unmeasured)
    std::string front = "rgs";  ///< the unit in the shading unit's place ("source" in a replay)
    std::string front_busy;     ///< what a busy cycle of the front unit is (units.<front>)
    /// The activity of the front unit, TU, LU and IU summed over pipelines.
    std::array<const rtl::UnitActivity*, 4> activity{};
    /// Two-level scenes: the transformation units' activity summed over pipelines
    /// ("units.xu"); null otherwise.
    const rtl::UnitActivity* xu_activity = nullptr;
    /// Per cache kind built: summed over its instances.
    std::array<const mem::CacheStats*, kCacheKinds> caches{};
    /// Per pipeline, per kind: the pipeline's own cache (registered when caches are per
    /// pipeline and there is more than one pipeline).
    std::vector<std::array<const mem::CacheStats*, kCacheKinds>> pipeline_caches;
    std::vector<PipelineCounters> pipelines;  ///< per pipeline
    /// A replay: registers pipeline p's ray source under `prefix` (front unit with rgs null).
    std::function<void(rtl::StatsRegistry&, uint32_t p, const std::string& prefix)> front_stats;
    /// Registers memory_interface.* and dram.*.
    std::function<void(rtl::StatsRegistry&)> memory;
};

/// Register every statistic of the chip of `cfg` with the caches `kinds` from `c`.
void registerChipStats(rtl::StatsRegistry& reg, const ChipConfig& cfg,
                       const std::vector<CacheKind>& kinds, const ChipCounters& c);

/// The memory interface's requesters: one per cache instance (kinds x pipelines, or kinds when
/// shared) and, with a framebuffer, one write port per pipeline — in that order.
uint32_t memoryRequesters(const ChipConfig& cfg, size_t cache_kinds, bool framebuffer);

/// The most requesters the memory interface arbitrates among (one bit each in its masks).
constexpr uint32_t kMaxMemoryRequesters = 64;

/// Throws rtl::ConfigError naming pipelines and caches.sharing when the frame's requesters
/// (memoryRequesters) exceed kMaxMemoryRequesters, with the most pipelines that fit. The chip
/// checks its frame (the caches the scene needs); the random configurations check the most a
/// frame can need (every cache kind and a framebuffer).
void checkMemoryRequesters(const ChipConfig& cfg, size_t cache_kinds, bool framebuffer);

}  // namespace rtsim
