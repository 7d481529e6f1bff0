// GoldenTracer's packet queries: up to kPacketLanes rays through the tree at once
// (golden/tracer_packets_kernel.h over datapath/kd_traversal_packet.h), each lane's hit and
// counters those of the single-ray query. Lanes that cannot share the packet (another
// direction sign on some axis than the first packet lane, untraceable rays, an emulated
// datapath, no SIMD) take the single-ray path. The SIMD kernel: SSE2, or AVX2 where the
// processor has it (packetKernel()).
#include <atomic>
#include <stdexcept>
#include <string>

#include "datapath/ray_setup_lanes.h"
#include "golden/packet_lanes.h"
#include "golden/tracer_packets_kernel.h"

namespace rtsim {
namespace {

using packet_kernel::kPacketGroups;
using packet_kernel::PacketLanes;
constexpr int kLanes = packet_kernel::kPacketLanes;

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
void traceWithKernel(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work, bool count) {
#if RTSIM_AVX2_KERNEL
    if (kernelInUse().load(std::memory_order_relaxed) == PacketKernel::Avx2) {
        packet_kernel::tracePacketAvx2<kAnyHit, kKind>(tree, vr, ur, p, packet, hits, work,
                                                       count);
        return;
    }
#endif
    packet_kernel::tracePacketWith<kAnyHit, kKind, SseLanes<kPacketGroups>>(
        tree, vr, ur, p, packet, hits, work, count);
}

#endif

}  // namespace

bool packetKernelAvailable(PacketKernel k) {
    switch (k) {
        case PacketKernel::Sse2:
            return RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES;
        case PacketKernel::Avx2:
#if RTSIM_AVX2_KERNEL && RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES
            // The kernel's file targets AVX2 with BMI1, BMI2 and POPCNT (every AVX2 processor
            // has them; checked all the same).
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") &&
                   __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt");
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
                               TraceCounters* counters, TraceCounters* packet_work,
                               std::vector<KdNodeVisit>* visits) const {
    if (kLanes < 32) lanes &= (1u << kLanes) - 1u;
    for (int l = 0; l < kLanes; ++l)
        if (lanes >> l & 1u) hits[l] = Hit{};
    uint32_t alone = lanes;  // lanes traced by the single-ray query
#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES
    PacketLanes p;
    uint32_t packet = 0;
    if (!formats_ && !instanced_ && !tree_.nodes.empty()) {
        // Every lane prepared, four at a time; the packet is the lanes inside the root cell
        // with the signs of the first of them. A ray that misses the root cell misses, with
        // no work (as traverseKdTree); an untraceable one is the single-ray query's.
        p.rays = rays;
        uint32_t traceable = 0, inside = 0, negative[3] = {0, 0, 0}, kz_x = 0, kz_y = 0,
                 swapped = 0;
        for (int g = 0; g < kPacketGroups; ++g) {
            const RaySetupLanes4 s = setupRayLanes4(rays + 4 * g, tree_.bounds, size_t(4 * g),
                                                    p.lanes, p.tnear, p.tfar, p.hit_margin,
                                                    p.wt[g]);
            traceable |= s.traceable << (4 * g);
            inside |= s.inside << (4 * g);
            for (int a = 0; a < 3; ++a) negative[a] |= s.negative[a] << (4 * g);
            kz_x |= s.kz_x << (4 * g);
            kz_y |= s.kz_y << (4 * g);
            swapped |= s.swapped << (4 * g);
        }
        traceable &= lanes;
        inside &= lanes;
        uint32_t same_signs = 0;
        if (inside) {
            const int lead = __builtin_ctz(inside);
            same_signs = ~0u;
            for (int a = 0; a < 3; ++a)
                same_signs &= (negative[a] >> lead & 1u) ? negative[a] : ~negative[a];
        }
        packet = inside & same_signs;
        alone = (lanes & ~traceable) | (inside & ~same_signs);
        if (__builtin_popcount(packet) < 2) {  // one lane: the single-ray loop is faster
            alone |= packet;
            packet = 0;
        }
        // The four-lane watertight test per group whose packet lanes share the permutation.
        for (int g = 0; g < kPacketGroups && packet; ++g) {
            const uint32_t in = (packet >> (4 * g)) & 15u;
            if (!in) continue;
            auto uniform = [&](uint32_t m) {
                const uint32_t x = (m >> (4 * g)) & in;
                return x == 0 || x == in;
            };
            if (!uniform(kz_x) || !uniform(kz_y) || !uniform(swapped)) continue;
            const int l = __builtin_ctz(in << (4 * g));
            watertightPermutation(kz_x >> l & 1u, kz_y >> l & 1u, swapped >> l & 1u, p.wt[g].kx,
                                  p.wt[g].ky, p.wt[g].kz);
            p.four_lane_groups |= 1u << g;
        }
    }
    if (packet) {
        // The lanes out of the packet get defined intervals (the SIMD loads read them).
        for (int l = 0; l < kLanes; ++l)
            if (!(packet >> l & 1u)) p.tnear[l] = p.tfar[l] = 0.0f;
        KdPacketWork<kPacketGroups> work;
        const bool count = counters != nullptr;  // the work is counted only when asked for
        if (count) work.visits = visits;
        const TriangleRecord* vr = vertex_records_.empty() ? nullptr : vertex_records_.data();
        const UnitTriangleRecord* ur = unit_records_.empty() ? nullptr : unit_records_.data();
        switch (test_) {
            case TriangleTestKind::Watertight:
                traceWithKernel<kAnyHit, TriangleTestKind::Watertight>(tree_, vr, ur, p, packet,
                                                                       hits, work, count);
                break;
            case TriangleTestKind::MollerTrumbore:
                traceWithKernel<kAnyHit, TriangleTestKind::MollerTrumbore>(
                    tree_, vr, ur, p, packet, hits, work, count);
                break;
            case TriangleTestKind::UnitTriangle:
                traceWithKernel<kAnyHit, TriangleTestKind::UnitTriangle>(
                    tree_, vr, ur, p, packet, hits, work, count);
                break;
        }
        if (counters) work.addTo(counters, packet);
        if (packet_work) work.addPacketTo(*packet_work);
    }
#endif
    for (int l = 0; l < kLanes; ++l) {
        if (!(alone >> l & 1u)) continue;
        TraceCounters own;
        TraceCounters* c = counters ? &own : nullptr;
        std::vector<KdNodeVisit>* v = counters ? visits : nullptr;
        const size_t first = v ? v->size() : 0;
        if constexpr (kAnyHit) {
            if (occluded(rays[l], c, v)) hits[l].prim = 0;  // any hit: a valid prim marks it
        } else {
            hits[l] = intersect(rays[l], c, v);
        }
        if (v)  // the lane's visits, as its own
            for (size_t k = first; k < v->size(); ++k) (*v)[k].lanes = 1u << l;
        if (counters) counters[l] += own;
        if (packet_work) *packet_work += own;  // a lane alone is a packet of one
    }
}

void GoldenTracer::intersectPacket(const Ray* rays, uint32_t lanes, Hit* hits,
                                   TraceCounters* counters, TraceCounters* packet_work,
                                   std::vector<KdNodeVisit>* visits) const {
    tracePacket<false>(rays, lanes, hits, counters, packet_work, visits);
}

void GoldenTracer::occludedPacket(const Ray* rays, uint32_t lanes, bool* occluded,
                                  TraceCounters* counters, TraceCounters* packet_work,
                                  std::vector<KdNodeVisit>* visits) const {
    Hit hits[kLanes];
    tracePacket<true>(rays, lanes, hits, counters, packet_work, visits);
    for (int l = 0; l < kLanes; ++l)
        if (lanes >> l & 1u) occluded[l] = hits[l].valid();
}

}  // namespace rtsim
