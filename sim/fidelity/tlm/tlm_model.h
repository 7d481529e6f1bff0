// The `tlm` fidelity mode: an approximately-timed model of the chip. The packets and their
// work are the analytic mode's (fidelity::PacketModel, the same walk as the cycle model's
// units, so every counter equals the cycle model's); their timing comes from transactions
// that pass through the units with annotated latencies, contention being modelled by resource
// occupancy (rtl_model/occupancy.h) instead of clocked handshakes. No clock ticks: an event loop
// advances in time order from one packet step to the next.
//
// Per pipeline:
//  - RGS: a ray tree takes one of shading.packets_in_flight slots from the start of its
//    primary packet's generation (ceil(rays / rays_per_cycle) cycles; the generator holds the
//    packet until a TU thread takes it) to the acknowledgement of its last framebuffer write.
//    Packets go to the TU one per cycle, queued secondary packets first. A hit packet's
//    records are read in stages (vertex and shading records, materials, texture headers,
//    texels), one read per cycle per port with requests_in_flight outstanding per port, then
//    its hit lanes occupy the shading pipeline ceil(lanes / shade_lanes_per_cycle) cycles and
//    take shade_latency more; the packets it spawns are ready then. A finished tree's rows are
//    written, one write per cycle, through the memory interface.
//  - TU: traversal.threads threads; a thread holds its packet from dispatch to the end of its
//    traversal. A node step: the node read through the node cache (the request reaches it over
//    the channel the next cycle, the answer is visible hit_latency after the cache accepts it), one start of the
//    step datapath (one per cycle, shared by the threads), and the next request
//    step_latency - 1 cycles after the step starts.
//  - LU and IU: a leaf takes one of lu.requests_in_flight entries, reads its list lines, and
//    emits ids_per_cycle jobs per cycle; a job takes one of iu.jobs_in_flight entries, reads
//    its triangle record, occupies the IU's issue ceil(lanes / iu.lanes) cycles, and its
//    result is back iu.latency cycles later; the thread's next step starts after the last.
//  - Caches: a read takes a port for a cycle; a hit answers hit_latency later, a read of a
//    line whose fill is on its way waits for the fill (merged), a miss takes an MSHR (mshrs of
//    them; a blocking cache one) until its fill arrives from the memory interface (a request
//    arbiter per DRAM channel, one request per cycle, and two clock-crossing cycles each way)
//    and the transaction-level DRAM (memory/dram_tlm.h). Hit and miss decisions are the
//    trace-driven model's (memory/cache_model.h), in the order the events reach the cache.
//
// A read that finds no MSHR free stalls the cache's in-order input until one is, and its
// requester asks again then; a read of a line being filled joins its MSHR while it has
// mshr_targets, else it stalls the input until the fill and is then a hit.
//
// Not modelled (the approximation): channel depths and back-pressure between units, the
// caches' response ports, lanes entering the shading pipeline one by one
// (a packet's lanes enter together after its last record), row-by-row framebuffer writes (a
// tree's rows are written when the whole tree is shaded), the DRAM's FR-FCFS reordering and
// queue depth.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "memory/dram_tlm.h"
#include "sim/config/cache_warming.h"
#include "sim/fidelity/analytic/analytic_model.h"
#include "traces/tile_shares.h"
#include "traces/time_series.h"

namespace rtsim::tlm {

/// The occupancy of one shared resource over the frame.
struct Occupancy {
    std::string unit;     ///< e.g. "pipeline0.tu.step_datapath", "dram.channel1.bus"
    double busy = 0;      ///< cycles booked, summed over its servers (chip cycles)
    uint32_t servers = 1; ///< parallel servers (ports, ids per cycle, threads)
    /// Busy fraction of the frame.
    double utilisation(double cycles) const {
        return cycles > 0 ? busy / (double(servers) * cycles) : 0.0;
    }
};

/// What a tlm run records besides its totals.
struct TlmOptions {
    /// Measure the occupancy shares (traces/tile_shares.h) of the frame's walk, which has this
    /// many tiles (the rendered ones of a sampled frame); 0: off.
    uint32_t tile_shares = 0;
    /// Sampled simulation's functional warming (sim/config/cache_warming.h): each group's lines
    /// are warmed in the cache models when its tile's tree takes a slot. Empty: none.
    CacheWarming warming;
};

/// What a tlm run measured.
struct TlmTotals {
    /// Counters, caches, DRAM bytes and frame totals; frame.frame_cycles is the simulated
    /// frame (set by runTlm).
    analytic::AnalyticTotals totals;
    double cycles = 0;  ///< chip time of the frame's last framebuffer acknowledgement
    std::vector<Occupancy> occupancy;  ///< every shared resource, per pipeline and channel
    mem::DramTlmStats dram;            ///< the DRAM's requests and row outcomes
    uint64_t events = 0;               ///< events the loop processed
    /// The counters at the frame's end: the chip time, the caches' reads and hits (in the
    /// order of the `kinds` run), DRAM bytes read (fills) and written (framebuffer writes
    /// sent), and the rays, packets and pixels of the packets whose traversal has finished.
    traces::SeriesSnapshot final_snapshot;
    /// Every tile's occupancy shares (TlmOptions::tile_shares; null when off).
    std::unique_ptr<traces::TileShares> shares;
};

/// Simulate the frame: every pipeline's packets from `model`, through caches of `kinds`.
TlmTotals runTlm(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                 fidelity::PacketModel& model, const TlmOptions& options = {});

/// The resource of `t` with the highest utilisation (its unit name; "" if none).
std::string busiestResource(const TlmTotals& t);

}  // namespace rtsim::tlm
