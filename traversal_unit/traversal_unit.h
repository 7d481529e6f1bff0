// The traversal unit (TU): lock-step packet traversal of the kd-tree. It takes ray packets
// from the shading unit, holds up to `threads` of them at once, walks each packet down the
// tree fetching 8-byte nodes through the node cache, sends the leaves the packet reaches to
// the list unit (which feeds the intersection unit), keeps each lane's closest hit from the
// intersection results, and returns one PacketResult per packet.
//
// Function (bit-exact with the golden model, datapath/kd_traversal.h):
//  - On accept, each lane's ray is written to the RayBuffer (for the IU), prepared with
//    makeTraversalRay and clipped to the root cell with clipRayToBox; untraceable rays and
//    rays that miss the root cell are inactive (miss) from the start.
//  - At an inner node every active lane runs kdTraversalStep on its own interval; the packet
//    visits a child if any lane visits it (per-lane masks and intervals). When both children
//    are visited, the packet descends first into the child the majority of its lanes visit
//    first (ties: the left child) and pushes the other with its lanes and their intervals.
//  - At a non-empty leaf the packet sends one LeafRequest (lanes active in the leaf) to the
//    list unit and waits for the leaf's `count` IntersectionResults; each lane applies
//    closerHit to its candidates. Any-hit packets retire a lane at its first hit (the first
//    result taken that hits it: PacketResult::hits[lane]); the leaf's other results are
//    still taken before the packet moves on (the IU reads the thread's rays until then).
//    LeafRequest: thread = tag = the thread, lane_mask = the lanes at the leaf.
//  - A stack pop drops the lanes of the entry for which hit.t + hit_margin < tnear (the
//    kd-tree early-termination rule of the golden model); an entry left with no lane is
//    skipped. The packet is done when its stack is empty, or, for any-hit, when every lane is
//    occluded.
//  - traversal.format (cfg.format) other than "float": every lane's preparation, root clip
//    and step compute in that format with conservative intervals (PacketWalk::beginInFormat,
//    stepInFormat; datapath/chip_formats.h), the golden model's format traversal; the
//    early-termination rule uses the format ray's hit margin. Timing is unchanged: a step
//    costs step_latency whatever the format (its datapath cost is `rtsim precision`'s area
//    estimate, not simulated). A coarse format visits many more cells (no work cap here).
//  Every lane therefore tests a superset of the triangles the golden model's single-ray
//  traversal tests, and its hit (min over (t, id)) is the same.
//  - Two-level scenes (cfg.two_level; traversal_unit_config.h): the packet walks the
//    top-level tree with its world rays (the same steps, early termination and pops). At a
//    non-empty top-level leaf it enters the leaf's instances one after another, in list
//    order: for each, a TransformJob (the list entry, the lanes at the leaf that are still
//    active, their world rays) goes to the transformation unit, and its TransformResult's
//    object-space rays are written to the RayBuffer and begin an object walk (the same walk
//    from the instance's root node, clipped to the object's root cell, with the lanes' best
//    hits so far) whose leaves go to the list unit with the instance's record base and first
//    triangle id. When the object walk's stack (above the entries of the top level) is empty,
//    or every lane is occluded, the lanes' best hits return to the top-level walk, and the
//    hit instance is noted per lane (PacketResult::instance); then the next instance, or the
//    top-level pop. The golden model's two-level tracer visits the same instances per ray
//    (golden/tracer_instances.cpp), so the hits are the same.
//
// Timing (cycles are rising clock edges counted alike by every module; channels are
// registered, rtl_model/channel.h: an item pushed at cycle c is visible from c + 1):
//  - Accept: a packet visible on packet_in is taken (at most one per cycle) when a thread is
//    free (lowest free thread; a thread freed by a result push in a cycle may be taken in
//    that same cycle). Its rays are written to the RayBuffer then, and its root node request
//    is pushed to node_req_out in the accept cycle (when the channel has room). A packet with
//    no lane entering the tree (all empty, untraceable or outside the root cell) sends no
//    request: it is finished in its accept cycle.
//  - Node request: a read of 8 bytes at nodes_base + 8 * node through node_req_out
//    (tag = thread). Requests wait in a FIFO while node_req_out is full; every cycle as many
//    as have room are pushed, oldest first. Every node response visible on node_resp_in is
//    taken in the cycle it becomes visible.
//  - Step: a thread whose node response is taken at cycle D starts its step in the first
//    cycle >= D in which the step datapath is free of other starts (one start per cycle, in
//    the order responses were taken). Every node (inner, leaf or empty leaf) goes through
//    the step datapath; the thread's next action issues at S + step_latency - 1 for a step
//    started at S (so in cycle S itself when step_latency = 1). The action of an inner node
//    is the child's node request (or, if no lane visits a child, a stack pop); of a
//    non-empty leaf, the LeafRequest (pushed to leaf_out then, or queued while it is full);
//    of an empty leaf, a stack pop.
//  - Leaf: every IntersectionResult visible on hit_in is taken in the cycle it becomes
//    visible (any number per cycle); a thread whose last result of the leaf is taken at R
//    does its stack pop at R + 1.
//  - Pop: all entries that are skipped and the one kept are popped in one cycle; the kept
//    entry's node request is pushed in that cycle. An empty stack (or, for any-hit, every
//    lane occluded) finishes the packet in that cycle.
//  - Result: a packet finished at cycle F is pushed to result_out at F + 1 (visible at
//    F + 2), or later while result_out is full (its thread stays held meanwhile; one result
//    per cycle, oldest finished first). Its thread and RayBuffer lanes are free from the push.
//  - Instances (two-level): the leaf's action pushes the first instance's TransformJob to
//    transform_out (queued while it is full, like node requests); every TransformResult
//    visible on transform_in is taken in the cycle it becomes visible, and in that cycle the
//    object walk's root node request is pushed (or, if no lane enters the object, the next
//    instance's job or the top-level pop follows at once). The object walk's last pop leaves
//    the object in its cycle: the next instance's job is pushed, or the top-level pop runs, in
//    that same cycle.
//  So a single-lane packet accepted at a into an idle unit whose node memory answers a
//  request pushed at c at c + 1 + L visits its n-th node's request at a + (n - 1)(L +
//  step_latency) as long as it meets only inner nodes and empty leaves, and a packet whose
//  walk is n such nodes is visible on result_out at a + n (L + step_latency) + 2
//  (tests/tu_test.cpp derives leaf visits from the list and intersection units' contracts).
//
// Statistics (registerStats): packets, results, rays, traversal steps, lane steps (active
// lanes summed over steps: packet_occupancy = lane_steps / (traversal_steps * lanes)), leaves
// visited (non-empty: one leaf request each; empty), lane leaf visits, intersection results,
// node requests and bytes, stack pushes / pops / max depth,
// early-terminated lanes, and the UnitActivity breakdown (busy = the step datapath holds a
// step, started this cycle or in flight, or a result was pushed; stall_output = not busy, a
// finished packet waits for result_out; stall_memory = not busy, threads held, waiting on
// node responses or intersection results; idle = no thread held; slots_full = a packet
// waits and every thread is held; request_full = a node or leaf request waited for room).
// Two-level scenes add (registered only then) top-level steps, leaves (non-empty) and empty
// leaves, transform jobs (packet instance visits) and lane instance visits; the other
// counters are the objects' walks.
// Invariants: node_requests = traversal_steps + leaves_visited + empty_leaves_visited (every
// node fetched is stepped once; two-level: + top_level_steps + top_level_leaves +
// top_level_empty_leaves); lane_steps <= traversal_steps * lanes; leaves_visited =
// the leaf requests sent; intersection_results = the sum of the counts of the leaves sent;
// stack_pops <= stack_pushes (any-hit packets may finish with entries left, cleared).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <systemc>

#include "datapath/kd_node.h"
#include "datapath/kd_traversal.h"
#include "datapath/kd_traversal_format.h"
#include "datapath/ray.h"
#include "datapath/ray_box.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/fifo.h"
#include "rtl_model/payloads.h"
#include "rtl_model/ray_buffer.h"
#include "rtl_model/stack_memory.h"
#include "rtl_model/unit_activity.h"
#include "traversal_unit/packet_walk.h"
#include "traversal_unit/traversal_unit_config.h"
#include "traversal_unit/traversal_unit_stats.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::tu {

class TraversalUnit : public sc_core::sc_module, public rtl::Clocked {
  public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (TraversalUnit::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;

    /// Ray packets from the shading unit (one taken per cycle at most).
    rtl::Channel<rtl::RayPacket>* packet_in = nullptr;
    /// Packet results to the shading unit, one per packet.
    rtl::Channel<rtl::PacketResult>* result_out = nullptr;
    /// Leaves reached, to the list unit (tag = thread).
    rtl::Channel<rtl::LeafRequest>* leaf_out = nullptr;
    /// Intersection results from the intersection unit.
    rtl::Channel<rtl::IntersectionResult>* hit_in = nullptr;
    /// Node reads to the node cache (8 bytes, tag = thread).
    rtl::Channel<rtl::MemRequest>* node_req_out = nullptr;
    /// Node data from the node cache.
    rtl::Channel<rtl::MemResponse>* node_resp_in = nullptr;

    SC_HAS_PROCESS(TraversalUnit);
    /// `rays` (threads x lanes) is written on every accept and read by the IU; cfg is
    /// validated here.
    TraversalUnit(sc_core::sc_module_name name, const TraversalUnitConfig& cfg,
                  rtl::RayBuffer& rays);

    /// Two-level scenes: the channels to and from the transformation unit (cfg.two_level).
    rtl::Channel<rtl::TransformJob>* transform_out = nullptr;
    rtl::Channel<rtl::TransformResult>* transform_in = nullptr;

    /// Bind the six channels.
    void bind(rtl::Channel<rtl::RayPacket>& packets, rtl::Channel<rtl::PacketResult>& results,
              rtl::Channel<rtl::LeafRequest>& leaves, rtl::Channel<rtl::IntersectionResult>& hits,
              rtl::Channel<rtl::MemRequest>& node_req, rtl::Channel<rtl::MemResponse>& node_resp);
    /// Bind the transformation unit's channels (two-level scenes).
    void bindTransformation(rtl::Channel<rtl::TransformJob>& jobs,
                            rtl::Channel<rtl::TransformResult>& results) {
        transform_out = &jobs;
        transform_in = &results;
    }

    const TraversalUnitConfig& config() const { return cfg_; }
    const TraversalUnitStats& stats() const { return stats_; }
    /// True when no thread is held.
    bool idle() const;
    /// A counter that changes whenever the unit makes progress (for the watchdog).
    uint64_t progress() const { return progress_; }
    /// One line per held thread: its packet, state and what it waits for (watchdog dump).
    std::string describe() const;

    /// Called for every packet accepted, in its accept cycle: (cycle from 0, the packet as
    /// taken). Unset (the default) costs one test per accepted packet.
    using AcceptObserver = std::function<void(uint64_t cycle, const rtl::RayPacket& packet)>;
    void setAcceptObserver(AcceptObserver observer) { accept_observer_ = std::move(observer); }

    /// Register every counter and packet_occupancy = lane_steps / (traversal_steps * lanes)
    /// under `prefix` (e.g. "pipeline0.tu").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

  private:
    /// A deferred cell: the node, the lanes that visit it and their intervals inside it.
    using StackEntry = PacketCell;
    enum class State : uint8_t {
        Free,      ///< no packet
        WaitNode,  ///< node request queued or sent, response not yet taken
        WaitStep,  ///< node taken, waiting for the step datapath
        Stepping,  ///< in the step datapath; `action` issues at action_cycle
        WaitLeaf,  ///< leaf request queued or sent; `pending` results outstanding
        WaitTransform,  ///< two-level: transform job queued or sent, result not yet taken
        PopDue,    ///< all leaf results taken; the stack pop issues at action_cycle
        Done,      ///< result ready from action_cycle + 1, waiting for result_out
    };
    enum class Action : uint8_t { NodeRequest, LeafRequest, Pop, Instances };
    /// One packet slot.
    struct Thread {
        State state = State::Free;
        Action action = Action::NodeRequest;
        uint64_t action_cycle = 0;  ///< Stepping / PopDue: action cycle; Done: finish cycle
        uint64_t done_seq = 0;      ///< order of finishing (results leave oldest first)
        uint32_t packet_id = 0;
        rtl::RayKind kind = rtl::RayKind::Primary;
        KdNode node_data;        ///< the current node, once taken
        uint32_t pending = 0;    ///< WaitLeaf: results still to take
        uint64_t leaf_mask = 0;  ///< WaitLeaf: lanes of the leaf request
        PacketWalk walk;         ///< the packet's function state (lanes, cell, hits); two-level:
                                 ///< the top-level walk
    };
    /// A thread's state for the level change of a two-level scene (held per thread only when
    /// cfg.two_level).
    struct Level {
        bool in_object = false;   ///< the object walk is the current one
        PacketWalk object;        ///< the walk in the current instance's object
        uint32_t leaf_first = 0;  ///< the top-level leaf's first list entry
        uint32_t leaf_count = 0;  ///< its instances
        uint32_t leaf_next = 0;   ///< the next of them to enter
        uint64_t leaf_lanes = 0;  ///< the lanes at the leaf
        unsigned stack_base = 0;  ///< the stack's size when the object was entered
        uint32_t instance = 0;    ///< the instance entered
        uint32_t record_base = 0, id_base = 0;  ///< its record base and first triangle id
        std::array<Ray, rtl::kMaxPacketLanes> world{};        ///< per lane: the world ray
        std::array<uint32_t, rtl::kMaxPacketLanes> hit_instance{};  ///< per lane: the hit's
    };
    /// The walk thread t steps now: its object walk inside an instance, else its walk.
    PacketWalk& walkOf(int t) {
        return levels_.empty() || !levels_[size_t(t)].in_object ? threads_[size_t(t)].walk
                                                                : levels_[size_t(t)].object;
    }
    const PacketWalk& walkOf(int t) const { return const_cast<TraversalUnit*>(this)->walkOf(t); }
    /// The byte address of node `node` of the tree thread t walks now.
    uint64_t nodeAddr(int t, uint32_t node) const {
        const bool top = cfg_.two_level && !levels_[size_t(t)].in_object;
        return (top ? cfg_.top_nodes_base : cfg_.nodes_base) + 8 * uint64_t(node);
    }

    void tick();
    void takeNodeResponses();
    void takeResults();
    void startStep();
    void step(int t);
    void doActions();
    void pop(int t);
    void finish(int t);
    void output();
    void accept();
    void sendRequests();
    void account();
    void requestNode(int t);
    void syncStackStats();
    void takeTransformResults();
    void enterNextInstance(int t);
    void leaveObject(int t);

    TraversalUnitConfig cfg_;
    rtl::RayBuffer& rays_;
    TraversalUnitStats stats_;
    uint64_t progress_ = 0;
    uint64_t cycle_ = 0;     ///< rising edges seen
    uint64_t done_seq_ = 0;  ///< finished packets so far
    std::vector<Thread> threads_;
    /// traversal.format not "float": the format, and each thread's lanes prepared in it
    /// (FormatLanes); empty for the float datapath. Chosen once: every step and pop branches
    /// on it once, not per operation.
    std::optional<TraversalPrecision> precision_;
    std::vector<FormatLanes> format_lanes_;
    rtl::StackMemory<StackEntry> stack_;
    std::deque<int> step_queue_;               ///< threads waiting for the step datapath
    std::deque<int> node_queue_;               ///< threads whose node request waits to be sent
    rtl::Fifo<rtl::LeafRequest> leaf_queue_;   ///< leaf requests waiting to be sent
    std::vector<Level> levels_;                ///< per thread, two-level scenes only
    rtl::Fifo<rtl::TransformJob> transform_queue_;  ///< transform jobs waiting to be sent
    uint64_t step_busy_until_ = 0;             ///< a step is in the datapath while cycle_ < this
    bool busy_ = false;            ///< this cycle: a step started or a result was pushed
    bool acted_ = false;           ///< this cycle: a step started or a thread's action ran
    static constexpr uint64_t kNoAction = UINT64_MAX;
    uint64_t next_action_ = kNoAction;  ///< earliest action_cycle of a Stepping or PopDue thread
    uint32_t done_threads_ = 0;         ///< threads in State::Done
    bool output_blocked_ = false;  ///< this cycle: a finished packet met a full result_out
    AcceptObserver accept_observer_;
};

}  // namespace rtsim::tu
