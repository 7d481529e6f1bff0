// The statistics registry: every statistic a unit keeps is registered with a name, a unit and
// a description (gem5's ADD_STAT), pointing at the unit's own counter. Derived figures (hit
// rate, utilisation, GB/s) are formulas over counters, never counted separately. Dumped as
// JSON (one schema for every fidelity mode) and summarised as text.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rtsim::rtl {

struct StatInfo {
    std::string name;         ///< hierarchical, e.g. "pipeline0.tu.steps", "caches.node.hits"
    std::string unit;         ///< "cycles", "requests", "bytes", "ratio", ...
    std::string description;  ///< one line
    bool derived = false;     ///< a formula rather than a counter
};

class StatsRegistry {
public:
    /// A counter owned by a unit; read when dumping (the pointer must outlive the registry's use).
    void addCounter(const std::string& name, const uint64_t* value, const std::string& unit,
                    const std::string& description);
    /// A derived figure computed from counters when dumping.
    void addFormula(const std::string& name, std::function<double()> formula,
                    const std::string& unit, const std::string& description);

    /// Nested JSON: "a.b.c" becomes {"a": {"b": {"c": value}}}.
    nlohmann::json toJson() const;
    /// One line per statistic: name, value, unit.
    std::string summary() const;
    /// Name, unit and description of every statistic (for `rtsim config --explain`).
    std::string explain() const;
    const std::vector<StatInfo>& stats() const { return infos_; }
    /// Current value of one statistic (counter or formula); throws std::out_of_range if absent.
    double value(const std::string& name) const;

private:
    std::vector<StatInfo> infos_;
    std::vector<std::function<double()>> readers_;
};

}  // namespace rtsim::rtl
