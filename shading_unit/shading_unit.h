// The ray generation and shading unit (RGS): generates primary-ray packets (square tiles of P
// pixels, in tile order), hands packets to the traversal unit, shades the hits it gets back
// with the datapath shading functions, spawns shadow packets (one per light), reflection and
// refraction packets only where the frame's effects call for them, combines each pixel's ray
// tree bottom-up and writes the pixel (RGBA32F) into the framebuffer region of the memory.
//
// Function (bit-exact with golden/render.cpp): each lane of a packet belongs to one node of a
// pixel's ray tree. A hit is shaded exactly as the golden model's traceRadiance does it, from
// the bytes of the memory image (vertex, shading and material records, texture headers and
// texels read through the shading and texture caches): direct light is summed over the
// lights in scene order, skipping the occluded ones; reflected and refracted radiance come
// from the child rays; combineRadiance joins them when all of a node's children are back. A
// secondary packet keeps the lanes of its parent packet (lane i of a reflection packet is the
// reflection ray of lane i of the packet that spawned it); empty packets are not sent.
//
// Packets: a primary packet is a square tile of P = packet_rays pixels (side 1, 2, 4, 8),
// lane = row * side + column within the tile; lanes outside the image are empty. Tiles are
// numbered in scanline order over the tile grid and walked in tile_order (scanline, or Morton
// over the smallest power-of-two square holding the grid, skipping tiles outside it; a sampled
// frame keeps only ShadingFrame::sample_positions of that order); this unit renders the tiles
// at walk positions k with k % pipelines == pipeline. A shaded packet
// spawns, once all its hit lanes are shaded, one shadow packet per light (the lanes that
// need that light's shadow ray: tmin 0, tmax = distance to the light), then one reflection
// and one refraction packet (lane i = the ray spawned by lane i); empty packets are not sent.
//
// Memory: a hit lane reads its vertex record (48 B at vertices_base + 48 * prim) and shading
// record (64 B at shading_base + 64 * prim) from the shading port, then, once the shading
// record is back, its material (64 B at materials_base + 64 * material; an index >=
// material_count shades with the default Material without a read). With frame.textures and
// a diffuse texture index < texture_count it then reads the texture header (16 B) and, once
// that is back, the (up to 4) texels sampleBilinear reads, from the texture port. Every
// record is split at the port's line size, one request per piece; identical records of one
// packet are read once. Two-level scenes (frame.two_level): a hit lane first reads its
// instance's 144-byte record (instances_base + 144 * PacketResult::instance), and once it is
// back the vertex and shading records of index record_base + (prim - first_triangle), which
// it takes to world space (recordsToWorld, the golden model's InstancedTree::worldTriangle)
// before shading. Pixels are written per tile row (its pixels contiguous), RGBA32F
// (r, g, b, 1), split at framebuffer_write_bytes boundaries; a pixel counts when all the
// writes of its tile row are acknowledged.
//
// Timing, per rising edge, in this order:
//  1. Every visible result, read response and write acknowledgement is taken. A result's
//     miss lanes finish at once (missRadiance); its hit lanes queue their record reads; a
//     lane whose data is complete (the cycle its last record arrives) is ready to shade.
//     Shadow verdicts are recorded; a node combines (combineRadiance, direct light summed in
//     light order over the unoccluded lights) the cycle its last verdict or child arrives.
//  2. Lanes that entered the shading pipeline shade_latency cycles ago leave it: their light
//     samples, shadow and secondary rays and node state are computed; when the last hit lane
//     of a packet leaves, its secondary packets are queued.
//  3. Up to shade_lanes_per_cycle ready lanes enter the shading pipeline.
//  4. One read request per port (shading, texture) is pushed, while fewer than
//     requests_in_flight of that port's reads are unanswered.
//  5. Generation: with no primary packet held and fewer than packets_in_flight trees, the
//     next tile's packet starts (its tree counts from now until all its pixel writes are
//     acknowledged); it takes ceil(rays / rays_per_cycle) cycles including this one.
//  6. One packet is pushed: a queued secondary packet first, else the generated primary
//     packet once its generation cycles are done (so a 1-ray packet started in cycle c is
//     pushed in cycle c).
//  7. One framebuffer write is pushed; a pixel's row write is queued in the cycle its last
//     pixel finishes (step 1 or 2), so a pixel whose hit lane became ready in cycle a (no
//     secondary rays) is written in cycle a + shade_latency.
// So with memory whose answer to a read pushed in cycle q is visible in q + 1 + L, a lone hit
// lane whose result is visible in cycle r pushes its vertex record pieces (n of them) in
// cycles r .. r + n - 1, its shading record in r + n, its material in r + n + 1 + L, is
// ready in a = r + n + 2 + 2L and writes its pixel in a + shade_latency
// (tests/rgs_test.cpp, Rgs.CycleOfOnePixel).
// Activity: busy = rays generated, lanes entered the shading pipeline, or a packet or write
// pushed; else stall_memory = reads queued or unanswered; else stall_output = a packet or
// write waited for a full channel; else idle. slots_full: a tile waited for a tree slot;
// request_full: a read waited for a full request channel.

// Statistics (registerStats): packets and rays by kind, pixels written, framebuffer bytes,
// shading and texture bytes requested, lanes shaded, and the UnitActivity breakdown.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <systemc>

#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/payloads.h"
#include "rtl_model/unit_activity.h"
#include "shading_unit/shading_unit_config.h"
#include "shading_unit/shading_unit_stats.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::rgs {

/// The cycles each tile of the frame took: from the cycle its primary packet was pushed to the
/// cycle the last write acknowledgement of its pixels was taken (the difference of the two).
struct TileCycles {
    uint32_t tile_size = 1;        ///< tile side in pixels (the primary packet's square)
    uint32_t columns = 0, rows = 0;  ///< the tile grid over the image
    /// Per tile, scanline order over the grid (tile t covers column t % columns, row t /
    /// columns); 0 for tiles this unit does not render or has not finished.
    std::vector<uint64_t> cycles;
};

/// A tile taking a ray-tree slot (the start of its primary packet's generation) or leaving it
/// (the acknowledgement of its last framebuffer write): the occupancy shares of sampled
/// simulation (traces/tile_shares.h) are computed from these.
struct TileEvent {
    uint32_t index = 0;    ///< the tile's position in the frame's walk (all pipelines)
    bool started = false;  ///< true: takes a slot; false: leaves it
};

class ShadingUnit : public sc_core::sc_module, public rtl::Clocked {
public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (ShadingUnit::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;

    /// Ray packets to the traversal unit.
    rtl::Channel<rtl::RayPacket>* packet_out = nullptr;
    /// Packet results from the traversal unit (taken every cycle they are visible).
    rtl::Channel<rtl::PacketResult>* result_in = nullptr;
    /// Reads of vertex, shading and material records to the shading cache.
    rtl::Channel<rtl::MemRequest>* shade_req_out = nullptr;
    /// Their data (taken every cycle it is visible).
    rtl::Channel<rtl::MemResponse>* shade_resp_in = nullptr;
    /// Texture header and texel reads to the texture cache; null when frame.textures is false.
    rtl::Channel<rtl::MemRequest>* tex_req_out = nullptr;
    /// Their data; null when frame.textures is false.
    rtl::Channel<rtl::MemResponse>* tex_resp_in = nullptr;
    /// Framebuffer writes (within framebuffer_write_bytes-aligned granules).
    rtl::Channel<rtl::MemRequest>* fb_req_out = nullptr;
    /// Their acknowledgements (write = true; taken every cycle they are visible).
    rtl::Channel<rtl::MemResponse>* fb_resp_in = nullptr;

    SC_HAS_PROCESS(ShadingUnit);
    /// cfg is validated here; `frame` is copied (the registers).
    ShadingUnit(sc_core::sc_module_name name, const ShadingUnitConfig& cfg,
                const ShadingFrame& frame);
    ~ShadingUnit() override;

    /// Bind the channels; tex_req / tex_resp may be null when the frame has no textures.
    void bind(rtl::Channel<rtl::RayPacket>& packets, rtl::Channel<rtl::PacketResult>& results,
              rtl::Channel<rtl::MemRequest>& shade_req, rtl::Channel<rtl::MemResponse>& shade_resp,
              rtl::Channel<rtl::MemRequest>* tex_req, rtl::Channel<rtl::MemResponse>* tex_resp,
              rtl::Channel<rtl::MemRequest>& fb_req, rtl::Channel<rtl::MemResponse>& fb_resp);

    const ShadingUnitConfig& config() const { return cfg_; }
    const ShadingFrame& frame() const { return frame_; }
    const ShadingUnitStats& stats() const { return stats_; }
    /// Every tile of this unit generated, every pixel written and acknowledged.
    bool done() const;
    /// Tiles of this unit (the frame's tiles t with t % pipelines == pipeline).
    uint64_t tilesTotal() const;
    /// Tiles whose every pixel is written and acknowledged.
    uint64_t tilesDone() const;
    /// Cycles per tile of this unit's finished tiles (0 for the others).
    const TileCycles& tileCycles() const { return tiles_; }
    /// Record TileEvents from now on (off by default: a run that reads none keeps none).
    void recordTileEvents() { record_tile_events_ = true; }
    /// The tile events of the edges since the caller last cleared them, in order.
    std::vector<TileEvent>& tileEvents() { return tile_events_; }
    /// A counter that changes whenever the unit makes progress (for the watchdog).
    uint64_t progress() const { return progress_; }
    /// What the unit holds and waits for (watchdog dump).
    std::string describe() const;

    /// Register every counter under `prefix` (e.g. "pipeline0.rgs").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

private:
    struct Impl;  ///< the ray trees, queues and timing state (shading_unit.cpp)
    void tick();

    ShadingUnitConfig cfg_;
    ShadingFrame frame_;
    ShadingUnitStats stats_;
    TileCycles tiles_;
    uint64_t progress_ = 0;
    bool record_tile_events_ = false;
    std::vector<TileEvent> tile_events_;
    Impl* impl_ = nullptr;
};

}  // namespace rtsim::rgs
