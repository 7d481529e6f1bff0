// The functional packet model shared by the tlm and analytic modes (contract in
// packet_model.h).
#include "sim/fidelity/packet_model.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <unordered_set>

#include "datapath/camera.h"
#include "datapath/chip_formats.h"
#include "datapath/intersect_triangle_format.h"
#include "datapath/intersect_triangle.h"
#include "datapath/kd_node.h"
#include "datapath/texture_sample.h"
#include "datapath/triangle_record.h"
#include "intersection_unit/intersection_timing.h"
#include "intersection_unit/lane_test.h"
#include "shading_unit/lane_shading.h"
#include "shading_unit/shading_timing.h"
#include "shading_unit/tile_walk.h"
#include "traversal_unit/packet_walk.h"
#include "traversal_unit/traversal_timing.h"

namespace rtsim::fidelity {

namespace {

/// Threads for a request of `t` (0: every core).
unsigned hostThreads(unsigned t) {
    return t > 0 ? t : std::max(1u, std::thread::hardware_concurrency());
}

/// Call fn(addr, size) for every piece of [addr, addr + size) split at line boundaries.
template <class Fn>
void forEachLinePiece(uint64_t addr, uint64_t size, uint32_t line, Fn&& fn) {
    while (size > 0) {
        const uint64_t room = line - (addr & (line - 1));
        const uint64_t len = std::min(size, room);
        fn(addr, uint32_t(len));
        addr += len;
        size -= len;
    }
}

}  // namespace

// ---- the packet model ------------------------------------------------------------------------

/// The packet model's fixed part: the chip, the image and the frame's geometry, copied into
/// every walker (read only).
struct PacketModel::Setup {
    const ChipConfig& cfg;
    const MemoryImage& image;
    CameraBasis basis;
    uint32_t side = 1, tiles_x = 0, tiles_y = 0;
    uint64_t nodes_base = 0, lists_base = 0, triangles_base = 0;
    uint32_t line[kCacheKinds] = {};
    /// traversal.format / intersection.format: the chip's datapaths in a number format (none:
    /// the float datapaths), computed as the TU and IU compute them.
    std::optional<TraversalPrecision> precision;
    std::optional<NumberFormat> test_format;

    Setup(const ChipConfig& c, const MemoryImage& img, const rgs::ShadingFrame& frame)
        : cfg(c),
          image(img),
          precision(chipTraversalPrecision(c.traversal.format, c.intersection.format)),
          test_format(parseChipFormat(c.intersection.format)) {
        basis = makeCameraBasis(frame.camera);
        side = rgs::tileSide(cfg.shading.packet_rays);
        const uint32_t w = uint32_t(std::max(0, frame.camera.width));
        const uint32_t h = uint32_t(std::max(0, frame.camera.height));
        tiles_x = (w + side - 1) / side;
        tiles_y = (h + side - 1) / side;
        nodes_base = image.section("nodes").base;
        lists_base = image.section("lists").base;
        triangles_base = image.section("triangles").base;
        for (int k = 0; k < kCacheKinds; ++k) line[k] = cfg.caches[k].line_bytes;
    }
};

struct PacketModel::Impl {
    /// A packet formed, not yet traced: its rays and each lane's ray-tree depth.
    struct Pending {
        rtl::RayPacket packet;
        uint32_t tree = 0;
        uint64_t parent = UINT64_MAX;
        std::array<uint8_t, rtl::kMaxPacketLanes> depth{};
    };
    /// One ray tree walked: a primary tile's packet and every packet its shading spawns, in
    /// the order the shading unit sends them (seq and parent numbered within the tree), and
    /// after each, how many of the tree's packets were spawned and not yet sent.
    struct Tree {
        std::vector<PacketWork> works;    ///< the first `count` are the tree's (the rest spare)
        std::vector<size_t> queued_after;  ///< per packet: secondary packets queued after it
        size_t count = 0;                  ///< packets of the tree
        std::exception_ptr error;          ///< the walk failed (rethrown when it is taken)
    };
    /// A tree claimed by a thread (done: walked into `tree`).
    struct Slot {
        bool done = false;
        Tree tree;
    };
    /// One pipeline's shading unit: its tiles and the trees handed out.
    struct Pipe {
        rgs::ShadingFrame frame;  ///< the pipeline's registers (read only once built)
        std::vector<uint32_t> walk;  ///< its tiles in walk order (read only once built)
        // The caller's thread only:
        Tree current;       ///< the tree being handed out
        size_t pos = 0;     ///< its next packet
        uint64_t seq = 0;   ///< seq of the current tree's first packet
        size_t queued = 0;  ///< secondary packets queued after the last packet handed out
        // Under the mutex:
        size_t next_tree = 0;     ///< walk position of the next tree to hand out
        size_t claimed = 0;       ///< trees [0, claimed) are walked or being walked
        std::deque<Slot> ahead;   ///< trees [next_tree, claimed), claimed by a thread
    };

    /// A walker: one thread's scratch and the rules of the units, walking a tree at a time.
    struct Walker : Setup {
        const PacketHitObserver* observer = nullptr;
        tu::PacketWalk walk;
        tu::FormatLanes format_lanes;
        std::array<FormatPreparedRay, rtl::kMaxPacketLanes> format_prepared{};
        std::vector<tu::PacketCell> stack;
        std::array<PreparedRay, rtl::kMaxPacketLanes> prepared{};
        std::array<Hit, rtl::kMaxPacketLanes> candidates{};
#if RTSIM_WATERTIGHT_LANES
        /// The float watertight test runs four lanes at a time (iu::testWatertightLanes, the
        /// same hits as the lane-by-lane test).
        bool four_lane_test = false;
        iu::WatertightGroups<rtl::kMaxPacketLanes> groups;
#endif
        std::unordered_set<uint64_t> fetched;
        rgs::LaneShade shaded;
        std::deque<Pending> secondary;  ///< the tree's packets spawned, not yet walked

        Walker(const Setup& s, const PacketHitObserver* obs) : Setup(s), observer(obs) {
            if (precision) format_lanes.precision = *precision;
#if RTSIM_WATERTIGHT_LANES
            four_lane_test = !test_format && cfg.intersection.test == TriangleTestKind::Watertight;
#endif
        }

        template <class Record>
        Record read(uint64_t addr) const {
            if (addr + sizeof(Record) > image.bytes.size())
                throw std::out_of_range("analytic model: read beyond the memory image");
            return decodeRecord<Record>(image.bytes.data() + addr);
        }

        /// The primary packet of walk position `k` of pipeline `pl`; its rows' framebuffer writes
        /// go to `writes`.
        Pending primary(const Pipe& pl, size_t k, WorkCounters& c,
                        std::vector<rtl::LineAccess>& writes) const {
            Pending pk;
            const uint32_t t = pl.walk[k];
            const int x0 = int((t % tiles_x) * side), y0 = int((t / tiles_x) * side);
            pk.packet.kind = rtl::RayKind::Primary;
            pk.tree = uint32_t(k);
            const Camera& cam = pl.frame.camera;
            for (uint32_t ly = 0; ly < side; ++ly) {
                const int y = y0 + int(ly);
                if (y >= cam.height) continue;
                const uint32_t width = std::min<uint32_t>(side, uint32_t(cam.width - x0));
                for (uint32_t lx = 0; lx < width; ++lx) {
                    const size_t lane = ly * side + lx;
                    pk.packet.rays[lane] = primaryRay(basis, x0 + int(lx), y);
                    pk.packet.lane_mask |= uint64_t(1) << lane;
                    pk.depth[lane] = 1;
                }
                c.rgs.pixels += width;
                c.rgs.framebuffer_bytes += 16ull * width;
                rtl::LineAccess pieces[16];
                const uint64_t row =
                    pl.frame.framebuffer_base +
                    16ull * (uint64_t(y) * uint64_t(cam.width) + uint64_t(x0));
                const int n = rtl::splitIntoLineAccesses(row, 16 * width,
                                                         cfg.framebufferWriteBytes(), pieces, 16);
                writes.insert(writes.end(), pieces, pieces + n);
            }
            return pk;
        }

        uint32_t newGroup(PacketWork& w, StepKind kind, uint32_t fixed, uint32_t busy = 0,
                          Resource resource = Resource::None, bool traversal = true) {
            WorkGroup g;
            g.fixed = fixed;
            g.busy = busy;
            g.resource = resource;
            g.traversal = traversal;
            g.kind = kind;
            w.groups.push_back(g);
            return uint32_t(w.groups.size() - 1);
        }
        void access(PacketWork& w, CacheKind kind, uint64_t addr, uint32_t size, uint32_t group) {
            w.accesses.push_back({kind, addr, size, group});
        }

        /// The leaf `n` at the packet's current cell: the list unit's reads, the intersection
        /// unit's record reads and tests, and the traversal unit's taking of the results.
        void leaf(const KdNode& n, PacketWork& w) {
            WorkCounters& c = w.counters;
            const uint64_t mask = walk.at().mask;
            const uint32_t count = n.triangleCount(), first = n.firstTriangle();
            ++c.tu.leaves_visited;
            c.tu.lane_leaf_visits += rtl::laneCount(mask);
            ++c.lu.leaf_requests;
            const uint32_t list_group = newGroup(w, StepKind::List, 1);
            forEachLinePiece(lists_base + 4ull * first, 4ull * count, line[int(CacheKind::List)],
                             [&](uint64_t a, uint32_t s) {
                                 access(w, CacheKind::List, a, s, list_group);
                                 ++c.lu.line_requests;
                                 c.lu.list_bytes_requested += s;
                             });
            const uint32_t lanes = rtl::laneCount(mask);
            const uint32_t beats = iu::issueBeats(cfg.intersection, lanes);
            const uint32_t emit = tu::emitCycles(cfg.list, count);
            const uint32_t tri_group =
                newGroup(w, StepKind::Triangles, cfg.intersection.latency,
                         std::max(emit, count * beats), Resource::Intersection);
            w.groups[tri_group].jobs = count;
            w.groups[tri_group].beats = beats;
            for (uint32_t i = 0; i < count; ++i) {
                const uint32_t tri = read<uint32_t>(lists_base + 4ull * (first + i));
                const uint64_t rec = triangles_base + uint64_t(kTriangleRecordBytes) * tri;
                forEachLinePiece(rec, kTriangleRecordBytes, line[int(CacheKind::Triangle)],
                                 [&](uint64_t a, uint32_t s) {
                                     access(w, CacheKind::Triangle, a, s, tri_group);
                                     ++c.iu.record_requests;
                                     c.iu.record_bytes_requested += s;
                                 });
                if (rec + kTriangleRecordBytes > image.bytes.size())
                    throw std::out_of_range("analytic model: triangle record beyond the image");
                const uint8_t* bytes = image.bytes.data() + rec;
                uint64_t hit_mask = 0;
#if RTSIM_WATERTIGHT_LANES
                if (four_lane_test) {
                    hit_mask = iu::testWatertightLanes(prepared.data(), groups, bytes, tri, mask,
                                                       candidates.data());
                } else
#endif
                for (uint64_t m = mask; m; m &= m - 1) {
                    const size_t l = size_t(__builtin_ctzll(m));
                    Hit h;
                    const TriangleTestKind test = cfg.intersection.test;
                    const bool crossed =
                        test_format
                            ? iu::testTriangleLaneInFormat(test, format_prepared[l], bytes, tri, h)
                            : iu::testTriangleLane(test, prepared[l], bytes, tri, h);
                    if (crossed) {
                        hit_mask |= uint64_t(1) << l;
                        candidates[l] = h;
                    }
                }
                ++c.lu.ids;
                ++c.iu.jobs;
                ++c.iu.results;  // every job's result goes back to the TU
                c.iu.lane_tests += lanes;
                c.iu.hits += rtl::laneCount(hit_mask);
                c.iu_issue_cycles += beats;
                ++c.tu.intersection_results;
                walk.takeResult(hit_mask, candidates);
            }
        }

        /// Walk the packet through the tree (the traversal unit's rules) and return its result.
        rtl::PacketResult traverse(const Pending& pk, PacketWork& w) {
            WorkCounters& c = w.counters;
            const uint64_t traceable =
                precision ? walk.beginInFormat(pk.packet, image.kd_bounds, format_lanes)
                          : walk.begin(pk.packet, image.kd_bounds);
            for (uint64_t m = traceable; m; m &= m - 1) {
                const size_t l = size_t(__builtin_ctzll(m));
                prepared[l] = prepareRay(pk.packet.rays[l]);
                if (test_format)
                    format_prepared[l] = prepareRayInFormat(prepared[l].ray, *test_format);
            }
#if RTSIM_WATERTIGHT_LANES
            if (four_lane_test) groups.prepare(prepared.data(), traceable);
#endif
            stack.clear();
            // No lane enters the tree: the packet is done at once.
            if (!walk.active) newGroup(w, StepKind::Start, 1);
            if (walk.active) {
                for (;;) {
                    const uint32_t g =
                        newGroup(w, StepKind::Node, tu::stepToAction(cfg.traversal), 1,
                                 Resource::StepDatapath);
                    const uint64_t addr = nodes_base + 8ull * walk.at().node;
                    access(w, CacheKind::Node, addr, 8, g);
                    ++c.tu.node_requests;
                    c.tu.node_bytes_requested += 8;
                    if (addr + 8 > image.bytes.size())
                        throw std::out_of_range("analytic model: node beyond the memory image");
                    const KdNode n = decodeKdNode(image.bytes.data() + addr);
                    bool descend = false;
                    if (!n.isLeaf()) {
                        ++c.tu.traversal_steps;
                        c.tu.lane_steps += rtl::laneCount(walk.at().mask);
                        const tu::PacketStep s =
                            precision ? walk.stepInFormat(n, format_lanes) : walk.step(n);
                        if (s.push) {
                            if (stack.size() >= cfg.traversal.stack_depth)
                                throw std::length_error("analytic model: traversal stack overflow");
                            stack.push_back(s.deferred);
                            ++c.tu.stack_pushes;
                            c.tu.max_stack_depth =
                                std::max<uint64_t>(c.tu.max_stack_depth, stack.size());
                        }
                        descend = s.descend;
                    } else if (n.triangleCount() == 0) {
                        ++c.tu.empty_leaves_visited;
                    } else {
                        leaf(n, w);
                    }
                    if (descend) continue;
                    const bool more =
                        walk.pop([&] { return !stack.empty(); },
                                 [&] {
                                     const tu::PacketCell e = stack.back();
                                     stack.pop_back();
                                     ++c.tu.stack_pops;
                                     return e;
                                 },
                                 c.tu.early_terminated_lanes, precision ? &format_lanes : nullptr);
                    if (!more) break;
                }
            }
            return walk.result(0, pk.packet.kind);
        }

        /// Read a record through the shading (port 0) or texture (port 1) cache once per packet.
        void fetch(PacketWork& w, bool texture, uint64_t addr, uint32_t size, uint32_t group) {
            if (!fetched.insert((uint64_t(texture) << 63) | addr).second) return;
            WorkCounters& c = w.counters;
            const CacheKind kind = texture ? CacheKind::Texture : CacheKind::Shading;
            forEachLinePiece(addr, size, line[int(kind)], [&](uint64_t a, uint32_t s) {
                access(w, kind, a, s, group);
                ++(texture ? c.rgs.texture_requests : c.rgs.shading_requests);
                (texture ? c.rgs.texture_bytes_requested : c.rgs.shading_bytes_requested) += s;
            });
        }

        /// The shading unit's work on a closest-hit result: record reads and shading of every
        /// hit lane; the spawned packets are queued on the pipeline.
        void shade(const rgs::ShadingFrame& f, const Pending& pk, const rtl::PacketResult& r,
                   PacketWork& w) {
            const uint64_t hits = r.hit_mask & r.lane_mask;
            if (!hits) return;
            w.counters.rgs.lanes_shaded += rtl::laneCount(hits);
            fetched.clear();
            const size_t first_access = w.accesses.size();
            const uint32_t g_rec = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
            const uint32_t g_mat = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
            const uint32_t g_hdr = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
            const uint32_t g_tex = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
            newGroup(w, StepKind::Shade, cfg.shading.shade_latency,
                     rgs::shadeEntryCycles(cfg.shading, rtl::laneCount(hits)), Resource::Shading,
                     false);
            const size_t n_lights = f.lights.size();
            std::vector<Pending> shadow(n_lights);
            Pending refl, refr;
            for (uint64_t m = hits; m; m &= m - 1) {
                const size_t lane = size_t(__builtin_ctzll(m));
                const Hit& hit = r.hits[lane];
                const uint64_t va = rgs::vertexRecordAddr(f, hit.prim);
                const uint64_t sa = rgs::shadingRecordAddr(f, hit.prim);
                fetch(w, false, va, rgs::kVertexRecordBytes, g_rec);
                fetch(w, false, sa, rgs::kShadingRecordBytes, g_rec);
                const TriangleRecord vert = read<TriangleRecord>(va);
                const ShadingRecord sh = read<ShadingRecord>(sa);
                MaterialRecord mat = rgs::defaultMaterialRecord();
                if (rgs::readsMaterial(f, sh)) {
                    const uint64_t ma = rgs::materialRecordAddr(f, sh.material);
                    fetch(w, false, ma, rgs::kMaterialRecordBytes, g_mat);
                    mat = read<MaterialRecord>(ma);
                }
                glm::vec3 albedo = mat.diffuse;
                if (rgs::readsTexture(f, mat)) {
                    const uint64_t ha = rgs::textureHeaderAddr(f, mat);
                    fetch(w, true, ha, rgs::kTextureHeaderBytes, g_hdr);
                    const TextureRecord hdr = read<TextureRecord>(ha);
                    if (rgs::samplesTexels(hdr)) {
                        const glm::vec2 uv = rgs::hitUv(sh, hit);
                        const glm::vec4 texel = sampleBilinear(
                            int(hdr.width), int(hdr.height), uv, [&](int x, int y) {
                                const uint64_t ta = rgs::texelAddr(f, hdr, x, y);
                                fetch(w, true, ta, rgs::kTexelBytes, g_tex);
                                const uint32_t v = read<uint32_t>(ta);
                                std::array<uint8_t, 4> b;
                                std::memcpy(b.data(), &v, 4);
                                return b;
                            });
                        albedo = mat.diffuse * glm::vec3(texel);
                    }
                }
                const int depth = pk.depth[lane];
                rgs::shadeLane(f, vert, sh, mat, albedo, hit, pk.packet.rays[lane].dir, depth,
                               shaded);
                const uint64_t bit = uint64_t(1) << lane;
                for (size_t l = 0; l < shaded.light_state.size(); ++l) {
                    if (shaded.light_state[l] != rgs::LightState::Pending) continue;
                    shadow[l].packet.rays[lane] = shaded.shadow[l];
                    shadow[l].packet.lane_mask |= bit;
                }
                if (shaded.reflect) {
                    refl.packet.rays[lane] = shaded.reflection;
                    refl.packet.lane_mask |= bit;
                    refl.depth[lane] = uint8_t(depth + 1);
                }
                if (shaded.refract) {
                    refr.packet.rays[lane] = shaded.refraction;
                    refr.packet.lane_mask |= bit;
                    refr.depth[lane] = uint8_t(depth + 1);
                }
            }
            auto queue = [&](Pending& s, rtl::RayKind kind) {
                if (!s.packet.lane_mask) return;
                s.packet.kind = kind;
                s.tree = pk.tree;
                s.parent = w.seq;
                secondary.push_back(std::move(s));
            };
            // Issue order: every lane's records of one stage before the next stage's.
            std::stable_sort(
                w.accesses.begin() + std::ptrdiff_t(first_access), w.accesses.end(),
                [](const CacheAccess& x, const CacheAccess& y) { return x.group < y.group; });
            for (Pending& s : shadow) queue(s, rtl::RayKind::Shadow);
            queue(refl, rtl::RayKind::Reflection);
            queue(refr, rtl::RayKind::Refraction);
        }

        /// Walk the ray tree of walk position `k` of pipeline `p` (`pl`) into `out`: its primary
        /// packet, then the packets each shaded packet spawns, in the order the shading unit sends
        /// them (queued secondary packets first: a tree's packets are sent before the next tile's).
        void walkTree(const Pipe& pl, uint32_t p, size_t k, Tree& out) {
            out.count = 0;
            out.queued_after.clear();
            out.error = nullptr;
            secondary.clear();
            do {
                if (out.works.size() == out.count) out.works.emplace_back();
                PacketWork& w = out.works[out.count];
                w.pipeline = p;
                w.counters = WorkCounters{};
                w.groups.clear();
                w.accesses.clear();
                w.framebuffer_writes.clear();
                Pending pk;
                if (out.count == 0) {
                    pk = primary(pl, k, w.counters, w.framebuffer_writes);
                } else {
                    pk = std::move(secondary.front());
                    secondary.pop_front();
                }
                w.seq = out.count;
                w.tree = pk.tree;
                w.parent = pk.parent;
                w.kind = pk.packet.kind;
                w.lane_mask = pk.packet.lane_mask;
                WorkCounters& c = w.counters;
                const size_t kind = size_t(pk.packet.kind);
                ++c.rgs.packets[kind];
                c.rgs.rays[kind] += rtl::laneCount(pk.packet.lane_mask);
                ++c.rgs.results;  // every packet sent comes back with its result
                ++c.tu.packets;
                ++c.tu.results;
                c.tu.rays += rtl::laneCount(pk.packet.lane_mask);
                pk.packet.id = uint32_t(w.seq);
                const rtl::PacketResult r = traverse(pk, w);
                if (*observer) (*observer)(pk.packet, r);
                if (pk.packet.kind != rtl::RayKind::Shadow) shade(pl.frame, pk, r, w);
                ++out.count;
                out.queued_after.push_back(secondary.size());
            } while (!secondary.empty());
        }
    };

    Setup setup;
    std::vector<Pipe> pipes;
    PacketHitObserver observer;
    unsigned threads = 1;
    Walker own;  ///< the caller's walker

    // The helpers (threads - 1 of them, started by the first next()) walk trees ahead of the
    // caller, each pipeline at most `window` trees ahead of what it has handed out.
    size_t window = 0;
    std::mutex mu;
    std::condition_variable wake_helpers;  ///< a pipeline has room, or stop
    std::condition_variable tree_done;     ///< a helper finished a tree
    bool started = false, stop = false;
    std::vector<Tree> spare;  ///< trees handed out, their buffers kept for reuse
    std::vector<std::thread> helpers;

    Impl(const ChipConfig& c, const MemoryImage& img, const rgs::ShadingFrame& frame,
         unsigned t)
        : setup(c, img, frame), threads(std::max(1u, t)), own(setup, &observer) {
        window = 2 * size_t(threads);
        pipes.resize(c.pipelines);
        for (uint32_t p = 0; p < c.pipelines; ++p) {
            Pipe& pl = pipes[p];
            pl.frame = frame;
            pl.frame.pipeline = p;
            pl.frame.pipelines = c.pipelines;
            pl.frame.max_depth = std::max(1, pl.frame.max_depth);
            pl.walk = rgs::tileWalk(c.shading.tile_order, setup.tiles_x, setup.tiles_y, p,
                                    c.pipelines, frame.sample_positions);
        }
    }

    ~Impl() {
        {
            std::lock_guard<std::mutex> lock(mu);
            stop = true;
        }
        wake_helpers.notify_all();
        for (std::thread& h : helpers) h.join();
    }

    /// Claim a tree and walk it with `walker` into its slot: the next of pipeline `prefer`
    /// when it is unclaimed (the caller's own next tree), else one of the pipeline least far
    /// ahead, within the window. False when no tree can be claimed now. `lock` holds `mu` on
    /// entry and on return (it is released during the walk).
    bool walkOne(std::unique_lock<std::mutex>& lock, Walker& walker, int prefer) {
        int best = -1;
        for (uint32_t p = 0; p < pipes.size(); ++p) {
            const Pipe& pl = pipes[p];
            if (pl.claimed >= pl.walk.size() || pl.claimed - pl.next_tree >= window) continue;
            if (int(p) == prefer && pl.claimed == pl.next_tree) {
                best = int(p);
                break;
            }
            if (best < 0 || pl.claimed - pl.next_tree <
                                pipes[size_t(best)].claimed - pipes[size_t(best)].next_tree)
                best = int(p);
        }
        if (best < 0) return false;
        Pipe& pl = pipes[size_t(best)];
        const size_t k = pl.claimed++;
        pl.ahead.emplace_back();
        Tree tree;
        if (!spare.empty()) {
            tree = std::move(spare.back());
            spare.pop_back();
        }
        lock.unlock();
        try {
            walker.walkTree(pl, uint32_t(best), k, tree);
        } catch (...) {
            tree.error = std::current_exception();
            tree.count = 0;
        }
        lock.lock();
        Slot& slot = pl.ahead[k - pl.next_tree];
        slot.tree = std::move(tree);
        slot.done = true;
        tree_done.notify_all();
        return true;
    }

    /// A helper's loop: walk trees ahead until every tree is claimed or the model stops.
    void help() {
        Walker walker(setup, &observer);
        std::unique_lock<std::mutex> lock(mu);
        while (!stop) {
            if (walkOne(lock, walker, -1)) continue;
            bool left = false;
            for (const Pipe& pl : pipes) left |= pl.claimed < pl.walk.size();
            if (!left) return;
            wake_helpers.wait(lock);
        }
    }

    /// Make the next tree of `pl` (pipeline p) current, walking trees here while it is not
    /// ready (it first, when no helper has claimed it). False when the pipeline has none left.
    bool takeTree(Pipe& pl, uint32_t p) {
        if (threads > 1 && !started) {
            started = true;
            for (unsigned i = 1; i < threads; ++i) helpers.emplace_back([this] { help(); });
        }
        std::unique_lock<std::mutex> lock(mu);
        if (pl.next_tree >= pl.walk.size()) return false;
        while (pl.ahead.empty() || !pl.ahead.front().done)
            if (!walkOne(lock, own, int(p))) tree_done.wait(lock);
        spare.push_back(std::move(pl.current));
        pl.current = std::move(pl.ahead.front().tree);
        pl.ahead.pop_front();
        ++pl.next_tree;
        lock.unlock();
        wake_helpers.notify_all();
        pl.pos = 0;
        if (pl.current.error) std::rethrow_exception(pl.current.error);
        return true;
    }

    bool next(uint32_t p, PacketWork& w) {
        Pipe& pl = pipes.at(p);
        if (pl.pos >= pl.current.count) {
            pl.seq += pl.current.count;
            pl.current.count = 0;
            if (!takeTree(pl, p)) return false;
        }
        std::swap(w, pl.current.works[pl.pos]);  // the caller's old buffers go to the tree's
        w.seq += pl.seq;
        if (w.parent != UINT64_MAX) w.parent += pl.seq;
        pl.queued = pl.current.queued_after[pl.pos];
        ++pl.pos;
        return true;
    }
};

PacketModel::PacketModel(const ChipConfig& cfg, const MemoryImage& image,
                         const rgs::ShadingFrame& frame, unsigned threads)
    : impl_(std::make_unique<Impl>(cfg, image, frame, hostThreads(threads))) {}

PacketModel::~PacketModel() = default;

uint32_t PacketModel::pipelines() const {
    return uint32_t(impl_->pipes.size());
}

bool PacketModel::next(uint32_t p, PacketWork& work) {
    return impl_->next(p, work);
}

size_t PacketModel::queuedSecondary(uint32_t p) const {
    return impl_->pipes.at(p).queued;
}

unsigned PacketModel::threads() const {
    return impl_->threads;
}

void PacketModel::setHitObserver(PacketHitObserver observer) {
    impl_->observer = std::move(observer);
}

}  // namespace rtsim::fidelity
