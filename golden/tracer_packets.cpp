// GoldenTracer's packet queries: up to kPacketLanes rays through the tree at once
// (golden/tracer_packets_kernel.h over datapath/kd_traversal_packet.h), each lane's hit and
// counters those of the single-ray query. Lanes that cannot share the packet (another
// direction sign on some axis than the first packet lane, untraceable rays, an emulated
// datapath, no SIMD) take the single-ray path. The SIMD kernel: SSE2, or AVX2 where the
// processor has it (packetKernel()).
#include <atomic>
#include <stdexcept>
#include <string>

#include "golden/packet_lanes.h"
#include "golden/tracer_packets_kernel.h"

namespace rtsim {
namespace {

using packet_kernel::kPacketGroups;
using packet_kernel::PacketLanes;
constexpr int kLanes = packet_kernel::kPacketLanes;

/// Whether two prepared rays have the direction's sign in common on every axis.
bool sameSigns(const TraversalRay& a, const TraversalRay& b) {
    return a.dir_negative[0] == b.dir_negative[0] && a.dir_negative[1] == b.dir_negative[1] &&
           a.dir_negative[2] == b.dir_negative[2];
}

/// The kernel in use: the widest the processor and the build have, unless set.
std::atomic<PacketKernel>& kernelInUse() {
    static std::atomic<PacketKernel> k{packetKernelAvailable(PacketKernel::Avx2)
                                           ? PacketKernel::Avx2
                                           : PacketKernel::Sse2};
    return k;
}

#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

/// The packet `packet` of `p` through the kernel in use, with the test kKind.
template <bool kAnyHit, TriangleTestKind kKind>
void tracePacketWith(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     const PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work) {
#if RTSIM_AVX2_KERNEL
    if (kernelInUse().load(std::memory_order_relaxed) == PacketKernel::Avx2) {
        packet_kernel::tracePacketAvx2<kAnyHit, kKind>(tree, vr, ur, p, packet, hits, work);
        return;
    }
#endif
    packet_kernel::tracePacketWith<kAnyHit, kKind, SseLanes<kPacketGroups>>(tree, vr, ur, p,
                                                                           packet, hits, work);
}

#endif

}  // namespace

bool packetKernelAvailable(PacketKernel k) {
    switch (k) {
        case PacketKernel::Sse2:
            return RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES;
        case PacketKernel::Avx2:
#if RTSIM_AVX2_KERNEL && RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES
            return __builtin_cpu_supports("avx2");
#else
            return false;
#endif
    }
    return false;
}

PacketKernel packetKernel() { return kernelInUse().load(std::memory_order_relaxed); }

void setPacketKernel(PacketKernel k) {
    if (!packetKernelAvailable(k))
        throw std::invalid_argument(std::string("packet kernel ") + packetKernelName(k) +
                                    " is not available on this processor or in this build");
    kernelInUse().store(k, std::memory_order_relaxed);
}

const char* packetKernelName(PacketKernel k) {
    return k == PacketKernel::Avx2 ? "avx2" : "sse2";
}

template <bool kAnyHit>
void GoldenTracer::tracePacket(const Ray* rays, uint32_t lanes, Hit* hits,
                               TraceCounters* counters) const {
    if (kLanes < 32) lanes &= (1u << kLanes) - 1u;
    for (int l = 0; l < kLanes; ++l)
        if (lanes >> l & 1u) hits[l] = Hit{};
    uint32_t alone = lanes;  // lanes traced by the single-ray query
#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES
    PacketLanes p;
    uint32_t packet = 0;
    int lead = -1;
    if (!formats_ && !instanced_ && !tree_.nodes.empty()) {
        for (int l = 0; l < kLanes; ++l) {
            if (!(lanes >> l & 1u) || !isTraceable(rays[l])) continue;
            p.tr[l] = makeTraversalRay(rays[l], tree_.bounds);
            if (lead >= 0 && !sameSigns(p.tr[l], p.tr[lead])) continue;
            alone &= ~(1u << l);
            // A ray that misses the root cell misses, with no work (as traverseKdTree).
            if (!clipRayToBox(p.tr[l], tree_.bounds, p.tnear[l], p.tfar[l])) continue;
            if (lead < 0) lead = l;
            p.pr[l] = prepareRay(rays[l]);
            packet |= 1u << l;
        }
        if (__builtin_popcount(packet) < 2) {  // one lane: the single-ray loop is faster
            alone |= packet;
            packet = 0;
        }
    }
    if (packet) {
        // The lanes out of the packet get defined intervals (the SIMD loads read them).
        for (int l = 0; l < kLanes; ++l)
            if (!(packet >> l & 1u)) p.tnear[l] = p.tfar[l] = 0.0f;
        KdPacketWork<kPacketGroups> work;
        const TriangleRecord* vr = vertex_records_.empty() ? nullptr : vertex_records_.data();
        const UnitTriangleRecord* ur = unit_records_.empty() ? nullptr : unit_records_.data();
        switch (test_) {
            case TriangleTestKind::Watertight:
                tracePacketWith<kAnyHit, TriangleTestKind::Watertight>(tree_, vr, ur, p, packet,
                                                                       hits, work);
                break;
            case TriangleTestKind::MollerTrumbore:
                tracePacketWith<kAnyHit, TriangleTestKind::MollerTrumbore>(tree_, vr, ur, p,
                                                                           packet, hits, work);
                break;
            case TriangleTestKind::UnitTriangle:
                tracePacketWith<kAnyHit, TriangleTestKind::UnitTriangle>(tree_, vr, ur, p,
                                                                         packet, hits, work);
                break;
        }
        if (counters) work.addTo(counters, packet);
    }
#endif
    for (int l = 0; l < kLanes; ++l) {
        if (!(alone >> l & 1u)) continue;
        TraceCounters* c = counters ? &counters[l] : nullptr;
        if constexpr (kAnyHit) {
            if (occluded(rays[l], c)) hits[l].prim = 0;  // any hit: a valid prim marks it
        } else {
            hits[l] = intersect(rays[l], c);
        }
    }
}

void GoldenTracer::intersectPacket(const Ray* rays, uint32_t lanes, Hit* hits,
                                   TraceCounters* counters) const {
    tracePacket<false>(rays, lanes, hits, counters);
}

void GoldenTracer::occludedPacket(const Ray* rays, uint32_t lanes, bool* occluded,
                                  TraceCounters* counters) const {
    Hit hits[kLanes];
    tracePacket<true>(rays, lanes, hits, counters);
    for (int l = 0; l < kLanes; ++l)
        if (lanes >> l & 1u) occluded[l] = hits[l].valid();
}

}  // namespace rtsim
