// footprintReads (sim/fidelity/sampling/footprint_reads.h): each tile's footprint read through
// the configured caches in walk order, on hand-made footprints of the Cornell box's tree with
// known answers: a cold tile reads every line of its nodes, lists and triangles once, a tile
// that reads the same lines after it on the same caches reads nothing, another pipeline's
// caches (per-pipeline caches) start cold, shared caches do not, and a cache not built reads
// every line.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <vector>

#include "sim/fidelity/sampling/footprint_reads.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/scene_setup.h"

namespace rtsim {
namespace {

/// The line bytes of reading node `n` (and, for a leaf, its list and triangles) cold.
double coldBytes(const ChipConfig& cfg, const MemoryImage& image, const KdTree& tree, uint32_t n) {
    std::set<uint64_t> node, list, tri;
    const uint32_t nl = cfg.cache(CacheKind::Node).line_bytes;
    const uint32_t ll = cfg.cache(CacheKind::List).line_bytes;
    const uint32_t tl = cfg.cache(CacheKind::Triangle).line_bytes;
    const uint64_t nodes = image.section("nodes").base, lists = image.section("lists").base;
    const MemorySection& t = image.section("triangles");
    node.insert((nodes + 8ull * n) / nl);
    const KdNode& k = tree.nodes[n];
    if (k.isLeaf())
        for (uint32_t i = k.firstTriangle(); i < k.firstTriangle() + k.triangleCount(); ++i) {
            list.insert((lists + 4ull * i) / ll);
            const uint64_t a = t.base + uint64_t(t.record_bytes) * tree.tri_ids[i];
            for (uint64_t l = a / tl; l <= (a + t.record_bytes - 1) / tl; ++l) tri.insert(l);
        }
    return double(node.size() * nl + list.size() * ll + tri.size() * tl);
}

TEST(FootprintReads, EachTilesMissesThroughTheCachesInWalkOrder) {
    PreparedFrame m;
    SceneArgs sa;
    sa.scene = "cornell";
    sa.width = 32;
    sa.height = 32;
    prepareFrame(m, sa, "", {}, 5);
    const KdTree& tree = m.setup.tree;
    const MemoryImage& image = m.setup.image;
    uint32_t leaf = 0;
    while (leaf < tree.nodes.size() &&
           !(tree.nodes[leaf].isLeaf() && tree.nodes[leaf].triangleCount() >= 2))
        ++leaf;
    ASSERT_LT(leaf, tree.nodes.size());
    const double cold = coldBytes(m.cc.chip, image, tree, 0) + coldBytes(m.cc.chip, image, tree, leaf);
    // Tiles 0 and 1 read the root and the leaf, tile 2 nothing; the walk visits 1, 2, 0.
    const std::vector<std::vector<uint32_t>> nodes = {{0, leaf, leaf}, {leaf, 0}, {}};
    const std::vector<uint32_t> walk = {1, 2, 0};
    ChipConfig one = m.cc.chip;
    one.pipelines = 1;
    const std::vector<double> r = footprintReads(one, m.kinds, image, tree, nodes, walk);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_DOUBLE_EQ(r[0], cold);  // the first tile walked is cold (a node read twice: once)
    EXPECT_DOUBLE_EQ(r[1], 0.0);
    EXPECT_DOUBLE_EQ(r[2], 0.0);  // its lines are in the caches already
    // No cache built: every tile reads every line of its footprint.
    const std::vector<double> none = footprintReads(one, {}, image, tree, nodes, walk);
    EXPECT_DOUBLE_EQ(none[0], cold);
    EXPECT_DOUBLE_EQ(none[2], cold);
    // Two pipelines: walk positions 0 and 2 are pipeline 0's, so position 2 hits; with
    // positions 0 and 1 on different pipelines' caches, the second starts cold.
    ChipConfig two = one;
    two.pipelines = 2;
    two.cache_sharing = CacheSharing::PerPipeline;
    const std::vector<double> per = footprintReads(two, m.kinds, image, tree, nodes, {1, 0, 2});
    EXPECT_DOUBLE_EQ(per[0], cold);
    EXPECT_DOUBLE_EQ(per[1], cold);
    EXPECT_DOUBLE_EQ(per[2], 0.0);
    two.cache_sharing = CacheSharing::Shared;
    const std::vector<double> shared = footprintReads(two, m.kinds, image, tree, nodes, {1, 0, 2});
    EXPECT_DOUBLE_EQ(shared[0], cold);
    EXPECT_DOUBLE_EQ(shared[1], 0.0);
    // Indices out of range are errors, not reads of other memory.
    EXPECT_THROW(footprintReads(one, m.kinds, image, tree, nodes, {3}), std::invalid_argument);
    EXPECT_THROW(footprintReads(one, m.kinds, image, tree, {{uint32_t(tree.nodes.size())}}, {0}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace rtsim
