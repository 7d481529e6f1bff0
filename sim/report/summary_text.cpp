// The text summary of a run (contract in summary_text.h).
#include "sim/report/summary_text.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>

namespace rtsim {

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
        if (!x["busy"].is_number()) continue;  // not known in this mode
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
                  "  sampled          %llu of %llu tiles measured (%llu blocks of %llu tiles in %llu "
                  "strata, %llu certain; %llu warm-up tiles before each, %llu after; seed "
                  "%llu), %llu rendered; %llu cycles simulated\n",
                  (unsigned long long)sm["measured_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["frame_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["blocks_measured"].get<uint64_t>(),
                  (unsigned long long)sm["block_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["strata"].get<uint64_t>(),
                  (unsigned long long)sm["blocks_certain"].get<uint64_t>(),
                  (unsigned long long)sm["warmup_tiles"].get<uint64_t>(),
                  (unsigned long long)sm["cooldown_tiles"].get<uint64_t>(),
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
      << ci(e["dram_read_gbps"], 1.0, "[%.3f, %.3f]") << " (t with "
      << sm["degrees_of_freedom"].get<uint64_t>() << " degrees of freedom)\n";
    for (auto it = e["caches"].begin(); it != e["caches"].end(); ++it)
        s << "  95% interval     " << it.key() << " hit rate "
          << ci(it.value()["hit_rate"], 100.0, "[%.1f%%, %.1f%%]") << "\n";
    return s.str();
}

namespace {

/// The lines of a tlm or analytic run after the chip's figures: the estimate and the hit check.
std::string modelFiguresText(const nlohmann::json& j) {
    const auto& fid = j["fidelity"];
    const std::string unit = fid["bounding_unit"].get<std::string>();
    char line[512];
    std::string s;
    // Runs recorded before the packet model had threads carry no count.
    const int threads = fid.contains("model_threads") ? fid["model_threads"].get<int>() : 1;
    if (fid.contains("events"))
        std::snprintf(line, sizeof line,
                      "  estimate         tlm event model, %llu events; busiest %s (%.0f%% "
                      "busy); model %.3f s wall on %d thread(s)\n",
                      (unsigned long long)fid["events"].get<uint64_t>(), unit.c_str(),
                      100.0 * fid["occupancy"][unit]["utilisation"].get<double>(),
                      fid["wall_seconds"].get<double>(), threads);
    else
        std::snprintf(line, sizeof line,
                      "  estimate         the tightest bound, %s (unit %s); model %.3f s wall on "
                      "%d thread(s)\n",
                      fid["bound"].get<std::string>().c_str(), unit.c_str(),
                      fid["wall_seconds"].get<double>(), threads);
    s += line;
    const auto& c = j["comparison"];
    std::snprintf(line, sizeof line,
                  "  hits vs golden   %llu lanes checked, %llu differ; image: the golden image\n",
                  (unsigned long long)c["lanes_checked"].get<uint64_t>(),
                  (unsigned long long)c["lanes_differing"].get<uint64_t>());
    s += line;
    const auto& g = j["golden"];
    std::snprintf(line, sizeof line,
                  "  golden (host)    %.3f s wall on %d thread(s), %.2f Mrays/s\n",
                  g["wall_seconds"].get<double>(), g["threads"].get<int>(),
                  g["rays_per_second"].get<double>() * 1e-6);
    s += line;
    return s;
}

/// The summary of `rtsim replay`.
std::string replaySummaryText(const nlohmann::json& j) {
    const auto& rt = j["ray_trace"];
    std::string text = "rtsim replay: " + rt["file"].get<std::string>() + " (" +
                       std::to_string(rt["packets"].get<uint64_t>()) + " packets, " +
                       std::to_string(rt["rays"].get<uint64_t>()) + " rays, pace " +
                       rt["pace"].get<std::string>() + ") on " +
                       j["scene"]["name"].get<std::string>() + "\n";
    for (const auto& h : j["hardware"]) text += "  hardware         " + h.get<std::string>() + "\n";
    if (!j["outcome"]["completed"].get<bool>())
        return text + "  OUTCOME          FAILED: " + j["outcome"]["error"].get<std::string>() + "\n";
    text += chipFiguresText(j);
    char line[160];
    std::snprintf(line, sizeof line, "  simulator        %.2f s wall, %.0f cycles/s\n",
                  j["simulator"]["wall_seconds"].get<double>(),
                  j["simulator"]["cycles_per_second"].get<double>());
    return text + line;
}

}  // namespace

std::string runSummaryText(const nlohmann::json& j) {
    if (j["command"] == "replay") return replaySummaryText(j);
    std::ostringstream s;
    char line[512];
    const std::string mode = j.contains("fidelity") && j["fidelity"].contains("mode")
                                 ? j["fidelity"]["mode"].get<std::string>()
                                 : "cycle";
    const bool model = mode != "cycle" && mode != "cycle-sampled";
    s << "rtsim run" << (model ? " --fidelity " + mode : std::string()) << ": "
      << j["scene"]["name"].get<std::string>() << " (" << j["scene"]["triangles"]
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
    if (model) {
        s << modelFiguresText(j);
        s << "  wrote            ";
        for (const auto& f2 : j["files"]) s << f2.get<std::string>() << " ";
        s << "\n";
        return s.str();
    }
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
