// The tlm fidelity mode: the event loop and the units as transaction targets (contract in
// fidelity_tlm.h).
#include "sim/fidelity/tlm/tlm_model.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <unordered_map>

#include "datapath/triangle_record.h"
#include "memory/cache_model.h"
#include "memory/dram_address_map.h"
#include "shading_unit/shading_timing.h"
#include "shading_unit/tile_walk.h"
#include "sim/fidelity/tlm/event_queue.h"
#include "traversal_unit/traversal_timing.h"
#include "rtl_model/occupancy.h"

namespace rtsim::tlm {

namespace {

using fidelity::CacheAccess;
using fidelity::PacketWork;
using fidelity::StepKind;
using fidelity::WorkGroup;

/// A request crosses one registered channel between two units: seen the cycle after it is
/// pushed (cycles).
constexpr double kChannel = 1.0;

/// The memory interface and the DRAM behind it: a request arbiter per DRAM channel grants one
/// request per chip cycle into the clock-crossing FIFO, which the DRAM sees at its first edge
/// strictly after; the response crosses back the same way (seen at the first chip edge after
/// the DRAM pushed it) and goes to the cache over its response channel.
class MemorySide {
public:
    explicit MemorySide(const ChipConfig& cfg)
        : dram_(cfg.dram, cfg.clock_mhz), map_(cfg.dram), arbiters_(cfg.dram.channels) {}

    /// A request pushed by a cache at `t`: the chip time its response is back at the cache;
    /// `waited` (if given): the cycles it waited for an entry of the DRAM's queue.
    double access(uint64_t addr, uint32_t size, bool write, double t, double* waited = nullptr) {
        const double granted = arbiters_[map_.channelOf(addr)].reserve(t + kChannel, 1);
        const double done = dram_.access(addr, size, write, granted, waited);
        return std::floor(done) + 1 + kChannel;
    }
    void forget(double t) {
        for (Calendar& c : arbiters_) c.forget(t);
        dram_.forget(t);
    }
    const mem::DramTlm& dram() const { return dram_; }

private:
    mem::DramTlm dram_;
    mem::DramAddressMap map_;
    std::vector<Calendar> arbiters_;
};

/// One cache instance as a transaction target: its ports, MSHRs and the trace-driven model
/// deciding hits.
struct CacheTarget {
    mem::CacheModel* model = nullptr;
    Pool ports;
    Slots mshrs;
    double hit_latency = 1;
    uint32_t line = 64;
    uint32_t targets = 4;  ///< requests one MSHR holds, the primary miss included
    /// Lines being filled: when the fill arrives and the requests waiting for it.
    std::unordered_map<uint64_t, std::pair<double, uint32_t>> filling;

    /// The cache accepts requests in order: one that cannot be taken at `t` stalls its input
    /// until `until`, so every port is held over the span.
    void stallInput(double t, double until) {
        ports.occupyAll(t, until);
    }

    /// When a read of `addr` arriving at `t` can be taken: t, or, if it would miss while every
    /// MSHR is held, when one is free (the requester waits and asks again then, so that its
    /// miss reaches the DRAM at its own time rather than being booked ahead of the events).
    double acceptable(uint64_t addr, double t) {
        const double free = mshrs.earliestFree();
        if (free <= t || model->holds(addr)) return t;  // the lookup only when MSHRs are full
        stallInput(t, free);  // in order: the requests behind it wait too
        return free;
    }

    /// A read arriving at `t`: when its data is at the cache's response side.
    double read(uint64_t addr, double t, MemorySide& mem) {
        const double a = ports.reserve(t, 1);
        const mem::CacheModel::TimedRead r = model->timedRead(addr, a, 0.0);
        switch (r.outcome) {
        case mem::CacheModel::Outcome::Hit:
            return a + hit_latency;
        case mem::CacheModel::Outcome::Merged: {
            // A secondary miss joins the fill's MSHR if it has a target free; else the input
            // stalls until the fill (the request is then a hit).
            auto it = filling.find(addr & ~uint64_t(line - 1));
            if (it != filling.end() && it->second.first == r.ready) {
                if (it->second.second >= targets)
                    stallInput(a + 1, r.ready);
                else
                    ++it->second.second;
            }
            return std::max(a, r.ready) + hit_latency;
        }
        case mem::CacheModel::Outcome::Miss:
            break;
        }
        const double m = mshrs.acquire(a);
        const uint64_t base = addr & ~uint64_t(line - 1);
        const double fill = mem.access(base, line, false, m + 1);
        mshrs.release(fill);
        model->setFillArrival(addr, fill);
        filling[base] = {fill, 1};
        return fill + hit_latency;
    }

    /// Forget the fills that arrived before t.
    void forget(double t) {
        ports.forget(t);
        for (auto it = filling.begin(); it != filling.end();)
            it = it->second.first < t ? filling.erase(it) : std::next(it);
    }
};

/// A packet in the model: its work and where it stands.
struct Packet {
    PacketWork work;
    size_t group = 0;        ///< next group to run
    uint32_t tree = 0;       ///< its ray tree (index into Pipe::trees)
    std::vector<Packet*> children;  ///< packets its shading spawns
    // The leaf in progress (its List group at `group`, Triangles after it).
    std::vector<size_t> job_access;  ///< per job: its first record access (+ one past the last)
    uint32_t jobs_emitted = 0;       ///< jobs the LU has emitted
    uint32_t jobs_left = 0;          ///< jobs whose result is not yet computed
    double emitted = 0;              ///< when the last job was emitted
    double last_result = 0;          ///< when the latest result is visible to the TU
    // Shading in progress (its groups from `group` on).
    size_t access = 0;       ///< next record read
    double stage_end = 0;    ///< when the reads so far are back
};

/// A ray tree in flight: its packets not yet done, the tile's writes.
struct Tree {
    uint32_t index = 0;  ///< its tile's position in the frame's walk
    uint32_t outstanding = 0;
    std::vector<rtl::LineAccess> writes;
    size_t writes_left = 0;  ///< writes not yet sent
    double acked = 0;        ///< when the writes so far are acknowledged
};

/// Per pipeline: the units' resources and the RGS's queues.
struct Pipe {
    uint32_t free_threads = 0;
    Pool step{1};       ///< TU step datapath: one start per cycle
    Slots lu_entries;   ///< LU leaf requests in flight
    Pool emit;          ///< LU job emission: ids_per_cycle per cycle
    Slots iu_entries;   ///< IU jobs in flight
    /// Leaves waiting for an LU entry, and emitted jobs waiting for an IU entry (their leaf's
    /// emission stalls meanwhile), oldest first: their entries are released only at later
    /// events.
    struct Waiter {
        Packet* packet;
        uint32_t job;
        double t;  ///< when it arrived
    };
    std::deque<Waiter> lu_waiting, iu_waiting;
    Pool iu_issue{1};   ///< IU lane-test issue
    Pool send{1};       ///< RGS -> TU packet channel: one per cycle
    Pool shade{1};      ///< RGS shading pipeline entry
    Pool ports[2] = {Pool(1), Pool(1)};  ///< RGS shading / texture read ports
    Slots outstanding[2];                ///< RGS reads in flight per port
    Pool fb{1};         ///< RGS framebuffer writes: one per cycle
    /// Framebuffer writes waiting for the RGS's write port, oldest first: (tree, write). While
    /// it is not empty an FbWrite event is scheduled for its head.
    std::deque<std::pair<uint32_t, uint32_t>> fb_pending;
    double generator_busy = 0;  ///< cycles the primary generator worked
    double thread_busy = 0;     ///< cycles threads held packets, summed
    uint32_t trees_in_flight = 0;
    bool generating = false;    ///< the generator is working on or holding a packet
    bool tiles_left = true;
    Packet* held = nullptr;     ///< a generated primary packet waiting for a thread
    std::deque<Packet*> secondary;  ///< ready secondary packets, oldest first
    std::vector<Tree> trees;
    std::vector<uint32_t> free_trees;
};

enum class EventKind : uint8_t {
    Step,        ///< a thread's next traversal request (node or leaf)
    LeafList,    ///< a leaf holds an LU entry: its list lines are read
    LeafEmit,    ///< the LU emits a leaf's next job
    JobFetch,    ///< a job holds an IU entry: its triangle record is read, then it issues
    ShadeStep,   ///< the RGS's next record read (or the shading pipeline) for a result
    Generated,   ///< a primary packet is generated (waits for a thread)
    ThreadFree,  ///< a TU thread is free
    PacketDone,  ///< a packet is shaded: its spawned packets are ready
    FbWrite,     ///< the RGS's next framebuffer write is pushed
    TreeDone,    ///< a ray tree's last framebuffer write is acknowledged
};

struct Event {
    double t;
    uint64_t order;  ///< ties: first scheduled first
    uint32_t pipe;
    EventKind kind;
    Packet* packet;
    uint32_t tree;  ///< TreeDone: the tree; JobFetch: the job
};

class Engine {
public:
    Engine(const ChipConfig& cfg, const std::vector<CacheKind>& kinds, fidelity::PacketModel& m,
           const TlmOptions& options)
        : cfg_(cfg), kinds_(kinds), model_(m), options_(options), mem_(cfg) {
        const uint32_t n = model_.pipelines();
        shared_ = cfg.cache_sharing == CacheSharing::Shared;
        caches_ = analytic::makeCacheModels(cfg, kinds, n);
        for (CacheKind k : kinds) {
            auto& models = caches_[int(k)];
            for (uint32_t i = 0; i < models.size(); ++i) {
                const mem::CacheConfig& c = cfg.cache(k);
                CacheTarget t;
                t.model = &models[i];
                t.ports = Pool(c.ports);
                t.mshrs = Slots(std::max<uint32_t>(1, c.mshrs));
                t.hit_latency = c.hit_latency;
                t.line = c.line_bytes;
                t.targets = c.mshrs == 0 ? 1 : c.mshr_targets;
                targets_[int(k)].push_back(std::move(t));
            }
        }
        pipes_.resize(n);
        for (Pipe& p : pipes_) {
            p.free_threads = std::max<uint32_t>(1, cfg.traversal.threads);
            p.lu_entries = Slots(cfg.list.requests_in_flight);
            p.emit = Pool(tu::jobsPerCycle(cfg.list));
            p.iu_entries = Slots(cfg.intersection.jobs_in_flight);
            p.outstanding[0] = Slots(cfg.shading.requests_in_flight);
            p.outstanding[1] = Slots(cfg.shading.requests_in_flight);
        }
    }

    TlmTotals run() {
        TlmTotals out;
        analytic::AnalyticTotals& t = out.totals;
        totals_ = &t;
        const uint32_t n = uint32_t(pipes_.size());
        t.pipelines.assign(n, fidelity::WorkCounters{});
        t.packets.assign(n, 0);
        t.latency.assign(n, analytic::AnalyticTotals::Latency{});
        t.dram_latency_cycles = analytic::dramReadLatencyCycles(cfg_);
        if (options_.tile_shares)
            shares_ = std::make_unique<traces::TileShares>(options_.tile_shares, n,
                                                           2 + 2 * kinds_.size());
        for (uint32_t p = 0; p < n; ++p) generate(p, 0.0);
        uint64_t events = 0;
        while (!queue_.empty()) {
            const Event e = queue_.top();
            queue_.pop();
            now_ = e.t;
            if ((++events & 4095) == 0) forget(now_);
            handle(e);
        }
        out.final_snapshot = snapshot(end_);
        out.shares = std::move(shares_);
        analytic::collectTotals(t, cfg_, kinds_, caches_);
        out.cycles = end_;
        t.frame.frame_cycles = uint64_t(std::ceil(end_));
        out.events = events;
        out.dram = mem_.dram().stats();
        occupancy(out);
        return out;
    }

private:
    const ChipConfig& cfg_;
    const std::vector<CacheKind>& kinds_;
    fidelity::PacketModel& model_;
    const TlmOptions& options_;
    MemorySide mem_;
    std::unique_ptr<traces::TileShares> shares_;  ///< TlmOptions::tile_shares
    size_t next_warm_ = 0;                        ///< next of TlmOptions::warming
    uint64_t fb_bytes_sent_ = 0;            ///< framebuffer bytes written so far
    bool shared_ = false;
    analytic::CacheModels caches_;
    std::array<std::vector<CacheTarget>, kCacheKinds> targets_;
    std::vector<Pipe> pipes_;
    std::vector<std::unique_ptr<Packet>> store_;
    std::vector<Packet*> free_packets_;
    EventQueue<Event> queue_;  ///< in (t, order) order
    uint64_t order_ = 0;
    double now_ = 0, end_ = 0;
    analytic::AnalyticTotals* totals_ = nullptr;  ///< where finished packets' counters go

    void schedule(double t, uint32_t p, EventKind k, Packet* pk = nullptr, uint32_t tree = 0) {
        queue_.push({t, order_++, p, k, pk, tree});
    }

    CacheTarget& cache(CacheKind k, uint32_t p) { return targets_[int(k)][shared_ ? 0 : p]; }

    /// When the reads w.accesses[first, last) of pipeline p's units, arriving at `t`, can all
    /// be taken (CacheTarget::acceptable): t unless some miss must wait for an MSHR.
    double acceptable(uint32_t p, const PacketWork& w, size_t first, size_t last, double t) {
        double at = t;
        for (size_t a = first; a < last; ++a)
            at = std::max(at, cache(w.accesses[a].kind, p).acceptable(w.accesses[a].addr, t));
        return at;
    }
    /// Read w.accesses[first, last) of pipeline p's units, sent at `t` (each arrives the next
    /// cycle); `data` = when the last answer is visible (at least t). If some miss must wait
    /// for an MSHR, nothing is read: the event `retry` (for `pk`, `job`) is scheduled for when
    /// the reads can go, and false is returned.
    bool readAll(uint32_t p, Packet* pk, size_t first, size_t last, double t, EventKind retry,
                 uint32_t job, double& data) {
        const PacketWork& w = pk->work;
        const double at = acceptable(p, w, first, last, t + kChannel);
        if (at > t + kChannel) {
            schedule(at - kChannel, p, retry, pk, job);
            return false;
        }
        data = t;
        for (size_t a = first; a < last; ++a)
            data = std::max(data, cache(w.accesses[a].kind, p).read(w.accesses[a].addr,
                                                                   t + kChannel, mem_));
        return true;
    }
    /// One past the last access of group `g` from `first`.
    static size_t groupEnd(const PacketWork& w, size_t first, uint32_t g) {
        while (first < w.accesses.size() && w.accesses[first].group == g) ++first;
        return first;
    }

    Packet* newPacket() {
        if (!free_packets_.empty()) {
            Packet* pk = free_packets_.back();
            free_packets_.pop_back();
            return pk;
        }
        store_.push_back(std::make_unique<Packet>());
        return store_.back().get();
    }

    /// The counters at chip time t (TlmTotals::final_snapshot, TileShares' counters).
    traces::SeriesSnapshot snapshot(double t) const {
        traces::SeriesSnapshot s;
        s.cycle = uint64_t(std::ceil(t));
        s.unit_busy.assign(4, 0);  // not tracked by the tlm model
        for (CacheKind k : kinds_) {
            uint64_t reads = 0, hits = 0;
            for (const mem::CacheModel& c : caches_[int(k)]) {
                reads += c.stats().accesses;
                hits += c.stats().hits;
                s.dram_bytes_read += c.stats().bytes_read_below;
            }
            s.cache_reads.push_back(reads);
            s.cache_hits.push_back(hits);
        }
        s.dram_bytes_written = fb_bytes_sent_;
        for (const fidelity::WorkCounters& w : totals_->pipelines) {
            for (int k = 0; k < rtl::kRayKinds; ++k) {
                s.rays_issued += w.rgs.rays[size_t(k)];
                s.packets_issued += w.rgs.packets[size_t(k)];
            }
            s.pixels += w.rgs.pixels;
        }
        s.packets_finished = s.packets_issued;
        return s;
    }

    void forget(double t) {
        mem_.forget(t);
        for (auto& ts : targets_)
            for (CacheTarget& c : ts) c.forget(t);
        for (Pipe& p : pipes_) {
            p.step.forget(t);
            p.emit.forget(t);
            p.iu_issue.forget(t);
            p.send.forget(t);
            p.shade.forget(t);
            p.ports[0].forget(t);
            p.ports[1].forget(t);
            p.fb.forget(t);
        }
    }

    /// Start the next primary packet's generation on pipeline `p` if a tree slot and the
    /// generator are free: the whole ray tree is walked now (its work is known up front).
    void generate(uint32_t p, double t) {
        Pipe& pl = pipes_[p];
        if (pl.generating || !pl.tiles_left ||
            pl.trees_in_flight >= cfg_.shading.packets_in_flight)
            return;
        Packet* root = newPacket();
        if (!model_.next(p, root->work)) {
            free_packets_.push_back(root);
            pl.tiles_left = false;
            return;
        }
        uint32_t id;
        if (!pl.free_trees.empty()) {
            id = pl.free_trees.back();
            pl.free_trees.pop_back();
        } else {
            id = uint32_t(pl.trees.size());
            pl.trees.emplace_back();
        }
        Tree& tr = pl.trees[id];
        tr.writes = root->work.framebuffer_writes;
        tr.outstanding = 1;
        root->tree = id;
        root->group = 0;
        root->children.clear();
        // The tree's secondary packets, in the order the model spawns them.
        std::unordered_map<uint64_t, Packet*> by_seq{{root->work.seq, root}};
        while (model_.queuedSecondary(p) > 0) {
            Packet* s = newPacket();
            model_.next(p, s->work);
            s->tree = id;
            s->group = 0;
            s->children.clear();
            by_seq.at(s->work.parent)->children.push_back(s);
            by_seq.emplace(s->work.seq, s);
            ++tr.outstanding;
        }
        tr.index = uint32_t(root->work.tree) * uint32_t(pipes_.size()) + p;
        if (shares_) shares_->start(tr.index, p, t, traces::shareCounters(snapshot(t)));
        const CacheWarming& warming = options_.warming;
        while (next_warm_ < warming.size() && warming[next_warm_].start_index <= tr.index) {
            for (const WarmAccess& a : warming[next_warm_].accesses)
                caches_[int(a.kind)].at(shared_ ? 0 : a.pipeline).warm(a.addr);
            ++next_warm_;
        }
        ++pl.trees_in_flight;
        pl.generating = true;
        const uint32_t rays = rtl::laneCount(root->work.lane_mask);
        const double cycles = std::max<uint32_t>(1, rgs::generationCycles(cfg_.shading, rays));
        pl.generator_busy += cycles;
        schedule(t + cycles, p, EventKind::Generated, root);
    }

    /// Hand ready packets to free TU threads (secondary packets first), one per cycle.
    void dispatch(uint32_t p, double t) {
        Pipe& pl = pipes_[p];
        while (pl.free_threads > 0) {
            Packet* pk = nullptr;
            if (!pl.secondary.empty()) {
                pk = pl.secondary.front();
                pl.secondary.pop_front();
            } else if (pl.held) {
                pk = pl.held;
                pl.held = nullptr;
                pl.generating = false;
                generate(p, t);
            } else {
                break;
            }
            --pl.free_threads;
            // Pushed this cycle, taken by the TU the next, which sends its first request then.
            const double taken = pl.send.reserve(t, 1) + kChannel;
            pl.thread_busy -= taken;  // plus the traversal's end, added when it ends
            schedule(taken, p, EventKind::Step, pk);
        }
    }

    /// The leaf's list lines, read once it holds an LU entry (at `t`); the jobs are emitted
    /// from the cycle after the last line is back.
    void leafList(uint32_t p, Packet* pk, double t) {
        const PacketWork& w = pk->work;
        const uint32_t g = uint32_t(pk->group);
        const WorkGroup& tris = w.groups.at(g + 1);
        size_t a = firstAccess(w, g);
        const size_t end = groupEnd(w, a, g);
        double lines = t;
        if (!readAll(p, pk, a, end, t, EventKind::LeafList, 0, lines)) return;
        a = end;
        // Each job's record accesses: consecutive pieces of one record.
        pk->job_access.clear();
        for (uint32_t j = 0; j < tris.jobs; ++j) {
            pk->job_access.push_back(a);
            uint32_t bytes = 0;
            while (bytes < kTriangleRecordBytes && a < w.accesses.size() &&
                   w.accesses[a].group == g + 1)
                bytes += w.accesses[a++].size;
        }
        pk->job_access.push_back(a);
        pk->jobs_emitted = 0;
        pk->jobs_left = tris.jobs;
        pk->emitted = lines + w.groups[g].fixed;  // the first job leaves the cycle after
        pk->last_result = lines;
        schedule(lines + w.groups[g].fixed, p, EventKind::LeafEmit, pk);
    }

    /// The LU emits the leaf's next job (ids_per_cycle per cycle over the leaves it holds).
    void leafEmit(uint32_t p, Packet* pk, double t) {
        Pipe& pl = pipes_[p];
        const double e = pl.emit.reserve(std::max(t, pk->emitted), 1);
        pk->emitted = e;
        const uint32_t j = pk->jobs_emitted++;
        if (!pl.iu_entries.available()) {
            pl.iu_waiting.push_back({pk, j, e + kChannel});  // the IU is full: the LU stalls
            return;
        }
        schedule(pl.iu_entries.acquire(e + kChannel), p, EventKind::JobFetch, pk, j);
        nextEmission(p, pk, e);
    }

    /// After a job of `pk` left the LU at `e`: its next job, or the LU entry is free.
    void nextEmission(uint32_t p, Packet* pk, double e) {
        Pipe& pl = pipes_[p];
        if (pk->jobs_emitted < pk->job_access.size() - 1) {
            schedule(e, p, EventKind::LeafEmit, pk);  // the emission pool spaces them
            return;
        }
        if (pl.lu_waiting.empty()) {
            pl.lu_entries.release(e + 1);
            return;
        }
        const Pipe::Waiter w = pl.lu_waiting.front();
        pl.lu_waiting.pop_front();
        schedule(std::max(e + 1, w.t), p, EventKind::LeafList, w.packet);
    }

    /// An IU entry is free from `end`: to the oldest waiting job, whose leaf emits again.
    void releaseIuEntry(uint32_t p, double end) {
        Pipe& pl = pipes_[p];
        if (pl.iu_waiting.empty()) {
            pl.iu_entries.release(end);
            return;
        }
        const Pipe::Waiter w = pl.iu_waiting.front();
        pl.iu_waiting.pop_front();
        const double taken = std::max(end, w.t);
        schedule(taken, p, EventKind::JobFetch, w.packet, w.job);
        nextEmission(p, w.packet, taken - kChannel);
    }

    /// A job in the IU from `t`: its record read, its issue beats, its result.
    void jobFetch(uint32_t p, Packet* pk, uint32_t j, double t) {
        Pipe& pl = pipes_[p];
        const PacketWork& w = pk->work;
        const WorkGroup& tris = w.groups.at(pk->group + 1);
        double data = t;
        if (!readAll(p, pk, pk->job_access[j], pk->job_access[j + 1], t, EventKind::JobFetch, j,
                     data))
            return;
        const double issue = pl.iu_issue.reserve(data, tris.beats);
        releaseIuEntry(p, issue + tris.beats);
        // Visible on the result channel `latency` after the job's last issue cycle.
        pk->last_result = std::max(pk->last_result, issue + tris.beats - 1 + tris.fixed);
        if (--pk->jobs_left == 0) {
            // The TU pops the next cell the cycle after the last result.
            pk->group += 2;
            continueTraversal(p, pk, pk->last_result + 1);
        }
    }

    /// One traversal step of `pk` at `t` (a node, or a leaf with its jobs); schedules the
    /// next, or at the end of the traversal frees the thread and shades the packet.
    void step(uint32_t p, Packet* pk, double t) {
        Pipe& pl = pipes_[p];
        PacketWork& w = pk->work;
        size_t a = firstAccess(w, uint32_t(pk->group));
        const WorkGroup& g = w.groups[pk->group];
        const uint32_t gi = uint32_t(pk->group);
        double end = t;
        switch (g.kind) {
        case StepKind::Node: {
            double data = t;
            if (!readAll(p, pk, a, groupEnd(w, a, gi), t, EventKind::Step, 0, data)) return;
            // The step starts the cycle the node is visible; its action (the next request)
            // comes step_latency - 1 cycles later.
            end = pl.step.reserve(data, 1) + tu::stepToAction(cfg_.traversal);
            ++pk->group;
            break;
        }
        case StepKind::List:
            // The leaf request reaches the LU next cycle and waits for an entry there.
            if (pl.lu_entries.available())
                schedule(pl.lu_entries.acquire(t + kChannel), p, EventKind::LeafList, pk);
            else
                pl.lu_waiting.push_back({pk, 0, t + kChannel});
            return;
        default:  // Start: no lane enters the tree
            end = t + g.fixed;
            ++pk->group;
            break;
        }
        continueTraversal(p, pk, end);
    }

    /// The thread of `pk` goes on at `t`: its next step, or, at the end of the traversal, the
    /// thread is free and the result goes to the RGS to be shaded.
    void continueTraversal(uint32_t p, Packet* pk, double t) {
        Pipe& pl = pipes_[p];
        PacketWork& w = pk->work;
        if (pk->group < w.groups.size() && w.groups[pk->group].traversal) {
            schedule(t, p, EventKind::Step, pk);
            return;
        }
        pl.thread_busy += t;
        schedule(t, p, EventKind::ThreadFree);
        totals_->pipelines[p] += w.counters;
        ++totals_->packets[p];
        pk->access = firstAccess(w, uint32_t(pk->group));
        pk->stage_end = t + kChannel;
        schedule(t + kChannel, p, EventKind::ShadeStep, pk);
    }

    static size_t firstAccess(const PacketWork& w, uint32_t group) {
        auto it = std::lower_bound(w.accesses.begin(), w.accesses.end(), group,
                                   [](const CacheAccess& x, uint32_t g) { return x.group < g; });
        return size_t(it - w.accesses.begin());
    }

    /// The RGS's work on a packet's result at `t`, one event per record read so that every
    /// read reaches its cache (and the DRAM) in time order: the reads stage by stage, then the
    /// shading pipeline; at the end its spawned packets are ready (PacketDone).
    void shadeStep(uint32_t p, Packet* pk, double t) {
        Pipe& pl = pipes_[p];
        const PacketWork& w = pk->work;
        while (pk->group < w.groups.size()) {
            const WorkGroup& g = w.groups[pk->group];
            if (g.kind == StepKind::Shade) {
                const double done = pl.shade.reserve(std::max(t, pk->stage_end), g.busy) +
                                    g.busy + g.fixed;
                ++pk->group;
                schedule(done, p, EventKind::PacketDone, pk);
                return;
            }
            if (g.kind != StepKind::Fetch) {
                ++pk->group;
                continue;
            }
            if (pk->access >= w.accesses.size() || w.accesses[pk->access].group != pk->group) {
                // The stage is complete when its last read is back: the next one's reads go
                // then, at their own event.
                ++pk->group;
                if (pk->stage_end > t) {
                    schedule(pk->stage_end, p, EventKind::ShadeStep, pk);
                    return;
                }
                continue;
            }
            const CacheAccess& x = w.accesses[pk->access];
            const int port = x.kind == CacheKind::Texture ? 1 : 0;
            const double free = pl.outstanding[port].earliestFree();
            if (free > t) {  // requests_in_flight reads outstanding: wait for one back
                schedule(free, p, EventKind::ShadeStep, pk);
                return;
            }
            const double at = cache(x.kind, p).acceptable(x.addr, t + kChannel);
            if (at > t + kChannel) {  // its miss waits for an MSHR: ask again then
                schedule(at - kChannel, p, EventKind::ShadeStep, pk);
                return;
            }
            pl.outstanding[port].acquire(t);
            const double sent = pl.ports[port].reserve(t, 1);
            const double back = cache(x.kind, p).read(x.addr, sent + kChannel, mem_);
            pl.outstanding[port].release(back);
            pk->stage_end = std::max(pk->stage_end, back);
            ++pk->access;
            if (sent > t) {  // the port is taken this cycle: the next read goes later
                schedule(sent, p, EventKind::ShadeStep, pk);
                return;
            }
        }
        schedule(t, p, EventKind::PacketDone, pk);  // nothing to shade (shadow, no hit)
    }

    void handle(const Event& e) {
        Pipe& pl = pipes_[e.pipe];
        switch (e.kind) {
        case EventKind::Step:
            step(e.pipe, e.packet, e.t);
            break;
        case EventKind::LeafList:
            leafList(e.pipe, e.packet, e.t);
            break;
        case EventKind::LeafEmit:
            leafEmit(e.pipe, e.packet, e.t);
            break;
        case EventKind::JobFetch:
            jobFetch(e.pipe, e.packet, e.tree, e.t);
            break;
        case EventKind::ShadeStep:
            shadeStep(e.pipe, e.packet, e.t);
            break;
        case EventKind::Generated:
            pl.held = e.packet;
            dispatch(e.pipe, e.t);
            break;
        case EventKind::ThreadFree:
            ++pl.free_threads;
            dispatch(e.pipe, e.t);
            break;
        case EventKind::PacketDone: {
            Packet* pk = e.packet;
            for (Packet* c : pk->children) pl.secondary.push_back(c);
            Tree& tr = pl.trees[pk->tree];
            const uint32_t tree = pk->tree;
            free_packets_.push_back(pk);
            if (--tr.outstanding == 0) {
                // The tile's rows to the framebuffer: queued on the RGS's write port, which
                // pushes one per cycle while the memory takes them (FbWrite).
                tr.writes_left = tr.writes.size();
                tr.acked = e.t;
                if (tr.writes.empty())
                    schedule(e.t, e.pipe, EventKind::TreeDone, nullptr, tree);
                else if (pl.fb_pending.empty())  // the port was idle
                    schedule(pl.fb.earliest(e.t, 1), e.pipe, EventKind::FbWrite);
                for (size_t i = 0; i < tr.writes.size(); ++i)
                    pl.fb_pending.emplace_back(tree, uint32_t(i));
            }
            dispatch(e.pipe, e.t);
            break;
        }
        case EventKind::FbWrite:
            sendWrite(e.pipe, e.t);
            break;
        case EventKind::TreeDone:
            end_ = std::max(end_, e.t);
            if (shares_)
                shares_->finish(pl.trees[e.tree].index, e.t, traces::shareCounters(snapshot(e.t)));
            --pl.trees_in_flight;
            pl.free_trees.push_back(e.tree);
            generate(e.pipe, e.t);
            break;
        }
    }

    /// Pipeline p pushes the write at the head of its port at `t`. The port is in order: its
    /// next write follows a cycle later, and as much later again as this one waited for an
    /// entry of the DRAM's queue (a full queue holds the writer), so that under a full queue
    /// the pipelines' rows reach the banks interleaved, as the chip's do.
    void sendWrite(uint32_t p, double t) {
        Pipe& pl = pipes_[p];
        const auto [tree, i] = pl.fb_pending.front();
        pl.fb_pending.pop_front();
        Tree& tr = pl.trees[tree];
        const rtl::LineAccess& x = tr.writes[i];
        const double sent = pl.fb.reserve(t, 1);
        fb_bytes_sent_ += x.size;
        double waited = 0;
        tr.acked = std::max(
            tr.acked, mem_.access(x.addr, x.size, true, sent + kChannel, &waited) + kChannel);
        if (--tr.writes_left == 0) schedule(tr.acked, p, EventKind::TreeDone, nullptr, tree);
        if (!pl.fb_pending.empty())
            schedule(pl.fb.earliest(sent + 1 + waited, 1), p, EventKind::FbWrite);
    }

    void occupancy(TlmTotals& out) const {
        for (size_t p = 0; p < pipes_.size(); ++p) {
            const Pipe& pl = pipes_[p];
            const std::string n = "pipeline" + std::to_string(p) + ".";
            out.occupancy.push_back({n + "rgs.generator", pl.generator_busy, 1});
            out.occupancy.push_back({n + "rgs.shading_pipeline", pl.shade.busy(), 1});
            out.occupancy.push_back({n + "rgs.shading_port", pl.ports[0].busy(), 1});
            out.occupancy.push_back({n + "rgs.texture_port", pl.ports[1].busy(), 1});
            out.occupancy.push_back({n + "rgs.framebuffer_port", pl.fb.busy(), 1});
            out.occupancy.push_back({n + "tu.threads", pl.thread_busy, cfg_.traversal.threads});
            out.occupancy.push_back({n + "tu.step_datapath", pl.step.busy(), 1});
            out.occupancy.push_back({n + "lu.emission", pl.emit.busy(), pl.emit.servers()});
            out.occupancy.push_back({n + "iu.issue", pl.iu_issue.busy(), 1});
        }
        for (CacheKind k : kinds_) {
            const auto& ts = targets_[int(k)];
            for (size_t i = 0; i < ts.size(); ++i)
                out.occupancy.push_back(
                    {(ts.size() > 1 ? "pipeline" + std::to_string(i) + "." : std::string()) +
                         "caches." + cacheKindName(k) + ".ports",
                     ts[i].ports.busy(), ts[i].ports.servers()});
        }
        const std::vector<double> bus = mem_.dram().busBusyChipCycles();
        for (size_t c = 0; c < bus.size(); ++c)
            out.occupancy.push_back({"dram.channel" + std::to_string(c) + ".bus", bus[c], 1});
    }
};

}  // namespace

TlmTotals runTlm(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                 fidelity::PacketModel& model, const TlmOptions& options) {
    Engine e(cfg, kinds, model, options);
    return e.run();
}

std::string busiestResource(const TlmTotals& t) {
    std::string best;
    double u = -1;
    for (const Occupancy& o : t.occupancy) {
        if (o.unit.find(".threads") != std::string::npos) continue;  // holding, not a server
        const double x = o.utilisation(t.cycles);
        if (x > u) {
            u = x;
            best = o.unit;
        }
    }
    return best;
}

}  // namespace rtsim::tlm
