// The intersection unit (IU): takes jobs "test triangle T against lanes M of packet P", fetches
// the triangle's 48-byte record through the triangle cache, and runs the ray-triangle tests of
// the job's lanes in a pipelined datapath, `lanes` tests started per cycle.
//
// Contract (cycles are rising clock edges counted alike by every module; channels are
// registered, rtl_model/channel.h: an item pushed at cycle c is visible from c + 1):
//  - Accept: a job visible on job_in is taken (at most one per cycle) when a job slot is free
//    (jobs_in_flight slots; a slot freed by issue in a cycle may be taken in that same cycle)
//    and mem_req_out has room for all the record's pieces. In that cycle the record
//    [triangles_base + 48 * (record_base + tri_id), + 48) is split at line_bytes boundaries
//    and its 1 to 3 pieces (3 only for 16-byte lines) are pushed to mem_req_out (tag = slot *
//    kMaxRecordPieces + piece index).
//  - Record: every response visible on mem_resp_in is taken in the cycle it becomes visible;
//    the record is complete in the cycle D its last piece is taken.
//  - Issue: each cycle the oldest complete job (in completion order) issues up to `lanes` of
//    its remaining lanes (lowest lane first), so a job of k lanes issues in
//    n = max(1, ceil(k / lanes)) consecutive cycles, D .. D + n - 1 at the earliest. Each test
//    is intersectTriangleWith<test> on the lane's PreparedRay of the RayBuffer with an empty Hit
//    (intersection.format other than "float": intersectTriangleInFormat on the lane's ray
//    prepared in that format, the golden model's format test; the same cycles, since the
//    datapath cost of a format is `rtsim precision`'s area estimate, not simulated).
//    Its slot is free once its last beat has issued.
//  - Result: the job's IntersectionResult is visible on result_out exactly `latency` cycles
//    after its last issue cycle, when result_out does not back-pressure. With a job pushed at
//    P and a memory that makes piece responses visible at D (the latest one for several pieces):
//    result visible at D + max(1, ceil(k / lanes)) - 1 + latency. With no contention the job is
//    taken at P + 1 and its requests pushed at P + 1.
//  - Order: results leave in the order jobs complete their records, so they leave in job order
//    whenever the memory answers in request order; they may leave out of job order only when
//    records return out of order.
//  - Shared issue stage (shareIssue, two-level scenes with transformation.shared): in a cycle
//    claimed by the transformation unit (rtl_model/shared_issue.h) no test beat issues (the
//    cycle counts as busy and in shared_cycles); the results in the pipeline still move.
//  - Back-pressure: the pipeline is a stall-all pipe: if the result due in a cycle cannot be
//    pushed (result_out full), nothing issues and nothing moves in that cycle (counted as
//    stall_output_cycles); jobs are still accepted and responses still taken meanwhile.
#pragma once

#include <algorithm>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <systemc>

#include "datapath/number_format.h"
#include "datapath/triangle_record.h"
#include "intersection_unit/intersection_unit_stats.h"
#include "intersection_unit/iu_config.h"
#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/fifo.h"
#include "rtl_model/job_unit_ports.h"
#include "rtl_model/payloads.h"
#include "rtl_model/ray_buffer.h"
#include "rtl_model/shared_issue.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::iu {

// Ports (rtl_model/job_unit_ports.h): job_in, jobs from the list unit / traversal; result_out,
// results to the traversal unit; mem_req_out / mem_resp_in, record reads from the triangle
// cache (tag = slot * kMaxRecordPieces + piece).
class IntersectionUnit
    : public sc_core::sc_module,
      public rtl::Clocked,
      public rtl::JobUnitPorts<rtl::IntersectionJob, rtl::IntersectionResult> {
public:
    /// The most line pieces of a record: a 48-byte record on the shortest lines (16 bytes).
    static constexpr int kMaxRecordPieces = int(kTriangleRecordBytes / rtl::kMinLineBytes) + 1;
    /// The most pieces a record takes on lines of `line_bytes` (records start at multiples of
    /// 48 from a line-aligned base): 3 on 16-byte lines, else 2. The request channel must hold
    /// that many for a job to be accepted.
    static int recordPieces(uint32_t line_bytes) {
        int most = 0;
        rtl::LineAccess pieces[kMaxRecordPieces];
        for (uint32_t k = 0; k < line_bytes / rtl::kMinLineBytes; ++k)
            most = std::max(most, rtl::splitIntoLineAccesses(k * kTriangleRecordBytes, kTriangleRecordBytes,
                                                             line_bytes, pieces, kMaxRecordPieces));
        return most;
    }
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (IntersectionUnit::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;


    SC_HAS_PROCESS(IntersectionUnit);
    /// `rays` is read for every test (the traversal unit writes it); cfg is validated here.
    IntersectionUnit(sc_core::sc_module_name name, const IntersectionUnitConfig& cfg,
                     const rtl::RayBuffer& rays);

    const IntersectionUnitConfig& config() const { return cfg_; }
    const IntersectionUnitStats& stats() const { return stats_; }
    /// True when no job is held and the pipeline is empty.
    bool idle() const;
    /// Share the issue stage with a transformation unit, which claims cycles in `stage`
    /// (before the run; the stage must outlive the unit).
    void shareIssue(rtl::SharedIssue* stage) { shared_ = stage; }

    /// Register every counter and lane_utilisation = lane_tests / (busy_cycles * lanes)
    /// under `prefix` (e.g. "pipeline0.iu").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

private:
    struct Slot {
        bool used = false;
        bool complete = false;
        rtl::IntersectionJob job;
        int pieces = 0;
        int arrived = 0;
        rtl::LineAccess piece[kMaxRecordPieces];
        uint8_t bytes[kTriangleRecordBytes] = {};
        uint64_t remaining = 0;  ///< lanes still to issue
        rtl::IntersectionResult result;
    };
    struct InFlight {
        uint64_t exit;  ///< pipe_clock_ at which it is pushed plus one (exit - pipe_clock_ = cycles to its push cycle)
        rtl::IntersectionResult result;
    };

    void tick();
    void takeResponses();
    bool issue();  ///< false if the issue was held by back-pressure (latency 1)
    void accept();
    void runTests(Slot& s, int count);

    IntersectionUnitConfig cfg_;
    /// intersection.format other than "float": the test's format (chosen once; runTests
    /// branches on it once per issue beat, not per operation).
    std::optional<NumberFormat> format_;
    const rtl::RayBuffer& rays_;
    std::vector<Slot> slots_;
    std::deque<int> complete_order_;  ///< slots with complete records, oldest first
    rtl::Fifo<InFlight> pipe_;        ///< results in the test pipeline, oldest first
    uint64_t pipe_clock_ = 0;         ///< cycles the pipeline advanced (not frozen by a full output)
    bool frozen_ = false;             ///< this cycle: the pipe froze (its oldest result had no room)
    IntersectionUnitStats stats_;
    rtl::SharedIssue* shared_ = nullptr;  ///< shareIssue, else null
    uint64_t cycle_ = 0;                  ///< rising edges seen
    bool acted_ = false;  ///< this cycle: the pipe advanced or tests ran
};

}  // namespace rtsim::iu
