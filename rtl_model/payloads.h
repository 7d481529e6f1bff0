// The records carried by the chip's channels, declared in one place (as pbrt-v4's
// workitems.soa): memory requests and responses between units, caches, the memory
// interface and DRAM; ray packets between the shading unit (RGS) and the traversal unit (TU);
// leaf requests, intersection jobs and their results between TU, list unit and IU.
#pragma once

#include <array>
#include <cstdint>

#include "datapath/instance_record.h"
#include "datapath/ray.h"

namespace rtsim::rtl {

/// Largest cache line / memory burst the model supports, in bytes.
inline constexpr uint32_t kMaxLineBytes = 256;
/// Smallest cache line the model supports, in bytes.
inline constexpr uint32_t kMinLineBytes = 16;

/// A read or write of `size` bytes at byte address `addr` of the memory image. A request never
/// crosses a line boundary of the cache it is sent to (requesters split records with
/// splitIntoLineAccesses). `tag` is the requester's own identifier, returned in the response;
/// `source` names the requester's port at an arbiter (filled by the arbiter).
struct MemRequest {
    uint64_t addr = 0;
    uint32_t size = 0;      ///< 1 .. line size
    uint32_t tag = 0;       ///< requester-defined (e.g. thread and record slot)
    uint16_t source = 0;    ///< arbiter input the request came from
    bool write = false;
    std::array<uint8_t, kMaxLineBytes> data{};  ///< write data (first `size` bytes)
};

/// The answer to a MemRequest: for reads, the `size` bytes at `addr`.
struct MemResponse {
    uint64_t addr = 0;
    uint32_t size = 0;
    uint32_t tag = 0;
    uint16_t source = 0;
    bool write = false;
    std::array<uint8_t, kMaxLineBytes> data{};  ///< read data (first `size` bytes)
};

/// One piece of a record access that fits in a line.
struct LineAccess {
    uint64_t addr = 0;
    uint32_t size = 0;
    uint32_t offset = 0;  ///< offset of this piece within the record
};

/// Split [addr, addr + size) at line boundaries (line_bytes a power of two). Returns the
/// number of pieces written to `out` (at most 1 + size / line_bytes + 1; `out` must hold
/// `max_pieces`).
inline int splitIntoLineAccesses(uint64_t addr, uint32_t size, uint32_t line_bytes, LineAccess* out,
                                 int max_pieces) {
    int n = 0;
    uint32_t done = 0;
    while (done < size && n < max_pieces) {
        uint64_t a = addr + done;
        uint32_t room = line_bytes - uint32_t(a & (line_bytes - 1));
        uint32_t len = size - done < room ? size - done : room;
        out[n++] = {a, len, done};
        done += len;
    }
    return n;
}

/// Most rays in a packet (lanes); lane masks are 64-bit.
inline constexpr int kMaxPacketLanes = 64;

/// Lanes set in a lane mask (its population count): the POPCNT instruction where the target
/// has it, else a few shifts and one multiply, never a library call.
constexpr uint32_t laneCount(uint64_t m) {
#if defined(__POPCNT__)
    return uint32_t(__builtin_popcountll(m));
#else
    m = m - ((m >> 1) & 0x5555555555555555ull);
    m = (m & 0x3333333333333333ull) + ((m >> 2) & 0x3333333333333333ull);
    m = (m + (m >> 4)) & 0x0f0f0f0f0f0f0f0full;
    return uint32_t((m * 0x0101010101010101ull) >> 56);
#endif
}

/// Traversal → list unit: the leaf a packet reached. The list unit reads the `count` triangle
/// ids at list entries first .. first + count - 1 (4 bytes each, at lists base + 4 * index) and
/// sends one IntersectionJob per id, in list order, with this request's thread, lanes and tag.
struct LeafRequest {
    uint16_t thread = 0;     ///< traversal thread (packet slot)
    uint32_t first = 0;      ///< index of the leaf's first entry in the triangle-id list
    uint32_t count = 0;      ///< triangles in the leaf (>= 1; empty leaves never reach the list unit)
    uint64_t lane_mask = 0;  ///< lanes whose ray interval overlaps the leaf
    uint32_t tag = 0;        ///< requester-defined, copied into every job
    /// Two-level scenes (an object's leaf): the object's first record in the triangle section
    /// and its instance's first triangle id, copied into every job; 0 for a flattened scene.
    uint32_t record_base = 0;
    uint32_t id_base = 0;
};

/// Traversal → list unit → intersection unit: test triangle `tri_id` against the lanes in
/// `lane_mask` of the packet held by traversal thread `thread` (the rays themselves are read
/// from the pipeline's RayBuffer, rtl_model/ray_buffer.h). In a two-level scene tri_id is the
/// object's own triangle index: the record is record_base + tri_id and the hit's id
/// id_base + tri_id (the flattened scene's id).
struct IntersectionJob {
    uint16_t thread = 0;     ///< traversal thread (packet slot) the rays belong to
    uint32_t tri_id = 0;     ///< triangle index (record address = triangles base + 48 * tri_id)
    uint64_t lane_mask = 0;  ///< lanes to test (bit i = lane i)
    uint32_t tag = 0;        ///< requester-defined, returned in the result (e.g. leaf sequence)
    uint32_t record_base = 0;  ///< two-level: the object's first record (LeafRequest)
    uint32_t id_base = 0;      ///< two-level: the instance's first triangle id (LeafRequest)
};

/// Intersection unit → traversal: the raw crossings of one job. For every lane in `hit_mask`,
/// `candidates[lane]` is the crossing of that lane's ray with the triangle inside the ray's
/// [tmin, tmax] (t, u, v, prim = id_base + tri_id), as datapath intersectTriangle computes it
/// from an empty Hit; the traversal unit applies closerHit against its per-lane best hit.
struct IntersectionResult {
    uint16_t thread = 0;
    uint32_t tri_id = 0;
    uint64_t lane_mask = 0;  ///< the job's lanes (all were tested)
    uint64_t hit_mask = 0;   ///< lanes whose ray crosses the triangle within its interval
    uint32_t tag = 0;
    std::array<Hit, kMaxPacketLanes> candidates{};
};

/// What a packet's rays are for; decides the query (closest hit or any hit) and how the RGS
/// uses the result.
enum class RayKind : uint8_t {
    Primary = 0,     ///< camera rays (closest hit)
    Shadow = 1,      ///< towards one light (any hit in [tmin, tmax])
    Reflection = 2,  ///< mirror rays (closest hit)
    Refraction = 3,  ///< transmitted rays (closest hit; total internal reflection included)
};
inline constexpr int kRayKinds = 4;
inline const char* rayKindName(RayKind k) {
    switch (k) {
        case RayKind::Primary: return "primary";
        case RayKind::Shadow: return "shadow";
        case RayKind::Reflection: return "reflection";
        case RayKind::Refraction: return "refraction";
    }
    return "?";
}

/// RGS -> TU: up to kMaxPacketLanes rays traced in lock-step. Lane i holds rays[i] if bit i
/// of lane_mask is set; the other lanes are empty. Lanes whose ray is not traceable
/// (datapath isTraceable) miss without entering the tree.
struct RayPacket {
    uint32_t id = 0;                  ///< RGS-defined, returned in the PacketResult
    RayKind kind = RayKind::Primary;  ///< Shadow = any-hit query, others closest hit
    uint64_t lane_mask = 0;           ///< lanes holding a ray
    std::array<Ray, kMaxPacketLanes> rays{};

    bool anyHit() const { return kind == RayKind::Shadow; }
};

/// TU -> RGS: the answer to one RayPacket. For a closest-hit packet, hits[i] is lane i's
/// closest hit (the golden model's tie-break) for every lane in hit_mask; for an any-hit
/// packet, hit_mask holds the occluded lanes (hits[i] is the hit that ended the lane).
struct PacketResult {
    uint32_t id = 0;                  ///< the packet's id
    RayKind kind = RayKind::Primary;  ///< the packet's kind
    uint64_t lane_mask = 0;           ///< the packet's lanes
    uint64_t hit_mask = 0;            ///< lanes with a hit (closest hit) / occluded (any hit)
    std::array<Hit, kMaxPacketLanes> hits{};
    /// Two-level scenes: per lane of hit_mask, the instance whose object the hit is on (the
    /// shading unit reads its record to take the triangle to world space); 0 otherwise.
    std::array<uint32_t, kMaxPacketLanes> instance{};
};

/// Traversal -> transformation unit (two-level scenes): enter the instance listed at entry
/// `list_index` of the top-level lists with the lanes of `lane_mask`, whose world rays are
/// `rays` (the traversal unit keeps them while the packet is in an object).
struct TransformJob {
    uint16_t thread = 0;     ///< traversal thread (packet slot)
    uint32_t list_index = 0; ///< top-level list entry (4 bytes at top_lists base + 4 * index)
    uint64_t lane_mask = 0;  ///< lanes entering the instance
    std::array<Ray, kMaxPacketLanes> rays{};  ///< per lane of lane_mask: the world ray
};

/// Transformation unit -> traversal: the instance entered and every lane's ray in the
/// object's space (datapath/affine_transform.h, transformRay with the record's to_object).
struct TransformResult {
    uint16_t thread = 0;
    uint32_t instance = 0;   ///< the instance index read from the top-level list
    InstanceRecord record;   ///< its record (root node, bounds, list and record bases, ...)
    uint64_t lane_mask = 0;  ///< the job's lanes
    std::array<Ray, kMaxPacketLanes> rays{};  ///< per lane of lane_mask: the object-space ray
};

}  // namespace rtsim::rtl
