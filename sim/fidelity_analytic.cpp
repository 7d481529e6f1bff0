// The analytic fidelity mode: the functional packet model, the cache-stream model and the
// bounds (contract in fidelity_analytic.h).
#include "sim/fidelity_analytic.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "datapath/camera.h"
#include "datapath/chip_formats.h"
#include "datapath/intersect_triangle_format.h"
#include "datapath/intersect_triangle.h"
#include "datapath/kd_node.h"
#include "datapath/texture_sample.h"
#include "datapath/triangle_record.h"
#include "intersection_unit/lane_test.h"
#include "memory/cache_model.h"
#include "rtl_model/stats.h"
#include "shading_unit/lane_shading.h"
#include "shading_unit/tile_walk.h"
#include "sim/run_report.h"
#include "traversal_unit/packet_walk.h"

namespace rtsim::analytic {

namespace {

uint32_t popcount(uint64_t m) {
    return uint32_t(__builtin_popcountll(m));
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

WorkCounters& WorkCounters::operator+=(const WorkCounters& o) {
    for (int k = 0; k < rtl::kRayKinds; ++k) {
        packets[size_t(k)] += o.packets[size_t(k)];
        rays[size_t(k)] += o.rays[size_t(k)];
    }
    lanes_shaded += o.lanes_shaded;
    shading_requests += o.shading_requests;
    shading_bytes_requested += o.shading_bytes_requested;
    texture_requests += o.texture_requests;
    texture_bytes_requested += o.texture_bytes_requested;
    pixels += o.pixels;
    framebuffer_bytes += o.framebuffer_bytes;
    tu_packets += o.tu_packets;
    tu_rays += o.tu_rays;
    traversal_steps += o.traversal_steps;
    lane_steps += o.lane_steps;
    leaves_visited += o.leaves_visited;
    empty_leaves_visited += o.empty_leaves_visited;
    lane_leaf_visits += o.lane_leaf_visits;
    intersection_results += o.intersection_results;
    node_requests += o.node_requests;
    node_bytes_requested += o.node_bytes_requested;
    stack_pushes += o.stack_pushes;
    stack_pops += o.stack_pops;
    max_stack_depth = std::max(max_stack_depth, o.max_stack_depth);
    early_terminated_lanes += o.early_terminated_lanes;
    leaf_requests += o.leaf_requests;
    ids += o.ids;
    line_requests += o.line_requests;
    list_bytes_requested += o.list_bytes_requested;
    jobs += o.jobs;
    lane_tests += o.lane_tests;
    iu_hits += o.iu_hits;
    record_requests += o.record_requests;
    record_bytes_requested += o.record_bytes_requested;
    iu_issue_cycles += o.iu_issue_cycles;
    return *this;
}

// ---- the packet model ------------------------------------------------------------------------

struct PacketModel::Impl {
    /// A packet formed, not yet traced: its rays and each lane's ray-tree depth.
    struct Pending {
        rtl::RayPacket packet;
        uint32_t tree = 0;
        uint64_t parent = UINT64_MAX;
        std::array<uint8_t, rtl::kMaxPacketLanes> depth{};
    };
    /// One pipeline's shading unit: its tiles and its queued secondary packets.
    struct Pipe {
        rgs::ShadingFrame frame;
        std::vector<uint32_t> walk;
        size_t next_tile = 0;
        uint64_t seq = 0;
        std::deque<Pending> secondary;
    };

    const ChipConfig& cfg;
    const MemoryImage& image;
    CameraBasis basis;
    uint32_t side = 1, tiles_x = 0, tiles_y = 0;
    uint64_t nodes_base = 0, lists_base = 0, triangles_base = 0;
    uint32_t line[kCacheKinds] = {};
    std::vector<Pipe> pipes;
    PacketHitObserver observer;

    /// traversal.format / intersection.format: the chip's datapaths in a number format (none:
    /// the float datapaths), computed as the TU and IU compute them.
    std::optional<TraversalPrecision> precision;
    std::optional<NumberFormat> test_format;

    // Scratch reused for every packet.
    tu::PacketWalk walk;
    tu::FormatLanes format_lanes;
    std::array<FormatPreparedRay, rtl::kMaxPacketLanes> format_prepared{};
    std::vector<tu::PacketCell> stack;
    std::array<PreparedRay, rtl::kMaxPacketLanes> prepared{};
    std::array<Hit, rtl::kMaxPacketLanes> candidates{};
    std::unordered_set<uint64_t> fetched;
    rgs::LaneShade shaded;

    Impl(const ChipConfig& c, const MemoryImage& img, const rgs::ShadingFrame& frame)
        : cfg(c),
          image(img),
          precision(chipTraversalPrecision(c.traversal.format, c.intersection.format)),
          test_format(parseChipFormat(c.intersection.format)) {
        if (precision) format_lanes.precision = *precision;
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
        pipes.resize(cfg.pipelines);
        for (uint32_t p = 0; p < cfg.pipelines; ++p) {
            Pipe& pl = pipes[p];
            pl.frame = frame;
            pl.frame.pipeline = p;
            pl.frame.pipelines = cfg.pipelines;
            pl.frame.max_depth = std::max(1, pl.frame.max_depth);
            pl.walk = rgs::tileWalk(cfg.shading.tile_order, tiles_x, tiles_y, p, cfg.pipelines,
                                    frame.sample_positions);
        }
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
            c.pixels += width;
            c.framebuffer_bytes += 16ull * width;
            rtl::LineAccess pieces[16];
            const int n = rtl::splitIntoLineAccesses(
                pl.frame.framebuffer_base + 16ull * (uint64_t(y) * uint64_t(cam.width) + uint64_t(x0)),
                16 * width, cfg.framebufferWriteBytes(), pieces, 16);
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
        const uint64_t mask = walk.at.mask;
        const uint32_t count = n.triangleCount(), first = n.firstTriangle();
        ++c.leaves_visited;
        c.lane_leaf_visits += popcount(mask);
        ++c.leaf_requests;
        const uint32_t ids_per_cycle = cfg.list.ids_per_cycle;
        const uint32_t list_group = newGroup(w, StepKind::List, 1);
        forEachLinePiece(lists_base + 4ull * first, 4ull * count, line[int(CacheKind::List)],
                         [&](uint64_t a, uint32_t s) {
                             access(w, CacheKind::List, a, s, list_group);
                             ++c.line_requests;
                             c.list_bytes_requested += s;
                         });
        const uint32_t lanes = popcount(mask);
        const uint32_t beats = (lanes + cfg.intersection.lanes - 1) / cfg.intersection.lanes;
        const uint32_t emit = (count + ids_per_cycle - 1) / ids_per_cycle;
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
                                 ++c.record_requests;
                                 c.record_bytes_requested += s;
                             });
            if (rec + kTriangleRecordBytes > image.bytes.size())
                throw std::out_of_range("analytic model: triangle record beyond the image");
            const uint8_t* bytes = image.bytes.data() + rec;
            uint64_t hit_mask = 0;
            for (uint64_t m = mask; m; m &= m - 1) {
                const size_t l = size_t(__builtin_ctzll(m));
                Hit h;
                const bool crossed =
                    test_format ? iu::testTriangleLaneInFormat(cfg.intersection.test,
                                                               format_prepared[l], bytes, tri, h)
                                : iu::testTriangleLane(cfg.intersection.test, prepared[l], bytes,
                                                       tri, h);
                if (crossed) {
                    hit_mask |= uint64_t(1) << l;
                    candidates[l] = h;
                }
            }
            ++c.ids;
            ++c.jobs;
            c.lane_tests += lanes;
            c.iu_hits += popcount(hit_mask);
            c.iu_issue_cycles += beats;
            ++c.intersection_results;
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
            if (test_format) format_prepared[l] = prepareRayInFormat(prepared[l].ray, *test_format);
        }
        stack.clear();
        if (!walk.active) newGroup(w, StepKind::Start, 1);  // no lane enters the tree: done at once
        if (walk.active) {
            for (;;) {
                const uint32_t g =
                    newGroup(w, StepKind::Node, cfg.traversal.step_latency - 1, 1,
                             Resource::StepDatapath);
                const uint64_t addr = nodes_base + 8ull * walk.at.node;
                access(w, CacheKind::Node, addr, 8, g);
                ++c.node_requests;
                c.node_bytes_requested += 8;
                if (addr + 8 > image.bytes.size())
                    throw std::out_of_range("analytic model: node beyond the memory image");
                const KdNode n = decodeKdNode(image.bytes.data() + addr);
                bool descend = false;
                if (!n.isLeaf()) {
                    ++c.traversal_steps;
                    c.lane_steps += popcount(walk.at.mask);
                    const tu::PacketStep s =
                        precision ? walk.stepInFormat(n, format_lanes) : walk.step(n);
                    if (s.push) {
                        if (stack.size() >= cfg.traversal.stack_depth)
                            throw std::length_error("analytic model: traversal stack overflow");
                        stack.push_back(s.deferred);
                        ++c.stack_pushes;
                        c.max_stack_depth = std::max<uint64_t>(c.max_stack_depth, stack.size());
                    }
                    descend = s.descend;
                } else if (n.triangleCount() == 0) {
                    ++c.empty_leaves_visited;
                } else {
                    leaf(n, w);
                }
                if (descend) continue;
                const bool more = walk.pop([&] { return !stack.empty(); },
                                           [&] {
                                               const tu::PacketCell e = stack.back();
                                               stack.pop_back();
                                               ++c.stack_pops;
                                               return e;
                                           },
                                           c.early_terminated_lanes,
                                           precision ? &format_lanes : nullptr);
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
            ++(texture ? c.texture_requests : c.shading_requests);
            (texture ? c.texture_bytes_requested : c.shading_bytes_requested) += s;
        });
    }

    /// The shading unit's work on a closest-hit result: record reads and shading of every
    /// hit lane; the spawned packets are queued on the pipeline.
    void shade(Pipe& pl, const Pending& pk, const rtl::PacketResult& r, PacketWork& w) {
        const uint64_t hits = r.hit_mask & r.lane_mask;
        if (!hits) return;
        const rgs::ShadingFrame& f = pl.frame;
        w.counters.lanes_shaded += popcount(hits);
        fetched.clear();
        const size_t first_access = w.accesses.size();
        const uint32_t g_rec = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
        const uint32_t g_mat = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
        const uint32_t g_hdr = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
        const uint32_t g_tex = newGroup(w, StepKind::Fetch, 0, 0, Resource::None, false);
        const uint32_t rate = cfg.shading.shade_lanes_per_cycle;
        newGroup(w, StepKind::Shade, cfg.shading.shade_latency,
                 (popcount(hits) + rate - 1) / rate, Resource::Shading, false);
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
                    const glm::vec4 texel = sampleBilinear(
                        int(hdr.width), int(hdr.height), rgs::hitUv(sh, hit), [&](int x, int y) {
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
            rgs::shadeLane(f, vert, sh, mat, albedo, hit, pk.packet.rays[lane].dir, depth, shaded);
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
            pl.secondary.push_back(std::move(s));
        };
        // Issue order: every lane's records of one stage before the next stage's.
        std::stable_sort(w.accesses.begin() + std::ptrdiff_t(first_access), w.accesses.end(),
                         [](const CacheAccess& x, const CacheAccess& y) { return x.group < y.group; });
        for (Pending& s : shadow) queue(s, rtl::RayKind::Shadow);
        queue(refl, rtl::RayKind::Reflection);
        queue(refr, rtl::RayKind::Refraction);
    }

    bool next(uint32_t p, PacketWork& w) {
        Pipe& pl = pipes.at(p);
        w.pipeline = p;
        w.counters = WorkCounters{};
        w.groups.clear();
        w.accesses.clear();
        w.framebuffer_writes.clear();
        Pending pk;
        if (!pl.secondary.empty()) {
            pk = std::move(pl.secondary.front());
            pl.secondary.pop_front();
        } else if (pl.next_tile < pl.walk.size()) {
            pk = primary(pl, pl.next_tile++, w.counters, w.framebuffer_writes);
        } else {
            return false;
        }
        w.seq = pl.seq++;
        w.tree = pk.tree;
        w.parent = pk.parent;
        w.kind = pk.packet.kind;
        w.lane_mask = pk.packet.lane_mask;
        WorkCounters& c = w.counters;
        const size_t kind = size_t(pk.packet.kind);
        ++c.packets[kind];
        c.rays[kind] += popcount(pk.packet.lane_mask);
        ++c.tu_packets;
        c.tu_rays += popcount(pk.packet.lane_mask);
        pk.packet.id = uint32_t(w.seq);
        const rtl::PacketResult r = traverse(pk, w);
        if (observer) observer(pk.packet, r);
        if (pk.packet.kind != rtl::RayKind::Shadow) shade(pl, pk, r, w);
        return true;
    }
};

PacketModel::PacketModel(const ChipConfig& cfg, const MemoryImage& image,
                         const rgs::ShadingFrame& frame)
    : impl_(std::make_unique<Impl>(cfg, image, frame)) {}

PacketModel::~PacketModel() = default;

uint32_t PacketModel::pipelines() const {
    return uint32_t(impl_->pipes.size());
}

bool PacketModel::next(uint32_t p, PacketWork& work) {
    return impl_->next(p, work);
}

size_t PacketModel::queuedSecondary(uint32_t p) const {
    return impl_->pipes.at(p).secondary.size();
}

void PacketModel::setHitObserver(PacketHitObserver observer) {
    impl_->observer = std::move(observer);
}

// ---- the cache stream --------------------------------------------------------------------------

double dramReadLatencyCycles(const ChipConfig& cfg) {
    const mem::DramConfig& d = cfg.dram;
    double ns;
    if (d.model == mem::DramModel::Simple) {
        ns = d.latency_ns + 1e3 * d.interleave_bytes / (d.bandwidth_gbps * 1e3);
    } else {
        // A row miss on average: precharge, activate, column read, the burst.
        const double dram_cycles = d.tRP + d.tRCD + d.tCL + d.burstCycles();
        ns = dram_cycles * 1e3 / d.clock_mhz;
    }
    // Plus the memory interface: a clock-domain crossing each way and the arbiter.
    return ns * cfg.clock_mhz / 1e3 + 2.0 * 2.0 + 2.0;
}

double DramLoad::wait(double cycles) const {
    auto md1 = [cycles](double demand, double service) {
        if (service <= 0 || demand <= 0) return 0.0;
        const double rho = std::min(0.999, demand / cycles);
        return rho / (2 * (1 - rho)) * service;
    };
    return md1(bank_demand, bank_service) + md1(bus_demand, bus_service);
}

DramLoad dramLoad(const ChipConfig& cfg, double read_bursts, double write_bursts) {
    const mem::DramConfig& d = cfg.dram;
    DramLoad l;
    const double to_chip = cfg.clock_mhz / d.clock_mhz;
    if (d.model == mem::DramModel::Simple) {
        const double per_channel = d.bandwidth_gbps * 1e9 / (cfg.clock_mhz * 1e6);
        l.bus_service = d.burstBytes() / per_channel;
        l.bus_demand = (read_bursts + write_bursts) * l.bus_service / d.channels;
        return l;
    }
    l.bus_service = d.burstCycles() * to_chip;
    l.bus_demand = (read_bursts + write_bursts) * l.bus_service / d.channels;
    l.bank_service = double(d.tRAS + d.tRP) * to_chip;
    l.bank_demand = read_bursts * l.bank_service / (double(d.channels) * d.ranks * d.banks);
    l.activate_demand = read_bursts * d.tRRD * to_chip / (double(d.channels) * d.ranks);
    return l;
}

std::vector<CacheKind> builtCacheKinds(const rgs::ShadingFrame& frame) {
    std::vector<CacheKind> kinds = {CacheKind::Node, CacheKind::List, CacheKind::Triangle,
                                    CacheKind::Shading};
    if (frame.textures) kinds.push_back(CacheKind::Texture);
    return kinds;
}

CacheModels makeCacheModels(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                            uint32_t pipelines) {
    const uint32_t instances = cfg.cache_sharing == CacheSharing::Shared ? 1 : pipelines;
    CacheModels caches;
    for (CacheKind k : kinds) {
        caches[int(k)].reserve(instances);
        for (uint32_t i = 0; i < instances; ++i) caches[int(k)].emplace_back(cfg.cache(k));
    }
    return caches;
}

void collectTotals(AnalyticTotals& t, const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                   const CacheModels& caches) {
    t.chip = WorkCounters{};
    for (const WorkCounters& c : t.pipelines) t.chip += c;
    const double burst = cfg.dram.burstBytes();
    double read_bursts = 0;
    for (CacheKind k : kinds) {
        mem::CacheStats& sum = t.caches[int(k)];
        for (const mem::CacheModel& c : caches[int(k)]) {
            const mem::CacheStats& s = c.stats();
            t.cache_instances[int(k)].push_back(s);
            sum.accesses += s.accesses;
            sum.hits += s.hits;
            sum.misses += s.misses;
            sum.merged += s.merged;
            sum.fills += s.fills;
            sum.evictions += s.evictions;
            sum.bytes_read_below += s.bytes_read_below;
        }
        t.frame.dram_bytes_read += sum.bytes_read_below;
        read_bursts += double(sum.fills) * std::ceil(double(cfg.cache(k).line_bytes) / burst);
    }
    t.dram = dramLoad(cfg, read_bursts, std::ceil(double(t.chip.framebuffer_bytes) / burst));
    FrameTotals& f = t.frame;
    f.dram_bytes_written = t.chip.framebuffer_bytes;
    f.pixels = t.chip.pixels;
    f.rays_by_kind = t.chip.rays;
    f.packets_by_kind = t.chip.packets;
    f.traversal_steps = t.chip.traversal_steps;
    f.lane_steps = t.chip.lane_steps;
    f.lane_tests = t.chip.lane_tests;
}

AnalyticTotals runAnalytic(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                           PacketModel& model, const std::function<void(const PacketWork&)>& sink) {
    AnalyticTotals t;
    const uint32_t n = model.pipelines();
    const bool shared = cfg.cache_sharing == CacheSharing::Shared;
    CacheModels caches = makeCacheModels(cfg, kinds, n);
    t.pipelines.assign(n, WorkCounters{});
    t.latency.assign(n, AnalyticTotals::Latency{});
    t.packets.assign(n, 0);
    t.dram_latency_cycles = dramReadLatencyCycles(cfg);
    const double channel = 2.0;  // a request and its response each cross one registered channel

    /// A traversal thread: the packet it holds, the next of its groups to issue and its time
    /// (unloaded cycles: when the group starts).
    struct Slot {
        bool busy = false;
        PacketWork work;
        size_t group = 0, access = 0;
        double clock = 0;      ///< the current group's start
        double traversed = 0;  ///< when the packet's traversal ended (its thread is free)
    };
    /// A ray tree in flight: when its primary packet started and its last shading ended.
    struct Tree {
        double start = 0, end = 0;
    };
    const uint32_t threads = std::max<uint32_t>(1, cfg.traversal.threads);
    std::vector<std::vector<Slot>> slots(n, std::vector<Slot>(threads));
    std::vector<std::unordered_map<uint64_t, double>> finished(n);  // seq -> shading end
    std::vector<std::unordered_map<uint32_t, Tree>> trees(n);
    std::vector<bool> drained(n, false);
    uint32_t live = n;
    while (live > 0) {
        for (uint32_t p = 0; p < n; ++p) {
            if (drained[p]) continue;
            bool any = false;
            AnalyticTotals::Latency& lat = t.latency[p];
            for (Slot& s : slots[p]) {
                if (!s.busy) {
                    if (!model.next(p, s.work)) continue;
                    s.busy = true;
                    s.group = s.access = 0;
                    // The thread is free from its last packet's traversal; a secondary packet
                    // starts once its parent is shaded.
                    s.clock = s.traversed;
                    if (s.work.parent != UINT64_MAX) {
                        auto it = finished[p].find(s.work.parent);
                        if (it != finished[p].end()) s.clock = std::max(s.clock, it->second);
                    } else {
                        trees[p][s.work.tree] = {s.clock, s.clock};
                    }
                }
                any = true;
                // Issue one group: its accesses, then its datapath cycles.
                PacketWork& w = s.work;
                const WorkGroup& g = w.groups[s.group];
                double slowest = 0;
                bool missed = false;
                while (s.access < w.accesses.size() && w.accesses[s.access].group == s.group) {
                    const CacheAccess& a = w.accesses[s.access++];
                    mem::CacheModel& c = caches[int(a.kind)].at(shared ? 0 : p);
                    const double now = s.clock + channel / 2;
                    const mem::CacheModel::TimedRead r =
                        c.timedRead(a.addr, now, t.dram_latency_cycles + channel);
                    const bool hit = r.outcome == mem::CacheModel::Outcome::Hit;
                    missed |= !hit;
                    const double back = hit ? now : r.ready;
                    slowest = std::max(slowest, back - s.clock + c.config().hit_latency +
                                                    channel / 2);
                }
                const double step = slowest + g.fixed + g.busy;
                s.clock += step;
                if (g.traversal) {
                    lat.unloaded += step;
                    lat.demand[size_t(g.resource)] += g.busy;
                    lat.visits[size_t(g.resource)] += g.busy ? 1 : 0;
                    lat.miss_groups += missed ? 1 : 0;
                    s.traversed = s.clock;
                }
                if (++s.group < w.groups.size()) continue;
                finished[p][w.seq] = s.clock;
                Tree& tr = trees[p][w.tree];
                tr.end = std::max(tr.end, s.clock);
                t.pipelines[p] += w.counters;
                ++t.packets[p];
                if (sink) sink(w);
                s.busy = false;
            }
            if (!any) {
                drained[p] = true;
                --live;
            }
        }
    }
    for (uint32_t p = 0; p < n; ++p)
        for (const auto& [id, tr] : trees[p]) t.latency[p].tree_lifetimes += tr.end - tr.start;
    collectTotals(t, cfg, kinds, caches);
    return t;
}

// ---- statistics and bounds -------------------------------------------------------------------

void registerAnalyticStats(rtl::StatsRegistry& reg, const ChipConfig& cfg,
                           const std::vector<CacheKind>& kinds, const AnalyticTotals& t) {
    registerFrameTotals(reg, t.frame, cfg.clock_mhz, cfg.shading.packet_rays,
                        "estimated chip cycles of the frame (analytic: the tightest bound)",
                        "analytic: cache-model line fills, framebuffer writes");
    for (CacheKind k : kinds)
        t.caches[int(k)].registerStats(reg, std::string("caches.") + cacheKindName(k));
    for (size_t p = 0; p < t.pipelines.size(); ++p) {
        const WorkCounters& w = t.pipelines[p];
        const std::string n = "pipeline" + std::to_string(p) + ".";
        for (int k = 0; k < rtl::kRayKinds; ++k) {
            const std::string kind = rtl::rayKindName(rtl::RayKind(k));
            reg.addCounter(n + "rgs.packets." + kind, &w.packets[size_t(k)], "packets",
                           kind + " packets sent to traversal");
            reg.addCounter(n + "rgs.rays." + kind, &w.rays[size_t(k)], "rays",
                           kind + " rays sent to traversal");
        }
        struct Named {
            const char* name;
            const uint64_t* value;
            const char* unit;
            const char* description;
        };
        const Named named[] = {
            {"rgs.lanes_shaded", &w.lanes_shaded, "lanes", "hit lanes shaded"},
            {"rgs.pixels", &w.pixels, "pixels", "pixels written to the framebuffer"},
            {"rgs.framebuffer_bytes", &w.framebuffer_bytes, "bytes", "framebuffer bytes"},
            {"rgs.shading_requests", &w.shading_requests, "requests", "shading cache reads"},
            {"rgs.shading_bytes_requested", &w.shading_bytes_requested, "bytes",
             "bytes requested from the shading cache"},
            {"rgs.texture_requests", &w.texture_requests, "requests", "texture cache reads"},
            {"rgs.texture_bytes_requested", &w.texture_bytes_requested, "bytes",
             "bytes requested from the texture cache"},
            {"tu.packets", &w.tu_packets, "packets", "packets traversed"},
            {"tu.rays", &w.tu_rays, "rays", "lanes holding a ray"},
            {"tu.traversal_steps", &w.traversal_steps, "steps", "packet steps at inner nodes"},
            {"tu.lane_steps", &w.lane_steps, "steps", "active lanes summed over steps"},
            {"tu.leaves_visited", &w.leaves_visited, "leaves", "non-empty leaf visits"},
            {"tu.empty_leaves_visited", &w.empty_leaves_visited, "leaves", "empty leaf visits"},
            {"tu.lane_leaf_visits", &w.lane_leaf_visits, "visits", "lanes over leaf visits"},
            {"tu.intersection_results", &w.intersection_results, "results", "IU results"},
            {"tu.node_requests", &w.node_requests, "requests", "node reads"},
            {"tu.node_bytes_requested", &w.node_bytes_requested, "bytes", "node bytes"},
            {"tu.stack_pushes", &w.stack_pushes, "entries", "stack entries pushed"},
            {"tu.stack_pops", &w.stack_pops, "entries", "stack entries popped"},
            {"tu.max_stack_depth", &w.max_stack_depth, "entries", "deepest stack"},
            {"tu.early_terminated_lanes", &w.early_terminated_lanes, "lanes",
             "lane entries dropped at a pop by the hit rule"},
            {"lu.leaf_requests", &w.leaf_requests, "leaves", "leaf requests"},
            {"lu.ids", &w.ids, "jobs", "intersection jobs (list entries)"},
            {"lu.line_requests", &w.line_requests, "requests", "list reads (one per line)"},
            {"lu.list_bytes_requested", &w.list_bytes_requested, "bytes", "list bytes"},
            {"iu.jobs", &w.jobs, "jobs", "jobs taken"},
            {"iu.lane_tests", &w.lane_tests, "tests", "ray-triangle tests"},
            {"iu.hits", &w.iu_hits, "tests", "tests that crossed"},
            {"iu.record_requests", &w.record_requests, "requests", "triangle record reads"},
            {"iu.record_bytes_requested", &w.record_bytes_requested, "bytes",
             "triangle record bytes"},
        };
        for (const Named& s : named) reg.addCounter(n + s.name, s.value, s.unit, s.description);
    }
    if (cfg.cache_sharing == CacheSharing::PerPipeline && t.pipelines.size() > 1)
        for (CacheKind k : kinds)
            for (size_t p = 0; p < t.cache_instances[int(k)].size(); ++p)
                t.cache_instances[int(k)][p].registerStats(
                    reg, "pipeline" + std::to_string(p) + ".caches." + cacheKindName(k));
}

namespace {

/// Cycles C of a pipeline whose packets, `threads` at a time, take `unloaded` cycles in all
/// plus the M/D/1 queueing delay rho / (2 (1 - rho)) x service at each shared datapath of
/// utilisation rho = demand / C, and DramLoad::wait at each step that waited for a miss: the
/// root of C = (unloaded + sum visits x wait(C) + miss steps x dram wait(C)) / threads.
double queuedLatencyCycles(const AnalyticTotals::Latency& l, double threads,
                           const DramLoad& dram) {
    auto queued = [&](double c) {
        // Every step that waits for a miss queues at the DRAM.
        double sum = l.unloaded + l.miss_groups * dram.wait(c);
        for (int r = 1; r < kResources; ++r) {
            if (l.visits[size_t(r)] <= 0) continue;
            const double service = l.demand[size_t(r)] / l.visits[size_t(r)];
            const double rho = std::min(0.999, l.demand[size_t(r)] / c);
            sum += l.visits[size_t(r)] * rho / (2 * (1 - rho)) * service;
        }
        return sum / threads;
    };
    double lo = l.unloaded / threads;
    for (int r = 1; r < kResources; ++r) lo = std::max(lo, l.demand[size_t(r)]);
    lo = std::max(lo, dram.busy());
    if (lo <= 0) return 0;
    double hi = lo;
    while (queued(hi) > hi) hi *= 2;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (queued(mid) > mid ? lo : hi) = mid;
    }
    return hi;
}

}  // namespace

nlohmann::json analyticBounds(const rtl::StatsRegistry& reg, const ChipConfig& cfg,
                              const AnalyticTotals& t) {
    nlohmann::json b = frameBounds(reg, cfg);
    double steps = 0, issue = 0, ids = 0, unloaded = 0, queued = 0, trees = 0;
    const double threads = cfg.traversal.threads;
    for (size_t p = 0; p < t.pipelines.size(); ++p) {
        const WorkCounters& w = t.pipelines[p];
        steps = std::max(steps, double(w.node_requests));
        issue = std::max(issue, double(w.iu_issue_cycles));
        ids = std::max(ids, double(w.ids) / cfg.list.ids_per_cycle);
        if (p < t.latency.size()) {
            const AnalyticTotals::Latency& l = t.latency[p];
            unloaded = std::max(unloaded, l.unloaded / threads);
            queued = std::max(queued,
                              queuedLatencyCycles(l, threads, t.dram));
            trees = std::max(trees, l.tree_lifetimes / cfg.shading.packets_in_flight);
        }
    }
    b["tu_step_starts"] = steps;
    b["iu_issue"] = issue;
    b["lu_emission"] = ids;
    for (int k = 0; k < kCacheKinds; ++k) {
        double busiest = 0;
        for (const mem::CacheStats& s : t.cache_instances[size_t(k)])
            busiest = std::max(busiest, double(s.accesses));
        if (t.cache_instances[size_t(k)].empty()) continue;
        b[std::string("cache_ports_") + cacheKindName(CacheKind(k))] =
            busiest / cfg.caches[k].ports;
    }
    b["tu_latency_unloaded"] = unloaded;
    b["tu_latency"] = queued;
    b["rgs_trees"] = trees;
    b["dram_row_misses"] = t.dram.busy();
    return b;
}

std::string boundingUnit(const std::string& bound) {
    if (bound == "dram_bandwidth" || bound == "dram_row_misses") return "dram";
    if (bound == "traversal_steps" || bound == "tu_step_starts" || bound == "tu_latency" ||
        bound == "tu_latency_unloaded")
        return "tu";
    if (bound == "intersection_tests" || bound == "iu_issue") return "iu";
    if (bound == "lu_emission") return "lu";
    if (bound == "ray_generation" || bound == "rgs_trees") return "rgs";
    const std::string ports = "cache_ports_";
    if (bound.compare(0, ports.size(), ports) == 0) return "cache." + bound.substr(ports.size());
    return bound;
}

}  // namespace rtsim::analytic
