// The lanes of one packet of GoldenTracer's packet queries, prepared (golden/tracer_packets.cpp),
// and the packet kernels that trace them: the SSE2 one of every x86-64 and, where the processor
// has AVX2, golden/tracer_packets_avx2.cpp's, bit for bit the same.
#pragma once

#include <cstdint>

#include "datapath/intersect_triangle.h"
#include "datapath/kd_packet_work.h"
#include "datapath/ray_box.h"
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

/// The lanes of a packet that share it, prepared: traversal constants, each lane's interval
/// in the root cell, and the triangle tests' constants. No default initialisation of the
/// arrays: only the lanes in the packet are read.
struct PacketLanes {
    TraversalRay tr[kPacketLanes];
    PreparedRay pr[kPacketLanes];
    alignas(32) float tnear[kPacketLanes];
    alignas(32) float tfar[kPacketLanes];
};

#if RTSIM_AVX2_KERNEL
/// tracePacketWith (golden/tracer_packets_kernel.h) with the AVX2 lanes, for the test kKind
/// (golden/tracer_packets_avx2.cpp); call it only when the processor has AVX2.
template <bool kAnyHit, TriangleTestKind kKind>
void tracePacketAvx2(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     const PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kPacketGroups>& work);
#endif

}  // namespace rtsim::packet_kernel
