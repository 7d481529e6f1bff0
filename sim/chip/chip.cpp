// The chip's netlist (see chip.h): building the modules and channels from the configuration,
// the frame controller (the scheduler's observer of the chip clock), running the frame and
// registering the statistics.
#include "sim/chip/chip.h"

#include <array>
#include <chrono>
#include <exception>
#include <sstream>

#include <systemc>

#include "intersection_unit/intersection_unit.h"
#include "memory/cache.h"
#include "memory/dram.h"
#include "memory/memory_backdoor.h"
#include "memory/memory_interface.h"
#include "rtl_model/arbiter.h"
#include "rtl_model/channel.h"
#include "rtl_model/clock.h"
#include "rtl_model/ray_buffer.h"
#include "rtl_model/scheduler.h"
#include "rtl_model/stats.h"
#include "shading_unit/shading_unit.h"
#include "shading_unit/tile_walk.h"
#include "sim/config/chip_stats.h"
#include "sim/config/frame_totals.h"
#include "traces/mem_trace.h"
#include "traces/time_series.h"
#include "traces/vcd_trace.h"
#include "transformation_unit/transformation_unit.h"
#include "traversal_unit/list_unit.h"
#include "traversal_unit/traversal_unit.h"

namespace rtsim {

namespace {

using ReqChannel = rtl::Channel<rtl::MemRequest>;
using RespChannel = rtl::Channel<rtl::MemResponse>;

/// The unit-to-cache ports of one pipeline for one cache kind.
struct CachePort {
    std::unique_ptr<ReqChannel> req;
    std::unique_ptr<RespChannel> resp;
};

/// A cache with its downstream (memory interface side) channels.
struct CacheInstance {
    CacheKind kind = CacheKind::Node;
    int pipeline = -1;  ///< -1: shared by all pipelines
    std::unique_ptr<ReqChannel> req;    ///< upstream request (shared: the arbiter's output)
    std::unique_ptr<RespChannel> resp;  ///< upstream response (shared: the router's input)
    std::unique_ptr<ReqChannel> miss;
    std::unique_ptr<RespChannel> fill;
    std::unique_ptr<mem::Cache> cache;
    std::unique_ptr<rtl::ChannelArbiter<rtl::MemRequest>> arbiter;  ///< shared only
    std::unique_ptr<rtl::ChannelRouter<rtl::MemResponse>> router;   ///< shared only
};

struct Pipeline {
    std::unique_ptr<rtl::RayBuffer> rays;
    std::unique_ptr<rtl::Channel<rtl::RayPacket>> packets;
    std::unique_ptr<rtl::Channel<rtl::PacketResult>> results;
    std::unique_ptr<rtl::Channel<rtl::LeafRequest>> leaves;
    std::unique_ptr<rtl::Channel<rtl::IntersectionJob>> jobs;
    std::unique_ptr<rtl::Channel<rtl::IntersectionResult>> hits;
    CachePort port[kCacheKinds];
    std::unique_ptr<ReqChannel> fb_req;    ///< null in a replay
    std::unique_ptr<RespChannel> fb_resp;  ///< null in a replay
    std::unique_ptr<rgs::ShadingUnit> rgs;         ///< null in a replay
    std::unique_ptr<traces::RaySource> source;     ///< a replay's ray source, else null
    std::unique_ptr<tu::TraversalUnit> tu;
    std::unique_ptr<tu::ListUnit> lu;
    std::unique_ptr<iu::IntersectionUnit> iu;
    // Two-level scenes only (null otherwise): the transformation unit, its channels to the
    // TU, its port to the node cache (beside the TU's, through an arbiter) and, when shared,
    // the issue stage it claims from the IU.
    std::unique_ptr<xu::TransformationUnit> xu;
    std::unique_ptr<rtl::Channel<rtl::TransformJob>> transform_jobs;
    std::unique_ptr<rtl::Channel<rtl::TransformResult>> transform_results;
    CachePort xu_port;
    CachePort tu_node_port;  ///< the TU's node port, merged with the XU's into port[Node]
    std::unique_ptr<rtl::ChannelArbiter<rtl::MemRequest>> node_merge;   ///< TU, XU -> port[Node]
    std::unique_ptr<rtl::ChannelRouter<rtl::MemResponse>> node_split;   ///< by the XU's tag base
    std::unique_ptr<rtl::SharedIssue> shared_issue;
};

/// Calls f on the unit that feeds pipeline `pl`'s traversal unit: its shading unit, or in a
/// replay its ray source (both have stats() with packets, rays and results, done(),
/// progress(), describe(), name() and registerStats()).
template <class F>
decltype(auto) withFront(const Pipeline& pl, F&& f) {
    return pl.rgs ? f(*pl.rgs) : f(*pl.source);
}

/// The activity counters of the unit that feeds pipeline `pl`.
const rtl::UnitActivity& frontActivity(const Pipeline& pl) {
    return withFront(pl, [](const auto& u) -> const rtl::UnitActivity& { return u.stats(); });
}

/// Chip-wide sums of per-pipeline counters (filled after the run).
struct UnitTotals {
    rtl::UnitActivity rgs, tu, lu, iu, xu;
};

/// The unit whose requests a cache of kind `k` serves ("tu", "lu", "iu", "rgs").
const char* unitOfCache(CacheKind k) {
    switch (k) {
    case CacheKind::Node: return "tu";
    case CacheKind::List: return "lu";
    case CacheKind::Triangle: return "iu";
    default: return "rgs";
    }
}

/// The memory-trace record type of a cache access.
traces::MemTraceType memTraceType(mem::CacheAccessKind k) {
    switch (k) {
    case mem::CacheAccessKind::ReadHit: return traces::MemTraceType::CacheHit;
    case mem::CacheAccessKind::ReadMiss: return traces::MemTraceType::CacheMiss;
    case mem::CacheAccessKind::ReadMerged: return traces::MemTraceType::CacheMerged;
    case mem::CacheAccessKind::WriteHit: return traces::MemTraceType::CacheWriteHit;
    case mem::CacheAccessKind::WriteMiss: return traces::MemTraceType::CacheWriteMiss;
    }
    return traces::MemTraceType::CacheHit;
}

/// occupancy, valid (an item committed) and ready (room committed) of `ch`.
template <class T>
void addChannelProbes(std::vector<traces::VcdProbe>& probes, const rtl::Channel<T>& ch,
                      std::vector<std::string> tags) {
    const std::string n = ch.name();
    const rtl::Channel<T>* c = &ch;
    probes.push_back({n + ".occupancy", tags, false, [c] { return int64_t(c->size()); }});
    probes.push_back({n + ".valid", tags, true, [c] { return int64_t(!c->empty()); }});
    probes.push_back({n + ".ready", tags, true, [c] { return int64_t(c->size() < c->depth()); }});
}

/// A unit's activity in the cycle just ended: 0 idle, 1 busy, 2 stalled on memory, 3 stalled
/// on its output (from the change of its UnitActivity counters since the last sample).
traces::VcdProbe unitStateProbe(const std::string& name, const std::string& tag,
                                const rtl::UnitActivity* a) {
    auto prev = std::make_shared<rtl::UnitActivity>(*a);
    return {name + ".state", {tag}, false, [a, prev] {
                int64_t state = 0;
                if (a->busy_cycles != prev->busy_cycles) state = 1;
                else if (a->stall_memory_cycles != prev->stall_memory_cycles) state = 2;
                else if (a->stall_output_cycles != prev->stall_output_cycles) state = 3;
                *prev = *a;
                return state;
            }};
}

}  // namespace

struct Chip::Impl : FrameTotals, rtl::CycleObserver {
    ChipConfig cfg;
    MemoryImage& image;
    rgs::ShadingFrame frame;
    ChipReplay replay;  ///< replay.trace non-null: ray sources instead of shading units
    std::vector<CacheKind> kinds;
    mem::MemoryBackdoor backdoor;
    sc_core::sc_time chip_period;  ///< the chip clock (rtl::ClockDomain::period)
    sc_core::sc_time dram_period;  ///< the DRAM clock
    /// Every unit's `clk` port is bound to this never-changing signal: the scheduler runs
    /// their edges instead (rtl_model/scheduler.h), so their SC_METHODs never run.
    sc_core::sc_signal<bool> no_clock{"no_clock"};
    std::unique_ptr<rtl::Scheduler> scheduler;
    int chip_domain = 0, dram_domain = 0;
    std::vector<Pipeline> pipes;
    std::vector<CacheInstance> caches;
    std::unique_ptr<mem::DramPorts> dram_ports;
    std::unique_ptr<mem::MemoryInterface> memif;
    std::unique_ptr<mem::Dram> dram;
    // The frame controller: the scheduler shows it the chip clock's falling edges.
    bool finished = false;        ///< every RGS done
    uint64_t cycles_seen = 0;     ///< chip cycles whose falling edge has passed
    std::unique_ptr<rtl::Watchdog> watchdog;
    // Trace recorders (traces/), built only when requested.
    ChipTraceOptions trace_opts;
    std::unique_ptr<traces::TimeSeries> series;
    std::unique_ptr<traces::TimeSeriesSampler> sampler;
    std::unique_ptr<traces::MemTraceWriter> mem_trace;
    std::unique_ptr<traces::VcdTracer> vcd;
    std::unique_ptr<traces::RayTraceWriter> ray_trace;
    std::unique_ptr<traces::TileShares> shares;       ///< ChipTraceOptions::tile_shares
    size_t next_warm = 0;                             ///< next of trace_opts.warming
    /// The cache of each kind serving each pipeline (warming), [pipeline][kind].
    std::vector<std::array<mem::Cache*, kCacheKinds>> cache_of;
    void warm(const WarmGroup& g);
    /// The tile events of the cycle that just ended, into `shares` (at its end, `cycle`).
    void takeTileEvents(uint64_t cycle);
    // Chip-wide sums, registered as statistics and filled by finishStats().
    UnitTotals units;
    mem::CacheStats cache_totals[kCacheKinds];
    uint64_t dram_cycles = 0;  ///< the rest (frame cycles, rays, ...) in FrameTotals

    Impl(const ChipConfig& c, MemoryImage& img, const rgs::ShadingFrame& f, const ChipReplay& r,
         const ChipTraceOptions& t)
        : cfg(c),
          image(img),
          frame(f),
          replay(r),
          backdoor(img.bytes),
          chip_period(rtl::ClockDomain::period(c.clock_mhz)),
          dram_period(rtl::ClockDomain::period(c.dram.clock_mhz)),
          trace_opts(t) {
        cfg.validate();
        // sc_stop() ends every frame; its "simulation stopped by user" note is not news.
        sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                                sc_core::SC_DO_NOTHING);
        two_level = image.twoLevel();
        if (two_level && replaying())
            throw std::invalid_argument("a replay runs on a flattened scene's image");
        kinds = {CacheKind::Node, CacheKind::List, CacheKind::Triangle};
        if (!replaying()) kinds.push_back(CacheKind::Shading);
        if (!replaying() && frame.textures) kinds.push_back(CacheKind::Texture);
        checkMemoryRequesters(cfg, kinds.size(), !replaying());
        scheduler = std::make_unique<rtl::Scheduler>("scheduler");
        chip_domain = scheduler->addDomain(chip_period);
        dram_domain = scheduler->addDomain(dram_period);
        build();
        buildTraces();
    }

    bool replaying() const { return replay.trace != nullptr; }
    /// The image is two-level (scene/memory_image.h): the transformation units are built.
    bool two_level = false;
    bool built(CacheKind k) const {
        for (CacheKind b : kinds)
            if (b == k) return true;
        return false;
    }

    void build();
    void buildPipeline(int p);
    void buildShadingUnit(int p);
    void buildTraversal(int p);
    void buildTransformation(int p);
    /// The name of the unit in the shading unit's place: "rgs", or "source" in a replay.
    const char* frontUnit() const { return replaying() ? "source" : "rgs"; }
    void buildCaches(std::vector<ReqChannel*>& misses, std::vector<RespChannel*>& fills);
    bool allDone() const {
        for (const Pipeline& p : pipes)
            if (!withFront(p, [](const auto& u) { return u.done(); })) return false;
        return true;
    }
    double tileFraction() const {
        uint64_t done = 0, total = 0;
        for (const Pipeline& p : pipes) {
            done += p.rgs ? p.rgs->tilesDone() : p.source->stats().results;
            total += p.rgs ? p.rgs->tilesTotal() : p.source->packetsTotal();
        }
        return total ? double(done) / double(total) : 1.0;
    }
    void finishStats();
    // rtl::CycleObserver: the frame controller and the watchdog at the chip clock's falling
    // edges (the scheduler shows every edge after which a watched unit ran, and the
    // watchdog's).
    bool fallingEdge(uint64_t cycle, uint64_t idle_before,
                     const std::vector<size_t>& watched_ran) override;
    std::vector<size_t> watch_unit_of;   ///< scheduler process id -> watchdog unit
    std::vector<size_t> ran_units;       ///< scratch of fallingEdge
    std::vector<uint8_t> front_unit;     ///< scheduler process id -> is a shading unit / ray source
    uint64_t mustSee(uint64_t from) const override;
    uint64_t syncCycle(uint64_t from) const override;
    void buildTraces();
    traces::SeriesSnapshot snapshot(uint64_t cycle) const;
    std::vector<traces::VcdProbe> vcdProbes();
    void finishTraces();
};

traces::SeriesSnapshot Chip::Impl::snapshot(uint64_t cycle) const {
    traces::SeriesSnapshot s;
    s.cycle = cycle;
    s.unit_busy.assign(4, 0);
    for (const Pipeline& pl : pipes) {
        s.unit_busy[0] += frontActivity(pl).busy_cycles;
        s.unit_busy[1] += pl.tu->stats().busy_cycles;
        s.unit_busy[2] += pl.lu->stats().busy_cycles;
        s.unit_busy[3] += pl.iu->stats().busy_cycles;
        withFront(pl, [&s](const auto& u) {
            for (int k = 0; k < rtl::kRayKinds; ++k) {
                s.rays_issued += u.stats().rays[size_t(k)];
                s.packets_issued += u.stats().packets[size_t(k)];
            }
            s.packets_finished += u.stats().results;
        });
        if (pl.rgs) s.pixels += pl.rgs->stats().pixels;
    }
    s.cache_reads.assign(kinds.size(), 0);
    s.cache_hits.assign(kinds.size(), 0);
    for (const CacheInstance& c : caches)
        for (size_t k = 0; k < kinds.size(); ++k)
            if (kinds[k] == c.kind) {
                s.cache_reads[k] += c.cache->stats().accesses;
                s.cache_hits[k] += c.cache->stats().hits;
            }
    for (uint32_t c = 0; c < cfg.dram.channels; ++c) {
        s.dram_bytes_read += memif->channelStats(c).bytes_from_dram;
        s.dram_bytes_written += memif->channelStats(c).bytes_to_dram;
    }
    return s;
}

void Chip::Impl::warm(const WarmGroup& g) {
    for (const WarmAccess& a : g.accesses) {
        mem::Cache* c = a.pipeline < cache_of.size() ? cache_of[a.pipeline][size_t(a.kind)] : nullptr;
        if (!c) throw std::logic_error("cache warming: no " + std::string(cacheKindName(a.kind)) +
                                       " cache for pipeline " + std::to_string(a.pipeline));
        c->warm(a.addr);
    }
}

void Chip::Impl::takeTileEvents(uint64_t cycle) {
    std::vector<uint64_t> counters;
    for (size_t p = 0; p < pipes.size(); ++p) {
        if (!pipes[p].rgs) continue;
        std::vector<rgs::TileEvent>& events = pipes[p].rgs->tileEvents();
        if (events.empty()) continue;
        for (const rgs::TileEvent& e : events) {
            if (counters.empty()) counters = traces::shareCounters(snapshot(cycle));
            if (e.started)
                shares->start(e.index, uint32_t(p), double(cycle), counters);
            else
                shares->finish(e.index, double(cycle), counters);
            const CacheWarming& w = trace_opts.warming;
            while (e.started && next_warm < w.size() && w[next_warm].start_index <= e.index)
                warm(w[next_warm++]);
        }
        events.clear();
    }
}

std::vector<traces::VcdProbe> Chip::Impl::vcdProbes() {
    std::vector<traces::VcdProbe> probes;
    for (Pipeline& pl : pipes) {
        addChannelProbes(probes, *pl.packets, {"rgs", "tu"});
        addChannelProbes(probes, *pl.results, {"tu", "rgs"});
        addChannelProbes(probes, *pl.leaves, {"tu", "lu"});
        addChannelProbes(probes, *pl.jobs, {"lu", "iu"});
        addChannelProbes(probes, *pl.hits, {"iu", "tu"});
        for (CacheKind k : kinds) {
            addChannelProbes(probes, *pl.port[int(k)].req, {unitOfCache(k), "cache"});
            addChannelProbes(probes, *pl.port[int(k)].resp, {unitOfCache(k), "cache"});
        }
        if (pl.fb_req) {
            addChannelProbes(probes, *pl.fb_req, {"rgs", "memif"});
            addChannelProbes(probes, *pl.fb_resp, {"rgs", "memif"});
        }
        // A replay's ray source stands in the shading unit's place, under its tag.
        probes.push_back(unitStateProbe(withFront(pl, [](const auto& u) { return std::string(u.name()); }),
                                        "rgs", &frontActivity(pl)));
        probes.push_back(unitStateProbe(pl.tu->name(), "tu", &pl.tu->stats()));
        probes.push_back(unitStateProbe(pl.lu->name(), "lu", &pl.lu->stats()));
        probes.push_back(unitStateProbe(pl.iu->name(), "iu", &pl.iu->stats()));
        if (pl.xu) {  // two-level scenes
            addChannelProbes(probes, *pl.transform_jobs, {"tu", "xu"});
            addChannelProbes(probes, *pl.transform_results, {"xu", "tu"});
            addChannelProbes(probes, *pl.xu_port.req, {"xu", "cache"});
            addChannelProbes(probes, *pl.xu_port.resp, {"xu", "cache"});
            addChannelProbes(probes, *pl.tu_node_port.req, {"tu", "cache"});
            addChannelProbes(probes, *pl.tu_node_port.resp, {"tu", "cache"});
            probes.push_back(unitStateProbe(pl.xu->name(), "xu", &pl.xu->stats()));
        }
    }
    for (CacheInstance& c : caches) {
        if (c.req) addChannelProbes(probes, *c.req, {"cache"});
        if (c.resp) addChannelProbes(probes, *c.resp, {"cache"});
        addChannelProbes(probes, *c.miss, {"cache", "memif"});
        addChannelProbes(probes, *c.fill, {"cache", "memif"});
        const mem::Cache* cache = c.cache.get();
        probes.push_back({std::string(cache->name()) + ".outstanding_misses", {"cache"}, false,
                          [cache] { return int64_t(cache->outstandingMisses()); }});
    }
    return probes;
}

void Chip::Impl::buildTraces() {
    const ChipTraceOptions& t = trace_opts;
    if (t.tile_shares) {
        if (replaying()) throw std::invalid_argument("tile shares need shading units, not a replay");
        uint64_t tiles = 0;
        for (const Pipeline& pl : pipes) tiles += pl.rgs->tilesTotal();
        shares = std::make_unique<traces::TileShares>(uint32_t(tiles), uint32_t(pipes.size()),
                                                      2 + 2 * kinds.size());
    }
    if (!t.warming.empty()) {
        if (!t.tile_shares) throw std::invalid_argument("cache warming needs tile_shares");
        cache_of.assign(pipes.size(), {});
        for (CacheInstance& c : caches)
            for (size_t p = 0; p < pipes.size(); ++p)
                if (c.pipeline < 0 || size_t(c.pipeline) == p) cache_of[p][size_t(c.kind)] = c.cache.get();
    }
    if (t.sample_every > 0) {
        traces::TimeSeriesLayout layout;
        layout.units = {frontUnit(), "tu", "lu", "iu"};
        for (CacheKind k : kinds) layout.caches.push_back(cacheKindName(k));
        layout.pipelines = cfg.pipelines;
        layout.clock_mhz = cfg.clock_mhz;
        series = std::make_unique<traces::TimeSeries>(layout, t.sample_every);
        sampler = std::make_unique<traces::TimeSeriesSampler>(
            "timeseries", chip_period, [this](uint64_t c) { return snapshot(c); },
            *series);
    }
    if (!t.mem_trace.empty()) {
        // Requester r of the memory interface: the caches in build order, then each
        // pipeline's framebuffer port (build()).
        std::vector<traces::MemTraceRequester> req;
        for (const CacheInstance& c : caches)
            req.push_back({c.cache->basename(), cacheKindName(c.kind), unitOfCache(c.kind),
                           c.pipeline});
        for (size_t p = 0; p < pipes.size(); ++p)
            if (pipes[p].fb_req)
                req.push_back({"p" + std::to_string(p) + "_framebuffer", "framebuffer", "rgs",
                               int32_t(p)});
        std::vector<traces::MemTraceSection> sections;
        for (const MemorySection& s : image.sections) sections.push_back({s.name, s.base, s.size});
        mem_trace = std::make_unique<traces::MemTraceWriter>(
            t.mem_trace, t.mem_trace_caches, cfg.clock_mhz, cfg.dram.clock_mhz, req, sections);
        traces::MemTraceWriter* w = mem_trace.get();
        memif->setRequestObserver([w](uint64_t cycle, uint32_t r, const rtl::MemRequest& q) {
            w->write({cycle, q.addr, uint16_t(r), uint16_t(q.size),
                      q.write ? traces::MemTraceType::DramWrite : traces::MemTraceType::DramRead});
        });
        if (t.mem_trace_caches) {
            for (size_t i = 0; i < caches.size(); ++i) {
                const uint16_t r = uint16_t(i);
                caches[i].cache->setAccessObserver(
                    [w, r](uint64_t cycle, const rtl::MemRequest& q, mem::CacheAccessKind k) {
                        w->write({cycle, q.addr, r, uint16_t(q.size), memTraceType(k)});
                    });
            }
        }
    }
    if (!t.record_rays.empty()) {
        ray_trace = std::make_unique<traces::RayTraceWriter>(t.record_rays, t.rays_identity);
        traces::RayTraceWriter* w = ray_trace.get();
        for (size_t p = 0; p < pipes.size(); ++p)
            pipes[p].tu->setAcceptObserver(
                [w, p](uint64_t cycle, const rtl::RayPacket& pk) { w->write(cycle, uint16_t(p), pk); });
    }
    if (!t.vcd.empty())
        vcd = std::make_unique<traces::VcdTracer>("vcd", t.vcd, chip_period, t.vcd_start,
                                                  t.vcd_end, t.vcd_units, vcdProbes());
}

void Chip::Impl::finishTraces() {
    if (series) series->record(snapshot(frame_cycles));
    if (mem_trace) mem_trace->close();
    if (ray_trace) ray_trace->close();
    if (vcd) vcd->close();
}

void Chip::Impl::buildPipeline(int p) {
    Pipeline& pl = pipes[size_t(p)];
    const size_t depth = cfg.channel_depth;
    const std::string n = "p" + std::to_string(p) + "_";
    auto nm = [&](const char* what) { return n + what; };
    const uint32_t lanes = cfg.shading.packet_rays;

    pl.rays = std::make_unique<rtl::RayBuffer>(int(cfg.traversal.threads), int(lanes));
    pl.packets = std::make_unique<rtl::Channel<rtl::RayPacket>>(nm("packets").c_str(), depth);
    pl.results = std::make_unique<rtl::Channel<rtl::PacketResult>>(nm("results").c_str(), depth);
    pl.leaves = std::make_unique<rtl::Channel<rtl::LeafRequest>>(nm("leaves").c_str(), depth);
    // The job channel must sustain ids_per_cycle jobs per cycle (rtl_model/channel.h).
    pl.jobs = std::make_unique<rtl::Channel<rtl::IntersectionJob>>(
        nm("jobs").c_str(), std::max<size_t>(depth, 2 * cfg.list.ids_per_cycle));
    pl.hits = std::make_unique<rtl::Channel<rtl::IntersectionResult>>(nm("hits").c_str(), depth);
    for (CacheKind k : kinds) {
        CachePort& port = pl.port[int(k)];
        const std::string kn = n + cacheKindName(k);
        port.req = std::make_unique<ReqChannel>((kn + "_req").c_str(), depth);
        port.resp = std::make_unique<RespChannel>((kn + "_resp").c_str(), depth);
    }
    if (replaying()) {
        std::vector<size_t> mine;
        for (size_t i = 0; i < replay.trace->packets.size(); ++i)
            if (replay.trace->packets[i].pipeline % cfg.pipelines == uint32_t(p)) mine.push_back(i);
        pl.source = std::make_unique<traces::RaySource>(nm("source").c_str(), *replay.trace,
                                                        std::move(mine), replay.pace);
        pl.source->bind(*pl.packets, *pl.results);
        pl.source->clk(no_clock);
    scheduler->add(*pl.source, chip_domain, true);
    } else {
        buildShadingUnit(p);
    }
    buildTraversal(p);
}

void Chip::Impl::buildShadingUnit(int p) {
    Pipeline& pl = pipes[size_t(p)];
    const size_t depth = cfg.channel_depth;
    const std::string n = "p" + std::to_string(p) + "_";
    auto nm = [&](const char* what) { return n + what; };
    pl.fb_req = std::make_unique<ReqChannel>(nm("fb_req").c_str(), depth);
    pl.fb_resp = std::make_unique<RespChannel>(nm("fb_resp").c_str(), depth);

    rgs::ShadingUnitConfig sc = cfg.shading;
    sc.shading_line_bytes = cfg.cache(CacheKind::Shading).line_bytes;
    sc.texture_line_bytes = cfg.cache(CacheKind::Texture).line_bytes;
    sc.framebuffer_write_bytes = cfg.framebufferWriteBytes();
    rgs::ShadingFrame f = frame;
    f.pipeline = uint32_t(p);
    f.pipelines = cfg.pipelines;
    pl.rgs = std::make_unique<rgs::ShadingUnit>(nm("rgs").c_str(), sc, f);
    CachePort* tex = built(CacheKind::Texture) ? &pl.port[int(CacheKind::Texture)] : nullptr;
    pl.rgs->bind(*pl.packets, *pl.results, *pl.port[int(CacheKind::Shading)].req,
                 *pl.port[int(CacheKind::Shading)].resp, tex ? tex->req.get() : nullptr,
                 tex ? tex->resp.get() : nullptr, *pl.fb_req, *pl.fb_resp);
    pl.rgs->clk(no_clock);
    if (trace_opts.tile_shares) pl.rgs->recordTileEvents();
    scheduler->add(*pl.rgs, chip_domain, true);
}

void Chip::Impl::buildTraversal(int p) {
    Pipeline& pl = pipes[size_t(p)];
    const std::string n = "p" + std::to_string(p) + "_";
    auto nm = [&](const char* what) { return n + what; };
    const uint32_t lanes = cfg.shading.packet_rays;
    tu::TraversalUnitConfig tc = cfg.traversal;
    tc.lanes = lanes;
    tc.line_bytes = cfg.cache(CacheKind::Node).line_bytes;
    tc.nodes_base = image.section("nodes").base;
    tc.root_bounds = image.kd_bounds;
    // A two-level pipeline's node port is the merge of the TU's and the XU's
    // (buildTransformation): the TU gets its own channels to it.
    CachePort* node = &pl.port[int(CacheKind::Node)];
    if (two_level) {
        tc.two_level = true;
        tc.top_nodes_base = image.section("top_nodes").base;
        const size_t depth = cfg.channel_depth;
        pl.tu_node_port.req = std::make_unique<ReqChannel>(nm("tu_node_req").c_str(), depth);
        pl.tu_node_port.resp = std::make_unique<RespChannel>(nm("tu_node_resp").c_str(), depth);
        node = &pl.tu_node_port;
    }
    tc.intersection_format = cfg.intersection.format;
    pl.tu = std::make_unique<tu::TraversalUnit>(nm("tu").c_str(), tc, *pl.rays);
    pl.tu->bind(*pl.packets, *pl.results, *pl.leaves, *pl.hits, *node->req, *node->resp);
    pl.tu->clk(no_clock);
    scheduler->add(*pl.tu, chip_domain, true);
    if (two_level) buildTransformation(p);

    tu::ListUnitConfig lc = cfg.list;
    lc.line_bytes = cfg.cache(CacheKind::List).line_bytes;
    lc.lists_base = image.section("lists").base;
    pl.lu = std::make_unique<tu::ListUnit>(nm("lu").c_str(), lc);
    pl.lu->bind(*pl.leaves, *pl.jobs, *pl.port[int(CacheKind::List)].req,
                *pl.port[int(CacheKind::List)].resp);
    pl.lu->clk(no_clock);
    scheduler->add(*pl.lu, chip_domain, true);

    iu::IntersectionUnitConfig ic = cfg.intersection;
    ic.line_bytes = cfg.cache(CacheKind::Triangle).line_bytes;
    ic.triangles_base = image.section("triangles").base;
    pl.iu = std::make_unique<iu::IntersectionUnit>(nm("iu").c_str(), ic, *pl.rays);
    pl.iu->bind(*pl.jobs, *pl.hits, *pl.port[int(CacheKind::Triangle)].req,
                *pl.port[int(CacheKind::Triangle)].resp);
    pl.iu->clk(no_clock);
    scheduler->add(*pl.iu, chip_domain, true);
    if (pl.shared_issue) pl.iu->shareIssue(pl.shared_issue.get());
}

void Chip::Impl::buildTransformation(int p) {
    Pipeline& pl = pipes[size_t(p)];
    const size_t depth = cfg.channel_depth;
    const std::string n = "p" + std::to_string(p) + "_";
    pl.transform_jobs =
        std::make_unique<rtl::Channel<rtl::TransformJob>>((n + "transform_jobs").c_str(), depth);
    pl.transform_results = std::make_unique<rtl::Channel<rtl::TransformResult>>(
        (n + "transform_results").c_str(), depth);
    pl.xu_port.req = std::make_unique<ReqChannel>((n + "xu_node_req").c_str(), depth);
    pl.xu_port.resp = std::make_unique<RespChannel>((n + "xu_node_resp").c_str(), depth);
    xu::TransformationUnitConfig xc = cfg.transformation;
    xc.jobs_in_flight = cfg.traversal.threads;
    xc.line_bytes = cfg.cache(CacheKind::Node).line_bytes;
    xc.top_lists_base = image.section("top_lists").base;
    const MemorySection& table = image.section("instances");
    xc.instances_base = table.base;
    xc.instance_count = uint32_t(table.size / sizeof(InstanceRecord));
    xc.tag_base = xu::TransformationUnitConfig::kTagBase;
    if (xc.shared) pl.shared_issue = std::make_unique<rtl::SharedIssue>();
    pl.xu = std::make_unique<xu::TransformationUnit>((n + "xu").c_str(), xc,
                                                     pl.shared_issue.get());
    pl.xu->bind(*pl.transform_jobs, *pl.transform_results, *pl.xu_port.req, *pl.xu_port.resp);
    pl.xu->clk(no_clock);
    scheduler->add(*pl.xu, chip_domain, true);
    pl.tu->bindTransformation(*pl.transform_jobs, *pl.transform_results);
    // The pipeline's node port serves both: requests through an arbiter (the TU's input
    // first), responses back by the XU's tag base (a shared node cache's own arbiter
    // overwrites the requests' source with the pipeline's).
    CachePort& port = pl.port[int(CacheKind::Node)];
    pl.node_merge = std::make_unique<rtl::ChannelArbiter<rtl::MemRequest>>(
        (n + "node_merge").c_str(),
        std::vector<ReqChannel*>{pl.tu_node_port.req.get(), pl.xu_port.req.get()}, *port.req,
        cfg.memory_interface.arbitration);
    pl.node_merge->clk(no_clock);
    scheduler->add(*pl.node_merge, chip_domain);
    pl.node_split = std::make_unique<rtl::ChannelRouter<rtl::MemResponse>>(
        (n + "node_split").c_str(), *port.resp,
        std::vector<RespChannel*>{pl.tu_node_port.resp.get(), pl.xu_port.resp.get()},
        [](const rtl::MemResponse& r) -> size_t {
            return r.tag >= xu::TransformationUnitConfig::kTagBase ? 1 : 0;
        });
    pl.node_split->clk(no_clock);
    scheduler->add(*pl.node_split, chip_domain);
}

void Chip::Impl::buildCaches(std::vector<ReqChannel*>& misses, std::vector<RespChannel*>& fills) {
    const size_t depth = cfg.channel_depth;
    auto make = [&](CacheKind k, int pipeline) -> CacheInstance& {
        caches.emplace_back();
        CacheInstance& c = caches.back();
        c.kind = k;
        c.pipeline = pipeline;
        const std::string n = (pipeline < 0 ? std::string("shared_")
                                            : "p" + std::to_string(pipeline) + "_") +
                              cacheKindName(k) + "_cache";
        c.miss = std::make_unique<ReqChannel>((n + "_miss").c_str(), depth);
        c.fill = std::make_unique<RespChannel>((n + "_fill").c_str(), depth);
        c.cache = std::make_unique<mem::Cache>(n.c_str(), cfg.cache(k));
        c.cache->bindFunctional(backdoor);
        c.cache->clk(no_clock);
    scheduler->add(*c.cache, chip_domain, true);
        misses.push_back(c.miss.get());
        fills.push_back(c.fill.get());
        return c;
    };
    caches.reserve(kinds.size() * pipes.size());
    for (CacheKind k : kinds) {
        if (cfg.cache_sharing == CacheSharing::PerPipeline) {
            for (size_t p = 0; p < pipes.size(); ++p) {
                CacheInstance& c = make(k, int(p));
                CachePort& port = pipes[p].port[int(k)];
                c.cache->bind(*port.req, *port.resp, *c.miss, *c.fill);
            }
            continue;
        }
        CacheInstance& c = make(k, -1);
        const std::string n = std::string("shared_") + cacheKindName(k);
        c.req = std::make_unique<ReqChannel>((n + "_req").c_str(), depth);
        c.resp = std::make_unique<RespChannel>((n + "_resp").c_str(), depth);
        std::vector<ReqChannel*> ins;
        std::vector<RespChannel*> outs;
        for (Pipeline& pl : pipes) {
            ins.push_back(pl.port[int(k)].req.get());
            outs.push_back(pl.port[int(k)].resp.get());
        }
        c.arbiter = std::make_unique<rtl::ChannelArbiter<rtl::MemRequest>>(
            (n + "_arbiter").c_str(), ins, *c.req, cfg.memory_interface.arbitration);
        c.arbiter->clk(no_clock);
    scheduler->add(*c.arbiter, chip_domain);
        c.router = std::make_unique<rtl::ChannelRouter<rtl::MemResponse>>((n + "_router").c_str(),
                                                                          *c.resp, outs);
        c.router->clk(no_clock);
    scheduler->add(*c.router, chip_domain);
        c.cache->bind(*c.req, *c.resp, *c.miss, *c.fill);
    }
}

void Chip::Impl::build() {
    pipes.resize(cfg.pipelines);
    for (int p = 0; p < int(cfg.pipelines); ++p) buildPipeline(p);
    std::vector<ReqChannel*> misses;
    std::vector<RespChannel*> fills;
    buildCaches(misses, fills);
    // Framebuffer writes bypass the caches (the chip never reads the framebuffer back).
    for (Pipeline& pl : pipes) {
        if (!pl.fb_req) continue;
        misses.push_back(pl.fb_req.get());
        fills.push_back(pl.fb_resp.get());
    }
    dram_ports = std::make_unique<mem::DramPorts>("dram", cfg.dram.channels,
                                                  cfg.memory_interface.cdc_depth,
                                                  cfg.memory_interface.cdc_depth);
    // The requester list the fidelity modes' schema declares (memoryRequesters) is this one.
    if (misses.size() != memoryRequesters(cfg, kinds.size(), !replaying()))
        throw std::logic_error("memory interface requesters differ from memoryRequesters()");
    memif = std::make_unique<mem::MemoryInterface>("memif", cfg.memory_interface, cfg.dram,
                                                   misses, fills, *dram_ports);
    memif->clk(no_clock);
    scheduler->add(*memif, chip_domain);
    dram = mem::makeDram("dram", cfg.dram, backdoor, *dram_ports);
    dram->dram_clk(no_clock);
    scheduler->add(*dram, dram_domain);

    watchdog = std::make_unique<rtl::Watchdog>("watchdog", uint64_t(cfg.watchdog_idle_cycles));
    watchdog->clk(no_clock);
    scheduler->observe(chip_domain, *this, /*only_watched=*/true);
    // The watchdog's unit k is process watched[k] of the scheduler (added next, in order).
    auto watchOf = [this](const rtl::Clocked& process) {
        const size_t id = scheduler->idOf(process);
        if (watch_unit_of.size() <= id) watch_unit_of.resize(id + 1, SIZE_MAX);
        watch_unit_of[id] = watchdog->units();
    };
    for (size_t p = 0; p < pipes.size(); ++p) {
        Pipeline& pl = pipes[p];
        const std::string n = "pipeline" + std::to_string(p) + ".";
        const rtl::Clocked& front = withFront(pl, [](const auto& u) -> const rtl::Clocked& { return u; });
        watchOf(front);
        front_unit.resize(watch_unit_of.size(), 0);
        front_unit[scheduler->idOf(front)] = 1;
        watchdog->addUnit(
            n + frontUnit(), [&pl] { return withFront(pl, [](const auto& u) { return u.progress(); }); },
            [&pl] { return withFront(pl, [](const auto& u) { return u.describe(); }); });
        watchOf(*pl.tu);
        watchdog->addUnit(
            n + "tu", [&pl] { return pl.tu->progress(); }, [&pl] { return pl.tu->describe(); });
        watchOf(*pl.lu);
        watchdog->addUnit(
            n + "lu",
            [&pl] { return pl.lu->stats().leaf_requests + pl.lu->stats().ids; },
            [&pl] {
                return "leaf requests " + std::to_string(pl.lu->stats().leaf_requests) +
                       ", jobs " + std::to_string(pl.lu->stats().ids) +
                       (pl.lu->idle() ? ", idle" : ", holding leaves");
            });
        watchOf(*pl.iu);
        watchdog->addUnit(
            n + "iu", [&pl] { return pl.iu->stats().jobs + pl.iu->stats().results; },
            [&pl] {
                return "jobs " + std::to_string(pl.iu->stats().jobs) + ", results " +
                       std::to_string(pl.iu->stats().results) +
                       (pl.iu->idle() ? ", idle" : ", holding jobs");
            });
    }
    for (Pipeline& pl : pipes) {
        if (!pl.xu) continue;
        watchOf(*pl.xu);
        const xu::TransformationUnit* x = pl.xu.get();
        watchdog->addUnit(
            std::string(x->name()), [x] { return x->stats().jobs + x->stats().results; },
            [x] { return x->idle() ? std::string("idle") : x->describe(); });
    }
    for (CacheInstance& c : caches) {
        const mem::Cache* cache = c.cache.get();
        watchOf(*cache);
        watchdog->addUnit(
            cache->name(), [cache] { return cache->stats().accesses + cache->stats().fills; },
            [cache] {
                return "outstanding misses " + std::to_string(cache->outstandingMisses()) +
                       (cache->idle() ? ", idle" : "");
            });
    }
}

bool Chip::Impl::fallingEdge(uint64_t cycle, uint64_t idle_before,
                              const std::vector<size_t>& watched_ran) {
    // No watched unit ran in the `idle_before` cycles before: no progress counter moved, no
    // RGS finished (the memory interface and the arbiters are not watched).
    watchdog->skipIdle(idle_before);
    cycles_seen = cycle + 1;
    // Tiles start and frames end only in a cycle a shading unit (or ray source) ran in.
    bool front_ran = false;
    ran_units.clear();
    for (size_t id : watched_ran) {
        front_ran = front_ran || (id < front_unit.size() && front_unit[id]);
        ran_units.push_back(watch_unit_of[id]);
    }
    if (front_ran && shares) takeTileEvents(cycles_seen);
    bool stop = false;
    if (front_ran && !finished && allDone()) {
        finished = true;
        frame_cycles = cycles_seen;
        stop = true;
    }
    // A unit's progress counter moves only in a cycle the unit ran in: only those are read.
    if (watchdog->observeUnits(ran_units)) stop = true;
    return stop;
}

uint64_t Chip::Impl::mustSee(uint64_t from) const {
    // The cycle the watchdog fires in if nothing moves from `from` on.
    if (watchdog->report().fired) return rtl::Scheduler::kNever;
    return from + watchdog->idleLeft() - 1;
}

uint64_t Chip::Impl::syncCycle(uint64_t from) const {
    uint64_t c = rtl::Scheduler::kNever;
    if (trace_opts.sample_every > 0) {  // the time series samples after cycle nK - 1
        const uint64_t k = trace_opts.sample_every;
        c = (from / k + 1) * k - 1;
        if (c < from) c += k;
    }
    if (vcd && from < trace_opts.vcd_end) c = std::min(c, std::max(from, trace_opts.vcd_start));
    return c;
}

void Chip::Impl::finishStats() {
    if (!finished) {
        // Stopped by the watchdog or an error: the chip cycles whose falling edge had come.
        frame_cycles = scheduler->fallingEdgesUpTo(chip_domain, scheduler->stopTime());
    }
    dram_cycles = dram->cycles();
    units = {};
    rays_by_kind = {};
    packets_by_kind = {};
    pixels = traversal_steps = lane_steps = lane_tests = 0;
    for (const Pipeline& pl : pipes) {
        units.rgs += frontActivity(pl);
        units.tu += pl.tu->stats();
        units.lu += pl.lu->stats();
        units.iu += pl.iu->stats();
        if (pl.xu) units.xu += pl.xu->stats();
        withFront(pl, [this](const auto& u) {
            for (int k = 0; k < rtl::kRayKinds; ++k) {
                rays_by_kind[size_t(k)] += u.stats().rays[size_t(k)];
                packets_by_kind[size_t(k)] += u.stats().packets[size_t(k)];
            }
        });
        if (pl.rgs) pixels += pl.rgs->stats().pixels;
        traversal_steps += pl.tu->stats().traversal_steps;
        lane_steps += pl.tu->stats().lane_steps;
        lane_tests += pl.iu->stats().lane_tests;
    }
    for (mem::CacheStats& s : cache_totals) s = {};
    for (const CacheInstance& c : caches) cache_totals[int(c.kind)] += c.cache->stats();
    dram_bytes_read = dram_bytes_written = 0;
    for (uint32_t c = 0; c < cfg.dram.channels; ++c) {
        dram_bytes_read += memif->channelStats(c).bytes_from_dram;
        dram_bytes_written += memif->channelStats(c).bytes_to_dram;
    }
}

Chip::Chip(const ChipConfig& cfg, MemoryImage& image, const rgs::ShadingFrame& frame,
           const ChipTraceOptions& traces)
    : impl_(std::make_unique<Impl>(cfg, image, frame, ChipReplay{}, traces)) {}

Chip::Chip(const ChipConfig& cfg, MemoryImage& image, const ChipReplay& replay,
           const ChipTraceOptions& traces)
    : impl_(std::make_unique<Impl>(cfg, image, rgs::ShadingFrame{}, replay, traces)) {
    if (!replay.trace) throw std::invalid_argument("Chip: a replay needs a ray trace");
}

rgs::TileCycles Chip::tileCycles() const {
    rgs::TileCycles t;
    for (const Pipeline& pl : impl_->pipes) {
        if (!pl.rgs) continue;
        const rgs::TileCycles& mine = pl.rgs->tileCycles();
        if (t.cycles.empty()) {
            t = mine;
            continue;
        }
        // Every tile belongs to one pipeline: the others hold 0 for it.
        for (size_t i = 0; i < t.cycles.size(); ++i) t.cycles[i] += mine.cycles[i];
    }
    return t;
}

traces::RayTraceIdentity rayTraceIdentity(const ChipConfig& cfg, const MemoryImage& image,
                                          uint32_t width, uint32_t height,
                                          const std::string& scene) {
    std::vector<traces::HashedSection> sections;
    for (const char* name : {"nodes", "lists", "triangles"}) {
        const MemorySection& s = image.section(name);
        sections.push_back({s.base, image.bytes.data() + s.base, s.size});
    }
    traces::RayTraceIdentity id;
    id.image_hash = traces::traversalImageHash(sections);
    id.width = width;
    id.height = height;
    id.pipelines = cfg.pipelines;
    id.lanes = cfg.shading.packet_rays;
    id.triangle_test = uint32_t(cfg.intersection.test);
    id.scene = scene;
    return id;
}

Chip::~Chip() = default;

std::vector<CacheKind> Chip::cacheKinds() const { return impl_->kinds; }

const traces::TimeSeries* Chip::timeSeries() const { return impl_->series.get(); }


traces::SeriesSnapshot Chip::finalSnapshot() const { return impl_->snapshot(impl_->frame_cycles); }

const traces::TileShares* Chip::tileShares() const { return impl_->shares.get(); }

std::vector<std::string> Chip::hardware() const {
    const Impl& m = *impl_;
    std::vector<std::string> h;
    h.push_back(std::to_string(m.cfg.pipelines) + " pipeline" + (m.cfg.pipelines > 1 ? "s" : "") +
                (m.replaying() ? " of ray source (replay), TU (" : " of RGS, TU (") +
                std::to_string(m.cfg.traversal.threads) + " threads of " +
                std::to_string(m.cfg.shading.packet_rays) + " rays), LU, IU (" +
                std::to_string(m.cfg.intersection.lanes) + " lanes, " +
                triangleTestName(m.cfg.intersection.test) + ")");
    const xu::TransformationUnitConfig& xc = m.cfg.transformation;
    if (m.two_level)
        h.push_back("transformation unit per pipeline (" + std::to_string(xc.lanes) +
                    " rays/cycle, latency " + std::to_string(xc.latency) +
                    (xc.shared ? ", sharing the IU's issue stage)" : ", own datapath)"));
    std::string caches;
    for (CacheKind k : m.kinds) caches += (caches.empty() ? "" : ", ") + std::string(cacheKindName(k));
    h.push_back("caches (" +
                std::string(m.cfg.cache_sharing == CacheSharing::Shared ? "shared" : "per pipeline") +
                "): " + caches);
    const std::string memory =
        "memory interface -> DRAM (" +
        std::string(m.cfg.dram.model == mem::DramModel::Ddr ? "DDR" : "simple") + ", " +
        std::to_string(m.cfg.dram.channels) + " channels)";
    if (m.replaying()) {
        h.push_back("shading unit, shading and texture caches, framebuffer: not built (replay of " +
                    std::to_string(m.replay.trace->packets.size()) + " recorded packets, pace " +
                    traces::raySourcePaceName(m.replay.pace) + ")");
        h.push_back(memory);
        return h;
    }
    if (!m.built(CacheKind::Texture))
        h.push_back("texture cache: not built (no textured materials)");
    h.push_back(std::string("shadow packets: ") +
                (m.frame.shadows ? "one per light (" + std::to_string(m.frame.lights.size()) + ")"
                                 : m.frame.head_light ? "none (no lights: head light)" : "none"));
    h.push_back(std::string("reflection packets: ") +
                (m.frame.reflection ? "yes" : "none (no reflective material)"));
    h.push_back(std::string("refraction packets: ") +
                (m.frame.refraction ? "yes" : "none (no transmissive material)"));
    h.push_back(memory);
    return h;
}

ChipOutcome Chip::run(const std::function<void(double)>& progress) {
    Impl& m = *impl_;
    ChipOutcome out;
    const auto start = std::chrono::steady_clock::now();
    // Slices of simulated time between progress reports.
    const sc_core::sc_time slice = m.chip_period * 20000.0;
    m.scheduler->setYieldEvery(slice);
    try {
        while (!m.finished && !m.watchdog->report().fired) {
            sc_core::sc_start(slice);
            if (progress) progress(m.tileFraction());
            if (sc_core::sc_get_status() == sc_core::SC_STOPPED) break;
        }
        m.scheduler->finish();
        m.scheduler->rethrow();
    } catch (const std::exception& e) {
        out.error = e.what();
    }
    out.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    m.finishStats();
    m.finishTraces();
    out.completed = out.error.empty() && m.finished;
    out.deadlock = m.watchdog->report().fired;
    if (out.deadlock) out.error = m.watchdog->report().text;
    out.cycles = m.frame_cycles;
    out.dram_cycles = m.dram_cycles;
    out.unit_evaluations = m.scheduler->edgesRun();
    out.unit_edges_skipped = m.scheduler->edgesSkipped();
    auto& by = out.evaluations_by_unit;
    const rtl::Scheduler& s = *m.scheduler;
    for (const Pipeline& pl : m.pipes) {
        by[m.frontUnit()] += withFront(pl, [&s](const auto& u) { return s.edgesRunOf(u); });
        by["tu"] += s.edgesRunOf(*pl.tu);
        by["lu"] += s.edgesRunOf(*pl.lu);
        by["iu"] += s.edgesRunOf(*pl.iu);
        if (pl.xu) {
            by["xu"] += s.edgesRunOf(*pl.xu);
            by["arbiter"] += s.edgesRunOf(*pl.node_merge);
            by["router"] += s.edgesRunOf(*pl.node_split);
        }
    }
    for (const CacheInstance& c : m.caches) {
        by["cache"] += s.edgesRunOf(*c.cache);
        if (c.arbiter) by["arbiter"] += s.edgesRunOf(*c.arbiter);
        if (c.router) by["router"] += s.edgesRunOf(*c.router);
    }
    by["memif"] = s.edgesRunOf(*m.memif);
    by["dram"] = s.edgesRunOf(*m.dram);
    return out;
}

void Chip::registerStats(rtl::StatsRegistry& reg) {
    Impl& m = *impl_;
    ChipCounters c;
    c.frame = &m;
    c.cycles_description = "chip cycles of the frame";
    c.dram_description = "all channels";
    c.dram_cycles = &m.dram_cycles;
    c.front = m.frontUnit();
    c.front_busy = m.replaying() ? "summed over pipelines: ray source (replay) sent a packet"
                                 : "summed over pipelines: shading unit busy";
    c.activity = {&m.units.rgs, &m.units.tu, &m.units.lu, &m.units.iu};
    for (CacheKind k : m.kinds) c.caches[size_t(k)] = &m.cache_totals[int(k)];
    c.pipeline_caches.resize(m.pipes.size());
    for (const CacheInstance& ci : m.caches)
        if (ci.pipeline >= 0)
            c.pipeline_caches[size_t(ci.pipeline)][size_t(ci.kind)] = &ci.cache->stats();
    for (const Pipeline& pl : m.pipes)
        c.pipelines.push_back({pl.rgs ? &pl.rgs->stats() : nullptr, &pl.tu->stats(),
                               &pl.lu->stats(), &pl.iu->stats(),
                               pl.xu ? &pl.xu->stats() : nullptr});
    if (m.two_level) c.xu_activity = &m.units.xu;
    c.front_stats = [&m](rtl::StatsRegistry& r, uint32_t p, const std::string& prefix) {
        m.pipes[p].source->registerStats(r, prefix);
    };
    c.memory = [&m](rtl::StatsRegistry& r) {
        m.memif->registerStats(r, "memory_interface");
        m.dram->registerStats(r, "dram");
    };
    registerChipStats(reg, m.cfg, m.kinds, c);
}

}  // namespace rtsim
