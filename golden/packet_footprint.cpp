// The chip packets' lock-step work from the golden packets' node visits (contract in
// packet_footprint.h).
#include "golden/packet_footprint.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "golden/tracer.h"

namespace rtsim {

namespace {
constexpr int kPw = GoldenTracer::kPacketWidth;
constexpr int kLanes = GoldenTracer::kPacketLanes;
static_assert(kLanes <= 8, "lane masks of a byte");

/// Set bits of a lane mask, by table: this file is built for every x86-64, which need not
/// have a popcount instruction.
uint32_t laneCount(uint32_t lanes) {
    static constexpr auto kTable = [] {
        std::array<uint8_t, 256> t{};
        for (int i = 1; i < 256; ++i) t[size_t(i)] = uint8_t((i & 1) + t[size_t(i >> 1)]);
        return t;
    }();
    return kTable[lanes & 0xffu];
}
}  // namespace

PacketFootprint::PacketFootprint(int side, int test_lanes) : side_(side), test_lanes_(test_lanes) {
    if (side != 1 && side != 2 && side != 4 && side != 8)
        throw std::invalid_argument("packet footprint: side " + std::to_string(side) +
                                    ", expected 1, 2, 4 or 8");
    if (test_lanes < 1)
        throw std::invalid_argument("packet footprint: " + std::to_string(test_lanes) +
                                    " test lanes, expected at least 1");
}

void PacketFootprint::beginTile(int x0, int y0, int x1, int y1) {
    if (x0 % side_ != 0 || y0 % side_ != 0)
        throw std::invalid_argument("packet footprint: a golden tile at (" + std::to_string(x0) +
                                    ", " + std::to_string(y0) + ") is not aligned to packets of " +
                                    std::to_string(side_));
    x0_ = x0;
    y0_ = y0;
    x1_ = x1;
    y1_ = y1;
    cols_ = (x1 - x0 + side_ - 1) / side_;
    const int rows = (y1 - y0 + side_ - 1) / side_;
    blocks_.resize(size_t(cols_) * size_t(rows));
    for (Block& b : blocks_) {
        for (size_t k = 0; k < b.used; ++k) b.packets[k].entries.clear();
        b.used = 0;
        b.alone = 0.0;
    }
}

std::vector<PacketFootprint::Entry>& PacketFootprint::Block::packet(uint64_t path, uint32_t light) {
    for (size_t k = 0; k < used; ++k)
        if (packets[k].path == path && packets[k].light == light) return packets[k].entries;
    if (used == packets.size()) packets.emplace_back();
    Packet& p = packets[used++];
    p.path = path;
    p.light = light;
    return p.entries;
}

void PacketFootprint::add(uint64_t path, uint32_t light, int qx, int qy,
                          const std::vector<KdNodeVisit>& visits) {
    // The chip packets the golden packet's lanes fall in, and each one's lanes.
    uint32_t distinct[kLanes], masks[kLanes];
    int n = 0;
    for (int l = 0; l < kLanes; ++l) {
        const int x = qx + l % kPw, y = qy + l / kPw;
        if (x >= x1_ || y >= y1_) continue;
        const uint32_t block = uint32_t(((y - y0_) / side_) * cols_ + (x - x0_) / side_);
        int k = 0;
        while (k < n && distinct[k] != block) ++k;
        if (k == n) {
            distinct[n] = block;
            masks[n++] = 0;
        }
        masks[k] |= 1u << l;
    }
    for (int k = 0; k < n; ++k) {
        Block& b = blocks_[distinct[k]];
        std::vector<Entry>* entries = nullptr;
        for (const KdNodeVisit& v : visits) {
            const uint32_t lanes = v.lanes & masks[k];
            if (!lanes) continue;
            if (v.node == kAloneWork) {
                b.alone += double(v.tests);
                continue;
            }
            if (!entries) entries = &b.packet(path, light);
            entries->push_back({v.node, v.tests, laneCount(lanes), v.leaf});
        }
    }
}

double PacketFootprint::packetWork(const std::vector<Entry>& entries,
                                   std::vector<uint32_t>* tile_list) {
    if (++stamp_ == 0) {  // wrapped: no stale stamp may match
        for (NodeSeen& n : seen_) n.packet = 0;
        stamp_ = 1;
    }
    double work = 0.0;
    leaves_.clear();
    for (const Entry& e : entries) {
        if (e.node >= seen_.size())
            seen_.resize(std::max<size_t>(size_t(e.node) + 1, 2 * seen_.size()));
        NodeSeen& n = seen_[e.node];
        if (n.packet != stamp_) {  // the packet's first visit of the node
            n.packet = stamp_;
            n.lanes = 0;
            n.tests = 0;
            work += 1.0;  // a step, or the leaf's visit
            if (e.leaf) leaves_.push_back(e.node);
            if (tile_list && n.tile != tile_stamp_) {  // and the tile's
                n.tile = tile_stamp_;
                tile_list->push_back(e.node);
            }
        }
        n.lanes += e.lanes;  // the golden packets' lanes are disjoint
        n.tests = std::max(n.tests, e.tests);
    }
    // The intersection unit's issue rule (iu::issueBeats, which this layer cannot include).
    const uint32_t per_beat = uint32_t(test_lanes_);
    for (const uint32_t leaf : leaves_) {
        const NodeSeen& n = seen_[leaf];
        const uint32_t beats = (n.lanes + per_beat - 1) / per_beat;
        work += double(n.tests) * double(beats);
    }
    return work;
}

void PacketFootprint::endTile(float* per_pixel, int width,
                              std::vector<std::vector<uint32_t>>* tile_nodes) {
    const size_t tiles_per_row = size_t((width + side_ - 1) / side_);
    for (size_t i = 0; i < blocks_.size(); ++i) {
        Block& b = blocks_[i];
        const int bx0 = x0_ + int(i % size_t(cols_)) * side_;
        const int by0 = y0_ + int(i / size_t(cols_)) * side_;
        std::vector<uint32_t>* list = nullptr;
        if (tile_nodes) {
            if (++tile_stamp_ == 0) {  // wrapped: no stale stamp may match
                for (NodeSeen& n : seen_) n.tile = 0;
                tile_stamp_ = 1;
            }
            list = &(*tile_nodes)[size_t(by0 / side_) * tiles_per_row + size_t(bx0 / side_)];
            list->clear();
        }
        double work = b.alone;
        for (size_t k = 0; k < b.used; ++k) work += packetWork(b.packets[k].entries, list);
        const int bx1 = std::min(x1_, bx0 + side_), by1 = std::min(y1_, by0 + side_);
        const float share = float(work / double((bx1 - bx0) * (by1 - by0)));
        for (int y = by0; y < by1; ++y)
            for (int x = bx0; x < bx1; ++x)
                per_pixel[size_t(y) * size_t(width) + size_t(x)] += share;
    }
}

}  // namespace rtsim
