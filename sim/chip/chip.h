// The chip's netlist: N pipelines of units (RGS -> TU -> LU -> IU -> TU -> RGS), their caches
// (per pipeline or shared), the memory interface and the DRAM, wired from a ChipConfig over a
// MemoryImage, with the two clocks, a frame controller that ends the frame, and a watchdog.
//
//   pipeline p:  RGS ──packets──► TU ──leaves──► LU ──jobs──► IU ──results──► TU ──► RGS
//                 │ shading/texture   │ node         │ list      │ triangle
//                 ▼ caches            ▼ cache        ▼ cache     ▼ cache
//                 └── framebuffer writes (uncached) ─┴───────────┴──► memory interface ─► DRAM
//
// Only the hardware the frame's effects need is built: the texture cache exists only when the
// frame samples textures (ShadingFrame::textures); shadow, reflection and refraction packets
// exist only when the effects call for them (the RGS spawns none otherwise).
//
// Contract: one Chip per process (SystemC elaborates one design). run() simulates until every
// RGS has written and had acknowledged all of its pixels (the frame's cycle count is the chip
// cycles elapsed then), or the watchdog sees no progress for watchdog_idle_cycles cycles (a
// deadlock, reported with every unit's state), or a unit reports an error (e.g. a traversal
// stack overflow). The framebuffer lands in image.bytes (the DRAM's contents).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scene/memory_image.h"
#include "shading_unit/shading_unit.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/config/cache_warming.h"
#include "sim/config/chip_config.h"
#include "traces/ray_source.h"
#include "traces/ray_trace.h"
#include "traces/tile_shares.h"

namespace rtsim::rtl {
class StatsRegistry;
}
namespace rtsim::traces {
class TimeSeries;
struct SeriesSnapshot;
}

namespace rtsim {

/// How a run ended.
struct ChipOutcome {
    bool completed = false;      ///< every pixel written and acknowledged
    bool deadlock = false;       ///< the watchdog stopped it
    std::string error;           ///< a unit's error (stack overflow, ...), or the deadlock dump
    uint64_t cycles = 0;         ///< chip cycles of the frame (when completed), else simulated
    uint64_t dram_cycles = 0;    ///< DRAM clock cycles simulated
    double wall_seconds = 0.0;   ///< host time of the simulation proper
    uint64_t unit_evaluations = 0;    ///< unit edges the scheduler ran (rtl_model/scheduler.h)
    uint64_t unit_edges_skipped = 0;  ///< unit edges it accounted as quiet repeats instead
    /// Unit edges run, by kind of unit (rgs or source, tu, lu, iu, cache, arbiter, router,
    /// memif, dram), summed over pipelines.
    std::map<std::string, uint64_t> evaluations_by_unit;
};

/// The traces a run records (traces/); every one is off by default and costs nothing then.
struct ChipTraceOptions {
    uint64_t sample_every = 0;        ///< time series every K chip cycles (0: off)
    std::string mem_trace;            ///< memory-access trace file ("": off)
    bool mem_trace_caches = false;    ///< also record every cache access in mem_trace
    std::string vcd;                  ///< VCD file ("": off)
    uint64_t vcd_start = 0;           ///< first chip cycle traced
    uint64_t vcd_end = UINT64_MAX;    ///< first chip cycle no longer traced
    std::vector<std::string> vcd_units;  ///< units traced (traces::vcdUnitNames; empty: all)
    std::string record_rays;          ///< ray trace file: every packet entering traversal ("": off)
    traces::RayTraceIdentity rays_identity;  ///< the ray trace's header (rayTraceIdentity)
    /// Measure every tile's occupancy share of the cycles and counters (traces/tile_shares.h;
    /// Chip::tileShares; sampled simulation's measure). Off: nothing is recorded.
    bool tile_shares = false;
    /// Sampled simulation's functional warming (sim/config/cache_warming.h): each group's lines
    /// are warmed in their caches at the end of the cycle its tile starts in (needs
    /// tile_shares). Empty: none.
    CacheWarming warming;
};

/// A replay (rtsim replay): every pipeline's shading unit is replaced by a traces::RaySource
/// feeding recorded packets; no shading or texture cache and no framebuffer port is built.
/// Recorded pipeline r feeds pipeline r % pipelines, keeping the recorded order. The trace's
/// packets must fit the configuration's packet.rays lanes (checked by the caller).
struct ChipReplay {
    const traces::RayTrace* trace = nullptr;  ///< must outlive the chip
    traces::RaySourcePace pace = traces::RaySourcePace::Asap;
};

/// The ray trace header of a frame: the hash of the nodes, lists and triangles sections of
/// `image`, the resolution, cfg's pipelines, lanes and triangle test, and the scene's name.
traces::RayTraceIdentity rayTraceIdentity(const ChipConfig& cfg, const MemoryImage& image,
                                          uint32_t width, uint32_t height,
                                          const std::string& scene);

class Chip {
public:
    /// Builds the netlist. `image` must outlive the chip; its framebuffer section receives the
    /// frame. `frame` holds the registers every RGS gets (pipeline / pipelines are set here).
    /// `traces` adds the requested trace recorders (trace files are opened here: an unwritable
    /// path throws std::runtime_error before anything is simulated).
    Chip(const ChipConfig& cfg, MemoryImage& image, const rgs::ShadingFrame& frame,
         const ChipTraceOptions& traces = {});
    /// Builds the netlist of a replay: ray sources in place of the shading units (ChipReplay).
    /// The frame ends when every source has had all its packets answered.
    Chip(const ChipConfig& cfg, MemoryImage& image, const ChipReplay& replay,
         const ChipTraceOptions& traces = {});
    ~Chip();
    Chip(const Chip&) = delete;
    Chip& operator=(const Chip&) = delete;

    /// Simulate the frame. `progress(fraction of tiles done)` is called every few thousand
    /// cycles from this thread.
    ChipOutcome run(const std::function<void(double)>& progress);

    /// Every statistic: per pipeline ("pipeline<p>.rgs|tu|lu|iu.*", per-pipeline caches
    /// "pipeline<p>.caches.<kind>.*"), chip-wide sums ("caches.<kind>.*", "units.<unit>.*",
    /// "rays.<kind>"), "memory_interface.*", "dram.*" and "chip.*". Valid after run().
    void registerStats(rtl::StatsRegistry& reg);

    /// The hardware built, one line each ("4 pipelines: RGS, TU, LU, IU", "texture cache: not
    /// built (no textured materials)", ...).
    std::vector<std::string> hardware() const;
    /// Names of the cache kinds built (node, list, triangle, shading[, texture]).
    std::vector<CacheKind> cacheKinds() const;
    /// Cycles per tile of the frame, all pipelines merged (empty grid in a replay); valid
    /// after run().
    rgs::TileCycles tileCycles() const;
    /// The time series (null unless ChipTraceOptions::sample_every > 0); complete after run().
    const traces::TimeSeries* timeSeries() const;
    /// The counters at the end of the frame (cycle = the frame's cycles); after run().
    traces::SeriesSnapshot finalSnapshot() const;
    /// Every rendered tile's occupancy shares (null unless ChipTraceOptions::tile_shares);
    /// after run().
    const traces::TileShares* tileShares() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rtsim
