// The kd-tree cache: a sweep of N runs over one scene builds its tree once. An entry is the
// tree of one triangle set under one set of build parameters, stored under the cache folder
// as kdtree/<key>.rtkd, where the key is a hash of everything the tree is a function of: the
// triangles' vertex positions in order (so the scene's bytes, the files it references and
// the tessellation all enter through what they produce), the build parameters and the entry
// format's version. Entries are written atomically (temporary file, then rename) under a
// per-key lock, so concurrent workers on one scene build it once and never see half an entry;
// every load is verified (header, key, sizes, tree digest, node and list structure), and an
// entry that fails is rebuilt with a warning, never trusted.
//
// Entry layout (little-endian):
//     0  char[8]  magic "RTSIMKD\0"
//     8  u32      format version (kKdCacheVersion)
//    12  u32      0
//    16  u64      key
//    24  u64      triangle count of the scene
//    32  u64      node count N
//    40  u64      leaf-list length L
//    48  f32[6]   bounds lo.xyz, hi.xyz
//    72  u32      deepest leaf, u32 depth bound
//    80  f64      SAH cost of the tree
//    88  u64      kdTreeDigest of the tree (its N nodes, L list entries and bounds)
//    96  KdNode[N], then u32[L]
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scene/kdtree.h"

namespace rtsim {

inline constexpr uint32_t kKdCacheVersion = 2;  // 2: the digest covers the bounds

/// Where the cache lives: $RTSIM_CACHE_DIR, else $XDG_CACHE_HOME/rtsim, else ~/.cache/rtsim.
std::string defaultCacheDir();

/// The entry key of a triangle set built under `params` (the thread count is not part of
/// it: every count builds the same tree).
uint64_t kdCacheKey(const std::vector<Triangle>& triangles, const KdBuildParams& params);

/// The tree of `triangles`, from the cache when it holds a valid entry ("hit"), else built
/// and stored ("miss"); with `use_cache` false it is built and nothing is read or written
/// ("off"). tree.stats.cache says which; tree.stats.build_seconds is the time to obtain the
/// tree either way. A corrupt, stale or unreadable entry, or a cache folder that cannot be
/// written, gives a warning in `warnings` and the tree is built. `before_build`, if given, is
/// called just before a build (never on a hit): the memory check of the build's peak.
KdTree obtainKdTree(const std::vector<Triangle>& triangles, const KdBuildParams& params,
                    bool use_cache, const std::string& cache_dir,
                    std::vector<std::string>& warnings,
                    const std::function<void()>& before_build = {});

/// What the cache holds (for `rtsim cache info`).
struct KdCacheInfo {
    std::string dir;
    uint64_t entries = 0;
    uint64_t bytes = 0;
};
KdCacheInfo kdCacheInfo(const std::string& cache_dir);

/// Remove every entry, lock and stray temporary file; returns how many entries went.
uint64_t clearKdCache(const std::string& cache_dir);

}  // namespace rtsim
