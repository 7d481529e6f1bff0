// The statistics registry (see stats.h).
#include "rtl_model/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rtsim::rtl {
namespace {

/// Checks a new statistic's name against the existing ones: unique, well formed, and never
/// both a value and a group ("a" and "a.b"), so the JSON nesting is well defined.
void checkName(const std::vector<StatInfo>& infos, const std::string& name) {
    if (name.empty() || name.front() == '.' || name.back() == '.' ||
        name.find("..") != std::string::npos)
        throw std::logic_error("statistic name '" + name + "' is malformed");
    for (const StatInfo& s : infos) {
        if (s.name == name) throw std::logic_error("statistic '" + name + "' registered twice");
        if (s.name.compare(0, name.size() + 1, name + ".") == 0 ||
            name.compare(0, s.name.size() + 1, s.name + ".") == 0)
            throw std::logic_error("statistic '" + name + "' conflicts with '" + s.name + "'");
    }
}

std::string valueText(double v, bool derived) {
    if (std::isnan(v)) return "n/a";
    if (!derived) return std::to_string(static_cast<uint64_t>(v));
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

}  // namespace

void StatsRegistry::addCounter(const std::string& name, const uint64_t* value,
                               const std::string& unit, const std::string& description,
                               bool clocked) {
    if (!value) throw std::logic_error("statistic '" + name + "': null counter");
    checkName(infos_, name);
    const bool m = measuring(clocked);
    infos_.push_back({name, unit, description, false, clocked, m});
    if (m)
        readers_.push_back([value]() { return static_cast<double>(*value); });
    else
        readers_.push_back([] { return std::nan(""); });
}

void StatsRegistry::addFormula(const std::string& name, std::function<double()> formula,
                               const std::string& unit, const std::string& description,
                               bool clocked) {
    if (!formula) throw std::logic_error("statistic '" + name + "': empty formula");
    checkName(infos_, name);
    const bool m = measuring(clocked);
    infos_.push_back({name, unit, description, true, clocked, m});
    if (m)
        readers_.push_back(std::move(formula));
    else
        readers_.push_back([] { return std::nan(""); });
}

nlohmann::json StatsRegistry::toJson() const {
    nlohmann::json root = nlohmann::json::object();
    for (size_t i = 0; i < infos_.size(); ++i) {
        const std::string& name = infos_[i].name;
        nlohmann::json* node = &root;
        size_t start = 0;
        for (size_t dot; (dot = name.find('.', start)) != std::string::npos; start = dot + 1)
            node = &(*node)[name.substr(start, dot - start)];
        double v = readers_[i]();
        nlohmann::json value;
        if (!infos_[i].measured) {
            // declared only: null
        } else if (!infos_[i].derived) {
            // Counters are integers; a double holds them exactly below 2^53.
            value = static_cast<uint64_t>(v);
        } else if (std::isfinite(v)) {
            value = v;
        }  // a formula without a value (0 / 0) is null
        (*node)[name.substr(start)] = value;
    }
    return root;
}

std::string StatsRegistry::summary() const {
    size_t wn = 0, wv = 0;
    std::vector<std::string> values;
    for (size_t i = 0; i < infos_.size(); ++i) {
        values.push_back(valueText(readers_[i](), infos_[i].derived));
        wn = std::max(wn, infos_[i].name.size());
        wv = std::max(wv, values.back().size());
    }
    std::ostringstream os;
    for (size_t i = 0; i < infos_.size(); ++i) {
        os << infos_[i].name << std::string(wn - infos_[i].name.size() + 2, ' ')
           << std::string(wv - values[i].size(), ' ') << values[i] << "  " << infos_[i].unit
           << "\n";
    }
    return os.str();
}

std::string StatsRegistry::explain() const {
    size_t wn = 4, wu = 4;
    for (const StatInfo& s : infos_) {
        wn = std::max(wn, s.name.size());
        wu = std::max(wu, s.unit.size());
    }
    std::ostringstream os;
    os << "name" << std::string(wn - 4 + 2, ' ') << "unit" << std::string(wu - 4 + 2, ' ')
       << "description\n";
    for (const StatInfo& s : infos_) {
        os << s.name << std::string(wn - s.name.size() + 2, ' ') << s.unit
           << std::string(wu - s.unit.size() + 2, ' ') << s.description
           << (s.derived ? " (derived)" : "") << "\n";
    }
    return os.str();
}

bool StatsRegistry::has(const std::string& name) const {
    for (const StatInfo& s : infos_)
        if (s.name == name) return true;
    return false;
}

double StatsRegistry::value(const std::string& name) const {
    for (size_t i = 0; i < infos_.size(); ++i)
        if (infos_[i].name == name) return readers_[i]();
    throw std::out_of_range("no statistic named '" + name + "'");
}

}  // namespace rtsim::rtl
