// The ray generation and shading unit's clocked behaviour (contract and timing in
// shading_unit.h). Function: golden/render.cpp's traceRadiance, computed from memory-image
// bytes, node by node of each pixel's ray tree.
#include "shading_unit/shading_unit.h"
#include "shading_unit/shading_timing.h"

#include <algorithm>
#include <cstring>
#include <deque>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "datapath/ray_offset.h"
#include "datapath/secondary_rays.h"
#include "datapath/shading.h"
#include "datapath/texture_sample.h"
#include "datapath/triangle_record.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "shading_unit/lane_shading.h"
#include "shading_unit/tile_walk.h"

namespace rtsim::rgs {

namespace {

constexpr int kShadePort = 0;
constexpr int kTexPort = 1;

/// Lane work stages of a hit lane (which record it waits for).
enum class Stage : uint8_t { Instance, Records, Material, MaterialDone, Header, Texels, Ready };

}  // namespace

struct ShadingUnit::Impl {
    /// One ray of a pixel's ray tree.
    struct Node {
        int32_t parent = -1;  ///< node index, -1 for the root
        uint8_t slot = 0;     ///< 0: parent's reflected ray, 1: its refracted ray
        uint8_t lane = 0;     ///< lane (pixel of the tile) of the tree
        uint32_t tree = 0;
        int depth = 1;
        Ray ray;
        uint32_t pending = 0;  ///< shadow verdicts and child radiances still awaited
        bool head = false;     ///< head-light: direct is `head_direct`
        glm::vec3 head_direct{0.0f};
        glm::vec3 emission{0.0f}, reflected{0.0f}, refracted{0.0f};
        float reflectivity = 0.0f, transmission = 0.0f;
        std::vector<glm::vec3> contrib;       ///< per light: irradiance * f
        std::vector<LightState> light_state;  ///< per light
    };
    /// One primary packet with its ray trees (a tile of pixels).
    struct Tree {
        uint32_t walk = 0;  ///< position in this unit's walk
        int x0 = 0, y0 = 0;
        uint64_t issue_cycle = 0;  ///< the cycle its primary packet was pushed
        uint32_t rows_left = 0;  ///< rows whose writes are not all acknowledged
        std::array<glm::vec3, rtl::kMaxPacketLanes> color{};
        std::array<uint32_t, 8> row_pixels_left{};
        std::array<uint32_t, 8> row_width{};
        std::array<uint32_t, 8> row_acks_left{};
    };
    /// A packet sent (or to send) and the nodes its lanes belong to.
    struct PacketRec {
        rtl::RayPacket packet;
        uint32_t tree = 0;
        uint32_t light = 0;  ///< shadow packets: the light
        std::array<int32_t, rtl::kMaxPacketLanes> node{};
    };
    /// A record read (split into line pieces), shared by the lanes of one job that need it.
    struct Fetch {
        int port = kShadePort;
        uint64_t addr = 0;
        uint32_t size = 0;
        uint32_t pieces_left = 0;
        bool complete = false;
        std::vector<uint8_t> bytes;
        std::vector<uint8_t> waiters;  ///< lanes of the job
    };
    struct Piece {
        uint32_t fetch = 0;
        rtl::LineAccess access;
    };
    /// The data and state of one hit lane of a job.
    struct LaneWork {
        int32_t node = -1;
        Hit hit;
        Stage stage = Stage::Records;
        uint32_t pending = 0;  ///< fetches of the current stage not complete
        uint32_t f_vert = 0, f_shade = 0, f_mat = 0, f_hdr = 0, f_inst = 0;
        InstanceRecord inst{};  ///< two-level: the hit's instance
        TriangleRecord vert{};
        ShadingRecord sh{};
        MaterialRecord mat{};
        TextureRecord hdr{};
        glm::vec2 uv{0.0f};
        glm::vec3 albedo{0.0f};
    };
    /// The hit lanes of one closest-hit packet result, from record fetch to shading.
    struct Job {
        uint32_t tree = 0;
        uint64_t hit_mask = 0;
        uint32_t lanes_left = 0;  ///< hit lanes not yet out of the shading pipeline
        std::array<LaneWork, rtl::kMaxPacketLanes> lanes{};
        std::unordered_map<uint64_t, uint32_t> dedupe;  ///< (port, addr) -> fetch
        std::vector<PacketRec> shadow;                  ///< per light
        PacketRec reflection, refraction;
    };
    struct InPipe {
        uint64_t exit = 0;
        uint32_t job = 0;
        uint8_t lane = 0;
    };
    struct WriteTag {
        uint32_t tree = 0;
        uint32_t row = 0;
    };

    ShadingUnit& u;
    const ShadingUnitConfig& cfg;
    const ShadingFrame& frame;
    ShadingUnitStats& st;
    CameraBasis basis;
    uint32_t side = 1;
    uint32_t tiles_x = 0, tiles_y = 0;
    std::vector<uint32_t> walk;  ///< this unit's tiles (scanline numbers), in walk order
    size_t next_tile = 0;
    uint64_t tiles_done = 0;
    uint64_t cycle = 0;

    std::vector<Node> nodes;
    std::vector<int32_t> free_nodes;
    size_t live_nodes = 0;
    std::map<uint32_t, Tree> trees;
    std::unordered_map<uint32_t, PacketRec> in_flight;  ///< sent packets by id
    std::map<uint32_t, Job> jobs;
    std::unordered_map<uint32_t, Fetch> fetches;
    std::unordered_map<uint32_t, Piece> piece_tags;  ///< outstanding reads by tag
    std::array<std::deque<Piece>, 2> issue;          ///< pieces to send, per port
    std::array<uint32_t, 2> outstanding{};           ///< reads sent, not answered, per port
    std::deque<std::pair<uint32_t, uint8_t>> ready;  ///< (job, lane) with complete data
    std::deque<InPipe> pipe;
    std::deque<PacketRec> secondary;  ///< secondary packets to send, in creation order
    bool gen_held = false;            ///< the generator holds a primary packet
    uint32_t gen_cycles_left = 0;     ///< generation cycles it still needs
    PacketRec gen;
    std::deque<rtl::MemRequest> writes;
    std::unordered_map<uint32_t, WriteTag> write_tags;
    uint32_t next_packet_id = 0, next_tree_id = 0, next_job_id = 0, next_fetch_id = 0;
    uint32_t next_tag = 0;
    bool acted = false;  ///< this cycle: a change of state other than a channel operation

    Impl(ShadingUnit& unit) : u(unit), cfg(unit.cfg_), frame(unit.frame_), st(unit.stats_) {
        basis = makeCameraBasis(frame.camera);
        side = tileSide(cfg.packet_rays);
        const uint32_t w = uint32_t(std::max(0, frame.camera.width));
        const uint32_t h = uint32_t(std::max(0, frame.camera.height));
        tiles_x = (w + side - 1) / side;
        tiles_y = (h + side - 1) / side;
        u.tiles_.tile_size = side;
        u.tiles_.columns = tiles_x;
        u.tiles_.rows = tiles_y;
        u.tiles_.cycles.assign(size_t(tiles_x) * tiles_y, 0);
        walk = tileWalk(cfg.tile_order, tiles_x, tiles_y, frame.pipeline, frame.pipelines,
                        frame.sample_positions);
    }

    /// The index in the frame's walk of this unit's walk position `k`.
    uint32_t frameIndex(uint32_t k) const { return k * frame.pipelines + frame.pipeline; }

    // ---- nodes and trees ------------------------------------------------------------------

    int32_t newNode() {
        int32_t i;
        if (!free_nodes.empty()) {
            i = free_nodes.back();
            free_nodes.pop_back();
            nodes[size_t(i)] = Node{};
        } else {
            i = int32_t(nodes.size());
            nodes.emplace_back();
        }
        ++live_nodes;
        return i;
    }
    void freeNode(int32_t i) {
        nodes[size_t(i)].contrib.clear();
        nodes[size_t(i)].light_state.clear();
        free_nodes.push_back(i);
        --live_nodes;
    }

    /// The node's radiance is known: hand it to its parent (or write the pixel).
    void finishNode(int32_t ni, const glm::vec3& radiance) {
        ++u.progress_;
        Node& n = nodes[size_t(ni)];
        const int32_t parent = n.parent;
        const uint8_t slot = n.slot, lane = n.lane;
        const uint32_t tree_id = n.tree;
        freeNode(ni);
        if (parent >= 0) {
            Node& p = nodes[size_t(parent)];
            (slot == 0 ? p.reflected : p.refracted) = radiance;
            if (--p.pending == 0) completeNode(parent);
            return;
        }
        Tree& t = trees.at(tree_id);
        t.color[lane] = radiance;
        const uint32_t row = lane / side;
        if (--t.row_pixels_left[row] == 0) queueRowWrite(tree_id, t, row);
    }

    /// Every shadow verdict and child radiance of a shaded node is back: combine.
    void completeNode(int32_t ni) {
        Node& n = nodes[size_t(ni)];
        glm::vec3 direct(0.0f);
        if (n.head) {
            direct = n.head_direct;
        } else {
            for (size_t l = 0; l < n.contrib.size(); ++l)
                if (n.light_state[l] == LightState::Lit) direct += n.contrib[l];
        }
        const glm::vec3 rad = combineRadiance(n.emission, direct, n.reflectivity, n.transmission,
                                              n.reflected, n.refracted);
        finishNode(ni, rad);
    }

    void queueRowWrite(uint32_t tree_id, Tree& t, uint32_t row) {
        const uint32_t width = t.row_width[row];
        const uint64_t y = uint64_t(t.y0) + row;
        const uint64_t addr =
            frame.framebuffer_base + 16ull * (y * uint64_t(frame.camera.width) + uint64_t(t.x0));
        std::array<uint8_t, 8 * 16> bytes{};
        for (uint32_t i = 0; i < width; ++i) {
            const glm::vec3& c = t.color[row * side + i];
            const float px[4] = {c.x, c.y, c.z, 1.0f};
            std::memcpy(bytes.data() + 16 * i, px, 16);
        }
        rtl::LineAccess pieces[16];
        const int n =
            rtl::splitIntoLineAccesses(addr, 16 * width, cfg.framebuffer_write_bytes, pieces, 16);
        t.row_acks_left[row] = uint32_t(n);
        for (int k = 0; k < n; ++k) {
            rtl::MemRequest q;
            q.addr = pieces[k].addr;
            q.size = pieces[k].size;
            q.write = true;
            q.tag = next_tag++;
            std::memcpy(q.data.data(), bytes.data() + pieces[k].offset, pieces[k].size);
            write_tags[q.tag] = {tree_id, row};
            writes.push_back(q);
        }
    }

    // ---- record fetches ---------------------------------------------------------------------

    /// Ask for record [addr, addr + size) on `port` for lane `lane` of job `job_id`; returns
    /// the fetch and sets `wait` if the lane must wait for it (not complete yet).
    uint32_t need(uint32_t job_id, Job& job, int port, uint64_t addr, uint32_t size, uint8_t lane,
                  bool& wait) {
        const uint64_t key = (uint64_t(port) << 63) | addr;
        auto it = job.dedupe.find(key);
        if (it != job.dedupe.end()) {
            Fetch& f = fetches.at(it->second);
            wait = !f.complete;
            if (wait && std::find(f.waiters.begin(), f.waiters.end(), lane) == f.waiters.end())
                f.waiters.push_back(lane);
            else if (wait)
                wait = false;  // the lane already waits for this fetch (counted once)
            return it->second;
        }
        const uint32_t id = next_fetch_id++;
        fetch_owner[id] = job_id;
        Fetch& f = fetches[id];
        f.port = port;
        f.addr = addr;
        f.size = size;
        f.bytes.assign(size, 0);
        f.waiters.push_back(lane);
        const uint32_t line = port == kShadePort ? cfg.shading_line_bytes : cfg.texture_line_bytes;
        rtl::LineAccess pieces[12];  // a 144-byte instance record on 16-byte lines: 10
        const int n = rtl::splitIntoLineAccesses(addr, size, line, pieces, 12);
        f.pieces_left = uint32_t(n);
        for (int k = 0; k < n; ++k) issue[size_t(port)].push_back({id, pieces[k]});
        job.dedupe[key] = id;
        wait = true;
        return id;
    }

    /// Ask for the vertex and shading records `index` of a hit lane (stage Records).
    void needRecords(uint32_t job_id, Job& job, uint8_t lane, uint32_t index) {
        LaneWork& w = job.lanes[lane];
        bool wait_v = false, wait_s = false;
        w.stage = Stage::Records;
        w.f_vert = need(job_id, job, kShadePort, vertexRecordAddr(frame, index),
                        kVertexRecordBytes, lane, wait_v);
        w.f_shade = need(job_id, job, kShadePort, shadingRecordAddr(frame, index),
                         kShadingRecordBytes, lane, wait_s);
        w.pending = (wait_v ? 1 : 0) + (wait_s ? 1 : 0);
    }

    /// Run the lane's stages as far as its data allows.
    void advance(uint32_t job_id, uint8_t lane) {
        Job& job = jobs.at(job_id);
        LaneWork& w = job.lanes[lane];
        while (w.pending == 0 && w.stage != Stage::Ready) {
            bool wait = false;
            switch (w.stage) {
                case Stage::Instance: {
                    w.inst = decodeRecord<InstanceRecord>(fetches.at(w.f_inst).bytes.data());
                    needRecords(job_id, job, lane, instancedRecordIndex(w.inst, w.hit.prim));
                    break;
                }
                case Stage::Records: {
                    w.vert = decodeRecord<TriangleRecord>(fetches.at(w.f_vert).bytes.data());
                    w.sh = decodeRecord<ShadingRecord>(fetches.at(w.f_shade).bytes.data());
                    if (frame.two_level) recordsToWorld(w.inst, w.vert, w.sh);
                    if (readsMaterial(frame, w.sh)) {
                        w.stage = Stage::Material;
                        w.f_mat =
                            need(job_id, job, kShadePort,
                                 materialRecordAddr(frame, w.sh.material), kMaterialRecordBytes,
                                 lane, wait);
                        w.pending = wait ? 1 : 0;
                    } else {
                        w.mat = defaultMaterialRecord();
                        w.stage = Stage::MaterialDone;
                    }
                    break;
                }
                case Stage::Material:
                    w.mat = decodeRecord<MaterialRecord>(fetches.at(w.f_mat).bytes.data());
                    w.stage = Stage::MaterialDone;
                    break;
                case Stage::MaterialDone:
                    if (readsTexture(frame, w.mat)) {
                        w.stage = Stage::Header;
                        w.f_hdr =
                            need(job_id, job, kTexPort,
                                 textureHeaderAddr(frame, w.mat), kTextureHeaderBytes, lane,
                                 wait);
                        w.pending = wait ? 1 : 0;
                    } else {
                        w.albedo = w.mat.diffuse;
                        w.stage = Stage::Ready;
                    }
                    break;
                case Stage::Header: {
                    w.hdr = decodeRecord<TextureRecord>(fetches.at(w.f_hdr).bytes.data());
                    if (!samplesTexels(w.hdr)) {
                        w.albedo = w.mat.diffuse;
                        w.stage = Stage::Ready;
                        break;
                    }
                    w.uv = hitUv(w.sh, w.hit);
                    // The texels sampleBilinear reads: run it once with a recording fetch.
                    w.stage = Stage::Texels;
                    uint32_t waits = 0;
                    sampleBilinear(int(w.hdr.width), int(w.hdr.height), w.uv, [&](int x, int y) {
                        bool wt = false;
                        need(job_id, job, kTexPort, texelAddr(frame, w.hdr, x, y), kTexelBytes, lane,
                             wt);
                        waits += wt ? 1 : 0;
                        return std::array<uint8_t, 4>{0, 0, 0, 0};
                    });
                    w.pending = waits;
                    break;
                }
                case Stage::Texels: {
                    const glm::vec4 texel = sampleBilinear(
                        int(w.hdr.width), int(w.hdr.height), w.uv, [&](int x, int y) {
                            const uint64_t key =
                                (uint64_t(kTexPort) << 63) | texelAddr(frame, w.hdr, x, y);
                            const Fetch& f = fetches.at(job.dedupe.at(key));
                            return std::array<uint8_t, 4>{f.bytes[0], f.bytes[1], f.bytes[2],
                                                          f.bytes[3]};
                        });
                    w.albedo = w.mat.diffuse * glm::vec3(texel);
                    w.stage = Stage::Ready;
                    break;
                }
                case Stage::Ready:
                    break;
            }
        }
        if (w.stage == Stage::Ready && w.pending == 0) ready.push_back({job_id, lane});
    }

    // ---- results ---------------------------------------------------------------------------

    void takeResult(const rtl::PacketResult& r) {
        auto it = in_flight.find(r.id);
        if (it == in_flight.end() || it->second.packet.kind != r.kind ||
            it->second.packet.lane_mask != r.lane_mask)
            throw std::logic_error(std::string(u.name()) + ": result for unknown packet " +
                                   std::to_string(r.id));
        PacketRec rec = std::move(it->second);
        in_flight.erase(it);
        ++st.results;
        ++u.progress_;
        if (r.kind == rtl::RayKind::Shadow) {
            for (uint64_t m = r.lane_mask; m; m &= m - 1) {
                const int lane = __builtin_ctzll(m);
                Node& n = nodes[size_t(rec.node[size_t(lane)])];
                n.light_state[rec.light] =
                    (r.hit_mask >> lane) & 1u ? LightState::Occluded : LightState::Lit;
                if (--n.pending == 0) completeNode(rec.node[size_t(lane)]);
            }
            return;
        }
        const uint64_t hits = r.hit_mask & r.lane_mask;
        if (hits) {
            const uint32_t job_id = next_job_id++;
            Job& job = jobs[job_id];
            job.tree = rec.tree;
            job.hit_mask = hits;
            job.lanes_left = rtl::laneCount(hits);
            for (uint64_t m = hits; m; m &= m - 1) {
                const uint8_t lane = uint8_t(__builtin_ctzll(m));
                LaneWork& w = job.lanes[lane];
                w.node = rec.node[lane];
                w.hit = r.hits[lane];
                if (frame.two_level) {  // the instance record first: it locates the records
                    bool wait = false;
                    w.stage = Stage::Instance;
                    w.f_inst = need(job_id, job, kShadePort,
                                    instanceRecordAddr(frame, r.instance[lane]),
                                    kInstanceRecordBytes, lane, wait);
                    w.pending = wait ? 1 : 0;
                } else {
                    needRecords(job_id, job, lane, w.hit.prim);
                }
            }
        }
        for (uint64_t m = r.lane_mask & ~hits; m; m &= m - 1) {
            const int lane = __builtin_ctzll(m);
            finishNode(rec.node[size_t(lane)], missRadiance(frame.background));
        }
    }

    void takeRead(int port, const rtl::MemResponse& r) {
        auto it = piece_tags.find(r.tag);
        if (it == piece_tags.end() || r.write)
            throw std::logic_error(std::string(u.name()) + ": response with unknown tag " +
                                   std::to_string(r.tag));
        const Piece pc = it->second;
        piece_tags.erase(it);
        Fetch& f = fetches.at(pc.fetch);
        if (f.port != port || r.addr != pc.access.addr || r.size != pc.access.size)
            throw std::logic_error(std::string(u.name()) + ": response does not match its read");
        --outstanding[size_t(port)];
        ++u.progress_;
        std::memcpy(f.bytes.data() + pc.access.offset, r.data.data(), pc.access.size);
        if (--f.pieces_left > 0) return;
        f.complete = true;
        const uint32_t job_id = owner(pc.fetch);
        std::vector<uint8_t> waiters;
        waiters.swap(f.waiters);
        Job& job = jobs.at(job_id);
        for (uint8_t lane : waiters)
            if (--job.lanes[lane].pending == 0) advance(job_id, lane);
    }

    std::unordered_map<uint32_t, uint32_t> fetch_owner;  ///< fetch -> job
    LaneShade shaded;  ///< scratch of shade()
    uint32_t owner(uint32_t fetch) const { return fetch_owner.at(fetch); }

    void takeWriteAck(const rtl::MemResponse& r) {
        auto it = write_tags.find(r.tag);
        if (it == write_tags.end() || !r.write)
            throw std::logic_error(std::string(u.name()) +
                                   ": write acknowledgement with unknown "
                                   "tag " +
                                   std::to_string(r.tag));
        const WriteTag wt = it->second;
        write_tags.erase(it);
        ++u.progress_;
        Tree& t = trees.at(wt.tree);
        if (--t.row_acks_left[wt.row] > 0) return;
        st.pixels += t.row_width[wt.row];
        if (--t.rows_left > 0) return;
        u.tiles_.cycles[walk[t.walk]] = cycle - t.issue_cycle;
        if (u.record_tile_events_) u.tile_events_.push_back({frameIndex(t.walk), false});
        trees.erase(wt.tree);
        ++tiles_done;
    }

    // ---- shading ---------------------------------------------------------------------------

    /// Lane `lane` of job `job_id` leaves the shading pipeline: shade it as traceRadiance does.
    void shade(uint32_t job_id, uint8_t lane) {
        Job& job = jobs.at(job_id);
        LaneWork& w = job.lanes[lane];
        const int32_t ni = w.node;
        const size_t n_lights = frame.lights.size();
        const glm::vec3 d = nodes[size_t(ni)].ray.dir;
        const int depth = nodes[size_t(ni)].depth;
        shadeLane(frame, w.vert, w.sh, w.mat, w.albedo, w.hit, d, depth, shaded);
        uint32_t pending = 0;
        {
            Node& n = nodes[size_t(ni)];
            n.emission = shaded.emission;
            n.reflectivity = shaded.reflectivity;
            n.transmission = shaded.transmission;
            n.head = shaded.head;
            n.head_direct = shaded.head_direct;
            n.contrib = shaded.contrib;
            n.light_state = shaded.light_state;
            for (size_t l = 0; l < n.light_state.size(); ++l) {
                if (n.light_state[l] != LightState::Pending) continue;
                if (job.shadow.empty()) job.shadow.resize(n_lights);
                PacketRec& pk = job.shadow[l];
                pk.packet.rays[lane] = shaded.shadow[l];
                pk.packet.lane_mask |= uint64_t(1) << lane;
                pk.node[lane] = ni;
                ++pending;
            }
        }
        if (shaded.reflect) {
            spawn(job.reflection, lane, ni, 0, depth + 1, shaded.reflection);
            ++pending;
        }
        if (shaded.refract) {
            spawn(job.refraction, lane, ni, 1, depth + 1, shaded.refraction);
            ++pending;
        }
        ++st.lanes_shaded;
        ++u.progress_;
        nodes[size_t(ni)].pending = pending;
        if (pending == 0) completeNode(ni);
        if (--job.lanes_left == 0) finishJob(job_id);
    }

    void spawn(PacketRec& pk, uint8_t lane, int32_t parent, uint8_t slot, int depth, const Ray& r) {
        const uint32_t tree = nodes[size_t(parent)].tree;
        const int32_t ci = newNode();
        Node& c = nodes[size_t(ci)];
        c.parent = parent;
        c.slot = slot;
        c.lane = lane;
        c.tree = tree;
        c.depth = depth;
        c.ray = r;
        pk.packet.rays[lane] = r;
        pk.packet.lane_mask |= uint64_t(1) << lane;
        pk.node[lane] = ci;
    }

    /// Every hit lane of the job is shaded: its shadow, reflection and refraction packets go to
    /// the secondary queue (empty ones are not sent), in that order.
    void finishJob(uint32_t job_id) {
        Job& job = jobs.at(job_id);
        for (size_t l = 0; l < job.shadow.size(); ++l)
            queueSecondary(job.shadow[l], rtl::RayKind::Shadow, job.tree, uint32_t(l));
        queueSecondary(job.reflection, rtl::RayKind::Reflection, job.tree, 0);
        queueSecondary(job.refraction, rtl::RayKind::Refraction, job.tree, 0);
        for (const auto& [key, fid] : job.dedupe) {
            fetches.erase(fid);
            fetch_owner.erase(fid);
        }
        jobs.erase(job_id);
    }

    void queueSecondary(PacketRec& pk, rtl::RayKind kind, uint32_t tree, uint32_t light) {
        if (pk.packet.lane_mask == 0) return;
        pk.packet.kind = kind;
        pk.tree = tree;
        pk.light = light;
        secondary.push_back(std::move(pk));
    }

    // ---- primary generation ------------------------------------------------------------------

    void startPrimary() {
        const uint32_t t = walk[next_tile];
        const uint32_t tree_id = next_tree_id++;
        Tree& tr = trees[tree_id];
        tr.walk = uint32_t(next_tile);
        if (u.record_tile_events_) u.tile_events_.push_back({frameIndex(tr.walk), true});
        tr.x0 = int((t % tiles_x) * side);
        tr.y0 = int((t / tiles_x) * side);
        ++next_tile;
        gen = PacketRec{};
        gen.packet.kind = rtl::RayKind::Primary;
        gen.tree = tree_id;
        uint32_t rays = 0;
        for (uint32_t ly = 0; ly < side; ++ly) {
            const int y = tr.y0 + int(ly);
            if (y >= frame.camera.height) continue;
            const uint32_t width = std::min<uint32_t>(side, uint32_t(frame.camera.width - tr.x0));
            tr.row_width[ly] = width;
            tr.row_pixels_left[ly] = width;
            ++tr.rows_left;
            for (uint32_t lx = 0; lx < width; ++lx) {
                const uint8_t lane = uint8_t(ly * side + lx);
                const int32_t ni = newNode();
                Node& n = nodes[size_t(ni)];
                n.lane = lane;
                n.tree = tree_id;
                n.depth = 1;
                n.ray = primaryRay(basis, tr.x0 + int(lx), y);
                gen.packet.rays[lane] = n.ray;
                gen.packet.lane_mask |= uint64_t(1) << lane;
                gen.node[lane] = ni;
                ++rays;
            }
        }
        gen_held = true;
        gen_cycles_left = generationCycles(cfg, rays);
        st.max_trees_in_flight = std::max<uint64_t>(st.max_trees_in_flight, trees.size());
    }

    bool sendPacket(PacketRec& pk) {
        pk.packet.id = next_packet_id++;
        const auto kind = size_t(pk.packet.kind);
        ++st.packets[kind];
        st.rays[kind] += rtl::laneCount(pk.packet.lane_mask);
        if (pk.packet.kind == rtl::RayKind::Primary) trees.at(pk.tree).issue_cycle = cycle;
        u.packet_out->push(pk.packet);
        in_flight.emplace(pk.packet.id, std::move(pk));
        ++u.progress_;
        return true;
    }

    // ---- the cycle ---------------------------------------------------------------------------

    void tick() {
        ++st.cycles;
        acted = false;
        bool busy = false, out_blocked = false, req_blocked = false;

        // 1. Results, read data and write acknowledgements: all that is visible.
        while (u.result_in->canPop()) takeResult(u.result_in->pop());
        while (u.shade_resp_in->canPop()) takeRead(kShadePort, u.shade_resp_in->pop());
        while (u.tex_resp_in && u.tex_resp_in->canPop()) takeRead(kTexPort, u.tex_resp_in->pop());
        while (u.fb_resp_in->canPop()) takeWriteAck(u.fb_resp_in->pop());

        // 2. Lanes leaving the shading pipeline.
        while (!pipe.empty() && pipe.front().exit <= cycle) {
            acted = true;
            const InPipe x = pipe.front();
            pipe.pop_front();
            shade(x.job, x.lane);
        }
        // 3. Lanes with complete data enter it.
        for (uint32_t k = 0; k < lanesEnteringPerCycle(cfg) && !ready.empty(); ++k) {
            pipe.push_back({cycle + cfg.shade_latency, ready.front().first, ready.front().second});
            ready.pop_front();
            busy = true;
        }
        // 4. One read per port.
        for (int port = 0; port < 2; ++port) {
            auto& q = issue[size_t(port)];
            if (q.empty()) continue;
            rtl::Channel<rtl::MemRequest>* ch =
                port == kShadePort ? u.shade_req_out : u.tex_req_out;
            if (outstanding[size_t(port)] >= cfg.requests_in_flight) continue;
            if (!ch->canPush()) {
                req_blocked = true;
                continue;
            }
            const Piece pc = q.front();
            q.pop_front();
            rtl::MemRequest r;
            r.addr = pc.access.addr;
            r.size = pc.access.size;
            r.tag = next_tag++;
            piece_tags[r.tag] = pc;
            ch->push(r);
            ++outstanding[size_t(port)];
            if (port == kShadePort) {
                ++st.shading_requests;
                st.shading_bytes_requested += r.size;
            } else {
                ++st.texture_requests;
                st.texture_bytes_requested += r.size;
            }
        }
        // 5. Primary generation: start a packet when a tree slot is free, rays_per_cycle rays
        //    a cycle.
        if (!gen_held && next_tile < walk.size()) {
            if (trees.size() < cfg.packets_in_flight) {
                startPrimary();
                acted = true;
            } else {
                ++st.slots_full_cycles;
            }
        }
        if (gen_held && gen_cycles_left > 0) {
            --gen_cycles_left;
            busy = true;
        }
        // 6. One packet: secondary packets first.
        if (!secondary.empty()) {
            if (u.packet_out->canPush()) {
                sendPacket(secondary.front());
                secondary.pop_front();
                busy = true;
            } else {
                out_blocked = true;
            }
        } else if (gen_held && gen_cycles_left == 0) {
            if (u.packet_out->canPush()) {
                sendPacket(gen);
                gen_held = false;
                busy = true;
            } else {
                out_blocked = true;
            }
        }
        // 7. One framebuffer write.
        if (!writes.empty()) {
            if (u.fb_req_out->canPush()) {
                st.framebuffer_bytes += writes.front().size;
                u.fb_req_out->push(writes.front());
                writes.pop_front();
                busy = true;
            } else {
                out_blocked = true;
            }
        }

        if (req_blocked) ++st.request_full_cycles;
        const bool wait_memory =
            !issue[0].empty() || !issue[1].empty() || outstanding[0] + outstanding[1] > 0;
        if (busy) acted = true;
        if (busy)
            ++st.busy_cycles;
        else if (wait_memory)
            ++st.stall_memory_cycles;
        else if (out_blocked)
            ++st.stall_output_cycles;
        else
            ++st.idle_cycles;
        ++cycle;
    }
};

ShadingUnit::ShadingUnit(sc_core::sc_module_name name, const ShadingUnitConfig& cfg,
                         const ShadingFrame& frame)
    : sc_core::sc_module(name), clk("clk"), cfg_(cfg), frame_(frame) {
    cfg_.validate(std::string(basename()));
    if (frame_.pipelines < 1 || frame_.pipeline >= frame_.pipelines)
        throw rtl::ConfigError(std::string(basename()) + ": pipeline " +
                               std::to_string(frame_.pipeline) + " of " +
                               std::to_string(frame_.pipelines) + " is out of range");
    if (frame_.camera.width < 0 || frame_.camera.height < 0)
        throw rtl::ConfigError(std::string(basename()) + ": negative image size");
    if (frame_.max_depth < 1) frame_.max_depth = 1;
    impl_ = new Impl(*this);
    rtl::perCycleActivity(*this, stats_);
    perCycle(&impl_->cycle);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

ShadingUnit::~ShadingUnit() {
    delete impl_;
}

void ShadingUnit::bind(
    rtl::Channel<rtl::RayPacket>& packets, rtl::Channel<rtl::PacketResult>& results,
    rtl::Channel<rtl::MemRequest>& shade_req, rtl::Channel<rtl::MemResponse>& shade_resp,
    rtl::Channel<rtl::MemRequest>* tex_req, rtl::Channel<rtl::MemResponse>* tex_resp,
    rtl::Channel<rtl::MemRequest>& fb_req, rtl::Channel<rtl::MemResponse>& fb_resp) {
    packet_out = &packets;
    result_in = &results;
    shade_req_out = &shade_req;
    shade_resp_in = &shade_resp;
    tex_req_out = tex_req;
    tex_resp_in = tex_resp;
    fb_req_out = &fb_req;
    fb_resp_in = &fb_resp;
}

void ShadingUnit::tick() {
    if (!packet_out || !result_in || !shade_req_out || !shade_resp_in || !fb_req_out ||
        !fb_resp_in || (frame_.textures && (!tex_req_out || !tex_resp_in)))
        throw std::logic_error(std::string(name()) + ": channels not bound");
    impl_->tick();
}

uint64_t ShadingUnit::quietCycles() const {
    // Results, reads and acknowledgements taken and packets, reads and writes sent are channel
    // operations; lanes leaving or entering the shading pipeline, a primary packet started or
    // generated are the other changes. The one condition on the cycle number is the oldest
    // lane's exit from the shading pipeline (shaded once exit <= cycle).
    const Impl& m = *impl_;
    if (m.acted) return 0;
    rtl::NextFlip flip(m.cycle);
    if (!m.pipe.empty()) flip.at(m.pipe.front().exit);
    return flip.quietCycles();
}

bool ShadingUnit::done() const {
    return impl_->next_tile == impl_->walk.size() && !impl_->gen_held && impl_->trees.empty();
}

uint64_t ShadingUnit::tilesTotal() const {
    return impl_->walk.size();
}

uint64_t ShadingUnit::tilesDone() const {
    return impl_->tiles_done;
}

std::string ShadingUnit::describe() const {
    const Impl& m = *impl_;
    std::ostringstream os;
    os << name() << ": tiles " << m.tiles_done << "/" << m.walk.size() << " done, " << m.next_tile
       << " started; trees " << m.trees.size() << ", nodes " << m.live_nodes
       << ", packets in flight " << m.in_flight.size() << ", secondary queued "
       << m.secondary.size() << ", generator " << (m.gen_held ? "holds a packet" : "empty")
       << "; jobs " << m.jobs.size() << ", lanes ready " << m.ready.size() << ", in pipeline "
       << m.pipe.size() << "; reads queued " << m.issue[0].size() << "+" << m.issue[1].size()
       << ", outstanding " << m.outstanding[0] << "+" << m.outstanding[1] << "; writes queued "
       << m.writes.size() << ", unacknowledged " << m.write_tags.size();
    return os.str();
}

void ShadingUnit::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    registerShadingUnitStats(reg, prefix, stats_);
}

}  // namespace rtsim::rgs
