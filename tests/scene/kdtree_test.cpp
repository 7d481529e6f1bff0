// The SAH kd-tree builder (scene/kdtree.cpp): structure and statistics, coverage (every
// triangle is referenced by every leaf whose cell it passes through), determinism, depth
// bounds, and termination on degenerate inputs.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "scene/kdtree.h"
#include "scene/kdtree_clip.h"
#include "scene/loader.h"
#include "support/kdtree_test_util.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::makeTriangle;

std::vector<Triangle> randomSoup(int n, uint32_t seed, float size = 0.05f, float scale = 1.0f,
                                 glm::vec3 offset = glm::vec3(0.0f)) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), d(-1.0f, 1.0f);
    std::vector<Triangle> out;
    for (int i = 0; i < n; ++i) {
        glm::vec3 c(u(rng), u(rng), u(rng));
        Triangle t;
        for (glm::vec3& p : t.p)
            p = (c + size * glm::vec3(d(rng), d(rng), d(rng))) * scale + offset;
        out.push_back(t);
    }
    return out;
}

/// Axis-aligned unit quads on a grid in three families of planes: many triangles lie in
/// split planes and share edges and vertices on them.
std::vector<Triangle> axisGrid(int n) {
    std::vector<Triangle> out;
    auto quad = [&](glm::vec3 o, glm::vec3 a, glm::vec3 b) {
        out.push_back(makeTriangle(o, o + a, o + a + b));
        out.push_back(makeTriangle(o, o + a + b, o + b));
    };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; k += 2) {
                const glm::vec3 o = glm::vec3(float(i), float(j), float(k));
                quad(o, {1, 0, 0}, {0, 1, 0});
                quad(glm::vec3(float(k), float(i), float(j)), {0, 1, 0}, {0, 0, 1});
                quad(glm::vec3(float(j), float(k), float(i)), {0, 0, 1}, {1, 0, 0});
            }
    return out;
}

struct WalkInfo {
    std::vector<int> visits;  ///< per node: how often the walk reached it (must be 1)
    uint32_t max_depth = 0;
    uint64_t references = 0, leaves = 0, inner = 0, empty = 0;
};

void walk(const KdTree& tree, uint32_t index, const Aabb& cell, uint32_t depth, WalkInfo& info,
          const std::function<void(const KdNode&, const Aabb&)>& leaf_fn) {
    ASSERT_LT(index, tree.nodes.size());
    ++info.visits[index];
    const KdNode& n = tree.nodes[index];
    if (n.isLeaf()) {
        ++info.leaves;
        info.empty += n.triangleCount() == 0;
        info.references += n.triangleCount();
        info.max_depth = std::max(info.max_depth, depth);
        ASSERT_LE(uint64_t(n.firstTriangle()) + n.triangleCount(), tree.tri_ids.size());
        leaf_fn(n, cell);
        return;
    }
    ++info.inner;
    ASSERT_GT(n.leftChild(), index);  // children come after their parent: no cycles
    const float s = n.split();
    ASSERT_TRUE(std::isfinite(s));
    ASSERT_GE(s, cell.lo[n.axis()]);
    ASSERT_LE(s, cell.hi[n.axis()]);
    Aabb l = cell, r = cell;
    l.hi[n.axis()] = s;
    r.lo[n.axis()] = s;
    walk(tree, n.leftChild(), l, depth + 1, info, leaf_fn);
    walk(tree, n.leftChild() + 1, r, depth + 1, info, leaf_fn);
}

/// The part of a cell strictly inside it: faces moved in by a small fraction of the extent,
/// at least a few ulps (flat axes stay flat). A triangle reaching into it passes through the
/// cell. Empty if the cell is too thin to have a representable interior.
Aabb interior(const Aabb& c) {
    Aabb r = c;
    for (int a = 0; a < 3; ++a) {
        float e = c.hi[a] - c.lo[a];
        if (e > 0.0f) {
            float mag = std::max(std::fabs(c.lo[a]), std::fabs(c.hi[a]));
            float m = std::max(1e-4f * e, 4.0f * mag * std::numeric_limits<float>::epsilon());
            r.lo[a] = c.lo[a] + m;
            r.hi[a] = c.hi[a] - m;
            if (!(r.lo[a] < r.hi[a])) return Aabb{};
        }
    }
    return r;
}

bool finite(const Triangle& t) {
    for (const glm::vec3& p : t.p)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
}

/// Structure, statistics and coverage; returns for each triangle in how many leaves it is.
std::vector<int> checkTree(const std::vector<Triangle>& tris, const KdTree& tree,
                           bool perfect_splits = true) {
    std::vector<int> count(tris.size(), 0);
    const KdBuildStats& s = tree.stats;
    EXPECT_EQ(s.triangles, tris.size());
    EXPECT_EQ(s.nodes, tree.nodes.size());
    EXPECT_EQ(s.nodes, s.inner_nodes + s.leaves);
    EXPECT_EQ(s.references, tree.tri_ids.size());
    EXPECT_LE(s.max_depth, s.depth_limit);
    EXPECT_LE(s.depth_limit, 60u);
    EXPECT_FALSE(tree.nodes.empty());
    if (tree.nodes.empty()) return count;
    WalkInfo info;
    info.visits.assign(tree.nodes.size(), 0);
    std::vector<int> list_use(tree.tri_ids.size(), 0);
    uint64_t missing = 0;
    walk(tree, 0, tree.bounds, 0, info, [&](const KdNode& n, const Aabb& cell) {
        std::vector<uint32_t> ids(tree.tri_ids.begin() + n.firstTriangle(),
                                  tree.tri_ids.begin() + n.firstTriangle() + n.triangleCount());
        for (uint32_t i = 0; i < n.triangleCount(); ++i) ++list_use[n.firstTriangle() + i];
        for (size_t i = 0; i < ids.size(); ++i) {
            ASSERT_LT(ids[i], tris.size());
            if (i > 0) {
                EXPECT_LT(ids[i - 1], ids[i]) << "leaf lists sorted, no duplicates";
            }
            const Triangle& t = tris[ids[i]];
            if (perfect_splits) {  // bounding boxes alone may overlap cells the triangle misses
                EXPECT_FALSE(clipTriangleToBox(t.p[0], t.p[1], t.p[2], cell).empty())
                    << "triangle " << ids[i] << " referenced by a cell it does not touch";
            }
            ++count[ids[i]];
        }
        // Every triangle passing through the cell's interior must be in its list.
        Aabb in = interior(cell);
        if (in.empty()) return;
        for (size_t t = 0; t < tris.size(); ++t) {
            const Triangle& tr = tris[t];
            if (!finite(tr)) continue;  // left out of the tree on purpose
            Aabb b;
            for (const glm::vec3& p : tr.p) b.extend(p);
            if (b.lo.x > in.hi.x || b.hi.x < in.lo.x || b.lo.y > in.hi.y || b.hi.y < in.lo.y ||
                b.lo.z > in.hi.z || b.hi.z < in.lo.z)
                continue;
            if (clipTriangleToBox(tr.p[0], tr.p[1], tr.p[2], in).empty()) continue;
            if (!std::binary_search(ids.begin(), ids.end(), uint32_t(t))) ++missing;
        }
    });
    EXPECT_EQ(missing, 0u) << "triangles missing from cells they pass through";
    for (size_t i = 0; i < info.visits.size(); ++i) EXPECT_EQ(info.visits[i], 1) << "node " << i;
    for (size_t i = 0; i < list_use.size(); ++i) EXPECT_EQ(list_use[i], 1) << "list entry " << i;
    EXPECT_EQ(info.leaves, s.leaves);
    EXPECT_EQ(info.inner, s.inner_nodes);
    EXPECT_EQ(info.empty, s.empty_leaves);
    EXPECT_EQ(info.references, s.references);
    EXPECT_EQ(info.max_depth, s.max_depth);
    const uint64_t full = s.leaves - s.empty_leaves;
    if (full) {
        EXPECT_DOUBLE_EQ(s.avg_triangles_per_leaf, double(s.references) / double(full));
    }
    if (!tris.empty()) {
        EXPECT_DOUBLE_EQ(s.references_per_triangle, double(s.references) / double(tris.size()));
    }
    EXPECT_TRUE(std::isfinite(s.sah_cost));
    EXPECT_GE(s.sah_cost, 0.0);
    EXPECT_GE(s.build_seconds, 0.0);
    return count;
}

void expectEveryTriangleReferenced(const std::vector<int>& count) {
    for (size_t i = 0; i < count.size(); ++i) EXPECT_GT(count[i], 0) << "triangle " << i;
}

TEST(KdTree, RandomSoupIsCompleteAndBeatsOneLeaf) {
    std::vector<Triangle> tris = randomSoup(1500, 1);
    KdTree tree = buildKdTree(tris);
    expectEveryTriangleReferenced(checkTree(tris, tree));
    EXPECT_GT(tree.stats.inner_nodes, 100u);
    EXPECT_LT(tree.stats.sah_cost, 0.1 * 1.5 * double(tris.size()));
    EXPECT_LT(tree.stats.references_per_triangle, 3.0);
    // The automatic depth bound: 8 + 1.3 log2(N).
    EXPECT_EQ(tree.stats.depth_limit, uint32_t(std::lround(8.0 + 1.3 * std::log2(1500.0))));
}

TEST(KdTree, WithoutPerfectSplitsStillComplete) {
    std::vector<Triangle> tris = randomSoup(1000, 2, 0.2f);
    KdBuildParams p;
    p.perfect_splits = false;
    KdTree loose = buildKdTree(tris, p);
    expectEveryTriangleReferenced(checkTree(tris, loose, /*perfect_splits=*/false));
    KdTree tight = buildKdTree(tris);
    expectEveryTriangleReferenced(checkTree(tris, tight));
    // Clipping to the cells can only make the bounds tighter: SAH at least as good overall.
    EXPECT_LE(tight.stats.sah_cost, loose.stats.sah_cost * 1.05);
}

TEST(KdTree, TrianglesInSplitPlanes) {
    std::vector<Triangle> tris = axisGrid(6);
    KdTree tree = buildKdTree(tris);
    std::vector<int> count = checkTree(tris, tree);
    expectEveryTriangleReferenced(count);
    EXPECT_GT(tree.stats.inner_nodes, 10u);
    // Planar triangles go to one side of a plane through them, not both.
    EXPECT_LT(tree.stats.references_per_triangle, 4.0);
}

TEST(KdTree, FlatSceneWithZeroExtentAxis) {
    std::vector<Triangle> tris = randomSoup(2000, 3, 0.03f);
    for (Triangle& t : tris)
        for (glm::vec3& p : t.p) p.z = 0.25f;
    KdTree tree = buildKdTree(tris);
    expectEveryTriangleReferenced(checkTree(tris, tree));
    EXPECT_EQ(tree.bounds.lo.z, tree.bounds.hi.z);
    EXPECT_GT(tree.stats.inner_nodes, 100u);
    for (const KdNode& n : tree.nodes) {
        if (!n.isLeaf()) {
            EXPECT_NE(n.axis(), 2) << "no split on the flat axis";
        }
    }
}

TEST(KdTree, TenThousandCoincidentTrianglesTerminateFast) {
    std::vector<Triangle> tris(10000, makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 1}));
    auto t0 = std::chrono::steady_clock::now();
    KdTree tree = buildKdTree(tris);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(secs, 2.0);
    expectEveryTriangleReferenced(checkTree(tris, tree));
    EXPECT_LE(tree.stats.references, 4u * 10000u);
    // Plus a few others around them.
    std::vector<Triangle> mixed = tris;
    std::vector<Triangle> soup = randomSoup(500, 4);
    mixed.insert(mixed.end(), soup.begin(), soup.end());
    KdTree m = buildKdTree(mixed);
    expectEveryTriangleReferenced(checkTree(mixed, m));
}

TEST(KdTree, EmptyAndSingleTriangle) {
    std::vector<Triangle> none;
    KdTree e = buildKdTree(none);
    ASSERT_EQ(e.nodes.size(), 1u);
    EXPECT_TRUE(e.nodes[0].isLeaf());
    EXPECT_EQ(e.nodes[0].triangleCount(), 0u);
    EXPECT_TRUE(e.bounds.empty());
    EXPECT_EQ(e.stats.references, 0u);
    EXPECT_EQ(e.stats.leaves, 1u);
    EXPECT_EQ(e.stats.empty_leaves, 1u);
    EXPECT_EQ(e.stats.sah_cost, 0.0);

    std::vector<Triangle> one = {makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0})};
    KdTree t = buildKdTree(one);
    expectEveryTriangleReferenced(checkTree(one, t));
    EXPECT_EQ(t.stats.references, 1u);
    EXPECT_EQ(t.bounds.lo, glm::vec3(0, 0, 0));
    EXPECT_EQ(t.bounds.hi, glm::vec3(1, 1, 0));
}

TEST(KdTree, DegenerateTrianglesAndExtremeMagnitudes) {
    std::vector<std::vector<Triangle>> inputs;
    // Points and segments.
    inputs.push_back({makeTriangle({1, 1, 1}, {1, 1, 1}, {1, 1, 1}), makeTriangle({0, 0, 0}, {1, 1, 1}, {2, 2, 2}),
                      makeTriangle({0, 0, 0}, {0, 0, 0}, {0, 0, 5}), makeTriangle({-1, 0, 0}, {1, 0, 0}, {0, 1, 0})});
    // Huge, tiny and mixed coordinates; a far-away translated soup.
    inputs.push_back(randomSoup(500, 5, 0.05f, 1e30f));
    inputs.push_back(randomSoup(500, 6, 0.05f, 1e-30f));
    inputs.push_back(randomSoup(500, 7, 0.05f, 1.0f, glm::vec3(148376.0f, 1234.0f, -223423.0f)));
    {
        std::vector<Triangle> mixed = randomSoup(300, 8);
        std::vector<Triangle> big = randomSoup(100, 9, 0.3f, 3e37f, glm::vec3(-1e38f));
        mixed.insert(mixed.end(), big.begin(), big.end());
        inputs.push_back(mixed);
    }
    // Long skinny diagonal slivers crossing everything.
    {
        std::vector<Triangle> slivers;
        std::mt19937 rng(10);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        for (int i = 0; i < 400; ++i) {
            glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
            slivers.push_back(makeTriangle(a, b, b + glm::vec3(1e-4f, 0, 0)));
        }
        inputs.push_back(slivers);
    }
    for (size_t i = 0; i < inputs.size(); ++i) {
        SCOPED_TRACE("input " + std::to_string(i));
        KdTree tree = buildKdTree(inputs[i]);
        EXPECT_LT(tree.stats.build_seconds, 2.0);
        expectEveryTriangleReferenced(checkTree(inputs[i], tree));
    }
}

TEST(KdTree, NonFiniteTrianglesAreLeftOut) {
    std::vector<Triangle> tris = randomSoup(200, 11);
    tris.push_back(makeTriangle({0, 0, 0}, {kInfinity, 0, 0}, {0, 1, 0}));
    tris.push_back(makeTriangle({0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::quiet_NaN(), 0}));
    KdTree tree = buildKdTree(tris);
    std::vector<int> count = checkTree(tris, tree);
    EXPECT_EQ(count[200], 0);
    EXPECT_EQ(count[201], 0);
    for (int i = 0; i < 200; ++i) EXPECT_GT(count[i], 0);
    EXPECT_TRUE(std::isfinite(tree.bounds.hi.x));
}

TEST(KdTree, BuildIsDeterministic) {
    std::vector<Triangle> tris = randomSoup(3000, 12, 0.1f);
    std::vector<Triangle> grid = axisGrid(4);
    tris.insert(tris.end(), grid.begin(), grid.end());
    KdTree a = buildKdTree(tris);
    KdTree b = buildKdTree(tris);
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    ASSERT_EQ(a.tri_ids.size(), b.tri_ids.size());
    EXPECT_EQ(std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(KdNode)), 0);
    EXPECT_EQ(a.tri_ids, b.tri_ids);
    EXPECT_EQ(a.stats.sah_cost, b.stats.sah_cost);
}

TEST(KdTree, DepthBoundRespected) {
    std::vector<Triangle> tris = randomSoup(2000, 13, 0.01f);
    for (int limit : {1, 3, 7}) {
        KdBuildParams p;
        p.max_depth = limit;
        KdTree t = buildKdTree(tris, p);
        EXPECT_EQ(t.stats.depth_limit, uint32_t(limit));
        EXPECT_LE(t.stats.max_depth, uint32_t(limit));
        expectEveryTriangleReferenced(checkTree(tris, t));
    }
    KdBuildParams deep;
    deep.max_depth = 500;
    EXPECT_EQ(buildKdTree(tris, deep).stats.depth_limit, 60u);
    KdBuildParams flat;
    flat.max_depth = 0;
    EXPECT_EQ(buildKdTree(tris, flat).stats.depth_limit,
              uint32_t(std::lround(8.0 + 1.3 * std::log2(2000.0))));
}

TEST(KdTree, CostModelSteersTheTree) {
    std::vector<Triangle> tris = randomSoup(2000, 14, 0.02f);
    KdBuildParams cheap_tests;
    cheap_tests.intersect_cost = 0.01f;  // intersection almost free: hardly worth splitting
    KdTree shallow = buildKdTree(tris, cheap_tests);
    KdTree normal = buildKdTree(tris);
    EXPECT_LT(shallow.stats.nodes, normal.stats.nodes / 4);
    KdBuildParams no_bonus;
    no_bonus.empty_bonus = 1.0f;
    KdTree plain = buildKdTree(tris, no_bonus);
    EXPECT_LT(plain.stats.empty_leaves, normal.stats.empty_leaves);
    expectEveryTriangleReferenced(checkTree(tris, plain));
}

TEST(KdTree, SharedNffScenesBuild) {
    for (const char* name : {"nff/tetra.nff", "nff/mount.nff", "nff/teapot.nff"}) {
        SCOPED_TRACE(name);
        Scene scene = loadScene(test::sharedScene(name));
        KdTree tree = buildKdTree(scene.triangles);
        expectEveryTriangleReferenced(checkTree(scene.triangles, tree));
        EXPECT_GT(tree.stats.inner_nodes, 10u);
    }
}

}  // namespace
}  // namespace rtsim

namespace rtsim {
namespace {

// The parallel build lays the tree out exactly as the serial one: any thread count, the same
// nodes, lists and statistics. 20,000 triangles give parallel parts (the cutoff is 4,096
// triangles) a few levels deep.
TEST(KdTree, EveryThreadCountBuildsTheSameTree) {
    std::vector<Triangle> tris = randomSoup(20000, 21, 0.01f);
    std::vector<Triangle> grid = axisGrid(6);
    tris.insert(tris.end(), grid.begin(), grid.end());
    KdBuildParams one;
    one.threads = 1;
    const KdTree ref = buildKdTree(tris, one);
    for (int threads : {2, 3, 8}) {
        SCOPED_TRACE(threads);
        KdBuildParams p;
        p.threads = threads;
        const KdTree t = buildKdTree(tris, p);
        test::expectSameTree(t, ref);
        EXPECT_EQ(t.stats.max_depth, ref.stats.max_depth);
        EXPECT_EQ(t.stats.sah_cost, ref.stats.sah_cost);
        EXPECT_EQ(kdTreeDigest(t), kdTreeDigest(ref));
    }
    EXPECT_GT(ref.stats.inner_nodes, 1000u);
}

// The trees of the serial builder before the parallel one (commit 89e6aba), by digest: the
// rewrite (radix-sorted root events, parallel parts, pooled buffers) changed no node.
TEST(KdTree, TreesMatchTheSerialBuilderOfRecord) {
    const std::pair<const char*, uint64_t> cases[] = {
        {"cornell", 0x0ce2fc87414d9f8dull},
        {"terrain", 0x0f8cd31e45b0fb0full},
        {"sphereflake", 0x411c6ecfcee7eb1cull},
    };
    for (const auto& [name, digest] : cases) {
        SCOPED_TRACE(name);
        const Scene scene = loadScene(name);
        EXPECT_EQ(kdTreeDigest(buildKdTree(scene.triangles)), digest);
    }
    const std::pair<const char*, uint64_t> shared[] = {
        {"nff/teapot.nff", 0xa606c9b14b8acdb1ull},
        {"nff/mount.nff", 0x90926ca3f07ac8f9ull},
        {"nff/gears.nff", 0xac0428bb2b48d7d8ull},
        {"gltf/OrientationTest.gltf", 0xd65a7d61072f54b1ull},
    };
    for (const auto& [name, digest] : shared) {
        SCOPED_TRACE(name);
        const Scene scene = loadScene(test::sharedScene(name));
        EXPECT_EQ(kdTreeDigest(buildKdTree(scene.triangles)), digest);
    }
}

}  // namespace
}  // namespace rtsim
