#include "sim/study/fidelity_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rtsim {

namespace {

double number(const nlohmann::json& v, double fallback = 0.0) {
    return v.is_number() ? v.get<double>() : fallback;
}

/// The [low, high] interval of a sampling estimate {"value", "ci95_low", "ci95_high"}, or null.
nlohmann::json interval(const nlohmann::json& estimate, double scale = 1.0) {
    if (!estimate.is_object() || !estimate.value("ci95_low", nlohmann::json()).is_number() ||
        !estimate.value("ci95_high", nlohmann::json()).is_number())
        return nullptr;  // no interval, or one without an upper end (fps of a zero-cycle bound)
    return {estimate["ci95_low"].get<double>() * scale, estimate["ci95_high"].get<double>() * scale};
}

const nlohmann::json& at(const nlohmann::json& j, std::initializer_list<const char*> path) {
    static const nlohmann::json none;
    const nlohmann::json* p = &j;
    for (const char* k : path) {
        if (!p->is_object() || !p->contains(k)) return none;
        p = &(*p)[k];
    }
    return *p;
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

std::string ciText(const nlohmann::json& ci, const char* f) {
    if (!ci.is_array()) return "";
    return "[" + fmt(f, ci[0].get<double>()) + ", " + fmt(f, ci[1].get<double>()) + "]";
}

nlohmann::json figureJson(const FidelityFigure& f, bool is_reference) {
    return {{"value", f.value},
            {"error", is_reference ? nlohmann::json() : nlohmann::json(f.error)},
            {"ci95", f.ci95}};
}

}  // namespace

std::vector<FidelityMode> fidelityModes(const std::string& list, const std::string& sample,
                                        uint64_t seed, uint32_t seeds,
                                        const std::vector<std::string>& design) {
    if (seeds == 0) throw std::invalid_argument("--seeds: at least 1");
    std::vector<FidelityMode> modes;
    std::stringstream ss(list);
    std::string name;
    bool has_cycle = false;
    while (std::getline(ss, name, ',')) {
        if (name.empty()) continue;
        FidelityMode m{name, {}};
        if (name == "cycle-sampled" || name == "tlm-sampled") {
            for (uint32_t k = 0; k < seeds; ++k) {
                const std::string s = std::to_string(seed + k);
                FidelityMode ms{seeds > 1 ? name + ".s" + s : name, {}};
                if (name == "tlm-sampled") ms.args = {"--fidelity", "tlm"};
                ms.args.insert(ms.args.end(), {"--sample", sample, "--seed", s});
                ms.args.insert(ms.args.end(), design.begin(), design.end());
                ms.calibrated = name == "cycle-sampled";
                modes.push_back(ms);
            }
            continue;
        }
        if (name == "cycle") {
            has_cycle = true;
        } else if (name == "tlm" || name == "analytic") {
            m.args = {"--fidelity", name};
        } else {
            throw std::invalid_argument("--modes: unknown mode '" + name +
                                        "' (expected cycle, cycle-sampled, tlm, tlm-sampled, analytic)");
        }
        modes.push_back(m);
    }
    if (!has_cycle)
        throw std::invalid_argument("--modes: 'cycle' (the reference of every error) is missing");
    // The reference first: the others' errors and speed-ups are relative to it.
    std::stable_partition(modes.begin(), modes.end(),
                          [](const FidelityMode& m) { return m.name == "cycle"; });
    return modes;
}

FidelityRow fidelityRow(const std::string& mode, const nlohmann::json& j, int exit_status,
                        double process_seconds, const FidelityRow* ref) {
    FidelityRow r;
    r.mode = mode;
    r.exit_status = exit_status;
    r.process_seconds = process_seconds;
    r.ok = j.is_object() && at(j, {"outcome", "completed"}).is_boolean() &&
           j["outcome"]["completed"].get<bool>() && j.contains("frame");
    if (!r.ok) return r;
    const nlohmann::json& fid = at(j, {"fidelity"});
    r.wall_seconds = number(at(fid, {"wall_seconds"}), number(at(j, {"simulator", "wall_seconds"})));
    // A run that reused a stored phase one (--sample-phase-one) is charged the time that phase
    // one took, so that every row is the cost of one run on its own.
    if (at(fid, {"phase_one", "reused"}) == true && at(fid, {"calibration_beside_chip"}) == false)
        r.wall_seconds += number(at(fid, {"phase_one", "seconds"}));
    const nlohmann::json& est = at(j, {"sampling", "estimates"});
    r.fps.value = number(at(j, {"frame", "fps"}));
    r.fps.ci95 = interval(at(est, {"fps"}));
    // The analytic mode's error band (in cycles) as an fps range, in the interval's place.
    const nlohmann::json& band = at(j, {"bounds", "band_cycles"});
    if (r.fps.ci95.is_null() && band.is_array() && band[0].get<double>() > 0) {
        const double hz = number(at(j, {"frame", "clock_mhz"})) * 1e6;
        r.fps.ci95 = {hz / band[1].get<double>(), hz / band[0].get<double>()};
    }
    r.dram_gbps.value = number(at(j, {"dram", "read_gbps"})) + number(at(j, {"dram", "write_gbps"}));
    r.dram_gbps.ci95 = interval(at(est, {"dram_gbps"}));
    if (j.contains("caches"))
        for (auto it = j["caches"].begin(); it != j["caches"].end(); ++it) {
            FidelityFigure f;
            f.value = number(it.value()["hit_rate"], std::nan(""));
            f.ci95 = interval(at(est, {"caches"}).is_object() && est["caches"].contains(it.key())
                                  ? est["caches"][it.key()]["hit_rate"]
                                  : nlohmann::json());
            r.hit_rates.emplace_back(it.key(), f);
        }
    // The image: the chip's framebuffer (cycle; its rendered tiles when sampled), or, where
    // the mode makes none (tlm, analytic), whether its packets' hits equal the golden model's.
    r.image_exact = at(j, {"comparison", "bit_exact"});
    r.image_note = j.contains("sampling") ? "rendered tiles" : "frame";
    if (r.image_exact.is_null() && at(j, {"comparison", "hits_match_golden"}).is_boolean()) {
        r.image_exact = j["comparison"]["hits_match_golden"];
        r.image_note = "golden image; packet hits vs golden";
    }
    r.bound = at(fid, {"bounding_unit"}).is_string()      ? fid["bounding_unit"].get<std::string>()
              : at(j, {"bounds", "tightest"}).is_string() ? j["bounds"]["tightest"].get<std::string>()
                                                          : "";
    if (ref && ref->ok) {
        r.speedup = r.wall_seconds > 0 ? ref->wall_seconds / r.wall_seconds : 0.0;
        r.fps.error = ref->fps.value > 0 ? r.fps.value / ref->fps.value - 1.0 : 0.0;
        r.dram_gbps.error = ref->dram_gbps.value > 0 ? r.dram_gbps.value / ref->dram_gbps.value - 1.0 : 0.0;
        for (auto& [kind, f] : r.hit_rates)
            for (const auto& [rk, rf] : ref->hit_rates)
                if (rk == kind) f.error = f.value - rf.value;
    } else if (!ref) {
        r.speedup = 1.0;
    }
    return r;
}

std::string fidelityText(const std::vector<FidelityRow>& rows, const std::string& title) {
    std::ostringstream s;
    s << title << "\n";
    char line[1024];
    std::snprintf(line, sizeof line, "%-14s %9s %9s %9s %9s %8s %-20s %9s %8s %-18s", "mode",
                  "wall s", "process s", "speed-up", "fps", "error", "fps 95% CI", "DRAM GB/s",
                  "error", "GB/s 95% CI");
    s << line;
    if (!rows.empty())
        for (const auto& kf : rows.front().hit_rates) {
            std::snprintf(line, sizeof line, " %12s %9s", (kf.first + " hit").c_str(), "error");
            s << line;
        }
    s << "  image\n";
    for (const FidelityRow& r : rows) {
        if (!r.ok) {
            std::snprintf(line, sizeof line, "%-14s FAILED (exit status %d) %s\n", r.mode.c_str(),
                          r.exit_status, r.error.c_str());
            s << line;
            continue;
        }
        const bool ref = &r == &rows.front();
        std::snprintf(line, sizeof line, "%-14s %9.3f %9.2f %8.1fx %9.2f %8s %-20s %9.3f %8s %-18s",
                      r.mode.c_str(), r.wall_seconds, r.process_seconds, r.speedup, r.fps.value,
                      ref ? "-" : fmt("%+.2f%%", 100.0 * r.fps.error).c_str(),
                      ciText(r.fps.ci95, "%.2f").c_str(), r.dram_gbps.value,
                      ref ? "-" : fmt("%+.2f%%", 100.0 * r.dram_gbps.error).c_str(),
                      ciText(r.dram_gbps.ci95, "%.3f").c_str());
        s << line;
        for (const auto& [kind, f] : r.hit_rates) {
            if (ref)
                std::snprintf(line, sizeof line, " %11.2f%% %9s", 100.0 * f.value, "-");
            else
                std::snprintf(line, sizeof line, " %11.2f%% %+7.2fpp", 100.0 * f.value,
                              100.0 * f.error);
            s << line;
        }
        s << "  "
          << (r.image_exact.is_boolean() ? (r.image_exact.get<bool>() ? "exact" : "DIFFERS")
                                         : "none")
          << " (" << r.image_note << ")";
        if (!r.bound.empty()) s << "; bound " << r.bound;
        s << "\n";
    }
    s << "speed-up: the cycle mode's wall time over the mode's; errors against cycle (hit rates "
         "in percentage points); 95% CI where sampled; analytic: its error band instead (the two "
         "busiest units overlapping fully .. not at all)\n";
    return s.str();
}

nlohmann::json fidelityJson(const std::vector<FidelityRow>& rows, const nlohmann::json& context) {
    nlohmann::json j = context;
    j["modes"] = nlohmann::json::array();
    for (const FidelityRow& r : rows) {
        const bool ref = &r == &rows.front();
        nlohmann::json m = {{"mode", r.mode}, {"ok", r.ok}, {"exit_status", r.exit_status}};
        if (!r.ok) {
            m["error"] = r.error;
            j["modes"].push_back(m);
            continue;
        }
        m["wall_seconds"] = r.wall_seconds;
        m["process_seconds"] = r.process_seconds;
        m["speedup"] = r.speedup;
        m["fps"] = figureJson(r.fps, ref);
        m["dram_gbps"] = figureJson(r.dram_gbps, ref);
        for (const auto& [kind, f] : r.hit_rates) m["hit_rates"][kind] = figureJson(f, ref);
        m["image_exact"] = r.image_exact;
        m["image"] = r.image_note;
        m["bound"] = r.bound;
        j["modes"].push_back(m);
    }
    return j;
}

std::vector<FidelitySeedSummary> fidelitySeedSummaries(const std::vector<FidelityRow>& rows) {
    std::vector<FidelitySeedSummary> out;
    if (rows.empty() || !rows.front().ok) return out;
    const double ref_fps = rows.front().fps.value;
    for (const char* base : {"cycle-sampled", "tlm-sampled"}) {
        FidelitySeedSummary s;
        s.mode = base;
        std::vector<double> abs_err, speedups;
        for (const FidelityRow& r : rows) {
            if (r.mode != base && r.mode.rfind(std::string(base) + ".s", 0) != 0) continue;
            if (!r.ok) continue;
            ++s.runs;
            s.fps_errors.push_back(r.fps.error);
            abs_err.push_back(std::fabs(r.fps.error));
            speedups.push_back(r.speedup);
            if (std::fabs(r.fps.error) > std::fabs(s.worst_error)) s.worst_error = r.fps.error;
            if (r.fps.ci95.is_array() && r.fps.ci95[0].get<double>() <= ref_fps &&
                ref_fps <= r.fps.ci95[1].get<double>())
                ++s.covered;
        }
        if (s.runs == 0) continue;
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            const size_t n = v.size();
            return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
        };
        s.median_abs_error = median(abs_err);
        s.median_speedup = median(speedups);
        out.push_back(s);
    }
    return out;
}

std::string fidelitySeedText(const std::vector<FidelitySeedSummary>& sums) {
    std::ostringstream s;
    for (const FidelitySeedSummary& m : sums) {
        s << m.mode << " over " << m.runs << " seed(s): fps error median |"
          << fmt("%.2f%%", 100.0 * m.median_abs_error) << "|, worst "
          << fmt("%+.2f%%", 100.0 * m.worst_error) << "; 95% interval held the cycle mode's fps in "
          << m.covered << " of " << m.runs << "; median speed-up " << fmt("%.1fx", m.median_speedup)
          << "\n  per seed:";
        for (double e : m.fps_errors) s << " " << fmt("%+.2f%%", 100.0 * e);
        s << "\n";
    }
    return s.str();
}

nlohmann::json fidelitySeedJson(const std::vector<FidelitySeedSummary>& sums) {
    nlohmann::json j = nlohmann::json::array();
    for (const FidelitySeedSummary& m : sums)
        j.push_back({{"mode", m.mode},
                     {"runs", m.runs},
                     {"fps_errors", m.fps_errors},
                     {"median_abs_fps_error", m.median_abs_error},
                     {"worst_fps_error", m.worst_error},
                     {"covered", m.covered},
                     {"median_speedup", m.median_speedup}});
    return j;
}

std::string fidelityCsv(const std::vector<FidelityRow>& rows) {
    std::ostringstream s;
    s << "mode,ok,wall_seconds,process_seconds,speedup,fps,fps_error,fps_ci_low,fps_ci_high,"
         "dram_gbps,dram_error,dram_ci_low,dram_ci_high";
    std::vector<std::string> kinds;
    for (const FidelityRow& r : rows)
        if (r.ok) {
            for (const auto& kf : r.hit_rates) kinds.push_back(kf.first);
            break;
        }
    for (const std::string& k : kinds) s << ",hit_" << k << ",hit_" << k << "_error";
    s << ",image_exact,bound\n";
    auto num = [](double v) { return std::isfinite(v) ? fmt("%.9g", v) : std::string(); };
    auto ci = [&](const nlohmann::json& c, int i) {
        return c.is_array() ? num(c[size_t(i)].get<double>()) : std::string();
    };
    for (const FidelityRow& r : rows) {
        s << r.mode << "," << (r.ok ? 1 : 0);
        if (!r.ok) {
            s << std::string(11 + 2 * kinds.size() + 1, ',') << "\n";
            continue;
        }
        s << "," << num(r.wall_seconds) << "," << num(r.process_seconds) << "," << num(r.speedup)
          << "," << num(r.fps.value) << "," << num(r.fps.error) << "," << ci(r.fps.ci95, 0) << ","
          << ci(r.fps.ci95, 1) << "," << num(r.dram_gbps.value) << "," << num(r.dram_gbps.error)
          << "," << ci(r.dram_gbps.ci95, 0) << "," << ci(r.dram_gbps.ci95, 1);
        for (const std::string& k : kinds) {
            double v = std::nan(""), e = std::nan("");
            for (const auto& [rk, f] : r.hit_rates)
                if (rk == k) v = f.value, e = f.error;
            s << "," << num(v) << "," << num(e);
        }
        s << "," << (r.image_exact.is_boolean() ? (r.image_exact.get<bool>() ? "1" : "0") : "")
          << "," << r.bound << "\n";
    }
    return s.str();
}

}  // namespace rtsim
