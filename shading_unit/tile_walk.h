// The order in which a shading unit generates its primary packets: square tiles of
// `side` x `side` pixels numbered in scanline order over the tile grid, walked in the
// configured TileOrder, every pipelines-th walk position to each pipeline. SystemC-free; used
// by the shading unit and the analytic fidelity mode.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

/// Tile side in pixels for a packet of `packet_rays` rays (1, 4, 16, 64 -> 1, 2, 4, 8).
inline uint32_t tileSide(uint32_t packet_rays) {
    return packet_rays == 1 ? 1 : packet_rays == 4 ? 2 : packet_rays == 16 ? 4 : 8;
}

/// The frame's tile order: the scanline numbers (t = row * tiles_x + column) of the tile grid
/// in walk order (Scanline, or Morton over the smallest power-of-two square holding the grid,
/// skipping tiles outside it).
inline std::vector<uint32_t> tileOrder(TileOrder order_kind, uint32_t tiles_x, uint32_t tiles_y) {
    std::vector<uint32_t> order;
    if (order_kind == TileOrder::Scanline) {
        for (uint32_t t = 0; t < tiles_x * tiles_y; ++t) order.push_back(t);
        return order;
    }
    uint32_t n = 1;
    while (n < std::max(tiles_x, tiles_y)) n *= 2;
    for (uint64_t code = 0; code < uint64_t(n) * n; ++code) {
        uint32_t x = 0, y = 0;
        for (int b = 0; b < 16; ++b) {
            x |= uint32_t((code >> (2 * b)) & 1u) << b;
            y |= uint32_t((code >> (2 * b + 1)) & 1u) << b;
        }
        if (x < tiles_x && y < tiles_y) order.push_back(y * tiles_x + x);
    }
    return order;
}

/// The tiles (scanline numbers over a tiles_x x tiles_y grid) that pipeline `pipeline` of
/// `pipelines` renders, in walk order: walk position k of the frame goes to pipeline
/// k % pipelines. The frame's walk is tileOrder, or, for a sampled frame, the positions
/// `sample` of it (strictly ascending; rgs::ShadingFrame::sample_positions); throws
/// std::invalid_argument if they are not.
inline std::vector<uint32_t> tileWalk(TileOrder order_kind, uint32_t tiles_x, uint32_t tiles_y,
                                      uint32_t pipeline, uint32_t pipelines,
                                      const std::vector<uint32_t>& sample = {}) {
    std::vector<uint32_t> order = tileOrder(order_kind, tiles_x, tiles_y);
    if (!sample.empty()) {
        std::vector<uint32_t> sampled;
        for (uint32_t k : sample) {
            if (k >= order.size() || (!sampled.empty() && k <= sampled.back()))
                throw std::invalid_argument("sample positions must be ascending tile positions "
                                            "below " + std::to_string(order.size()));
            sampled.push_back(k);
        }
        for (uint32_t& k : sampled) k = order[k];
        order = std::move(sampled);
    }
    std::vector<uint32_t> walk;
    for (size_t k = 0; k < order.size(); ++k)
        if (k % pipelines == pipeline) walk.push_back(order[k]);
    return walk;
}

}  // namespace rtsim::rgs
