#include "sim/report/report_html.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/report/base64.h"
#include "sim/report/svg_chart.h"

namespace rtsim {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw std::invalid_argument(p.string() + ": cannot read");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

/// The number at j[key] (NaN if absent or not a number).
double number(const json& j, const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return kNaN;
    return j[key].get<double>();
}

std::string percent(double v) { return std::isfinite(v) ? fmt("%.1f %%", 100.0 * v) : "–"; }
std::string count(double v) {
    if (!std::isfinite(v)) return "–";
    std::string s = fmt("%.0f", v), o;
    for (size_t i = 0; i < s.size(); ++i) {
        if (i && (s.size() - i) % 3 == 0 && s[i - 1] != '-') o += ',';
        o += s[i];
    }
    return o;
}

void row(std::ostringstream& o, const std::string& name, const std::string& value) {
    o << "<tr><th>" << escapeXml(name) << "</th><td>" << escapeXml(value) << "</td></tr>\n";
}

/// The <figure> of image file `name` in DIR, embedded as a data: URI.
std::string imageFigure(const fs::path& dir, const std::string& name, const std::string& caption) {
    const std::string data = base64Encode(readFile(dir / name));
    return "<figure><img alt=\"" + escapeXml(name) + "\" src=\"data:image/png;base64," + data +
           "\"><figcaption>" + escapeXml(caption) + "</figcaption></figure>\n";
}

std::string summaryTable(const json& j) {
    std::ostringstream o;
    o << "<table class=\"summary\">\n";
    const json& f = j.value("frame", json::object());
    row(o, "frame", count(number(f, "cycles")) + " cycles at " + fmt("%.0f MHz", number(f, "clock_mhz")) +
                        " = " + fmt("%.3f ms", 1e3 * number(f, "seconds")) + ", " +
                        fmt("%.2f fps", number(f, "fps")));
    const json& d = j.value("dram", json::object());
    row(o, "DRAM", fmt("read %.3f GB/s", number(d, "read_gbps")) +
                       fmt(", write %.3f GB/s", number(d, "write_gbps")) + ", " +
                       percent(number(d, "utilisation")) + " of " +
                       fmt("%.1f GB/s peak", number(d, "peak_gbps")) + "; " +
                       count(number(d, "bytes_read")) + " bytes read, " +
                       count(number(d, "bytes_written")) + " written");
    const json& r = j.value("rays", json::object());
    row(o, "rays", count(number(r, "primary")) + " primary, " + count(number(r, "shadow")) +
                       " shadow, " + count(number(r, "reflection")) + " reflection, " +
                       count(number(r, "refraction")) + " refraction");
    const json& t = j.value("traversal", json::object());
    row(o, "per ray", fmt("%.1f traversal steps", number(t, "steps_per_ray")) +
                          fmt(", %.1f intersection tests", number(t, "tests_per_ray")) +
                          "; packet occupancy " + percent(number(t, "packet_occupancy")));
    if (j.contains("bounds"))
        row(o, "tightest bound", j["bounds"].value("tightest", std::string("?")) + " (" +
                                     count(number(j["bounds"], "tightest_cycles")) +
                                     " cycles); frame / bound " +
                                     fmt("%.2f", number(j["bounds"], "frame_over_bound")));
    if (j.contains("comparison")) {
        const json& c = j["comparison"];
        row(o, "image vs golden",
            std::string(c.value("bit_exact", false) ? "bit-exact" : "DIFFERENT") + ", " +
                count(number(c, "differing_pixels")) + " differing pixels, PSNR " +
                (c.contains("psnr_db") && c["psnr_db"].is_number() ? fmt("%.2f dB", number(c, "psnr_db"))
                                                                   : std::string("inf")));
    }
    if (j.contains("simulator"))
        row(o, "simulator", fmt("%.2f s wall", number(j["simulator"], "wall_seconds")) +
                                fmt(", %.0f cycles/s", number(j["simulator"], "cycles_per_second")));
    if (j.contains("golden"))
        row(o, "golden (host)", fmt("%.3f s wall", number(j["golden"], "wall_seconds")) +
                                    fmt(", %.2f Mrays/s", 1e-6 * number(j["golden"], "rays_per_second")));
    o << "</table>\n";
    if (j.contains("caches") && j["caches"].is_object()) {
        o << "<table class=\"caches\"><tr><th>cache</th><th>accesses</th><th>hit rate</th>"
             "<th>misses</th><th>merged</th><th>bytes from DRAM</th></tr>\n";
        for (auto it = j["caches"].begin(); it != j["caches"].end(); ++it)
            o << "<tr><th>" << escapeXml(it.key()) << "</th><td>"
              << count(number(*it, "accesses")) << "</td><td>" << percent(number(*it, "hit_rate"))
              << "</td><td>" << count(number(*it, "misses")) << "</td><td>"
              << count(number(*it, "merged")) << "</td><td>"
              << count(number(*it, "bytes_from_below")) << "</td></tr>\n";
        o << "</table>\n";
    }
    if (j.contains("units") && j["units"].is_object()) {
        o << "<table class=\"units\"><tr><th>unit</th><th>busy</th><th>stalled on memory</th>"
             "<th>stalled on output</th><th>idle</th></tr>\n";
        for (auto it = j["units"].begin(); it != j["units"].end(); ++it) {
            const double c = std::max(1.0, number(*it, "cycles"));
            o << "<tr><th>" << escapeXml(it.key()) << "</th><td>"
              << percent(number(*it, "busy") / c) << "</td><td>"
              << percent(number(*it, "stall_memory") / c) << "</td><td>"
              << percent(number(*it, "stall_output") / c) << "</td><td>"
              << percent(number(*it, "idle") / c) << "</td></tr>\n";
        }
        o << "</table>\n";
    }
    return o.str();
}

/// The time-series charts from stats.json "timeseries".
std::string timeSeriesCharts(const json& ts) {
    const json& rows = ts.value("rows", json::array());
    if (!rows.is_array() || rows.empty()) return "<p>No time series (run with --sample-every K).</p>\n";
    LineChart util{"Unit utilisation", "chip cycle", "busy / cycles", {}, {}, 0.0, 1.0};
    LineChart dram{"DRAM bandwidth", "chip cycle", "GB/s", {}, {{"read", {}}, {"write", {}}}};
    LineChart flight{"Packets in flight", "chip cycle", "packets", {}, {{"in flight", {}}}};
    LineChart hits{"Cache hit rate", "chip cycle", "hits / reads", {}, {}, 0.0, 1.0};
    const json& first = rows.front();
    std::vector<std::string> units, caches;
    const json first_units = first.value("utilisation", json::object());
    const json first_caches = first.value("caches", json::object());
    for (auto it = first_units.begin(); it != first_units.end(); ++it) units.push_back(it.key());
    for (auto it = first_caches.begin(); it != first_caches.end(); ++it) caches.push_back(it.key());
    for (const std::string& u : units) util.series.push_back({u, {}});
    for (const std::string& c : caches) hits.series.push_back({c, {}});
    for (const json& r : rows) {
        const double x = number(r, "cycle");
        for (LineChart* c : {&util, &dram, &flight, &hits}) c->x.push_back(x);
        for (size_t i = 0; i < units.size(); ++i)
            util.series[i].y.push_back(number(r.value("utilisation", json::object()), units[i].c_str()));
        const json& d = r.value("dram", json::object());
        dram.series[0].y.push_back(number(d, "read_gbps"));
        dram.series[1].y.push_back(number(d, "write_gbps"));
        flight.series[0].y.push_back(number(r, "packets_in_flight"));
        for (size_t i = 0; i < caches.size(); ++i) {
            const json& c = r.value("caches", json::object());
            hits.series[i].y.push_back(
                c.contains(caches[i]) ? number(c[caches[i]], "hit_rate") : kNaN);
        }
    }
    return "<div class=\"charts\">\n" + lineChartSvg(util) + lineChartSvg(dram) +
           lineChartSvg(flight) + lineChartSvg(hits) + "</div>\n<p class=\"note\">One point per " +
           count(number(ts, "every_cycles")) + " chip cycles (the interval's change).</p>\n";
}

/// The heat map of stats.json "tiles".
std::string tileHeatMap(const json& t) {
    const uint32_t columns = t.value("columns", 0u), rows = t.value("rows", 0u);
    std::vector<double> cycles;
    for (const json& c : t.value("cycles", json::array())) cycles.push_back(c.get<double>());
    if (columns == 0 || rows == 0 || cycles.size() != size_t(columns) * rows)
        throw std::invalid_argument("\"tiles\": expected columns x rows cycles, got " +
                                    std::to_string(cycles.size()) + " for " +
                                    std::to_string(columns) + " x " + std::to_string(rows));
    const uint32_t size = t.value("tile_size", 1u);
    return heatMapSvg(cycles, columns, rows,
                      "Cycles per tile (" + std::to_string(size) + " x " + std::to_string(size) +
                          " pixels: first packet issued to last pixel written)",
                      "cycles");
}

const char kStyle[] = R"(
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1400px; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
figure { display: inline-block; margin: 0 1em 1em 0; text-align: center; }
figure img { width: 320px; image-rendering: pixelated; border: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1em 0; }
th, td { border: 1px solid #ddd; padding: 3px 8px; text-align: left; font-size: 0.9em; }
table.caches td, table.units td { text-align: right; }
svg.chart { width: 640px; max-width: 48%; margin: 0 1% 1em 0; }
svg.heatmap { width: 640px; max-width: 100%; }
svg .title { font-size: 14px; font-weight: bold; } svg .tick { font-size: 11px; }
svg .label { font-size: 12px; } .note { color: #666; font-size: 0.85em; }
)";

/// Marks the page: body data-rendered="ok" once every image decoded and no script error was
/// seen, else data-error names what failed (headless Chromium reads these, tests/report_test).
const char kCheckScript[] = R"(
<script>
window.onerror = function (msg) { document.body.dataset.error = 'script: ' + msg; };
window.addEventListener('load', function () {
  var imgs = document.images, bad = [];
  for (var i = 0; i < imgs.length; ++i)
    if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].alt);
  if (bad.length) document.body.dataset.error = 'images not decoded: ' + bad.join(', ');
  document.body.dataset.images = String(imgs.length);
  document.body.dataset.charts = String(document.querySelectorAll('svg').length);
  if (!document.body.dataset.error) document.body.dataset.rendered = 'ok';
});
</script>
)";

}  // namespace

/// The page of a sequence (`rtsim run --frames N`): per-frame cycles, fps and DRAM traffic as
/// charts and a table, the totals, and the first and last frames' chip images.
std::string sequenceReportHtml(const fs::path& dir, const json& j) {
    const json& seq = j.value("sequence", json::object());
    const json& frames = seq.value("per_frame", json::array());
    const json& totals = seq.value("totals", json::object());
    if (!frames.is_array() || frames.empty())
        throw std::invalid_argument((dir / "sequence.json").string() + ": no frames");
    const std::string title = "rtsim run --frames: " + std::to_string(frames.size()) + " frames";
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << escapeXml(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
    o << "<h1>" << escapeXml(title) << "</h1>\n<table class=\"summary\">\n";
    row(o, "frames",
        count(double(frames.size())) + fmt(" from t = %.4g s", number(seq, "start_time")) +
            fmt(", every %.4g s", number(seq, "frame_time")));
    row(o, "cycles",
        count(number(totals, "cycles")) +
            fmt(", %.2f fps over the sequence", number(totals, "fps")));
    row(o, "DRAM",
        count(number(totals, "dram_bytes")) +
            fmt(" bytes, %.3f GB/s", number(totals, "dram_gbps")));
    row(o, "trees", fmt("%.4f s to obtain the frames' trees", number(totals, "build_seconds")));
    o << "</table>\n";
    LineChart cycles{"cycles per frame", "frame", "cycles", {}, {{"cycles", {}}}};
    LineChart fps{"frames per second", "frame", "fps", {}, {{"fps", {}}}};
    LineChart dram{"DRAM traffic per frame", "frame", "MB", {}, {{"read + written", {}}}};
    for (const json& f : frames) {
        const double k = number(f, "frame");
        cycles.x.push_back(k);
        fps.x.push_back(k);
        dram.x.push_back(k);
        cycles.series[0].y.push_back(number(f, "cycles"));
        fps.series[0].y.push_back(number(f, "fps"));
        dram.series[0].y.push_back(number(f, "dram_bytes") / 1e6);
    }
    o << "<h2>Over the sequence</h2>\n"
      << lineChartSvg(cycles) << lineChartSvg(fps) << lineChartSvg(dram);
    o << "<h2>Frames</h2>\n<table class=\"summary\">\n<tr><th>frame</th><th>time s</th>"
         "<th>cycles</th><th>fps</th><th>DRAM MB</th><th>form</th><th>tree s</th>"
         "<th>image</th></tr>\n";
    for (const json& f : frames) {
        const bool failed = f.value("exit_status", 0) == 3 || !f.contains("cycles");
        o << "<tr><td>" << count(number(f, "frame")) << "</td><td>"
          << fmt("%.4g", number(f, "time")) << "</td><td>" << count(number(f, "cycles"))
          << "</td><td>" << fmt("%.2f", number(f, "fps")) << "</td><td>" << fmt("%.3f", number(f, "dram_bytes") / 1e6) << "</td><td>"
          << escapeXml(f.value("form", std::string("-"))) << "</td><td>"
          << fmt("%.4f", number(f, "build_seconds")) << "</td><td>"
          << (failed ? "failed" : f.value("image_exact", false) ? "bit-exact" : "DIFFERS")
          << "</td></tr>\n";
    }
    o << "</table>\n";
    o << "<h2>Images</h2>\n";
    for (const json* f : {&frames.front(), &frames.back()}) {
        const std::string sub = f->value("dir", std::string());
        if (!sub.empty() && fs::is_regular_file(dir / sub / "chip.png"))
            o << imageFigure(dir / sub, "chip.png",
                             "frame " + count(number(*f, "frame")) +
                                 fmt(", t = %.4g s", number(*f, "time")));
        if (f == &frames.back() && frames.size() == 1) break;
    }
    o << kCheckScript << "</body>\n</html>\n";
    return o.str();
}

std::string runReportHtml(const std::string& dir_name) {
    const fs::path dir(dir_name);
    if (!fs::is_directory(dir))
        throw std::invalid_argument(dir_name + ": not a directory (expected a run directory, "
                                    "written by rtsim run --out DIR)");
    if (!fs::is_regular_file(dir / "stats.json") && fs::is_regular_file(dir / "sequence.json")) {
        json j;
        try {
            j = json::parse(readFile(dir / "sequence.json"));
        } catch (const json::exception& e) {
            throw std::invalid_argument((dir / "sequence.json").string() + ": not valid JSON: " +
                                        e.what());
        }
        return sequenceReportHtml(dir, j);
    }
    const fs::path stats_path = dir / "stats.json";
    if (!fs::is_regular_file(stats_path))
        throw std::invalid_argument(dir_name + ": not a run directory: no stats.json (written by "
                                    "rtsim run --out DIR)");
    json j;
    try {
        j = json::parse(readFile(stats_path));
    } catch (const json::exception& e) {
        throw std::invalid_argument(stats_path.string() + ": not valid JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("command") || !j.contains("outcome"))
        throw std::invalid_argument(stats_path.string() +
                                    ": not the stats.json of rtsim run or replay (no \"command\" "
                                    "or \"outcome\")");
    std::vector<std::string> files;
    for (const json& f : j.value("files", json::array()))
        if (f.is_string()) files.push_back(f.get<std::string>());
    auto listed = [&](const std::string& f) {
        for (const std::string& x : files)
            if (x == f) return true;
        return false;
    };

    const std::string command = j.value("command", std::string("run"));
    const json& scene = j.value("scene", json::object());
    std::string title = "rtsim " + command + ": " + scene.value("name", std::string("?"));
    if (j.contains("camera"))
        title += ", " + std::to_string(j["camera"].value("width", 0)) + " x " +
                 std::to_string(j["camera"].value("height", 0));
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << escapeXml(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
    o << "<h1>" << escapeXml(title) << "</h1>\n<p>" << count(number(scene, "triangles"))
      << " triangles; configuration: ";
    const json& sources = j.value("config_sources", json::array());
    if (sources.empty()) o << "built-in defaults";
    for (const json& s : sources) o << escapeXml(s.get<std::string>()) << " ";
    o << "</p>\n";
    const json& outcome = j["outcome"];
    if (!outcome.value("completed", false))
        o << "<p class=\"failed\"><strong>The simulation failed:</strong> "
          << escapeXml(outcome.value("error", std::string())) << "</p>\n";

    if (listed("chip.png") || listed("golden.png") || listed("diff.png")) {
        o << "<h2>Images</h2>\n";
        if (listed("chip.png")) o << imageFigure(dir, "chip.png", "chip (simulated DRAM framebuffer)");
        if (listed("golden.png")) o << imageFigure(dir, "golden.png", "golden model");
        if (listed("diff.png")) o << imageFigure(dir, "diff.png", "|chip - golden| (black = equal)");
    }
    if (outcome.value("completed", false)) {
        o << "<h2>Summary</h2>\n" << summaryTable(j);
    }
    o << "<h2>Over time</h2>\n";
    if (j.contains("timeseries"))
        o << timeSeriesCharts(j["timeseries"]);
    else
        o << "<p>No time series (run with --sample-every K).</p>\n";
    if (j.contains("tiles")) o << "<h2>Cycles per tile</h2>\n" << tileHeatMap(j["tiles"]);
    o << "<h2>Hardware</h2>\n<ul>\n";
    for (const json& h : j.value("hardware", json::array()))
        o << "<li>" << escapeXml(h.get<std::string>()) << "</li>\n";
    o << "</ul>\n" << kCheckScript << "</body>\n</html>\n";
    return o.str();
}

}  // namespace rtsim
