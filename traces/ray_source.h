// The ray source: the unit that takes the shading unit's (RGS's) place in a replay
// (rtsim replay). It feeds one pipeline's traversal unit the packets of a recorded ray trace
// (traces/ray_trace.h), in their recorded order, and takes the packet results back. It reads
// no memory and spawns nothing: secondary packets are in the trace like every other packet.
//
// Function: packet k of this source is the trace's packet packets[k] with its lanes and rays
// unchanged; its id is renumbered k (recorded ids are unique only per recorded pipeline, and
// a replay may merge pipelines). Every result must name a packet sent and not yet answered
// (else the unit throws std::logic_error naming it).
//
// Timing, per rising edge (cycle c from 0), in this order:
//  1. Every packet result visible on result_in is taken.
//  2. Pace Asap: the next packet is pushed whenever packet_out has room (one per cycle), so
//     the traversal unit takes packets as fast as its threads free up. Pace Recorded: the next
//     packet is pushed no earlier than cycle recorded_cycle - 1, so that it is visible (and
//     can be accepted) from its recorded accept cycle on, never earlier; later if the unit is
//     busier than it was in the recording.
// done() once every packet is pushed and its result taken.
// Activity: busy = a packet pushed; else stall_output = a packet due waited for a full
// packet_out; else stall_memory = results outstanding (waiting on traversal); else idle.
// slots_full: a packet waited for its recorded cycle (Recorded pace only).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include <systemc>

#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"
#include "rtl_model/payloads.h"
#include "rtl_model/unit_activity.h"
#include "traces/ray_trace.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim::traces {

/// When the ray source pushes its packets.
enum class RaySourcePace {
    Asap,      ///< as fast as the traversal unit accepts them
    Recorded,  ///< not before the cycle they entered traversal in the recording
};
/// "asap" / "recorded"; parseRaySourcePace throws std::invalid_argument on anything else.
const char* raySourcePaceName(RaySourcePace p);
RaySourcePace parseRaySourcePace(const std::string& name);

/// The source's counters (the same names as the shading unit's for packets, rays, results).
struct RaySourceStats : rtl::UnitActivity {
    std::array<uint64_t, rtl::kRayKinds> packets{};  ///< packets sent, by rtl::RayKind
    std::array<uint64_t, rtl::kRayKinds> rays{};     ///< rays sent, by rtl::RayKind
    uint64_t results = 0;                            ///< packet results taken
};

class RaySource : public sc_core::sc_module, public rtl::Clocked {
public:
    // Under the activity-driven scheduler (rtl_model/clocked.h): one rising edge, and the
    // quiet cycles after it (RaySource::quietCycles() says which state it waits on).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const char* processName() const override { return name(); }

    /// Clock; the unit acts on its rising edge.
    sc_core::sc_in<bool> clk;
    /// Ray packets to the traversal unit.
    rtl::Channel<rtl::RayPacket>* packet_out = nullptr;
    /// Packet results from the traversal unit (taken every cycle they are visible).
    rtl::Channel<rtl::PacketResult>* result_in = nullptr;

    SC_HAS_PROCESS(RaySource);
    /// Feeds trace.packets[i] for i in `packets`, in that order; `trace` must outlive the unit.
    RaySource(sc_core::sc_module_name name, const RayTrace& trace, std::vector<size_t> packets,
              RaySourcePace pace);

    void bind(rtl::Channel<rtl::RayPacket>& packets, rtl::Channel<rtl::PacketResult>& results);

    const RaySourceStats& stats() const { return stats_; }
    /// Every packet sent and answered.
    bool done() const { return next_ == packets_.size() && outstanding_.empty(); }
    /// Packets this source feeds.
    uint64_t packetsTotal() const { return packets_.size(); }
    /// A counter that changes whenever the unit makes progress (for the watchdog).
    uint64_t progress() const { return progress_; }
    /// Packets sent, answered and outstanding (watchdog dump).
    std::string describe() const;
    /// Register every counter under `prefix` (e.g. "pipeline0.source").
    void registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const;

private:
    void tick();

    const RayTrace& trace_;
    std::vector<size_t> packets_;
    RaySourcePace pace_;
    RaySourceStats stats_;
    size_t next_ = 0;
    std::unordered_set<uint32_t> outstanding_;  ///< ids sent, not answered
    uint64_t cycle_ = 0;
    uint64_t progress_ = 0;
};

}  // namespace rtsim::traces
