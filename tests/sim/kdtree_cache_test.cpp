// The kd-tree cache (sim/run/kdtree_cache.h): a miss stores, a hit gives the identical tree
// and statistics; corrupt, truncated, stale and malformed entries are rebuilt with a warning,
// never trusted; an unwritable cache folder falls back to building; concurrent processes on
// one scene leave exactly one valid entry and build it once.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/loader.h"
#include "sim/run/kdtree_cache.h"
#include "sim/util/image_io.h"
#include "support/kdtree_test_util.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

std::vector<char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::vector<std::string> entries(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir + "/kdtree"))
        if (e.path().extension() == ".rtkd") out.push_back(e.path().string());
    return out;
}

/// The same tree and the same statistics.
void expectSameTree(const KdTree& a, const KdTree& b) {
    test::expectSameTree(a, b);
    EXPECT_EQ(a.stats.nodes, b.stats.nodes);
    EXPECT_EQ(a.stats.leaves, b.stats.leaves);
    EXPECT_EQ(a.stats.empty_leaves, b.stats.empty_leaves);
    EXPECT_EQ(a.stats.max_depth, b.stats.max_depth);
    EXPECT_EQ(a.stats.depth_limit, b.stats.depth_limit);
    EXPECT_EQ(a.stats.references, b.stats.references);
    EXPECT_EQ(a.stats.sah_cost, b.stats.sah_cost);
}

struct KdCache : ::testing::Test {
    std::string dir = test::makeTempDir("kdcache");
    Scene scene = loadScene("cornell");
    std::vector<std::string> warnings;

    KdTree obtain(bool use = true) { return obtainKdTree(scene.triangles, {}, use, dir, warnings); }

    /// Prime the cache and return the entry's path.
    std::string primed() {
        obtain();
        const auto e = entries(dir);
        EXPECT_EQ(e.size(), 1u);
        return e.empty() ? "" : e[0];
    }

    /// Expect the next obtain to warn with `reason`, rebuild, and leave a valid entry.
    void expectRebuiltBecause(const std::string& reason) {
        warnings.clear();
        const KdTree t = obtain();
        EXPECT_STREQ(t.stats.cache, "miss");
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_NE(warnings[0].find(reason), std::string::npos) << warnings[0];
        expectSameTree(t, buildKdTree(scene.triangles));
        warnings.clear();
        EXPECT_STREQ(obtain().stats.cache, "hit");
        EXPECT_TRUE(warnings.empty());
    }
};

TEST_F(KdCache, MissStoresAndHitGivesTheSameTree) {
    const KdTree built = buildKdTree(scene.triangles);
    const KdTree first = obtain();
    EXPECT_STREQ(first.stats.cache, "miss");
    const KdTree second = obtain();
    EXPECT_STREQ(second.stats.cache, "hit");
    EXPECT_TRUE(warnings.empty());
    expectSameTree(first, built);
    expectSameTree(second, built);
    EXPECT_GT(second.stats.build_seconds, 0.0);
    const KdCacheInfo info = kdCacheInfo(dir);
    EXPECT_EQ(info.entries, 1u);
    EXPECT_GT(info.bytes, built.nodes.size() * 8);
    EXPECT_EQ(clearKdCache(dir), 1u);
    EXPECT_EQ(kdCacheInfo(dir).entries, 0u);
    EXPECT_STREQ(obtain().stats.cache, "miss");
}

TEST_F(KdCache, TheBeforeBuildHookRunsOnlyWhenTheTreeIsBuilt) {
    // setupFrame's memory check of the build's peak: a cached tree needs none of it.
    int calls = 0;
    const auto hook = [&] { ++calls; };
    obtainKdTree(scene.triangles, {}, false, dir, warnings, hook);
    EXPECT_EQ(calls, 1) << "cache off: built";
    obtainKdTree(scene.triangles, {}, true, dir, warnings, hook);
    EXPECT_EQ(calls, 2) << "miss: built";
    const KdTree hit = obtainKdTree(scene.triangles, {}, true, dir, warnings, hook);
    EXPECT_STREQ(hit.stats.cache, "hit");
    EXPECT_EQ(calls, 2) << "hit: not built, not called";
    // A hook that refuses stops the build and stores nothing.
    const std::string other = test::makeTempDir("kdcache_refused");
    EXPECT_THROW(obtainKdTree(scene.triangles, {}, true, other, warnings,
                              [] { throw std::runtime_error("memory: refused"); }),
                 std::runtime_error);
    EXPECT_TRUE(entries(other).empty());
}

TEST_F(KdCache, OffReadsAndWritesNothing) {
    const KdTree t = obtain(false);
    EXPECT_STREQ(t.stats.cache, "off");
    EXPECT_FALSE(fs::exists(dir + "/kdtree"));
}

TEST_F(KdCache, KeyFollowsTrianglesAndParameters) {
    const uint64_t k = kdCacheKey(scene.triangles, {});
    KdBuildParams threads;
    threads.threads = 1;
    EXPECT_EQ(kdCacheKey(scene.triangles, threads), k);  // every thread count: the same tree
    KdBuildParams cost;
    cost.intersect_cost = 2.0f;
    EXPECT_NE(kdCacheKey(scene.triangles, cost), k);
    KdBuildParams loose;
    loose.perfect_splits = false;
    EXPECT_NE(kdCacheKey(scene.triangles, loose), k);
    std::vector<Triangle> moved = scene.triangles;
    moved[7].p[1].y = std::nextafter(moved[7].p[1].y, 1e9f);
    EXPECT_NE(kdCacheKey(moved, {}), k);
    LoadOptions finer;
    finer.tessellation = 2;
    EXPECT_NE(kdCacheKey(loadScene("cornell", finer).triangles, {}), k);
}

TEST_F(KdCache, CorruptPayloadIsRebuilt) {
    const std::string path = primed();
    std::vector<char> bytes = readBytes(path);
    bytes[bytes.size() / 2] ^= 0x5A;
    writeBytes(path, bytes);
    expectRebuiltBecause("corrupt");
}

TEST_F(KdCache, TruncatedEntryIsRebuilt) {
    const std::string path = primed();
    std::vector<char> bytes = readBytes(path);
    bytes.resize(bytes.size() - 13);
    writeBytes(path, bytes);
    expectRebuiltBecause("truncated");
    bytes.resize(40);
    writeBytes(entries(dir)[0], bytes);
    expectRebuiltBecause("shorter than its header");
}

TEST_F(KdCache, ForeignEntryUnderThisKeyIsStale) {
    const std::string path = primed();
    // Another scene's valid entry renamed to this scene's key.
    std::vector<std::string> w;
    const Scene other = loadScene("sphereflake:1");
    const std::string other_dir = test::makeTempDir("kdcache_other");
    obtainKdTree(other.triangles, {}, true, other_dir, w);
    fs::copy_file(entries(other_dir)[0], path, fs::copy_options::overwrite_existing);
    expectRebuiltBecause("stale");
}

TEST_F(KdCache, OtherFormatVersionIsRebuilt) {
    const std::string path = primed();
    std::vector<char> bytes = readBytes(path);
    bytes[8] = char(kKdCacheVersion + 1);
    writeBytes(path, bytes);
    expectRebuiltBecause("format version");
    writeBytes(entries(dir)[0], std::vector<char>(200, 'x'));
    expectRebuiltBecause("not a kd-tree cache entry");
}

TEST_F(KdCache, MalformedTreeWithAValidHashIsRebuilt) {
    // A forged entry: the root pointing back at itself, the digest recomputed to match.
    const std::string path = primed();
    std::vector<char> bytes = readBytes(path);
    KdTree forged = buildKdTree(scene.triangles);
    ASSERT_FALSE(forged.nodes[0].isLeaf());
    forged.nodes[0] = KdNode::makeInner(forged.nodes[0].axis(), forged.nodes[0].split(), 0);
    std::memcpy(&bytes[96], &forged.nodes[0], 8);
    const uint64_t h = kdTreeDigest(forged);
    std::memcpy(&bytes[88], &h, 8);
    writeBytes(path, bytes);
    expectRebuiltBecause("malformed tree");
}

TEST_F(KdCache, UnwritableFolderBuildsWithAWarning) {
    // A cache "folder" below a regular file can never be created (even by root).
    const std::string file = dir + "/plain-file";
    writeBytes(file, {'x'});
    const KdTree t = obtainKdTree(scene.triangles, {}, true, file + "/cache", warnings);
    EXPECT_STREQ(t.stats.cache, "off");
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("cannot create"), std::string::npos) << warnings[0];
    expectSameTree(t, buildKdTree(scene.triangles));
}

TEST(KdCacheDir, FollowsTheEnvironment) {
    const char* saved = std::getenv("RTSIM_CACHE_DIR");
    const std::string keep = saved ? saved : "";
    setenv("RTSIM_CACHE_DIR", "/somewhere/rtsim-cache", 1);
    EXPECT_EQ(defaultCacheDir(), "/somewhere/rtsim-cache");
    unsetenv("RTSIM_CACHE_DIR");
    setenv("XDG_CACHE_HOME", "/xdg", 1);
    EXPECT_EQ(defaultCacheDir(), "/xdg/rtsim");
    unsetenv("XDG_CACHE_HOME");
    setenv("HOME", "/home/user", 1);
    EXPECT_EQ(defaultCacheDir(), "/home/user/.cache/rtsim");
    if (saved) setenv("RTSIM_CACHE_DIR", keep.c_str(), 1);
}

// Six `rtsim golden` processes started together on one scene and one empty cache: one builds
// and stores (miss), the others wait on the key's lock and load it (hit); one entry, no
// temporary left, and every image the same.
TEST(KdCacheConcurrency, WorkersOnOneSceneBuildOnceAndShareOneEntry) {
    const std::string dir = test::makeTempDir("kdcache_concurrent");
    std::string cmd = "cd " + dir + " && for i in 1 2 3 4 5 6; do RTSIM_CACHE_DIR=" + dir +
                      "/cache " + test::rtsimBinary() +
                      " golden sphereflake:2 --width 32 --height 32 --threads 1 --out " + dir +
                      "/run$i > " + dir + "/log$i 2>&1 & done; wait";
    const test::RunResult r = test::runShell(cmd);
    ASSERT_EQ(r.status, 0) << r.output;
    int hits = 0, misses = 0;
    LoadedImage first_image;
    for (int i = 1; i <= 6; ++i) {
        const std::string run = dir + "/run" + std::to_string(i);
        ASSERT_TRUE(fs::exists(run + "/golden.json")) << readBytes(dir + "/log" + std::to_string(i)).data();
        const nlohmann::json j = test::readJsonFile(run + "/golden.json");
        const std::string c = j["kdtree"]["cache"];
        hits += c == "hit";
        misses += c == "miss";
        // The pixels (the EXR header carries a capture date, so its bytes may differ).
        const LoadedImage image = readImage(run + "/image.exr");
        if (i == 1) first_image = image;
        ASSERT_EQ(image.pixels.size(), 32u * 32u * size_t(image.channels)) << i;
        if (i > 1) {
            EXPECT_EQ(std::memcmp(image.pixels.data(), first_image.pixels.data(),
                                  image.pixels.size() * sizeof(float)),
                      0)
                << i;
        }
    }
    EXPECT_EQ(misses, 1);
    EXPECT_EQ(hits, 5);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir + "/cache/kdtree"))
        names.push_back(e.path().filename().string());
    int rtkd = 0;
    for (const std::string& n : names) {
        rtkd += n.size() > 5 && n.substr(n.size() - 5) == ".rtkd";
        EXPECT_NE(n.rfind(".tmp-", 0), 0u) << n;
    }
    EXPECT_EQ(rtkd, 1);
}

}  // namespace
}  // namespace rtsim
