#include "sim/run_report.h"

#include <algorithm>
#include <optional>
#include <cstdio>
#include <sstream>

#include "datapath/chip_formats.h"
#include "golden/tracer.h"
#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "sim/chip.h"
#include "sim/output_files.h"
#include "sim/report_json.h"
#include "traces/time_series.h"

namespace rtsim {

void addRunResults(nlohmann::json& j, const std::string& dir, const Chip& chip,
                   const rtl::StatsRegistry& stats, std::vector<std::string> files, int status) {
    if (const traces::TimeSeries* ts = chip.timeSeries()) {
        j["timeseries"] = ts->toJson();
        writeFileAtomic(dir + "/timeseries.csv", ts->toCsv());
        files.push_back("timeseries.csv");
    }
    j["stats"] = stats.toJson();
    files.push_back("stats.json");
    files.push_back("summary.txt");
    j["files"] = files;
    j["exit_status"] = status;
}

void writeRunResults(const std::string& dir, const nlohmann::json& j, const std::string& text) {
    writeFileAtomic(dir + "/stats.json", j.dump(2) + "\n");
    writeFileAtomic(dir + "/summary.txt", text);
    std::fputs(text.c_str(), stdout);
}

nlohmann::json runHeaderJson(const PreparedScene& p, const Effects& fx, const KdTree& tree,
                             const nlohmann::json& image_json, const ConfiguredChip& cc) {
    nlohmann::json j;
    j["command"] = "run";
    j["scene"] = {{"name", p.scene.name}, {"source", p.scene.source},
                  {"triangles", p.scene.triangles.size()}};
    j["camera"] = toJson(p.camera);
    j["camera_origin"] = p.camera_origin;
    j["effects"] = toJson(fx);
    j["kdtree"] = toJson(tree.stats);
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

double dramPeakBytesPerSecond(const mem::DramConfig& d) {
    if (d.model == mem::DramModel::Simple) return double(d.channels) * d.bandwidth_gbps * 1e9;
    return double(d.channels) * double(d.bus_bytes) * 2.0 * d.clock_mhz * 1e6;
}

nlohmann::json frameBounds(const rtl::StatsRegistry& s, const ChipConfig& cfg) {
    auto v = [&](const std::string& name) { return s.value(name); };
    // Each pipeline starts at most one traversal step per cycle, iu.lanes tests per cycle and
    // generates rays_per_cycle primary rays per cycle; the pipelines' average work bounds the
    // busiest one from below. DRAM moves at most its peak.
    double steps = 0, tests = 0;
    for (uint32_t p = 0; p < cfg.pipelines; ++p) {
        const std::string n = "pipeline" + std::to_string(p) + ".";
        steps += v(n + "tu.traversal_steps");
        tests += v(n + "iu.lane_tests");
    }
    const double n = cfg.pipelines;
    const double peak = dramPeakBytesPerSecond(cfg.dram);
    nlohmann::json b;
    b["dram_bandwidth"] = (v("dram.bytes_read") + v("dram.bytes_written")) /
                          (peak / (cfg.clock_mhz * 1e6));
    b["traversal_steps"] = steps / n;
    b["intersection_tests"] = tests / (n * cfg.intersection.lanes);
    b["ray_generation"] = v("rays.primary") / (n * cfg.shading.rays_per_cycle);
    return b;
}

std::pair<std::string, double> tightestBound(const nlohmann::json& bounds) {
    std::string bound = "dram_bandwidth";
    double best = 0;
    for (auto it = bounds.begin(); it != bounds.end(); ++it)
        if (it.value().get<double>() > best) {
            best = it.value().get<double>();
            bound = it.key();
        }
    return {bound, best};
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
    auto registered = [&](const std::string& name) {
        for (const rtl::StatInfo& i : s.stats())
            if (i.name == name) return true;
        return false;
    };
    // The unit in the shading unit's place is "rgs", or "source" in a replay.
    for (const char* unit : {"rgs", "source", "tu", "lu", "iu"}) {
        const std::string p = std::string("units.") + unit + ".";
        if (!registered(p + "cycles")) continue;
        j["units"][unit] = {{"cycles", u(p + "cycles")},
                            {"busy", u(p + "busy_cycles")},
                            {"stall_memory", u(p + "stall_memory_cycles")},
                            {"stall_output", u(p + "stall_output_cycles")},
                            {"idle", u(p + "idle_cycles")},
                            {"utilisation", v(p + "utilisation")}};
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

    j["bounds"] = boundsJson(frameBounds(s, cfg), cycles);
    return j;
}

std::string chipFiguresText(const nlohmann::json& j) {
    std::ostringstream s;
    char line[512];
    const auto& f = j["frame"];
    std::snprintf(line, sizeof line, "  frame            %llu cycles at %.0f MHz = %.3f ms: %.2f fps\n",
                  (unsigned long long)f["cycles"].get<uint64_t>(), f["clock_mhz"].get<double>(),
                  f["seconds"].get<double>() * 1e3, f["fps"].get<double>());
    s << line;
    const auto& d = j["dram"];
    std::snprintf(line, sizeof line,
                  "  DRAM             read %.2f MB/frame (%.3f GB/s), write %.2f MB/frame (%.3f GB/s); "
                  "%.1f%% of %.1f GB/s peak\n",
                  d["bytes_read"].get<double>() / 1e6, d["read_gbps"].get<double>(),
                  d["bytes_written"].get<double>() / 1e6, d["write_gbps"].get<double>(),
                  100.0 * d["utilisation"].get<double>(), d["peak_gbps"].get<double>());
    s << line;
    for (auto it = j["caches"].begin(); it != j["caches"].end(); ++it) {
        const auto& c = it.value();
        std::snprintf(line, sizeof line,
                      "  cache %-10s %12llu accesses, %5.1f%% hits, %10llu misses, %8llu merged, "
                      "%.2f MB from DRAM\n",
                      it.key().c_str(), (unsigned long long)c["accesses"].get<uint64_t>(),
                      100.0 * c["hit_rate"].get<double>(),
                      (unsigned long long)c["misses"].get<uint64_t>(),
                      (unsigned long long)c["merged"].get<uint64_t>(),
                      c["bytes_from_below"].get<double>() / 1e6);
        s << line;
    }
    for (auto it = j["units"].begin(); it != j["units"].end(); ++it) {
        const auto& x = it.value();
        const double c = std::max(1.0, x["cycles"].get<double>());
        std::snprintf(line, sizeof line,
                      "  unit %-6s      busy %5.1f%%, stalled on memory %5.1f%%, on output %5.1f%%, "
                      "idle (input empty) %5.1f%%\n",
                      it.key().c_str(), 100.0 * x["busy"].get<double>() / c,
                      100.0 * x["stall_memory"].get<double>() / c,
                      100.0 * x["stall_output"].get<double>() / c, 100.0 * x["idle"].get<double>() / c);
        s << line;
    }
    const auto& r = j["rays"];
    std::snprintf(line, sizeof line,
                  "  rays             %llu primary, %llu shadow, %llu reflection, %llu refraction\n",
                  (unsigned long long)r["primary"].get<uint64_t>(),
                  (unsigned long long)r["shadow"].get<uint64_t>(),
                  (unsigned long long)r["reflection"].get<uint64_t>(),
                  (unsigned long long)r["refraction"].get<uint64_t>());
    s << line;
    const auto& t = j["traversal"];
    std::snprintf(line, sizeof line,
                  "  per ray          %.1f traversal steps, %.1f intersection tests; packet "
                  "occupancy %.1f%%\n",
                  t["steps_per_ray"].get<double>(), t["tests_per_ray"].get<double>(),
                  100.0 * t["packet_occupancy"].get<double>());
    s << line;
    const auto& b = j["bounds"];
    std::snprintf(line, sizeof line,
                  "  bound            tightest: %s (%.0f cycles); frame takes %.2fx that\n",
                  b["tightest"].get<std::string>().c_str(), b["tightest_cycles"].get<double>(),
                  b["frame_over_bound"].get<double>());
    s << line;
    return s.str();
}

std::string sampledFiguresText(const nlohmann::json& sm) {
    std::ostringstream s;
    char line[512];
    std::snprintf(line, sizeof line,
                  "  sampled          %llu of %llu tiles measured (%llu chunks of %llu, %llu warm-up "
                  "tiles each, seed %llu), %llu rendered; %llu cycles simulated\n",
                  (unsigned long long)sm["measured_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["frame_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["chunks"].get<uint64_t>(),
                  (unsigned long long)sm["chunk_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["warmup_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["seed"].get<uint64_t>(),
                  (unsigned long long)sm["rendered_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["simulated_cycles"].get<uint64_t>());
    s << line;
    auto ci = [](const nlohmann::json& e, double scale, const char* fmt) {
        if (!e["ci95_low"].is_number() || !e["ci95_high"].is_number())
            return std::string("no interval");
        char b[128];
        std::snprintf(b, sizeof b, fmt, e["ci95_low"].get<double>() * scale,
                      e["ci95_high"].get<double>() * scale);
        return std::string(b);
    };
    const auto& e = sm["estimates"];
    s << "  95% interval     cycles " << ci(e["cycles"], 1.0, "[%.0f, %.0f]") << ", fps "
      << ci(e["fps"], 1.0, "[%.2f, %.2f]") << ", DRAM read GB/s "
      << ci(e["dram_read_gbps"], 1.0, "[%.3f, %.3f]") << "\n";
    for (auto it = e["caches"].begin(); it != e["caches"].end(); ++it)
        s << "  95% interval     " << it.key() << " hit rate "
          << ci(it.value()["hit_rate"], 100.0, "[%.1f%%, %.1f%%]") << "\n";
    return s.str();
}

std::string runSummaryText(const nlohmann::json& j) {
    std::ostringstream s;
    char line[512];
    s << "rtsim run: " << j["scene"]["name"].get<std::string>() << " (" << j["scene"]["triangles"]
      << " triangles), " << j["camera"]["width"] << "x" << j["camera"]["height"] << "\n";
    s << "  configuration    ";
    for (const auto& src : j["config_sources"]) s << src.get<std::string>() << " ";
    if (j["config_sources"].empty()) s << "built-in defaults";
    s << "\n";
    std::string fx;
    for (const auto& n : j["effects"]["list"]) fx += (fx.empty() ? "" : ", ") + n.get<std::string>();
    s << "  effects          " << fx << "; max depth " << j["effects"]["max_depth"] << "\n";
    if (j.contains("formats")) {
        const auto& fm = j["formats"];
        const std::string tf = fm["traversal"].get<std::string>();
        const std::string itf = fm["intersection"].get<std::string>();
        s << "  formats          traversal " << tf
          << (fm["traversal_conservative"].get<bool>() ? " (conservative)" : "")
          << ", intersection " << itf
          << (tf == "float" && itf == "float" ? " (the chip's float datapaths)"
                                              : "; the golden model in the same formats")
          << "\n";
    }
    for (const auto& h : j["hardware"]) s << "  hardware         " << h.get<std::string>() << "\n";
    const auto& o = j["outcome"];
    if (!o["completed"].get<bool>()) {
        s << "  OUTCOME          FAILED: " << o["error"].get<std::string>() << "\n";
        return s.str();
    }
    s << chipFiguresText(j);
    if (j.contains("sampling")) s << sampledFiguresText(j["sampling"]);
    const auto& f = j["frame"];
    const auto& sim = j["simulator"];
    const auto& g = j["golden"];
    std::snprintf(line, sizeof line,
                  "  simulator        %.2f s wall, %.0f cycles/s, %.0f rays/s\n"
                  "  golden (host)    %.3f s wall on %d thread(s), %.2f Mrays/s: %.1f fps on this "
                  "host vs %.2f fps for the chip\n"
                  "  simulation / golden wall time  %.1fx\n",
                  sim["wall_seconds"].get<double>(), sim["cycles_per_second"].get<double>(),
                  sim["rays_per_second"].get<double>(), g["wall_seconds"].get<double>(),
                  g["threads"].get<int>(), g["rays_per_second"].get<double>() * 1e-6,
                  g["fps"].get<double>(), f["fps"].get<double>(),
                  sim["wall_over_golden"].get<double>());
    s << line;
    const auto& c = j["comparison"];
    std::snprintf(line, sizeof line,
                  "  image vs golden  %s: %llu differing pixels, PSNR %s dB, max |diff| %.3g\n",
                  c["bit_exact"].get<bool>() ? "BIT-EXACT" : "DIFFERENT",
                  (unsigned long long)c["differing_pixels"].get<uint64_t>(),
                  c["psnr_db"].is_null() ? "inf"
                                         : std::to_string(c["psnr_db"].get<double>()).c_str(),
                  c["max_abs_diff"].get<double>());
    s << line;
    s << "  wrote            ";
    for (const auto& f2 : j["files"]) s << f2.get<std::string>() << " ";
    s << "\n";
    return s.str();
}

}  // namespace rtsim
