// The order in which a shading unit generates its primary packets: square tiles of
// `side` x `side` pixels numbered in scanline order over the tile grid, walked in the
// configured TileOrder, every pipelines-th walk position to each pipeline. SystemC-free; used
// by the shading unit and the analytic fidelity mode.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

/// Tile side in pixels for a packet of `packet_rays` rays (1, 4, 16, 64 -> 1, 2, 4, 8).
inline uint32_t tileSide(uint32_t packet_rays) {
    return packet_rays == 1 ? 1 : packet_rays == 4 ? 2 : packet_rays == 16 ? 4 : 8;
}

/// The tiles (scanline numbers over a tiles_x x tiles_y grid) that pipeline `pipeline` of
/// `pipelines` renders, in walk order.
inline std::vector<uint32_t> tileWalk(TileOrder order_kind, uint32_t tiles_x, uint32_t tiles_y,
                                      uint32_t pipeline, uint32_t pipelines) {
    std::vector<uint32_t> order;
    if (order_kind == TileOrder::Scanline) {
        for (uint32_t t = 0; t < tiles_x * tiles_y; ++t) order.push_back(t);
    } else {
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
    }
    std::vector<uint32_t> walk;
    for (size_t k = 0; k < order.size(); ++k)
        if (k % pipelines == pipeline) walk.push_back(order[k]);
    return walk;
}

}  // namespace rtsim::rgs
