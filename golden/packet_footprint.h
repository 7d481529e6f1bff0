// The lock-step work of the chip's packets, from the golden model's narrower packets.
//
// The golden tracer traces a tile's primary rays in packets of 4 x 2 (GoldenTracer::
// kPacketWidth x kPacketHeight), and each pixel block's shadow rays towards one light as one
// packet too; the chip traces square packets of 1, 4, 16 or 64 rays (packet.rays). A packet
// that walks the kd-tree in lock-step visits a node when any of its rays does, and a ray's own
// walk does not depend on the packet it is in (the same front-to-back order for one sign of
// the direction; the same early termination by its own best hit). So the chip packet's walk is
// the union of its rays' walks, which the golden packets record (KdNodeVisit, with the lanes
// that took each node): its work is one step per distinct inner node, and per distinct leaf
// one visit plus, for each triangle tested there (the most any of its golden packets tested),
// the beats of an intersection unit that tests `test_lanes` rays a beat, ceil(lanes / test_lanes)
// for the packet's lanes that reached the leaf. Each kind of ray is a packet of its own, as
// on the chip: the primary rays, the shadow rays towards each light, and the secondary rays
// of each path through the ray tree (the reflection rays of the primary hits, the refraction
// rays of those, ...; the golden model traces them one at a time, and records each one's walk
// in the same way). Lanes the golden model traces without a record of their walk (a sign of
// the direction unlike the packet's, the emulated formats, the two-level form) add their own
// work, unshared.
//
// PacketFootprint collects that per chip packet of a golden tile and writes each packet's
// work, split evenly among its pixels (GoldenImage::chip_packet_work); summed over a chip
// tile's pixels it is the tile's lock-step work, the sample design's auxiliary
// (sim/fidelity/sampling/sampling.h).
#pragma once

#include <cstdint>
#include <vector>

#include "datapath/kd_packet_work.h"

namespace rtsim {

class PacketFootprint {
public:
    /// Chip packets of side x side pixels (1, 2, 4 or 8; a divisor of the golden tile side,
    /// aligned to the image's corner as the chip's tiles are) whose intersection unit tests
    /// `test_lanes` (>= 1) rays a beat. Throws std::invalid_argument otherwise.
    PacketFootprint(int side, int test_lanes);

    /// Start the golden tile of pixels [x0, x1) x [y0, y1) (x0 and y0 multiples of the side).
    void beginTile(int x0, int y0, int x1, int y1);
    /// The node visits of one golden packet query whose lane l is pixel (qx + l % 4,
    /// qy + l / 4) of the tile, of the rays of ray-tree path `path` (light 0), or of the shadow
    /// rays from their hits towards light `light` - 1: the rays of one path and light of one
    /// chip packet are a packet.
    void add(uint64_t path, uint32_t light, int qx, int qy, const std::vector<KdNodeVisit>& visits);

    /// The path through the ray tree of a primary ray, and of the secondary ray of kind `step`
    /// (1: reflection, 2: refraction) of a ray of path `path`: two bits a level; a tree deeper
    /// than 30 levels keeps the path of its 30th.
    static constexpr uint64_t kPrimaryPath = 1;
    static uint64_t childPath(uint64_t path, uint32_t step) {
        return path >> 60 ? path : path << 2 | step;
    }

    /// Add each chip packet's work of the tile, split evenly among its pixels inside the image
    /// (width `width`), to per_pixel[y * width + x]. With `tile_nodes` (one entry per chip tile
    /// of the image, scanline order, ceil(width / side) a row), also each chip tile's distinct
    /// kd-tree nodes, over all its packets (every kind of ray), in the order first visited, to
    /// (*tile_nodes)[its index]: the reads its walk makes of the tree, which a cache model turns
    /// into its misses (sim/fidelity/sampling/footprint_reads.h).
    void endTile(float* per_pixel, int width,
                 std::vector<std::vector<uint32_t>>* tile_nodes = nullptr);

private:
    /// One node visit of one golden packet.
    struct Entry {
        uint32_t node;
        uint32_t tests;  ///< triangles tested (leaves)
        uint32_t lanes;  ///< of the chip packet's rays, those that took it
        bool leaf;
    };
    /// The visits of one packet of the chip: the rays of one path and light of a chip packet.
    struct Packet {
        uint64_t path = 0;
        uint32_t light = 0;
        std::vector<Entry> entries;
    };
    struct Block {
        std::vector<Packet> packets;  ///< the first `used` hold this tile's (the rest spare)
        size_t used = 0;
        double alone = 0.0;  ///< work of lanes traced one by one
        std::vector<Entry>& packet(uint64_t path, uint32_t light);
    };
    int side_, test_lanes_;
    int x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0, cols_ = 0;
    std::vector<Block> blocks_;
    /// Per node: the packet (a number unique to it, from `stamp_`) that last counted it, that
    /// packet's lanes and most tests there, and the chip tile (from `tile_stamp_`) that last
    /// listed it; one record a node, so that a visit touches one cache line.
    struct NodeSeen {
        uint32_t packet = 0, lanes = 0, tests = 0, tile = 0;
    };
    std::vector<NodeSeen> seen_;
    uint32_t stamp_ = 0, tile_stamp_ = 0;
    std::vector<uint32_t> leaves_;  ///< scratch: a packet's distinct leaves

    /// The lock-step work of one chip packet of visits `entries`; with `tile_list`, the nodes
    /// its tile (tile_stamp_) has not listed yet are appended to it.
    double packetWork(const std::vector<Entry>& entries, std::vector<uint32_t>* tile_list);
};

}  // namespace rtsim
