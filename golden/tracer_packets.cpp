// GoldenTracer's packet queries: up to kPacketLanes rays through the tree at once
// (datapath/kd_traversal_packet.h), each lane's hit and counters those of the single-ray
// query. Lanes that cannot share the packet (another direction sign on some axis than the
// first packet lane, untraceable rays, an emulated datapath, no SIMD) take the single-ray path.
#include "datapath/intersect_triangle.h"
#include "datapath/kd_traversal_packet.h"
#include "datapath/triangle_test_watertight_lanes.h"
#include "golden/tracer.h"

namespace rtsim {
namespace {

constexpr int kLanes = GoldenTracer::kPacketLanes;
static_assert(kLanes % 4 == 0 && kLanes <= 32, "packets are groups of four lanes, at most 32");
constexpr int kGroups = kLanes / 4;

/// Whether two prepared rays have the direction's sign in common on every axis.
bool sameSigns(const TraversalRay& a, const TraversalRay& b) {
    return a.dir_negative[0] == b.dir_negative[0] && a.dir_negative[1] == b.dir_negative[1] &&
           a.dir_negative[2] == b.dir_negative[2];
}

/// The lanes of a packet that share it, prepared: traversal constants, each lane's interval
/// in the root cell, and the triangle tests' constants. No default initialisation of the
/// arrays: only the lanes in the packet are read.
struct PacketLanes {
    TraversalRay tr[kLanes];
    PreparedRay pr[kLanes];
    alignas(16) float tnear[kLanes];
    alignas(16) float tfar[kLanes];
};

#if RTSIM_KD_TRAVERSAL_LANES && RTSIM_WATERTIGHT_LANES

/// The packet traversal of the lanes `packet` (signs shared, each clipped to the root cell)
/// with the triangle test kKind. Lane l's hit goes to hits[l], its work to work.
template <bool kAnyHit, TriangleTestKind kKind>
void tracePacketWith(const KdTree& tree, const TriangleRecord* vr, const UnitTriangleRecord* ur,
                     const PacketLanes& p, uint32_t packet, Hit* hits,
                     KdPacketWork<kGroups>& work) {
    KdLaneRays<kLanes> lanes;
    alignas(16) float hit_margin[kLanes] = {};
    for (int l = 0; l < kLanes; ++l)
        if (packet >> l & 1u) {
            lanes.set(size_t(l), p.tr[l]);
            hit_margin[l] = p.tr[l].hit_margin;
        }
    // The four-lane watertight test, per group of four lanes that share one shear
    // permutation (`four_lane_groups`, a bit per group); other groups test lane by lane.
    WatertightLanes4 wt[kGroups];
    uint32_t four_lane_groups = 0;
    if constexpr (kKind == TriangleTestKind::Watertight) {
        for (int g = 0; g < kGroups; ++g) {
            bool shared = true, first_lane = true;
            for (int l = 4 * g; l < 4 * g + 4 && shared; ++l) {
                if (!(packet >> l & 1u)) continue;
                const WatertightRay& w = p.pr[l].wt;
                if (first_lane) {
                    wt[g].kx = w.kx;
                    wt[g].ky = w.ky;
                    wt[g].kz = w.kz;
                    first_lane = false;
                } else if (!wt[g].sharesPermutation(w)) {
                    shared = false;
                }
                wt[g].set(l - 4 * g, w);
            }
            if (shared && !first_lane) four_lane_groups |= 1u << g;
        }
    }
    auto one_by_one = [&](uint32_t id, uint32_t active, Hit* h) {
        uint32_t replaced = 0;
        for (; active; active &= active - 1) {
            const int l = __builtin_ctz(active);
            if (intersectTriangleWith<kKind>(p.pr[l], vr ? vr + id : nullptr,
                                             ur ? ur + id : nullptr, id, h[l]))
                replaced |= 1u << l;
        }
        return replaced;
    };
    auto intersect = [&](uint32_t id, uint32_t active, Hit* h) {
        if (kKind != TriangleTestKind::Watertight) return one_by_one(id, active, h);
        uint32_t replaced = 0, alone = 0;
        for (int g = 0; g < kGroups; ++g) {
            const uint32_t in = (active >> (4 * g)) & 15u;
            if (!in) continue;
            if (!(four_lane_groups >> g & 1u)) {
                alone |= in << (4 * g);
                continue;
            }
            const WatertightLanesResult res = intersectWatertight4(wt[g], vr[id]);
            if (const uint32_t crossed = res.crossed & in) {
                alignas(16) float t[4], u[4], v[4];
                _mm_store_ps(t, res.t);
                _mm_store_ps(u, res.u);
                _mm_store_ps(v, res.v);
                for (uint32_t c = crossed; c; c &= c - 1) {
                    const int k = __builtin_ctz(c);
                    TriangleCandidate cand;
                    cand.t = t[k];
                    cand.u = u[k];
                    cand.v = v[k];
                    if (acceptCandidate(cand, p.pr[4 * g + k].ray, id, h[4 * g + k]))
                        replaced |= 1u << (4 * g + k);
                }
            }
            // An exact zero edge function: the scalar test decides it in double.
            alone |= (res.exact_zero & in) << (4 * g);
        }
        if (alone) replaced |= one_by_one(id, alone, h);
        return replaced;
    };
    traverseKdTreePacket<kAnyHit, kGroups>(tree.nodes.data(), tree.tri_ids.data(), lanes,
                                           hit_margin, packet, p.tnear, p.tfar, hits, intersect,
                                           work);
}

#endif

}  // namespace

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
        KdPacketWork<kGroups> work;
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
