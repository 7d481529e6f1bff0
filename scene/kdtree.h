// The SAH kd-tree (Wald & Havran 2006: O(n log n) event sorting, perfect splits by clipping
// triangles to cells, empty-space bonus, bounded depth). Nodes are stored already in the
// chip's 8-byte format (datapath/kd_node.h), so the golden model and the chip traverse the
// very same tree.
#pragma once

#include <cstdint>
#include <vector>

#include "datapath/aabb.h"
#include "datapath/kd_node.h"
#include "scene/scene.h"

namespace rtsim {

/// Build parameters (cost model of Wald & Havran 2006).
struct KdBuildParams {
    float traversal_cost = 1.0f;   ///< K_T: cost of one traversal step
    float intersect_cost = 1.5f;   ///< K_I: cost of one ray-triangle test
    float empty_bonus = 0.8f;      ///< lambda: the SAH cost of a split with an empty side is scaled by this
    int max_depth = 0;             ///< 0 = automatic: 8 + 1.3 * log2(N), at most 60
    bool perfect_splits = true;    ///< clip triangles to the cell when choosing candidate planes
    int threads = 0;               ///< worker threads (0 = all cores); the tree is the same for any count
};

/// Build statistics (printed by `rtsim golden` and written to its JSON).
struct KdBuildStats {
    uint64_t triangles = 0;
    uint64_t nodes = 0;
    uint64_t inner_nodes = 0;
    uint64_t leaves = 0;
    uint64_t empty_leaves = 0;
    uint32_t max_depth = 0;               ///< deepest leaf reached
    uint32_t depth_limit = 0;             ///< the depth bound used
    uint64_t references = 0;              ///< triangle ids stored in leaves
    double avg_triangles_per_leaf = 0.0;  ///< over non-empty leaves
    double references_per_triangle = 0.0;
    double sah_cost = 0.0;                ///< expected cost per ray of the built tree
    double build_seconds = 0.0;           ///< time to obtain the tree (build, or load from the cache)
    const char* cache = "off";            ///< kd-tree cache: "off" (built, not cached), "miss" (built and stored), "hit" (loaded)
};

struct KdTree {
    std::vector<KdNode> nodes;        ///< root at index 0; children of an inner node adjacent
    std::vector<uint32_t> tri_ids;    ///< leaf lists (triangle indices into Scene::triangles)
    Aabb bounds;                      ///< scene bounds (the root cell)
    KdBuildStats stats;
};

/// Build the kd-tree over the triangles. Deterministic; terminates on any input (flat
/// cells, triangles in split planes, many coincident triangles, NaN-free garbage).
KdTree buildKdTree(const std::vector<Triangle>& triangles, const KdBuildParams& params = {});

/// The kd-tree over axis-aligned boxes (the top level of a two-level scene, whose leaves list
/// box indices): buildKdTree's SAH with a box clipped to a cell as the box's part inside it
/// (exact for boxes, so `params.perfect_splits` is not used). Empty or non-finite boxes are
/// left out.
KdTree buildKdTreeOverBoxes(const std::vector<Aabb>& boxes, KdBuildParams params = {});

/// The build's peak memory per triangle, for estimates made before it (sim/run/memory_budget):
/// the root's events (up to six per triangle), the radix sort's buffers and the root split's
/// two children, as many again each; and, per thread, the scratch indexed by triangle (its
/// side and slot).
double kdBuildBytesPerTriangle();
double kdBuildScratchBytesPerTriangle();

/// Fill tree.stats from the finished tree (every field but build_seconds and cache).
void computeKdTreeStats(KdTree& tree, size_t triangle_count, uint32_t depth_limit,
                        uint32_t max_depth, const KdBuildParams& params);

/// Check that a tree is well formed over `triangle_count` triangles: every node reached once
/// from the root, children after their parent and in range, leaf lists in range, listed ids
/// valid, no leaf deeper than the hard depth bound. Returns the deepest leaf's depth; throws
/// std::runtime_error naming the first fault.
uint32_t validateKdTree(const KdTree& tree, size_t triangle_count);

/// A hash of everything a traversal reads from the tree (nodes, leaf lists, bounds): equal
/// digests mean the same tree. The build statistics are not part of it.
uint64_t kdTreeDigest(const KdTree& tree);

}  // namespace rtsim
