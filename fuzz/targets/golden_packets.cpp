// Fuzz target 'golden_packets': a differential check, not a parser. The golden tracer's
// packet queries (intersectPacket, occludedPacket) must give every lane the hit and the
// counters of the single-ray queries, bit for bit, whatever the rays (NaN, infinities, zeros,
// denormals, huge and tiny values, reversed intervals) and the triangles; any difference
// aborts. The input is read as little-endian words:
//   byte 0        : triangle count - 1 (mod 32), byte 1: the triangle test (mod 3)
//   9 floats each : the triangles' vertices (non-finite coordinates become 0: loaders refuse
//                   them, and the kd-tree builder's contract is finite input)
//   then packets  : a lane mask byte, a spread float, a base ray (org 3, dir 3, tmin, tmax
//                   floats) and per lane six perturbation bytes, each lane's ray the base ray
//                   plus spread * (byte - 128) / 128 on its origin and direction, so that
//                   coherent packets (the fast path) are as common as scattered ones
// Missing bytes read as zero; at most 8 packets.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz/targets/targets.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/scene.h"

namespace rtsim::fuzz::golden_packets {
namespace {

/// Reads the input front to back; past its end every read gives zeros.
struct Reader {
    const uint8_t* data;
    size_t size;
    size_t at = 0;

    uint8_t byte() { return at < size ? data[at++] : (at++, uint8_t(0)); }
    float real() {
        uint8_t b[4];
        for (uint8_t& x : b) x = byte();
        float f;
        std::memcpy(&f, b, 4);
        return f;
    }
    bool done() const { return at >= size; }
};

bool sameHit(const Hit& a, const Hit& b) {
    return std::memcmp(&a, &b, sizeof(Hit)) == 0;
}

[[noreturn]] void mismatch(const char* what, int packet, int lane) {
    std::fprintf(stderr, "rtsim fuzz golden_packets: %s differs from the single-ray query "
                         "(packet %d, lane %d)\n", what, packet, lane);
    std::abort();
}

}  // namespace

int fuzzOne(const uint8_t* data, size_t size) {
    Reader in{data, size};
    const int triangles = 1 + in.byte() % 32;
    const TriangleTestKind test = TriangleTestKind(in.byte() % 3);
    Scene scene;
    for (int i = 0; i < triangles; ++i) {
        Triangle t{};
        for (glm::vec3& p : t.p)
            for (int a = 0; a < 3; ++a) {
                const float f = in.real();
                p[a] = std::isfinite(f) ? f : 0.0f;
            }
        scene.triangles.push_back(t);
    }
    const KdTree tree = buildKdTree(scene.triangles);
    const GoldenTracer tracer(scene, tree, test);
    constexpr int kLanes = GoldenTracer::kPacketLanes;
    for (int packet = 0; packet < 8 && !in.done(); ++packet) {
        const uint32_t lanes = in.byte();
        const float spread = in.real();
        Ray base;
        for (int a = 0; a < 3; ++a) base.org[a] = in.real();
        for (int a = 0; a < 3; ++a) base.dir[a] = in.real();
        base.tmin = in.real();
        base.tmax = in.real();
        Ray rays[kLanes];
        for (int l = 0; l < kLanes; ++l) {
            rays[l] = base;
            for (int a = 0; a < 3; ++a)
                rays[l].org[a] += spread * (float(in.byte()) - 128.0f) / 128.0f;
            for (int a = 0; a < 3; ++a)
                rays[l].dir[a] += spread * (float(in.byte()) - 128.0f) / 128.0f;
        }
        Hit hits[kLanes];
        TraceCounters counters[kLanes];
        bool occluded[kLanes] = {};
        TraceCounters occluded_counters[kLanes];
        tracer.intersectPacket(rays, lanes, hits, counters);
        tracer.occludedPacket(rays, lanes, occluded, occluded_counters);
        for (int l = 0; l < kLanes; ++l) {
            if (!(lanes >> l & 1u)) continue;
            TraceCounters single, single_occluded;
            if (!sameHit(tracer.intersect(rays[l], &single), hits[l])) mismatch("hit", packet, l);
            if (single != counters[l]) mismatch("counters", packet, l);
            if (tracer.occluded(rays[l], &single_occluded) != occluded[l])
                mismatch("any hit", packet, l);
            if (single_occluded != occluded_counters[l])
                mismatch("any-hit counters", packet, l);
        }
    }
    return 0;
}

}  // namespace rtsim::fuzz::golden_packets
