#include "traces/ray_source.h"

#include <sstream>
#include <stdexcept>

#include "rtl_model/stats.h"

namespace rtsim::traces {

const char* raySourcePaceName(RaySourcePace p) {
    return p == RaySourcePace::Asap ? "asap" : "recorded";
}

RaySourcePace parseRaySourcePace(const std::string& name) {
    if (name == "asap") return RaySourcePace::Asap;
    if (name == "recorded") return RaySourcePace::Recorded;
    throw std::invalid_argument("pace: expected asap or recorded, got '" + name + "'");
}

RaySource::RaySource(sc_core::sc_module_name name, const RayTrace& trace,
                     std::vector<size_t> packets, RaySourcePace pace)
    : sc_core::sc_module(name), clk("clk"), trace_(trace), packets_(std::move(packets)),
      pace_(pace) {
    for (size_t i : packets_)
        if (i >= trace_.packets.size())
            throw std::invalid_argument(std::string(this->name()) + ": packet " +
                                        std::to_string(i) + " is not in the trace");
    rtl::perCycleActivity(*this, stats_);
    perCycle(&cycle_);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

void RaySource::bind(rtl::Channel<rtl::RayPacket>& packets,
                     rtl::Channel<rtl::PacketResult>& results) {
    packet_out = &packets;
    result_in = &results;
}

void RaySource::tick() {
    if (!packet_out || !result_in)
        throw std::logic_error(std::string(name()) + ": channels not bound");
    ++stats_.cycles;
    while (result_in->canPop()) {
        const rtl::PacketResult r = result_in->pop();
        if (outstanding_.erase(r.id) == 0)
            throw std::logic_error(std::string(name()) + ": result for packet " +
                                   std::to_string(r.id) + ", which is not outstanding");
        ++stats_.results;
        ++progress_;
    }
    bool busy = false, out_blocked = false, waiting = false;
    if (next_ < packets_.size()) {
        const RayTracePacket& rec = trace_.packets[packets_[next_]];
        if (pace_ == RaySourcePace::Recorded && cycle_ + 1 < rec.cycle) {
            waiting = true;
        } else if (!packet_out->canPush()) {
            out_blocked = true;
        } else {
            rtl::RayPacket p = trace_.packet(packets_[next_]);
            p.id = uint32_t(next_);
            packet_out->push(p);
            outstanding_.insert(p.id);
            ++stats_.packets[size_t(p.kind)];
            stats_.rays[size_t(p.kind)] += uint64_t(rtl::laneCount(p.lane_mask));
            ++next_;
            ++progress_;
            busy = true;
        }
    }
    if (waiting) ++stats_.slots_full_cycles;
    stats_.countCycle(busy, out_blocked, [this] { return !outstanding_.empty(); });
    ++cycle_;
}

uint64_t RaySource::quietCycles() const {
    // Packets sent and results taken are channel operations; the recorded pace waits for the
    // edge at which cycle_ + 1 reaches the next packet's recorded cycle.
    if (next_ >= packets_.size() || pace_ != RaySourcePace::Recorded) return rtl::Clocked::kForever;
    const uint64_t due = trace_.packets[packets_[next_]].cycle;  // sent once cycle_ + 1 >= due
    rtl::NextFlip flip(cycle_);
    flip.at(due > 0 ? due - 1 : 0);
    return flip.quietCycles();
}

std::string RaySource::describe() const {
    std::ostringstream os;
    os << name() << ": packets " << next_ << "/" << packets_.size() << " sent, "
       << stats_.results << " answered, " << outstanding_.size() << " outstanding";
    return os.str();
}

void RaySource::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    const std::string p = prefix + ".";
    for (int k = 0; k < rtl::kRayKinds; ++k) {
        const std::string kind = rtl::rayKindName(rtl::RayKind(k));
        reg.addCounter(p + "packets." + kind, &stats_.packets[size_t(k)], "packets",
                       kind + " packets sent to traversal (replayed)");
        reg.addCounter(p + "rays." + kind, &stats_.rays[size_t(k)], "rays",
                       kind + " rays sent to traversal (replayed)");
    }
    reg.addCounter(p + "results", &stats_.results, "packets", "packet results taken");
    rtl::registerActivity(reg, p, stats_, "sent a packet");
}

}  // namespace rtsim::traces
