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

#include "intersection_unit/intersection_unit_stats.h"
#include "rtl_model/payloads.h"
#include "scene/memory_image.h"
#include "shading_unit/shading_unit_config.h"
#include "shading_unit/shading_unit_stats.h"
#include "sim/config/chip_config.h"
#include "traversal_unit/list_unit_stats.h"
#include "traversal_unit/traversal_unit_stats.h"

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

/// The work counters of one packet (or, summed, of a pipeline): the units' own counter
/// structs, declared once beside each unit (traversal_unit/traversal_unit_stats.h, ...), so
/// that every mode reports them under the chip's names ("pipeline<p>.<unit>.<name>"); the
/// units' activity counters stay zero (a packet model has no clock).
struct WorkCounters {
    rgs::ShadingUnitStats rgs;     ///< the shading unit's counters (its work: packets, rays, ...)
    tu::TraversalUnitStats tu;     ///< the traversal unit's
    tu::ListUnitStats lu;          ///< the list unit's
    iu::IntersectionUnitStats iu;  ///< the intersection unit's
    uint64_t iu_issue_cycles = 0;  ///< IU beats: sum over jobs of ceil(lanes / iu lanes)

    /// Add `o` (the units' own sums).
    WorkCounters& operator+=(const WorkCounters& o) {
        rgs += o.rgs;
        tu += o.tu;
        lu += o.lu;
        iu += o.iu;
        iu_issue_cycles += o.iu_issue_cycles;
        return *this;
    }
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
    /// `threads` (0: every core) walk the frame's ray trees: the caller's thread and
    /// threads - 1 helpers, started by the first next(), which walk the trees ahead of it (at
    /// most 2 x threads per pipeline). The packets, their order and their work are the same for
    /// any count; only the observer then runs on several threads at once.
    PacketModel(const ChipConfig& cfg, const MemoryImage& image, const rgs::ShadingFrame& frame,
                unsigned threads = 1);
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
    /// Called with every packet and its result (e.g. to compare hits with the golden model),
    /// on the thread that walks it: with threads > 1, from several threads at once and not in
    /// the order next() hands the packets out (the packet's id is its position in its ray
    /// tree). Set it before the first next().
    void setHitObserver(PacketHitObserver observer);
    /// Threads walking the trees (the constructor's, 0 resolved to the cores).
    unsigned threads() const;

private:
    struct Setup;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rtsim::fidelity
