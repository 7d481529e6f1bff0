// The DRAM reads of each tile's footprint: a sampled run's estimate of how much each tile reads
// from the DRAM, made from the golden render (no chip model runs), for the sample design's
// memory auxiliary (sim/fidelity/sampling/sampling.h).
//
// The golden render lists each chip tile's distinct kd-tree nodes, over all its packets
// (GoldenImage::chip_tile_nodes). A tile's walk reads, through the configured caches, the
// lines of those nodes (node cache), of its leaves' triangle-id lists (list cache) and of the
// triangle records the lists name (triangle cache), each at least once. footprintReads plays
// the tiles in walk order, each tile's reads through trace-driven models (mem::CacheModel) of
// the caches of the pipeline that renders it in the full frame (walk position % pipelines; one
// set when the caches are shared), and counts each tile's misses in line bytes. What it leaves
// out: the order of the reads within a tile and the interleaving of the tiles in flight (a
// line read twice by a tile counts once), the shading and texture reads, the fills merged into
// one (a cache model without a clock), and the walks of lanes the golden model traced without
// a record (PacketFootprint). It estimates which tiles miss, not the chip's exact bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "sim/config/chip_config.h"

namespace rtsim {

/// Per walk position: the DRAM bytes its tile's footprint reads through `cfg`'s caches of
/// `kinds` (those the chip builds; a kind not built reads every line from the DRAM). `tree` is
/// the tree `image` lays out (its "nodes", "lists" and "triangles" sections); `tile_nodes[c]`
/// is chip tile c's node list (scanline order); walk position k is chip tile `walk[k]`.
/// Throws std::invalid_argument when a node or tile index is out of range.
std::vector<double> footprintReads(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                                   const MemoryImage& image, const KdTree& tree,
                                   const std::vector<std::vector<uint32_t>>& tile_nodes,
                                   const std::vector<uint32_t>& walk);

}  // namespace rtsim
