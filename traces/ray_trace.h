// The ray trace: every ray packet that entered a traversal unit, per pipeline, with the chip
// cycle it entered, in a compact little-endian binary file (rtsim run --record-rays FILE),
// and the identity of what it was traced against, so that a replay (rtsim replay FILE) can
// check it runs on the same kd-tree and triangles.
//
// File format, version 1 (all integers little-endian, floats IEEE 754 binary32 bit patterns):
//   header, 96 bytes:
//     0  char[8]  magic "RTSRAYS\0"
//     8  u32      version (1)
//     12 u32      header_bytes (96: where the packets start)
//     16 u64      traversal image hash (traversalImageHash: FNV-1a 64 over the base, size and
//                 bytes of the "nodes", "lists" and "triangles" sections of the memory image,
//                 the only bytes the traversal, list and intersection units read)
//     24 u32      image width, pixels
//     28 u32      image height, pixels
//     32 u32      pipelines of the recording chip
//     36 u32      lanes: rays per packet of the recording chip (packet.rays)
//     40 u32      triangle test of the records (0 watertight, 1 moller-trumbore, 2 unit-triangle)
//     44 u32      reserved (0)
//     48 char[48] scene name, NUL-padded (informational; longer names are cut)
//   packets, until the end of the file, in the order the traversal units took them (cycles
//   non-decreasing; so each pipeline's packets are in its accept order), each
//   24 + 32 x popcount(lane_mask) bytes:
//     0  u64      cycle (chip cycle from 0 in which the traversal unit accepted the packet)
//     8  u64      lane_mask (bit i: lane i holds a ray)
//     16 u32      packet id (the shading unit's, unique per pipeline)
//     20 u16      pipeline
//     22 u8       kind (rtl::RayKind: 0 primary, 1 shadow, 2 reflection, 3 refraction)
//     23 u8       reserved (0)
//     24 ...      per lane in lane_mask, lowest first, 32 bytes: org.x org.y org.z dir.x dir.y
//                 dir.z tmin tmax (binary32); the other lanes are empty (rtl::Ray{})
// The file is written under FILE.tmp and renamed to FILE when complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "datapath/ray.h"
#include "rtl_model/payloads.h"
#include "traces/binary_file.h"

namespace rtsim::traces {

inline constexpr char kRayTraceMagic[8] = {'R', 'T', 'S', 'R', 'A', 'Y', 'S', '\0'};
inline constexpr uint32_t kRayTraceVersion = 1;
inline constexpr uint32_t kRayTraceHeaderBytes = 96;
inline constexpr uint32_t kRayTracePacketBytes = 24;  ///< fixed part of a packet record
inline constexpr uint32_t kRayTraceRayBytes = 32;
inline constexpr size_t kRayTraceSceneChars = 47;     ///< scene names are cut to this

/// A memory-image section the hash covers (its name, base address and bytes).
struct HashedSection {
    uint64_t base = 0;
    const uint8_t* bytes = nullptr;
    uint64_t size = 0;
};

/// FNV-1a 64 over, per section in order, its base (u64 LE), its size (u64 LE) and its bytes.
uint64_t traversalImageHash(const std::vector<HashedSection>& sections);

/// What the trace was recorded against (the header).
struct RayTraceIdentity {
    uint64_t image_hash = 0;  ///< traversalImageHash of nodes, lists, triangles
    uint32_t width = 0, height = 0;
    uint32_t pipelines = 1;
    uint32_t lanes = 1;           ///< rays per packet
    uint32_t triangle_test = 0;   ///< datapath TriangleTestKind as an integer
    std::string scene;            ///< at most kRayTraceSceneChars characters are kept
};

/// One packet record; its rays are RayTrace::rays[first_ray .. first_ray + popcount(mask)).
struct RayTracePacket {
    uint64_t cycle = 0;
    uint64_t lane_mask = 0;
    uint32_t id = 0;
    uint16_t pipeline = 0;
    rtl::RayKind kind = rtl::RayKind::Primary;
    uint64_t first_ray = 0;
};

/// Everything a ray trace file holds (rays stored flat: a packet costs only its lanes).
struct RayTrace {
    RayTraceIdentity identity;
    std::vector<RayTracePacket> packets;
    std::vector<Ray> rays;

    /// The packet as the traversal unit took it (empty lanes = Ray{}).
    rtl::RayPacket packet(size_t i) const;
};

/// Streams packet records into FILE.tmp; close() renames it to FILE.
class RayTraceWriter {
public:
    /// Opens FILE.tmp and writes the header (the scene name is cut to kRayTraceSceneChars);
    /// throws std::runtime_error naming the file if it cannot be written.
    RayTraceWriter(const std::string& path, const RayTraceIdentity& identity);
    /// Append one packet as it entered pipeline `pipeline`'s traversal unit at `cycle`.
    void write(uint64_t cycle, uint16_t pipeline, const rtl::RayPacket& packet);
    /// Flush, close and rename FILE.tmp to FILE (throws std::runtime_error on failure).
    void close() { file_.commit(); }
    uint64_t packets() const { return packets_; }
    const std::string& path() const { return file_.path(); }

private:
    AtomicBinaryFile file_;
    uint64_t packets_ = 0;
    std::string buffer_;
};

/// Read a whole ray trace; throws std::runtime_error naming the file and what is wrong (bad
/// magic, unknown version, truncated header or packet, unknown kind).
RayTrace readRayTrace(const std::string& path);

}  // namespace rtsim::traces
