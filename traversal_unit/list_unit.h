// The list unit (LU): takes leaf requests "packet P reached the leaf whose triangle ids are list
// entries first .. first + count - 1", reads those ids through the list cache, and sends one
// intersection job per id, in list order, to the intersection unit, `ids_per_cycle` per cycle.
//
// Contract (cycles are rising clock edges counted alike by every module; channels are
// registered, rtl_model/channel.h: an item pushed at cycle c is visible from c + 1):
//  - Accept: a leaf request visible on leaf_in is taken (at most one per cycle) when a leaf
//    slot is free (requests_in_flight slots; a slot freed by emission in a cycle may be taken
//    in that same cycle). Its list [lists_base + 4 * first, + 4 * count) is split at
//    line_bytes boundaries into one piece per line touched (ceil over the lines: a leaf of
//    count ids touches between ceil(4 * count / line_bytes) and that + 1 lines).
//  - Request: each cycle, after the accept, unsent pieces are pushed to mem_req_out, oldest
//    leaf first and in list order within a leaf, while it has room; so an accepted leaf's
//    pieces are pushed in its accept cycle when the channel has room. Piece j of slot s has
//    tag = s + 64 * j; a piece covers only the leaf's bytes in its line.
//  - Response: every response visible on mem_resp_in is taken in the cycle it becomes
//    visible; an id is available from the cycle its piece is taken.
//  - Emit: each cycle up to ids_per_cycle jobs are pushed to job_out, while it has room, in
//    the global order leaves were accepted and list order within a leaf, stopping at the first
//    id not yet available (leaves never overtake each other, so jobs leave in request order
//    even when the memory answers out of order). A job copies its leaf's thread, lane_mask
//    and tag; tri_id is the list entry. A leaf's slot is free once its last job is pushed.
//  - Timing: with a leaf request pushed at P into an empty unit (taken at P + 1, its pieces
//    pushed at P + 1), and a memory that makes all of its pieces visible in cycle D, job k
//    (k = 0 .. count - 1) is visible on job_out at exactly D + 1 + floor(k / ids_per_cycle),
//    when job_out does not back-pressure (depth >= 2 * ids_per_cycle and the consumer pops
//    each job the cycle it becomes visible). In general, numbering jobs k globally in emission
//    order and with A_k the cycle the piece holding job k's id is taken, job k is pushed at
//    e_k = max(A_k, e_{k-1}, e_{k-ids_per_cycle} + 1) (absent terms dropped) and visible at
//    e_k + 1, delayed further only by cycles in which job_out has no room.
//  - Back-pressure: a full job_out stops emission only; requests are still accepted, pieces
//    still sent and responses still taken. A full mem_req_out delays pieces only.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <systemc>

#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/payloads.h"
#include "rtl_model/unit_activity.h"
#include "traversal_unit/list_unit_config.h"
#include "traversal_unit/list_unit_stats.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::tu {

class ListUnit : public sc_core::sc_module, public rtl::Clocked {
public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (ListUnit::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;

    /// Leaf requests from the traversal unit (one taken per cycle at most).
    rtl::Channel<rtl::LeafRequest>* leaf_in = nullptr;
    /// Intersection jobs to the intersection unit, one per list entry, in request order.
    rtl::Channel<rtl::IntersectionJob>* job_out = nullptr;
    /// List reads to the list cache (within one line each; tag = slot + 64 * piece).
    rtl::Channel<rtl::MemRequest>* mem_req_out = nullptr;
    /// List data from the list cache (write acknowledgements are not expected).
    rtl::Channel<rtl::MemResponse>* mem_resp_in = nullptr;

    SC_HAS_PROCESS(ListUnit);
    /// cfg is validated here.
    ListUnit(sc_core::sc_module_name name, const ListUnitConfig& cfg);

    /// Bind the four channels.
    void bind(rtl::Channel<rtl::LeafRequest>& leaves, rtl::Channel<rtl::IntersectionJob>& jobs,
              rtl::Channel<rtl::MemRequest>& mem_req, rtl::Channel<rtl::MemResponse>& mem_resp);

    const ListUnitConfig& config() const { return cfg_; }
    const ListUnitStats& stats() const { return stats_; }
    /// True when no leaf is held.
    bool idle() const { return order_.empty(); }

    /// Register every counter and ids_per_busy_cycle = ids / busy_cycles under `prefix`
    /// (e.g. "pipeline0.lu").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

    /// Most pieces one leaf may touch (tag = slot + 64 * piece fits 32 bits).
    static constexpr uint32_t kMaxPieces = 1u << 26;

private:
    struct Slot {
        bool used = false;
        rtl::LeafRequest leaf;
        std::vector<rtl::LineAccess> pieces;
        std::vector<uint8_t> arrived;  ///< per piece: its response was taken
        std::vector<uint8_t> bytes;    ///< the list, 4 * count bytes
        uint32_t sent = 0;             ///< pieces pushed to mem_req_out
        uint32_t emitted = 0;          ///< jobs pushed to job_out
        uint32_t first_offset = 0;     ///< offset of the list start within its line
    };

    void tick();
    void takeResponses();
    void emit();
    void accept();
    void sendRequests();

    ListUnitConfig cfg_;
    std::vector<Slot> slots_;
    std::deque<int> order_;  ///< held slots, in accept order
    ListUnitStats stats_;
};

}  // namespace rtsim::tu
