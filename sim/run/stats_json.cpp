// The stats.json schema of every run (contract in stats_json.h).
#include "sim/run/stats_json.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "datapath/chip_formats.h"
#include "golden/tracer.h"
#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "sim/chip/chip.h"
#include "sim/util/output_files.h"
#include "sim/fidelity/frame_bounds.h"
#include "sim/run/scene_json.h"
#include "traces/time_series.h"

namespace rtsim {

void startRunResults(const std::string& dir, const ConfiguredChip& chip) {
    ensureDirectory(dir);
    writeFileAtomic(dir + "/config.toml", chip.registry.resolvedToml());
}

void writeRunResults(nlohmann::json& j, const std::string& dir, const traces::TimeSeries* ts,
                     const rtl::StatsRegistry& stats, std::vector<std::string> files,
                     int status) {
    if (ts) {
        j["timeseries"] = ts->toJson();
        writeFileAtomic(dir + "/timeseries.csv", ts->toCsv());
        files.push_back("timeseries.csv");
    }
    j["stats"] = stats.toJson();
    files.push_back("stats.json");
    files.push_back("summary.txt");
    j["files"] = files;
    j["exit_status"] = status;
    writeFileAtomic(dir + "/stats.json", j.dump(2) + "\n");
}

nlohmann::json goldenJson(const GoldenImage& g) {
    const double s = g.seconds;
    return {{"wall_seconds", s},
            {"threads", g.threads_used},
            {"rays", toJson(g.rays)},
            {"rays_per_second", s > 0 ? double(g.rays.total()) / s : 0.0},
            {"fps", s > 0 ? 1.0 / s : 0.0}};
}

nlohmann::json simulatorJson(const ChipOutcome& outcome, uint64_t rays, double golden_seconds) {
    const double w = outcome.wall_seconds;
    const uint64_t cycles = outcome.cycles;
    nlohmann::json j = {
        {"wall_seconds", w},
        {"cycles_per_second", w > 0 ? double(cycles) / w : 0.0},
        {"rays_per_second", w > 0 ? double(rays) / w : 0.0},
        {"unit_evaluations", outcome.unit_evaluations},
        {"unit_edges_skipped", outcome.unit_edges_skipped},
        {"evaluations_per_cycle", cycles ? double(outcome.unit_evaluations) / double(cycles) : 0.0},
        {"evaluations_by_unit", outcome.evaluations_by_unit}};
    if (golden_seconds >= 0)
        j["wall_over_golden"] = golden_seconds > 0 ? w / golden_seconds : 0.0;
    return j;
}

nlohmann::json runHeaderJson(const std::string& command, const PreparedScene& p,
                             const Effects& fx, const KdTree& tree,
                             const nlohmann::json& image_json, const ConfiguredChip& cc) {
    nlohmann::json j;
    j["command"] = command;
    j["scene"] = {{"name", p.scene.name}, {"source", p.scene.source},
                  {"triangles", p.scene.triangles.size()}};
    j["camera"] = toJson(p.camera);
    j["camera_origin"] = p.camera_origin;
    j["effects"] = toJson(fx);
    j["kdtree"] = toJson(tree.stats);
    j["timing"] = {{"load_seconds", p.load_seconds}, {"build_seconds", tree.stats.build_seconds}};
    j["memory_image"] = image_json;
    j["config"] = cc.registry.resolvedJson();
    j["config_sources"] = cc.sources;
    j["formats"] = formatsJson(cc.chip);
    return j;
}

nlohmann::json formatsJson(const ChipConfig& cfg) {
    const std::optional<TraversalPrecision> t =
        chipTraversalPrecision(cfg.traversal.format, cfg.intersection.format);
    nlohmann::json j = {{"traversal", cfg.traversal.format},
                        {"intersection", cfg.intersection.format},
                        {"traversal_conservative", t.has_value()},
                        {"traversal_slack", t ? t->slack : double(kTraversalSlack)}};
    return j;
}

bool raysMatchGolden(const nlohmann::json& rays, const RayCounts& golden) {
    return rays["primary"] == golden.primary && rays["shadow"] == golden.shadow &&
           rays["reflection"] == golden.reflection && rays["refraction"] == golden.refraction;
}

nlohmann::json boundsJson(const nlohmann::json& bounds, double cycles) {
    const auto [bound, best] = tightestBound(bounds);
    return {{"cycles", bounds}, {"tightest", bound}, {"tightest_cycles", best},
            {"frame_over_bound", best > 0 ? cycles / best : 0.0}};
}

nlohmann::json headlineJson(const rtl::StatsRegistry& s, const ChipConfig& cfg,
                            const std::vector<CacheKind>& caches) {
    auto v = [&](const std::string& name) { return s.value(name); };
    auto u = [&](const std::string& name) { return uint64_t(s.value(name)); };
    nlohmann::json j;
    const double cycles = v("chip.cycles");
    j["frame"] = {{"cycles", u("chip.cycles")},
                  {"clock_mhz", cfg.clock_mhz},
                  {"seconds", v("chip.frame_seconds")},
                  {"fps", v("chip.fps")},
                  {"pixels", u("chip.pixels")}};
    const double peak = dramPeakBytesPerSecond(cfg.dram);
    j["dram"] = {{"bytes_read", u("dram.bytes_read")},
                 {"bytes_written", u("dram.bytes_written")},
                 {"read_gbps", v("dram.read_gbps")},
                 {"write_gbps", v("dram.write_gbps")},
                 {"peak_gbps", peak / 1e9},
                 {"utilisation",
                  peak > 0 ? (v("dram.read_gbps") + v("dram.write_gbps")) * 1e9 / peak : 0.0}};
    for (CacheKind k : caches) {
        const std::string p = std::string("caches.") + cacheKindName(k) + ".";
        j["caches"][cacheKindName(k)] = {{"accesses", u(p + "accesses")},
                                         {"hits", u(p + "hits")},
                                         {"misses", u(p + "misses")},
                                         {"merged", u(p + "merged")},
                                         {"hit_rate", v(p + "hit_rate")},
                                         {"bytes_from_below", u(p + "bytes_read_below")},
                                         {"size_kib", cfg.cache(k).size_kib},
                                         {"instances", cfg.cache_sharing == CacheSharing::Shared
                                                           ? 1u
                                                           : cfg.pipelines}};
    }
    // The unit in the shading unit's place is "rgs", or "source" in a replay. A mode that does
    // not clock the units declares their activity unmeasured: its figures are null.
    for (const char* unit : {"rgs", "source", "tu", "lu", "iu", "xu"}) {
        const std::string p = std::string("units.") + unit + ".";
        if (!s.has(p + "cycles")) continue;
        auto count = [&](const std::string& name) {
            const double x = v(p + name);
            return std::isnan(x) ? nlohmann::json() : nlohmann::json(uint64_t(x));
        };
        const double util = v(p + "utilisation");
        j["units"][unit] = {
            {"cycles", count("cycles")},
            {"busy", count("busy_cycles")},
            {"stall_memory", count("stall_memory_cycles")},
            {"stall_output", count("stall_output_cycles")},
            {"idle", count("idle_cycles")},
            {"utilisation", std::isnan(util) ? nlohmann::json() : nlohmann::json(util)}};
    }
    uint64_t rays = 0;
    for (int k = 0; k < rtl::kRayKinds; ++k) {
        const std::string kind = rtl::rayKindName(rtl::RayKind(k));
        j["rays"][kind] = u("rays." + kind);
        j["packets"][kind] = u("packets." + kind);
        rays += u("rays." + kind);
    }
    j["rays"]["total"] = rays;
    j["traversal"] = {{"steps_per_ray", v("traversal.steps_per_ray")},
                      {"tests_per_ray", v("intersection.tests_per_ray")},
                      {"packet_occupancy", v("traversal.packet_occupancy")}};

    j["bounds"] = boundsJson(frameCycleBounds(s, cfg), cycles);
    return j;
}

}  // namespace rtsim
