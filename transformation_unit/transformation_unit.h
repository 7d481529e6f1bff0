// The transformation unit (XU) of two-level scenes: when a packet's traversal reaches a leaf of
// the top-level kd-tree, the traversal unit sends one job per instance the leaf lists; the XU
// reads the instance's index and record and takes the lanes' world rays into the instance's
// object space, and the traversal unit then walks the object's tree with them. Built only for
// a scene with more than one instance or a non-identity transform (DESIGN.md, "Scenes over
// time").
//
// Function: each lane's object ray is transformRay(record.to_object, identity flag, world ray)
// (datapath/affine_transform.h), the golden model's two-level tracer's call, so the chip and
// the golden model test the same object-space rays bit for bit.
//
// Contract (cycles are rising clock edges counted alike by every module; channels are
// registered, rtl_model/channel.h: an item pushed at cycle c is visible from c + 1):
//  - Accept: a job visible on job_in is taken (at most one per cycle) when a slot is free
//    (jobs_in_flight slots); its list entry request (4 bytes at top_lists_base + 4 *
//    list_index) joins the request FIFO in that cycle.
//  - Memory: requests wait in a FIFO and are pushed to mem_req_out, oldest first, as many per
//    cycle as it has room for (tag = tag_base + slot * kTags + piece; kIdPiece for the list
//    entry). The
//    cycle the list entry is taken, the instance's 144-byte record (instances_base + 144 *
//    instance) joins the FIFO, split at line_bytes boundaries. The job is complete in the cycle
//    its record's last piece is taken (D).
//  - Beats: from cycle D + 1, the oldest complete job issues `lanes` of its remaining lanes
//    per cycle (lowest lane first), one job at a time: a job of k lanes issues in
//    max(1, ceil(k / lanes)) consecutive cycles. With `shared`, every beat's cycle is claimed
//    from the pipeline's intersection unit the cycle before (rtl_model/shared_issue.h), which
//    issues no test in it; the XU's own timing is the same either way.
//  - Result: a job whose last beat issues at B has its TransformResult pushed at
//    B + latency - 1 (visible at B + latency); results leave in beat order, one per cycle, and
//    wait (the beats going on) while result_out is full.
// Statistics: jobs, results, transforms (lanes), identity transforms, beats, record requests
// and bytes, and the UnitActivity breakdown (busy = a beat issued or a result in the
// pipeline; stall_output = not busy, a result waits for result_out; stall_memory = not busy,
// jobs held waiting on memory; idle = no job held; slots_full = a job waits and every slot is
// held; request_full = a request waited for room).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <systemc>

#include "datapath/instance_record.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/fifo.h"
#include "rtl_model/job_unit_ports.h"
#include "rtl_model/payloads.h"
#include "rtl_model/shared_issue.h"
#include "transformation_unit/transformation_unit_config.h"
#include "transformation_unit/transformation_unit_stats.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::xu {

// Ports (rtl_model/job_unit_ports.h): job_in, instance entries from the traversal unit;
// result_out, object-space rays to it, one result per job; mem_req_out / mem_resp_in, list
// entry and instance record reads through the node cache's arbiter.
class TransformationUnit
    : public sc_core::sc_module,
      public rtl::Clocked,
      public rtl::JobUnitPorts<rtl::TransformJob, rtl::TransformResult> {
  public:
    /// Instance records are 144 bytes: at most 144 / 16 + 1 pieces on the shortest lines.
    static constexpr int kRecordPieces = int(sizeof(InstanceRecord) / rtl::kMinLineBytes) + 1;
    /// The piece index of the list entry read; tags are slot * kTags + piece.
    static constexpr uint32_t kIdPiece = uint32_t(kRecordPieces);
    static constexpr uint32_t kTags = kIdPiece + 1;

    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(TransformationUnit);
    /// `shared` (when cfg.shared) is the issue stage claimed from the pipeline's IU; cfg is
    /// validated here.
    TransformationUnit(sc_core::sc_module_name name, const TransformationUnitConfig& cfg,
                       rtl::SharedIssue* shared);

    const TransformationUnitConfig& config() const { return cfg_; }
    const TransformationUnitStats& stats() const { return stats_; }
    /// True when no job is held and no result is in flight.
    bool idle() const;
    /// One line per held job (watchdog dump).
    std::string describe() const;
    /// Register every counter under `prefix` (e.g. "pipeline0.xu").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

  private:
    struct Slot {
        bool used = false;
        bool have_id = false;   ///< the list entry arrived (instance known)
        bool complete = false;  ///< every record piece arrived
        uint64_t complete_cycle = 0;
        rtl::TransformJob job;
        uint32_t instance = 0;
        int pieces = 0, arrived = 0;
        rtl::LineAccess piece[kRecordPieces];
        uint8_t bytes[sizeof(InstanceRecord)] = {};
        uint64_t remaining = 0;  ///< lanes still to transform
        rtl::TransformResult result;
    };
    struct InFlight {
        uint64_t push_cycle = 0;  ///< first cycle it may be pushed
        rtl::TransformResult result;
    };

    void tick();
    void takeResponses();
    void issue();
    void output();
    void accept();
    void sendRequests();
    void account();
    void request(uint32_t slot, uint32_t piece, uint64_t addr, uint32_t size);
    /// The slot whose beat issues at `cycle`, or -1.
    int nextBeat(uint64_t cycle) const;

    TransformationUnitConfig cfg_;
    rtl::SharedIssue* shared_;
    TransformationUnitStats stats_;
    uint64_t cycle_ = 0;
    std::vector<Slot> slots_;
    std::deque<int> complete_order_;        ///< complete slots, oldest first
    rtl::Fifo<rtl::MemRequest> requests_;  ///< requests waiting for mem_req_out
    rtl::Fifo<InFlight> pipe_;             ///< results in the pipeline, oldest first
    bool beat_ = false;         ///< this cycle: a beat issued
    bool acted_ = false;        ///< this cycle: a beat issued or a result left
    bool output_blocked_ = false;
};

}  // namespace rtsim::xu
