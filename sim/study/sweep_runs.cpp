// Run directories of a sweep: parameters, verification of results and records.
#include "sim/study/sweep_runs.h"

#include <cstdio>
#include <deque>
#include <fstream>

#include "rtl_model/params.h"
#include "sim/config/chip_config.h"

namespace rtsim {

std::string runDirectory(const std::string& sweep_dir, int index) {
    char name[32];
    std::snprintf(name, sizeof name, "%04d", index);
    return sweep_dir + "/runs/" + name;
}

nlohmann::json runParametersJson(const SweepSpec& spec, const SweepRun& run) {
    nlohmann::json settings = nlohmann::json::object();
    for (const auto& [k, v] : run.settings) settings[k] = v;
    return {{"index", run.index},
            {"product_index", run.product_index},
            {"scene", run.scene.scene},
            {"width", run.scene.width},
            {"height", run.scene.height},
            {"base", run.base},
            {"combination", run.combination},
            {"settings", settings},
            {"run_arguments", sweepRunArguments(spec, run)}};
}

nlohmann::json expectedRunConfig(const SweepRun& run) {
    ConfiguredChip cc;
    std::vector<std::string> sets;
    for (const auto& [k, v] : run.settings) sets.push_back(k + "=" + v);
    configureChip(cc, run.base, sets);
    return cc.registry.resolvedJson();
}

nlohmann::json readJsonOrNull(const std::string& path) {
    std::ifstream in(path);
    if (!in) return nullptr;
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
        return nullptr;
    }
}

bool runResultComplete(const std::string& run_dir, const SweepSpec& spec, const SweepRun& run,
                       std::string* why) {
    auto reason = [&](const std::string& s) {
        if (why) *why = s;
        return false;
    };
    const nlohmann::json params = readJsonOrNull(run_dir + "/run.json");
    if (params.is_null()) return reason("no readable run.json");
    if (params != runParametersJson(spec, run)) return reason("run.json has other parameters");
    const nlohmann::json stats = readJsonOrNull(run_dir + "/stats.json");
    if (stats.is_null()) return reason("no readable stats.json");
    try {
        if (!stats.at("outcome").at("completed").get<bool>())
            return reason("stats.json: the simulation did not complete");
        if (stats.at("config") != expectedRunConfig(run))
            return reason("stats.json: the resolved configuration differs from the run's");
        if (run.scene.width > 0 && stats.at("camera").at("width").get<int>() != run.scene.width)
            return reason("stats.json: other image width");
        if (run.scene.height > 0 && stats.at("camera").at("height").get<int>() != run.scene.height)
            return reason("stats.json: other image height");
        const int status = stats.at("exit_status").get<int>();
        if (status != 0 && status != 1) return reason("stats.json: exit status " +
                                                      std::to_string(status));
        stats.at("frame").at("cycles").get<double>();
    } catch (const nlohmann::json::exception& e) {
        return reason(std::string("stats.json: incomplete (") + e.what() + ")");
    }
    return true;
}

std::string fileTail(const std::string& path, int lines) {
    std::ifstream in(path);
    if (!in) return "";
    std::deque<std::string> last;
    std::string line;
    while (std::getline(in, line)) {
        last.push_back(line);
        if (int(last.size()) > lines) last.pop_front();
    }
    std::string out;
    for (const std::string& l : last) out += l + "\n";
    if (out.size() > 4000) out = out.substr(out.size() - 4000);
    return out;
}

nlohmann::json toJson(const RunRecord& r) {
    return {{"status", r.status},         {"exit_status", r.exit_status},
            {"error", r.error},           {"log_tail", r.log_tail},
            {"attempts", r.attempts},     {"resumed", r.resumed},
            {"wall_seconds", r.wall_seconds}};
}

RunRecord runRecordFromJson(const nlohmann::json& j) {
    RunRecord r;
    if (!j.is_object()) return r;
    r.status = j.value("status", r.status);
    r.exit_status = j.value("exit_status", r.exit_status);
    r.error = j.value("error", r.error);
    r.log_tail = j.value("log_tail", r.log_tail);
    r.attempts = j.value("attempts", r.attempts);
    r.resumed = j.value("resumed", r.resumed);
    r.wall_seconds = j.value("wall_seconds", r.wall_seconds);
    return r;
}

RunRecord inspectRunDirectory(const std::string& run_dir, const SweepSpec& spec,
                              const SweepRun& run) {
    RunRecord r = runRecordFromJson(readJsonOrNull(run_dir + "/status.json"));
    std::string why;
    if (runResultComplete(run_dir, spec, run, &why)) {
        const nlohmann::json stats = readJsonOrNull(run_dir + "/stats.json");
        r.exit_status = stats.at("exit_status").get<int>();
        r.status = r.exit_status == 0 ? "ok" : "differs";
        r.error = r.exit_status == 0 ? "" : "the chip's image differs from the golden image";
    } else if (r.status != "failed") {
        r.status = "missing";
        r.error = why;
    }
    return r;
}

nlohmann::json sweepManifestJson(const SweepSpec& spec, const std::vector<RunRecord>& records) {
    nlohmann::json runs = nlohmann::json::array();
    for (size_t i = 0; i < spec.runs.size(); ++i) {
        nlohmann::json j = runParametersJson(spec, spec.runs[i]);
        j["record"] = toJson(i < records.size() ? records[i] : RunRecord{});
        runs.push_back(j);
    }
    return {{"sweep_file", spec.path},
            {"base", spec.base},
            {"product_size", spec.product_size},
            {"swept_keys", spec.swept_keys},
            {"runs", runs}};
}

}  // namespace rtsim
