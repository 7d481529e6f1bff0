// The configuration-parameter registry: every configuration field of every unit is declared
// here once with its type, default, unit, allowed range and a one-line description (as gem5's
// `Param.Cycles("...")`), bound to the field of the unit's configuration struct. TOML files,
// `--set key=value` overrides, the resolved configuration written beside results and
// `rtsim config --explain` all go through it.
//
// Keys mirror the module hierarchy: "pipelines", "traversal.threads", "caches.node.size_kib",
// "dram.latency_ns". A TOML file sets them as nested tables ([caches.node] size_kib = 16) or
// dotted keys; unknown keys, wrong types and out-of-range values are ConfigError naming the
// key (and file:line for files) and what was expected.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace rtsim::rtl {

class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

enum class ParamType { Bool, Int, Float, Enum, String };

/// What `rtsim config --explain` prints for one key.
struct ParamInfo {
    std::string key;
    ParamType type = ParamType::Int;
    std::string default_value;  ///< as TOML text
    std::string unit;           ///< e.g. "cycles", "KiB", "bytes", "ns", "" for none
    std::string range;          ///< e.g. "1..65536" or "lru | fifo | random"
    std::string description;    ///< one line
};

class ParamRegistry {
public:
    /// Integer parameter in [lo, hi]; the field is set to `def` now.
    void addInt(const std::string& key, int64_t& field, int64_t def, int64_t lo, int64_t hi,
                const std::string& unit, const std::string& description);
    /// Unsigned 32-bit convenience overload (the common case for sizes and counts).
    void addUInt(const std::string& key, uint32_t& field, uint32_t def, uint32_t lo, uint32_t hi,
                 const std::string& unit, const std::string& description);
    void addFloat(const std::string& key, double& field, double def, double lo, double hi,
                  const std::string& unit, const std::string& description);
    void addBool(const std::string& key, bool& field, bool def, const std::string& description);
    /// String parameter; the field is set to `def` now. `range` is the text `--explain` shows
    /// for the accepted values. `check(value)` (may be empty) throws std::invalid_argument with
    /// the reason a value is not accepted; the error is a ConfigError naming the key, the value,
    /// the reason and `range`, and the field keeps its value.
    void addString(const std::string& key, std::string& field, const std::string& def,
                   const std::string& range, const std::string& description,
                   std::function<void(const std::string& value)> check);
    /// Enumeration given by its names; the field receives the chosen value.
    template <class E>
    void addEnum(const std::string& key, E& field, E def,
                 const std::vector<std::pair<std::string, E>>& names,
                 const std::string& description);

    /// Apply a TOML file / text. Keys not declared are errors (with file:line and key).
    void loadTomlFile(const std::string& path);
    void loadTomlText(const std::string& text, const std::string& source_name);
    /// Apply one "key=value" override (value in TOML syntax: 16, 2.5, true, "lru" or lru).
    void set(const std::string& key_equals_value);

    /// Every parameter with its current value, as TOML (nested tables), for results folders.
    std::string resolvedToml() const;
    nlohmann::json resolvedJson() const;
    /// The table printed by `rtsim config --explain`.
    std::string explain() const;
    const std::vector<ParamInfo>& params() const { return infos_; }
    bool has(const std::string& key) const { return entries_.count(key) != 0; }

private:
    struct Entry {
        size_t info_index = 0;
        /// Parse and range-check a value (given as TOML text), then assign; throws ConfigError
        /// with `where` (file:line or "--set") and the key.
        std::function<void(const std::string& value_text, const std::string& where)> assign;
        std::function<std::string()> current;  ///< current value as TOML text
    };
    void declare(ParamInfo info, Entry entry);
    /// addInt and addUInt: one integer parameter bound to a field of type T.
    template <class T>
    void addInteger(const std::string& key, T& field, int64_t def, int64_t lo, int64_t hi,
                    const std::string& unit, const std::string& description);
    std::vector<ParamInfo> infos_;
    std::map<std::string, Entry> entries_;
};

template <class E>
void ParamRegistry::addEnum(const std::string& key, E& field, E def,
                            const std::vector<std::pair<std::string, E>>& names,
                            const std::string& description) {
    field = def;
    ParamInfo info;
    info.key = key;
    info.type = ParamType::Enum;
    info.description = description;
    for (const auto& [n, v] : names) {
        if (!info.range.empty()) info.range += " | ";
        info.range += n;
        if (v == def) info.default_value = "\"" + n + "\"";
    }
    Entry e;
    e.assign = [&field, names, key, range = info.range](const std::string& text,
                                                        const std::string& where) {
        std::string s = text;
        if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
        for (const auto& [n, v] : names)
            if (n == s) {
                field = v;
                return;
            }
        throw ConfigError(where + ": " + key + ": '" + s + "' is not one of " + range);
    };
    e.current = [&field, names]() {
        for (const auto& [n, v] : names)
            if (v == field) return "\"" + n + "\"";
        return std::string("\"?\"");
    };
    declare(std::move(info), std::move(e));
}

}  // namespace rtsim::rtl
