// The functional packet model of the chip, shared by the tlm and analytic modes: it
// enumerates exactly the packets the chip's shading units form (primary tiles in walk order
// per pipeline, then the shadow / reflection / refraction packets each shaded packet spawns)
// and walks each with the traversal unit's lock-step rules (traversal_unit/packet_walk.h),
// the list unit's line-split list reads and the intersection unit's lane tests
// (intersection_unit/lane_test.h), shading each hit lane with the shading unit's function
// (shading_unit/lane_shading.h). Its counters equal the cycle model's
// (tests/sim/fidelity/fidelity_analytic_test.cpp). Each packet's work is handed out as a
// PacketWork: counters plus the ordered stream of cache accesses, grouped into the serial
// steps of the packet (node fetch, leaf list, leaf triangles, shading records), which the tlm
// mode times with resource occupancy and the analytic mode feeds to its cache models.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "rtl_model/payloads.h"
#include "scene/memory_image.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/config/chip_config.h"

namespace rtsim::fidelity {

/// One request a unit sends its cache: one line piece of a record.
struct CacheAccess {
    CacheKind kind = CacheKind::Node;  ///< which cache
    uint64_t addr = 0;                 ///< byte address (the piece lies within one line)
    uint32_t size = 0;                 ///< bytes
    uint32_t group = 0;                ///< the packet's serial step it belongs to (PacketWork)
};

/// The shared datapath a step of a packet's work occupies (queued for by the packets in
/// flight).
enum class Resource : uint8_t {
    None,          ///< no shared datapath
    StepDatapath,  ///< the TU's step datapath (one start per cycle)
    Intersection,  ///< the IU (fed by the LU): a leaf's jobs
    Shading,       ///< the RGS's shading pipeline entry
};
inline constexpr int kResources = 4;

/// What a serial step of a packet's work is (the unit that does it).
enum class StepKind : uint8_t {
    Start,      ///< no lane enters the tree: the packet is answered at once
    Node,       ///< TU: one node fetched and stepped
    List,       ///< LU: a leaf's list lines read
    Triangles,  ///< LU emission and IU: the leaf's jobs (record reads, lane tests)
    Fetch,      ///< RGS: one stage of the hit lanes' record reads (vertex and shading records,
                ///< materials, texture headers, texels)
    Shade,      ///< RGS: the hit lanes through the shading pipeline
};

/// A serial step of a packet's work: its accesses are issued together; the step ends when the
/// slowest is answered, plus `busy` cycles on `resource` and `fixed` cycles of pipeline
/// latency.
struct WorkGroup {
    uint32_t fixed = 0;  ///< pipeline latency after the data is back (cycles)
    uint32_t busy = 0;   ///< cycles the step occupies `resource` (cycles)
    Resource resource = Resource::None;  ///< the shared datapath it occupies
    bool traversal = true;  ///< part of the traversal (holds a TU thread); false: shading
    StepKind kind = StepKind::Start;  ///< which step it is
    uint32_t jobs = 0;   ///< Triangles: intersection jobs (list entries, one record each)
    uint32_t beats = 0;  ///< Triangles: IU issue cycles of each job (ceil(lanes / iu lanes))
};

/// The work counters of one packet (or, summed, of a pipeline), named as the chip's
/// statistics ("pipeline<p>.<unit>.<name>").
struct WorkCounters {
    std::array<uint64_t, rtl::kRayKinds> packets{};  ///< rgs.packets.<kind>: packets sent
    std::array<uint64_t, rtl::kRayKinds> rays{};     ///< rgs.rays.<kind>: rays sent
    uint64_t lanes_shaded = 0;            ///< rgs.lanes_shaded: hit lanes shaded
    uint64_t shading_requests = 0;        ///< rgs.shading_requests: reads to the shading cache
    uint64_t shading_bytes_requested = 0;  ///< rgs.shading_bytes_requested (bytes)
    uint64_t texture_requests = 0;        ///< rgs.texture_requests: reads to the texture cache
    uint64_t texture_bytes_requested = 0;  ///< rgs.texture_bytes_requested (bytes)
    uint64_t pixels = 0;                  ///< rgs.pixels: pixels written
    uint64_t framebuffer_bytes = 0;       ///< rgs.framebuffer_bytes: bytes written (bytes)
    uint64_t tu_packets = 0;              ///< tu.packets: packets traversed
    uint64_t tu_rays = 0;                 ///< tu.rays: lanes holding a ray
    uint64_t traversal_steps = 0;         ///< tu.traversal_steps: packet steps at inner nodes
    uint64_t lane_steps = 0;              ///< tu.lane_steps: active lanes summed over steps
    uint64_t leaves_visited = 0;          ///< tu.leaves_visited: non-empty leaf visits
    uint64_t empty_leaves_visited = 0;    ///< tu.empty_leaves_visited: empty leaf visits
    uint64_t lane_leaf_visits = 0;        ///< tu.lane_leaf_visits: lanes over leaf visits
    uint64_t intersection_results = 0;    ///< tu.intersection_results: IU results taken
    uint64_t node_requests = 0;           ///< tu.node_requests: node reads
    uint64_t node_bytes_requested = 0;    ///< tu.node_bytes_requested (bytes)
    uint64_t stack_pushes = 0;            ///< tu.stack_pushes: stack entries pushed
    uint64_t stack_pops = 0;              ///< tu.stack_pops: stack entries popped
    uint64_t max_stack_depth = 0;         ///< tu.max_stack_depth: deepest stack (entries)
    uint64_t early_terminated_lanes = 0;  ///< tu.early_terminated_lanes: lanes dropped at pops
    uint64_t leaf_requests = 0;           ///< lu.leaf_requests: leaves the LU took
    uint64_t ids = 0;                     ///< lu.ids: intersection jobs (list entries)
    uint64_t line_requests = 0;           ///< lu.line_requests: list reads (one per line)
    uint64_t list_bytes_requested = 0;    ///< lu.list_bytes_requested (bytes)
    uint64_t jobs = 0;                    ///< iu.jobs: jobs (triangles) taken
    uint64_t lane_tests = 0;              ///< iu.lane_tests: ray-triangle tests
    uint64_t iu_hits = 0;                 ///< iu.hits: tests that crossed
    uint64_t record_requests = 0;         ///< iu.record_requests: triangle record reads
    uint64_t record_bytes_requested = 0;  ///< iu.record_bytes_requested (bytes)
    uint64_t iu_issue_cycles = 0;         ///< IU beats: sum over jobs of ceil(lanes / iu lanes)

    /// Add `o` (max_stack_depth: the larger).
    WorkCounters& operator+=(const WorkCounters& o);
};

/// The work of one packet: what it is, its counters, its accesses in issue order, grouped.
struct PacketWork {
    uint32_t pipeline = 0;  ///< pipeline whose units handle it
    uint64_t seq = 0;       ///< position among the pipeline's packets (enumeration order)
    uint64_t parent = UINT64_MAX;  ///< seq of the packet whose shading spawned it (primary: none)
    uint32_t tree = 0;      ///< walk position of its primary tile in the pipeline
    rtl::RayKind kind = rtl::RayKind::Primary;  ///< ray kind
    uint64_t lane_mask = 0;  ///< lanes holding a ray
    WorkCounters counters;   ///< this packet's contribution to the pipeline's counters
    std::vector<WorkGroup> groups;      ///< its serial steps, in order
    std::vector<CacheAccess> accesses;  ///< every cache access, in issue order (by group)
    /// Primary packets: the framebuffer writes of the tile's rows once its ray trees are
    /// shaded (ChipConfig::framebufferWriteBytes pieces, row by row); empty otherwise.
    std::vector<rtl::LineAccess> framebuffer_writes;
};

/// Per-lane hit of a packet (for the check against the golden model).
using PacketHitObserver =
    std::function<void(const rtl::RayPacket& packet, const rtl::PacketResult& result)>;

/// Functional packet-level model of the chip: enumerates and walks every packet of a frame.
class PacketModel {
public:
    /// The chip of `cfg` rendering `frame` (pipeline / pipelines set per pipeline here; only
    /// the walk positions frame.sample_positions when it has any, as the chip does) over
    /// `image` (read only; its bytes are what the units would read). Both must outlive it.
    PacketModel(const ChipConfig& cfg, const MemoryImage& image, const rgs::ShadingFrame& frame);
    ~PacketModel();
    PacketModel(const PacketModel&) = delete;
    PacketModel& operator=(const PacketModel&) = delete;

    /// Pipelines of the chip.
    uint32_t pipelines() const;
    /// The next packet of pipeline `p` in the order its shading unit would send it (queued
    /// secondary packets first, then the next primary tile), walked to its result: fills
    /// `work`; false when the pipeline has no packet left. The framebuffer writes of the
    /// pipeline's pixels are counted with its first packet.
    bool next(uint32_t p, PacketWork& work);
    /// Secondary packets of pipeline `p` queued (spawned by packets already walked, not yet
    /// handed out by next()).
    size_t queuedSecondary(uint32_t p) const;
    /// Called with every packet and its result (e.g. to compare hits with the golden model).
    void setHitObserver(PacketHitObserver observer);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rtsim::fidelity
