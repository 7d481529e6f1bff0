#include "sim/run/kdtree_cache.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "scene/content_hash.h"
#include "sim/util/output_files.h"

namespace fs = std::filesystem;

namespace rtsim {

namespace {

constexpr char kMagic[8] = {'R', 'T', 'S', 'I', 'M', 'K', 'D', '\0'};
constexpr size_t kHeaderBytes = 96;

/// The fixed-size head of an entry (the layout of kdtree_cache.h).
struct Header {
    char magic[8];
    uint32_t version;
    uint32_t zero;
    uint64_t key;
    uint64_t triangles;
    uint64_t nodes;
    uint64_t list;
    float bounds[6];
    uint32_t max_depth;
    uint32_t depth_limit;
    double sah_cost;
    uint64_t payload_hash;  ///< kdTreeDigest: nodes, lists and bounds
};
static_assert(sizeof(Header) == kHeaderBytes, "the entry header is 96 bytes");
static_assert(sizeof(KdNode) == 8, "nodes are stored as their 8 bytes");

std::string hex(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)v);
    return buf;
}

std::string entryDir(const std::string& cache_dir) { return cache_dir + "/kdtree"; }
std::string entryPath(const std::string& cache_dir, uint64_t key) {
    return entryDir(cache_dir) + "/" + hex(key) + ".rtkd";
}

/// Read and verify an entry; throws std::runtime_error saying what is wrong with it.
KdTree readEntry(const std::string& path, uint64_t key, size_t triangle_count,
                 const KdBuildParams& params) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open");
    in.seekg(0, std::ios::end);
    const uint64_t file_bytes = uint64_t(in.tellg());
    in.seekg(0);
    Header h;
    if (file_bytes < kHeaderBytes || !in.read(reinterpret_cast<char*>(&h), kHeaderBytes))
        throw std::runtime_error("shorter than its header");
    if (std::memcmp(h.magic, kMagic, 8) != 0) throw std::runtime_error("not a kd-tree cache entry");
    if (h.version != kKdCacheVersion)
        throw std::runtime_error("format version " + std::to_string(h.version) + ", expected " +
                                 std::to_string(kKdCacheVersion));
    if (h.key != key || h.triangles != triangle_count)
        throw std::runtime_error("stale: it was built for other triangles or parameters");
    if (h.nodes > kKdMaxPayload + 1ull || h.list > 0xFFFFFFFFull ||
        file_bytes != kHeaderBytes + h.nodes * sizeof(KdNode) + h.list * sizeof(uint32_t))
        throw std::runtime_error("its size does not match its header (truncated?)");
    KdTree tree;
    tree.nodes.resize(h.nodes);
    tree.tri_ids.resize(h.list);
    in.read(reinterpret_cast<char*>(tree.nodes.data()), std::streamsize(h.nodes * sizeof(KdNode)));
    in.read(reinterpret_cast<char*>(tree.tri_ids.data()), std::streamsize(h.list * sizeof(uint32_t)));
    if (!in) throw std::runtime_error("read failed");
    tree.bounds.lo = glm::vec3(h.bounds[0], h.bounds[1], h.bounds[2]);
    tree.bounds.hi = glm::vec3(h.bounds[3], h.bounds[4], h.bounds[5]);
    if (kdTreeDigest(tree) != h.payload_hash) throw std::runtime_error("tree digest mismatch (corrupt)");
    uint32_t deepest = 0;
    try {
        deepest = validateKdTree(tree, triangle_count);
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string("malformed tree: ") + e.what());
    }
    if (deepest != h.max_depth) throw std::runtime_error("malformed tree: depth differs from its header");
    computeKdTreeStats(tree, triangle_count, h.depth_limit, deepest, params);
    if (tree.stats.sah_cost != h.sah_cost) throw std::runtime_error("SAH cost differs from its header");
    return tree;
}

void writeEntry(const std::string& path, uint64_t key, const KdTree& tree) {
    Header h{};
    std::memcpy(h.magic, kMagic, 8);
    h.version = kKdCacheVersion;
    h.key = key;
    h.triangles = tree.stats.triangles;
    h.nodes = tree.nodes.size();
    h.list = tree.tri_ids.size();
    const float b[6] = {tree.bounds.lo.x, tree.bounds.lo.y, tree.bounds.lo.z,
                        tree.bounds.hi.x, tree.bounds.hi.y, tree.bounds.hi.z};
    std::memcpy(h.bounds, b, sizeof b);
    h.max_depth = tree.stats.max_depth;
    h.depth_limit = tree.stats.depth_limit;
    h.sah_cost = tree.stats.sah_cost;
    h.payload_hash = kdTreeDigest(tree);
    produceFileAtomic(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(tmp + ": cannot open for writing");
        out.write(reinterpret_cast<const char*>(&h), kHeaderBytes);
        out.write(reinterpret_cast<const char*>(tree.nodes.data()),
                  std::streamsize(tree.nodes.size() * sizeof(KdNode)));
        out.write(reinterpret_cast<const char*>(tree.tri_ids.data()),
                  std::streamsize(tree.tri_ids.size() * sizeof(uint32_t)));
        out.close();
        if (!out) throw std::runtime_error(tmp + ": write failed (disk full?)");
    });
}

/// An exclusive lock on one key, held while the entry is looked up and, on a miss, built and
/// written: a second worker on the same scene waits and then finds the entry.
class KeyLock {
public:
    explicit KeyLock(const std::string& path) {
        fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
            ::close(fd_);
            fd_ = -1;
        }
    }
    ~KeyLock() {
        if (fd_ >= 0) ::close(fd_);  // closing releases the lock
    }
    KeyLock(const KeyLock&) = delete;
    KeyLock& operator=(const KeyLock&) = delete;
    bool held() const { return fd_ >= 0; }

private:
    int fd_ = -1;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string defaultCacheDir() {
    if (const char* d = std::getenv("RTSIM_CACHE_DIR"); d && *d) return d;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/rtsim";
    if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/rtsim";
    return ".rtsim-cache";
}

uint64_t kdCacheKey(const std::vector<Triangle>& triangles, const KdBuildParams& params) {
    ContentHash h;
    h.text("rtsim kd-tree").word(kKdCacheVersion).word(triangles.size());
    for (const Triangle& t : triangles) h.bytes(t.p, sizeof t.p);
    h.bytes(&params.traversal_cost, sizeof params.traversal_cost)
        .bytes(&params.intersect_cost, sizeof params.intersect_cost)
        .bytes(&params.empty_bonus, sizeof params.empty_bonus)
        .word(uint64_t(int64_t(params.max_depth)))
        .word(params.perfect_splits ? 1 : 0);
    return h.value();
}

KdTree obtainKdTree(const std::vector<Triangle>& triangles, const KdBuildParams& params,
                    bool use_cache, const std::string& cache_dir,
                    std::vector<std::string>& warnings, const std::function<void()>& before_build) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto build = [&] {
        if (before_build) before_build();
        return buildKdTree(triangles, params);
    };
    if (!use_cache) {
        KdTree tree = build();
        tree.stats.cache = "off";
        return tree;
    }
    const uint64_t key = kdCacheKey(triangles, params);
    const std::string path = entryPath(cache_dir, key);
    std::error_code ec;
    fs::create_directories(entryDir(cache_dir), ec);
    if (ec || !fs::is_directory(entryDir(cache_dir))) {
        warnings.push_back("kd-tree cache: cannot create " + entryDir(cache_dir) + " (" +
                           ec.message() + "); building without the cache");
        KdTree tree = build();
        tree.stats.cache = "off";
        tree.stats.build_seconds = secondsSince(t0);
        return tree;
    }
    KeyLock lock(entryDir(cache_dir) + "/" + hex(key) + ".lock");
    if (fs::exists(path, ec)) {
        try {
            KdTree tree = readEntry(path, key, triangles.size(), params);
            tree.stats.cache = "hit";
            tree.stats.build_seconds = secondsSince(t0);
            return tree;
        } catch (const std::exception& e) {
            warnings.push_back("kd-tree cache: " + path + ": " + e.what() + "; rebuilding it");
        }
    }
    KdTree tree = build();
    try {
        writeEntry(path, key, tree);
        tree.stats.cache = "miss";
    } catch (const std::exception& e) {
        warnings.push_back(std::string("kd-tree cache: ") + e.what() + "; the tree is not cached");
        tree.stats.cache = "off";
    }
    tree.stats.build_seconds = secondsSince(t0);
    return tree;
}

KdCacheInfo kdCacheInfo(const std::string& cache_dir) {
    KdCacheInfo info;
    info.dir = cache_dir;
    std::error_code ec;
    for (fs::directory_iterator it(entryDir(cache_dir), ec), end; !ec && it != end; it.increment(ec)) {
        if (it->path().extension() != ".rtkd" || !it->is_regular_file(ec)) continue;
        ++info.entries;
        info.bytes += it->file_size(ec);
    }
    return info;
}

uint64_t clearKdCache(const std::string& cache_dir) {
    uint64_t removed = 0;
    std::error_code ec;
    std::vector<fs::path> doomed;
    for (fs::directory_iterator it(entryDir(cache_dir), ec), end; !ec && it != end; it.increment(ec)) {
        const std::string ext = it->path().extension().string();
        const std::string name = it->path().filename().string();
        if (ext == ".rtkd" || ext == ".lock" || name.rfind(".tmp-", 0) == 0) doomed.push_back(it->path());
    }
    for (const fs::path& p : doomed) {
        const bool entry = p.extension() == ".rtkd";
        if (fs::remove(p, ec) && entry) ++removed;
        if (ec) throw std::runtime_error(p.string() + ": cannot remove: " + ec.message());
    }
    return removed;
}

}  // namespace rtsim
