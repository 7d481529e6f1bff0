// The DRAM reads of each tile's footprint (contract in footprint_reads.h).
#include "sim/fidelity/sampling/footprint_reads.h"

#include <memory>
#include <stdexcept>
#include <string>

#include "memory/cache_model.h"

namespace rtsim {

namespace {

/// The reads of one section through one kind of cache: per pipeline's cache (none when the
/// chip does not build the kind: every line from the DRAM), and per line of the section the
/// tile that read it last, so that a tile reads each line once.
struct SectionReads {
    uint64_t base = 0;
    uint32_t line = 64;
    std::vector<std::unique_ptr<mem::CacheModel>> caches;  ///< per cache set
    std::vector<uint32_t> read_by;  ///< per line of the section: 1 + the last tile to read it

    SectionReads(const MemorySection& s, const mem::CacheConfig& c, bool built, uint32_t sets)
        : base(s.base), line(c.line_bytes), read_by(s.size / c.line_bytes + 2, 0) {
        for (uint32_t k = 0; k < sets; ++k)
            caches.push_back(built ? std::make_unique<mem::CacheModel>(c) : nullptr);
    }
    /// The line bytes tile `tile` (on cache set `set`) misses reading [offset, offset + size)
    /// of the section, lines it read before not again.
    double read(uint32_t tile, uint32_t set, uint64_t offset, uint32_t size) {
        double bytes = 0;
        const uint64_t first = (base + offset) / line, last = (base + offset + size - 1) / line;
        for (uint64_t l = first; l <= last; ++l) {
            uint32_t& by = read_by[size_t(l - base / line)];
            if (by == tile + 1) continue;
            by = tile + 1;
            mem::CacheModel* c = caches[set].get();
            if (!c || !c->read(l * line)) bytes += line;
        }
        return bytes;
    }
};

}  // namespace

std::vector<double> footprintReads(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                                   const MemoryImage& image, const KdTree& tree,
                                   const std::vector<std::vector<uint32_t>>& tile_nodes,
                                   const std::vector<uint32_t>& walk) {
    auto built = [&](CacheKind k) {
        for (CacheKind b : kinds)
            if (b == k) return true;
        return false;
    };
    const uint32_t sets = cfg.cache_sharing == CacheSharing::Shared ? 1u : cfg.pipelines;
    auto reads = [&](const char* section, CacheKind k) {
        return SectionReads(image.section(section), cfg.cache(k), built(k), sets);
    };
    SectionReads nodes = reads("nodes", CacheKind::Node), lists = reads("lists", CacheKind::List),
                 tris = reads("triangles", CacheKind::Triangle);
    const uint32_t record = image.section("triangles").record_bytes;
    std::vector<double> out(walk.size(), 0.0);
    for (uint32_t k = 0; k < uint32_t(walk.size()); ++k) {
        if (walk[k] >= tile_nodes.size())
            throw std::invalid_argument("footprint reads: walk position " + std::to_string(k) +
                                        " names tile " + std::to_string(walk[k]) + " of " +
                                        std::to_string(tile_nodes.size()));
        const uint32_t set = sets == 1 ? 0 : k % sets;
        double bytes = 0;
        for (const uint32_t n : tile_nodes[walk[k]]) {
            if (n >= tree.nodes.size())
                throw std::invalid_argument("footprint reads: node " + std::to_string(n) +
                                            " of a tree of " + std::to_string(tree.nodes.size()));
            bytes += nodes.read(k, set, 8ull * n, 8);
            const KdNode& node = tree.nodes[n];
            if (!node.isLeaf() || node.triangleCount() == 0) continue;
            const uint32_t first = node.firstTriangle(), count = node.triangleCount();
            bytes += lists.read(k, set, 4ull * first, 4 * count);
            for (uint32_t i = first; i < first + count; ++i)
                bytes += tris.read(k, set, uint64_t(record) * tree.tri_ids[i], record);
        }
        out[k] = bytes;
    }
    return out;
}

}  // namespace rtsim
