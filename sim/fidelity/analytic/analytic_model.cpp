// The analytic fidelity mode: the cache-stream model and the bounds (contract in
// analytic_model.h).
#include "sim/fidelity/analytic/analytic_model.h"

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
#include "datapath/intersect_triangle.h"
#include "datapath/intersect_triangle_format.h"
#include "datapath/kd_node.h"
#include "datapath/texture_sample.h"
#include "datapath/triangle_record.h"
#include "intersection_unit/lane_test.h"
#include "memory/cache_model.h"
#include "memory/dram.h"
#include "memory/memory_interface.h"
#include "rtl_model/stats.h"
#include "shading_unit/lane_shading.h"
#include "shading_unit/tile_walk.h"
#include "sim/config/chip_stats.h"
#include "sim/fidelity/frame_bounds.h"
#include "traversal_unit/packet_walk.h"
#include "traversal_unit/traversal_timing.h"

namespace rtsim::analytic {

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
    t.chip = fidelity::WorkCounters{};
    for (const fidelity::WorkCounters& c : t.pipelines) t.chip += c;
    const double burst = cfg.dram.burstBytes();
    double read_bursts = 0;
    for (CacheKind k : kinds) {
        mem::CacheStats& sum = t.caches[int(k)];
        for (const mem::CacheModel& c : caches[int(k)]) {
            const mem::CacheStats& s = c.stats();
            t.cache_instances[int(k)].push_back(s);
            sum += s;
        }
        t.frame.dram_bytes_read += sum.bytes_read_below;
        read_bursts += double(sum.fills) * std::ceil(double(cfg.cache(k).line_bytes) / burst);
    }
    t.dram = dramLoad(cfg, read_bursts, std::ceil(double(t.chip.rgs.framebuffer_bytes) / burst));
    FrameTotals& f = t.frame;
    f.dram_bytes_written = t.chip.rgs.framebuffer_bytes;
    f.pixels = t.chip.rgs.pixels;
    f.rays_by_kind = t.chip.rgs.rays;
    f.packets_by_kind = t.chip.rgs.packets;
    f.traversal_steps = t.chip.tu.traversal_steps;
    f.lane_steps = t.chip.tu.lane_steps;
    f.lane_tests = t.chip.iu.lane_tests;
}

AnalyticTotals runAnalytic(const ChipConfig& cfg, const std::vector<CacheKind>& kinds,
                           fidelity::PacketModel& model, const std::function<void(const fidelity::PacketWork&)>& sink) {
    AnalyticTotals t;
    const uint32_t n = model.pipelines();
    const bool shared = cfg.cache_sharing == CacheSharing::Shared;
    CacheModels caches = makeCacheModels(cfg, kinds, n);
    t.pipelines.assign(n, fidelity::WorkCounters{});
    t.latency.assign(n, AnalyticTotals::Latency{});
    t.packets.assign(n, 0);
    t.dram_latency_cycles = dramReadLatencyCycles(cfg);
    const double channel = 2.0;  // a request and its response each cross one registered channel

    /// A traversal thread: the packet it holds, the next of its groups to issue and its time
    /// (unloaded cycles: when the group starts).
    struct Slot {
        bool busy = false;
        fidelity::PacketWork work;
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
                fidelity::PacketWork& w = s.work;
                const fidelity::WorkGroup& g = w.groups[s.group];
                double slowest = 0;
                bool missed = false;
                while (s.access < w.accesses.size() && w.accesses[s.access].group == s.group) {
                    const fidelity::CacheAccess& a = w.accesses[s.access++];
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
    // The packet model knows the units' work, not their cycles: the clocked statistics are
    // declared unmeasured, and so is the memory system below the caches.
    rtl::StatsRegistry::MeasuredScope unclocked(reg, rtl::Measured::Unclocked);
    static const rtl::UnitActivity no_activity;
    ChipCounters c;
    c.frame = &t.frame;
    c.cycles_description = "estimated chip cycles of the frame (analytic: the tightest bound)";
    c.dram_description = "analytic: cache-model line fills, framebuffer writes";
    c.front_busy = "summed over pipelines: shading unit busy";
    c.activity = {&no_activity, &no_activity, &no_activity, &no_activity};
    for (CacheKind k : kinds) c.caches[size_t(k)] = &t.caches[int(k)];
    c.pipeline_caches.resize(t.pipelines.size());
    for (CacheKind k : kinds)
        for (size_t p = 0; p < t.cache_instances[int(k)].size() && p < t.pipelines.size(); ++p)
            c.pipeline_caches[p][size_t(k)] = &t.cache_instances[int(k)][p];
    for (const fidelity::WorkCounters& w : t.pipelines)
        c.pipelines.push_back({&w.rgs, &w.tu, &w.lu, &w.iu});
    const uint32_t requesters = memoryRequesters(cfg, kinds.size(), true);
    c.memory = [&cfg, requesters](rtl::StatsRegistry& r) {
        rtl::StatsRegistry::MeasuredScope none(r, rtl::Measured::None);
        const uint64_t cycles = 0;
        mem::registerMemoryInterfaceStats(r, "memory_interface", &cycles,
                                          std::vector<mem::MemIfChannelStats>(cfg.dram.channels),
                                          std::vector<mem::MemIfRequesterStats>(requesters));
        mem::declareDramStats(r, "dram", cfg.dram);
    };
    registerChipStats(reg, cfg, kinds, c);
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
        for (int r = 1; r < fidelity::kResources; ++r) {
            if (l.visits[size_t(r)] <= 0) continue;
            const double service = l.demand[size_t(r)] / l.visits[size_t(r)];
            const double rho = std::min(0.999, l.demand[size_t(r)] / c);
            sum += l.visits[size_t(r)] * rho / (2 * (1 - rho)) * service;
        }
        return sum / threads;
    };
    double lo = l.unloaded / threads;
    for (int r = 1; r < fidelity::kResources; ++r) lo = std::max(lo, l.demand[size_t(r)]);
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
    nlohmann::json b = frameCycleBounds(reg, cfg);
    double steps = 0, issue = 0, ids = 0, unloaded = 0, queued = 0, trees = 0;
    const double threads = cfg.traversal.threads;
    for (size_t p = 0; p < t.pipelines.size(); ++p) {
        const fidelity::WorkCounters& w = t.pipelines[p];
        steps = std::max(steps, double(w.tu.node_requests));
        issue = std::max(issue, double(w.iu_issue_cycles));
        ids = std::max(ids, double(w.lu.ids) / tu::jobsPerCycle(cfg.list));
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

std::pair<double, double> analyticBand(const nlohmann::json& bounds) {
    std::string unit;
    double low = 0;
    for (auto it = bounds.begin(); it != bounds.end(); ++it)
        if (it.value().get<double>() > low) {
            low = it.value().get<double>();
            unit = boundingUnit(it.key());
        }
    double other = 0;
    for (auto it = bounds.begin(); it != bounds.end(); ++it)
        if (boundingUnit(it.key()) != unit) other = std::max(other, it.value().get<double>());
    return {low, low + other};
}

}  // namespace rtsim::analytic
