// The lanes of one packet of GoldenTracer's packet queries, prepared (golden/tracer_packets.cpp),
// and the packet kernels that trace them: the SSE2 one of every x86-64 and, where the processor
// has AVX2, golden/tracer_packets_avx2.cpp's, bit for bit the same.
#pragma once

#include <cstdint>
#include <new>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_packet_work.h"
#include "datapath/kd_traversal_lanes.h"
#include "datapath/ray_box.h"
#include "datapath/triangle_test_watertight_lanes.h"
#include "golden/tracer.h"

// The AVX2 kernel needs GCC's target pragma (golden/tracer_packets_avx2.cpp); other compilers
// build the SSE2 kernel alone.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define RTSIM_AVX2_KERNEL 1
#else
#define RTSIM_AVX2_KERNEL 0
#endif

namespace rtsim::packet_kernel {

inline constexpr int kPacketLanes = GoldenTracer::kPacketLanes;
static_assert(kPacketLanes % 4 == 0 && kPacketLanes <= 32,
              "packets are groups of four lanes, at most 32");
inline constexpr int kPacketGroups = kPacketLanes / 4;

/// The lanes of a packet, prepared four at a time (setupRayLanes4): the traversal's lane
/// constants and each lane's interval in the root cell and early-termination slack, the
/// four-lane watertight test's shear constants per group (`four_lane_groups`: the groups
/// whose packet lanes share one permutation), and each lane's scalar PreparedRay, made when
/// a lane is first tested alone (`prepared`). Only the lanes in the packet are read.
struct PacketLanes {
    const Ray* rays = nullptr;  ///< the packet's rays, as given
    KdLaneRays<kPacketLanes> lanes;
    alignas(32) float tnear[kPacketLanes];
    alignas(32) float tfar[kPacketLanes];
    alignas(32) float hit_margin[kPacketLanes];
    WatertightLanes4 wt[kPacketGroups];
    uint32_t four_lane_groups = 0;
    uint32_t prepared = 0;  ///< lanes whose `pr` is made

    /// Lane l's scalar test constants (prepareRay), made on first use.
    const PreparedRay& preparedRay(int l) {
        if (!(prepared >> l & 1u)) {
            new (&pr[l].ray) PreparedRay(prepareRay(rays[l]));
            prepared |= 1u << l;
        }
        return pr[l].ray;
    }

private:
    /// Storage for PreparedRay without its default initialisation (most lanes never need it).
    union Lazy {
        PreparedRay ray;
        Lazy() {}
    };
    Lazy pr[kPacketLanes];
};

#if RTSIM_AVX2_KERNEL
/// tracePacketWith (golden/tracer_packets_kernel.h) with the AVX2 lanes, for the test kKind
/// (golden/tracer_packets_avx2.cpp); call it only when the processor has AVX2, BMI1/2 and
/// POPCNT (packetKernelAvailable).
template <bool kAnyHit, TriangleTestKind kKind>
void tracePacketAvx2(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work, bool count);
#endif

}  // namespace rtsim::packet_kernel
