// Gathering the headline statistics of every run of a sweep into one table.
#include "sim/study/sweep_results.h"

#include <cstdio>
#include <set>

#include "sim/util/output_files.h"

namespace rtsim {

namespace {

/// j[a][b] or null.
nlohmann::json field(const nlohmann::json& j, const char* a, const char* b) {
    if (!j.is_object() || !j.contains(a) || !j[a].is_object() || !j[a].contains(b)) return nullptr;
    return j[a][b];
}

/// The value of a dotted key in the resolved configuration JSON, or null.
nlohmann::json configValue(const nlohmann::json& config, const std::string& key) {
    const nlohmann::json* node = &config;
    size_t start = 0;
    while (true) {
        const size_t dot = key.find('.', start);
        const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
        if (!node->is_object() || !node->contains(part)) return nullptr;
        node = &(*node)[part];
        if (dot == std::string::npos) return *node;
        start = dot + 1;
    }
}

std::string csvCell(const nlohmann::json& v) {
    if (v.is_null()) return "";
    std::string s;
    if (v.is_string()) {
        s = v.get<std::string>();
    } else if (v.is_number_float()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
        s = buf;
    } else {
        s = v.dump();
    }
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

}  // namespace

ResultRow headlineColumns(const nlohmann::json& stats) {
    ResultRow row;
    row.emplace_back("frame.cycles", field(stats, "frame", "cycles"));
    row.emplace_back("frame.fps", field(stats, "frame", "fps"));
    row.emplace_back("dram.read_gbps", field(stats, "dram", "read_gbps"));
    row.emplace_back("dram.write_gbps", field(stats, "dram", "write_gbps"));
    double cache_kib = 0;
    if (stats.contains("caches") && stats["caches"].is_object())
        for (auto it = stats["caches"].begin(); it != stats["caches"].end(); ++it) {
            row.emplace_back("caches." + it.key() + ".hit_rate", it.value().value("hit_rate", 0.0));
            cache_kib += it.value().value("size_kib", 0.0) * it.value().value("instances", 1.0);
        }
    if (stats.contains("units") && stats["units"].is_object())
        for (auto it = stats["units"].begin(); it != stats["units"].end(); ++it)
            row.emplace_back("units." + it.key() + ".utilisation",
                             it.value().value("utilisation", 0.0));
    row.emplace_back("area.cache_kib", cache_kib);
    row.emplace_back("comparison.bit_exact", field(stats, "comparison", "bit_exact"));
    row.emplace_back("simulator.wall_seconds", field(stats, "simulator", "wall_seconds"));
    return row;
}

std::vector<ResultRow> sweepResultRows(const std::string& sweep_dir, const SweepSpec& spec,
                                       const std::vector<RunRecord>& records) {
    std::vector<ResultRow> rows;
    for (size_t i = 0; i < spec.runs.size(); ++i) {
        const SweepRun& run = spec.runs[i];
        const RunRecord rec = i < records.size() ? records[i] : RunRecord{};
        nlohmann::json stats;
        if (rec.finished()) stats = readJsonOrNull(runDirectory(sweep_dir, run.index) + "/stats.json");
        ResultRow row;
        row.emplace_back("index", run.index);
        row.emplace_back("status", rec.status);
        row.emplace_back("exit_status", rec.exit_status);
        row.emplace_back("scene", run.scene.scene);
        row.emplace_back("width", stats.is_null() ? nlohmann::json(run.scene.width)
                                                  : field(stats, "camera", "width"));
        row.emplace_back("height", stats.is_null() ? nlohmann::json(run.scene.height)
                                                   : field(stats, "camera", "height"));
        if (spec.has_combine) row.emplace_back("combination", run.combination);
        for (const std::string& key : spec.swept_keys) {
            nlohmann::json v = stats.is_null() ? nlohmann::json() : configValue(stats["config"], key);
            if (v.is_null() && !run.value(key).empty()) {
                // Not run (or failed): the value as the sweep file gave it.
                const std::string text = run.value(key);
                try {
                    v = nlohmann::json::parse(text);
                } catch (const nlohmann::json::exception&) {
                    v = text;
                }
            }
            row.emplace_back(key, v);
        }
        if (!stats.is_null())
            for (auto& c : headlineColumns(stats)) row.push_back(std::move(c));
        rows.push_back(std::move(row));
    }
    return rows;
}

std::string resultsCsv(const std::vector<ResultRow>& rows) {
    std::vector<std::string> columns;
    std::set<std::string> seen;
    for (const ResultRow& r : rows)
        for (const auto& [k, v] : r)
            if (seen.insert(k).second) columns.push_back(k);
    std::string out;
    for (size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csvCell(columns[c]);
    out += "\n";
    for (const ResultRow& r : rows) {
        for (size_t c = 0; c < columns.size(); ++c) {
            nlohmann::json v;
            for (const auto& [k, x] : r)
                if (k == columns[c]) v = x;
            out += (c ? "," : "") + csvCell(v);
        }
        out += "\n";
    }
    return out;
}

std::string resultsJsonLines(const std::vector<ResultRow>& rows) {
    std::string out;
    for (const ResultRow& r : rows) {
        nlohmann::ordered_json j = nlohmann::ordered_json::object();
        for (const auto& [k, v] : r) j[k] = v;
        out += j.dump() + "\n";
    }
    return out;
}

void writeSweepResults(const std::string& sweep_dir, const SweepSpec& spec,
                       const std::vector<RunRecord>& records) {
    const std::vector<ResultRow> rows = sweepResultRows(sweep_dir, spec, records);
    writeFileAtomic(sweep_dir + "/results.csv", resultsCsv(rows));
    writeFileAtomic(sweep_dir + "/results.jsonl", resultsJsonLines(rows));
}

}  // namespace rtsim
