// The `analytic` fidelity mode: a functional run of the chip's packets (no SystemC, no clock)
// whose work counters and memory-access stream feed a trace-driven model of the configured
// caches and then throughput, bandwidth and latency bounds; the frame's estimate is the
// tightest bound, and the report names the unit that sets it.
//
//  - The packets and their work come from the functional packet model
//    (sim/fidelity/packet_model.h), shared with the tlm mode.
//  - runAnalytic interleaves the packets of each pipeline as the traversal unit's threads
//    hold them (a slot per thread, round-robin one group of accesses per turn, pipelines
//    round-robin) and feeds every access to a mem::CacheModel of its cache (per pipeline or
//    shared, as configured). Each slot keeps an unloaded clock: a group takes its slowest
//    access (hit latency plus channels; a miss adds the assumed DRAM latency, a read of a line
//    whose modelled fill has not arrived waits for it and counts as merged) plus its datapath
//    cycles; a secondary packet starts no earlier than its parent's shading ends.
//  - analyticBounds turns the totals into named bounds on the frame's cycles: throughput
//    bounds per unit and for the DRAM, and the latency bound of Little's law (traversal
//    latency summed over packets / threads) with queueing at the shared datapaths and the
//    DRAM solved as a fixed point. The estimate is the largest (rtsim run --fidelity analytic,
//    sim/run/run_frame.h).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "memory/cache_model.h"
#include "memory/cache_stats.h"
#include "rtl_model/payloads.h"
#include "scene/memory_image.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/config/chip_config.h"
#include "sim/config/frame_totals.h"
#include "sim/fidelity/packet_model.h"

namespace rtsim::rtl {
class StatsRegistry;
}


namespace rtsim::analytic {

/// The DRAM as queues, in chip cycles: every bank (channels x ranks x banks of them) and
/// every channel's data bus is a server. For DDR a read is taken to open a row (it holds its
/// bank tRAS + tRP and the rank's activate slot tRRD), a write burst (the framebuffer,
/// sequential) only the bus; for the simple model only the bus.
struct DramLoad {
    double bank_service = 0;  ///< cycles a read holds its bank (0: no bank queue)
    double bank_demand = 0;   ///< busy cycles per bank (reads spread evenly)
    double bus_service = 0;   ///< cycles a burst holds a data bus
    double bus_demand = 0;    ///< busy cycles per data bus
    double activate_demand = 0;  ///< cycles of activate slots per rank (tRRD apart)

    /// The busiest server's busy cycles: a frame takes at least this long.
    double busy() const { return std::max({bank_demand, bus_demand, activate_demand}); }
    /// M/D/1 queueing delay of one read at each server kind for a frame of `cycles`.
    double wait(double cycles) const;
};

/// Totals of a frame's analytic run.
struct AnalyticTotals {
    std::vector<fidelity::WorkCounters> pipelines;   ///< per pipeline
    fidelity::WorkCounters chip;                     ///< summed over pipelines
    std::array<mem::CacheStats, kCacheKinds> caches{};  ///< per kind, summed over instances
    /// Per cache kind and pipeline (per-pipeline sharing; index 0 when shared).
    std::array<std::vector<mem::CacheStats>, kCacheKinds> cache_instances;
    /// Per pipeline: the traversal latencies of its packets (thread occupancy), summed.
    struct Latency {
        double unloaded = 0;  ///< memory, pipeline and busy cycles, no queueing (cycles)
        std::array<double, fidelity::kResources> demand{};   ///< busy cycles per fidelity::Resource (cycles)
        std::array<double, fidelity::kResources> visits{};   ///< steps per fidelity::Resource (steps)
        double tree_lifetimes = 0;  ///< ray trees: first packet's start to last's shading end
        double miss_groups = 0;     ///< traversal steps whose slowest access missed (steps)
    };
    std::vector<Latency> latency;  ///< per pipeline
    std::vector<uint64_t> packets;              ///< per pipeline: packets
    /// The chip-wide totals: frame_cycles (the estimate, set by the caller), pixels, DRAM
    /// bytes read (line fills x line bytes, all caches) and written (framebuffer), rays and
    /// packets by kind, traversal steps, lane steps and lane tests.
    FrameTotals frame;
    double dram_latency_cycles = 0;   ///< assumed unloaded DRAM read latency (chip cycles)
    /// The DRAM's load by the frame's fills and framebuffer writes (dramLoad).
    DramLoad dram;
};

/// Run the whole frame: every pipeline's packets through fidelity::PacketModel, interleaved through the
/// trace-driven cache models; `kinds` are the caches the chip builds. Calls `sink` with every
/// packet's work (may be null).
AnalyticTotals runAnalytic(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                           fidelity::PacketModel& model,
                           const std::function<void(const fidelity::PacketWork&)>& sink = {});

/// The caches the chip builds for `frame`: node, list, triangle, shading, and texture when the
/// frame has textures.
std::vector<CacheKind> builtCacheKinds(const rgs::ShadingFrame& frame);

/// Trace-driven models of the caches in `kinds`, caches[kind][instance]: one per pipeline, or
/// one when the configuration shares them; empty for kinds the chip does not build.
using CacheModels = std::array<std::vector<mem::CacheModel>, kCacheKinds>;
CacheModels makeCacheModels(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                            uint32_t pipelines);

/// Fill the chip-wide totals of `t` from its per-pipeline counters and the cache models
/// (caches[kind][instance], for the `kinds` the chip builds): t.chip, t.caches,
/// t.cache_instances, t.dram (the load of the fills and framebuffer writes) and t.frame (all
/// but frame_cycles).
void collectTotals(AnalyticTotals& t, const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                   const CacheModels& caches);

/// The unloaded latency of a DRAM read in chip cycles, from the memory interface's clock
/// crossing to the data back (an assumption of the analytic mode, stated in its report).
double dramReadLatencyCycles(const ChipConfig& cfg);

/// The load of `read_bursts` and `write_bursts` DRAM bursts on `cfg`'s DRAM.
DramLoad dramLoad(const ChipConfig& cfg, double read_bursts, double write_bursts);

/// The named lower bounds on the frame's cycles (every one >= 0), `reg` holding the totals
/// (registerAnalyticStats): the four of frameCycleBounds (dram_bandwidth, traversal_steps, intersection_tests, ray_generation) plus tu_step_starts
/// (every node a packet visits takes one start of the step datapath), iu_issue (an IU job of
/// n lanes takes ceil(n / iu lanes) beats), lu_emission (ids_per_cycle jobs per cycle),
/// cache_ports_<kind> (accesses / ports of the busiest instance), tu_latency_unloaded
/// (Little's law: the busiest pipeline's summed unloaded traversal latency / threads),
/// tu_latency (the same with the M/D/1 queueing delay at each shared datapath at the
/// utilisation the frame time itself gives, solved as a fixed point) and rgs_trees (the
/// summed ray-tree lifetimes / shading.packets_in_flight); the DRAM adds dram_row_misses
/// (DramLoad::busy: an estimate assuming no row hits rather than a strict bound) and is a
/// queue in tu_latency (each step that waits for a miss waits DramLoad::wait).
nlohmann::json analyticBounds(const rtl::StatsRegistry& reg, const ChipConfig& cfg,
                              const AnalyticTotals& t);

/// Register the totals under the chip's statistic names (chip.*, dram.*, caches.<kind>.*,
/// rays.*, packets.*, traversal.*, intersection.*, pipeline<p>.rgs|tu|lu|iu.*), with
/// chip.cycles = t.frame.frame_cycles (the estimate, which may be set afterwards). The
/// registry keeps pointers into `t`.
void registerAnalyticStats(rtl::StatsRegistry& reg, const ChipConfig& cfg,
                           const std::vector<CacheKind>& kinds, const AnalyticTotals& t);

/// The unit a bound's name belongs to ("dram", "tu", "iu", "lu", "rgs", "cache.<kind>").
std::string boundingUnit(const std::string& bound);

/// The analytic estimate's error band, in frame cycles, from its own assumption: the estimate
/// (the tightest bound) assumes the busiest unit hides every other unit's time; the band's top
/// assumes the two busiest units (the tightest bound and the largest of another unit) do not
/// overlap at all. {low, high}; high = low when one unit has every bound.
std::pair<double, double> analyticBand(const nlohmann::json& bounds);

}  // namespace rtsim::analytic
