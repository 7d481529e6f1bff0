// The configuration-parameter registry: every configuration field of every unit is declared
// here once with its type, default, unit, allowed range (with, for an integer, a rule such as
// "a power of two") and a one-line description (as gem5's `Param.Cycles("...")`), bound to the
// field of the unit's configuration struct. TOML files, `--set key=value` overrides, the
// resolved configuration written beside results and `rtsim config --explain` all go through it,
// so a key's range is checked here and nowhere else; a struct's validate() holds only the rules
// that relate keys (throwFieldError, checkField).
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

/// A configuration value that is not accepted; the message names the key (and file:line).
class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The type of a parameter, as `--explain` shows it.
enum class ParamType { Bool, Int, Float, Enum, String };

/// A rule an integer key's values follow beside its range, declared with the key (addInt,
/// addUInt): the registry refuses a value of the range that the rule does not accept, and the
/// key's range text (`--explain`, errors) reads "lo..hi (<text>)".
struct IntRule {
    std::string text;                            ///< what the rule asks, e.g. "a power of two"
    std::function<bool(int64_t value)> accepts;  ///< empty: every value of the range
};

/// The rule "a power of two".
IntRule powerOfTwo();
/// The rule "one of `values`" (text "1, 4, 16 or 64" for {1, 4, 16, 64}).
IntRule oneOf(const std::vector<int64_t>& values);
/// The range text of an integer key or field: "lo..hi", then " (<rule.text>)" if `rule` has
/// a text.
std::string intRangeText(int64_t lo, int64_t hi, const IntRule& rule = {});

/// Throws ConfigError "<prefix>.<field>: <what>", the one form of the errors of a
/// configuration struct's validate() (its cross-key rules and the fields that are not keys).
/// `prefix` is the struct's key prefix (or the unit's name), `field` the field's name.
[[noreturn]] void throwFieldError(const std::string& prefix, const std::string& field,
                                  const std::string& what);

/// validate()'s check of an integer field that is not a key of its own (a value the builder
/// copies, e.g. a unit's line_bytes): throws ConfigError "<prefix>.<field>: expected <range>,
/// got <value>" (the range as intRangeText) unless `value` is in [lo, hi] and `rule` accepts
/// it.
void checkField(const std::string& prefix, const std::string& field, int64_t value, int64_t lo,
                int64_t hi, const IntRule& rule = {});

/// validate()'s check of a field holding the line size of the cache a unit reads, copied by the
/// builder from caches.<kind>.line_bytes: checkField with that key's range, a power of two in
/// kMinLineBytes..kMaxLineBytes (rtl_model/payloads.h).
void checkLineBytesField(const std::string& prefix, const std::string& field, int64_t value);

/// `cfg` after cfg.validate(prefix) (which throws on a bad field): for a unit's member
/// initialiser, so that the members built from its configuration see valid values.
template <class Config>
const Config& validated(const Config& cfg, const std::string& prefix) {
    cfg.validate(prefix);
    return cfg;
}

/// What `rtsim config --explain` prints for one key, and the bounds it was declared with.
struct ParamInfo {
    std::string key;                  ///< the full key, e.g. "caches.node.size_kib"
    ParamType type = ParamType::Int;  ///< the value's type
    std::string default_value;        ///< as TOML text
    std::string unit;                 ///< e.g. "cycles", "KiB", "bytes", "ns", "" for none
    std::string range;                ///< e.g. "1..65536" or "lru | fifo | random"
    std::string description;          ///< one line
    int64_t int_lo = 0;               ///< Int: the smallest value accepted
    int64_t int_hi = 0;               ///< Int: the largest value accepted
    IntRule int_rule;                 ///< Int: the rule beside the range (may be empty)
    double float_lo = 0;              ///< Float: the smallest value accepted
    double float_hi = 0;              ///< Float: the largest value accepted
};

/// The registry of every configuration key: each add* call declares one key, bound to the
/// field that holds its value (the field must outlive the registry and not move).
class ParamRegistry {
public:
    /// Integer parameter `key` in [lo, hi] (and accepted by `rule`, if it has one), with its
    /// `unit` ("" for none) and one-line `description`; `field` is set to `def` now. A default
    /// outside the range or refused by the rule is a std::logic_error.
    void addInt(const std::string& key, int64_t& field, int64_t def, int64_t lo, int64_t hi,
                const std::string& unit, const std::string& description,
                const IntRule& rule = {});
    /// Unsigned 32-bit convenience overload of addInt (the common case for sizes and counts).
    void addUInt(const std::string& key, uint32_t& field, uint32_t def, uint32_t lo, uint32_t hi,
                 const std::string& unit, const std::string& description,
                 const IntRule& rule = {});
    /// Floating-point parameter `key` in [lo, hi] (NaN never accepted; an integer value is
    /// read as a number), with its `unit` and `description`; `field` is set to `def` now.
    void addFloat(const std::string& key, double& field, double def, double lo, double hi,
                  const std::string& unit, const std::string& description);
    /// Boolean parameter `key` with its `description`; `field` is set to `def` now.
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
    /// Apply TOML `text`, all or nothing; errors name `source_name`:line and the key.
    void loadTomlText(const std::string& text, const std::string& source_name);
    /// Apply one "key=value" override (value in TOML syntax: 16, 2.5, true, "lru" or lru).
    void set(const std::string& key_equals_value);

    /// Every parameter with its current value, as TOML (nested tables), for results folders.
    std::string resolvedToml() const;
    /// Every parameter with its current value, as typed JSON (nested objects).
    nlohmann::json resolvedJson() const;
    /// The table printed by `rtsim config --explain`.
    std::string explain() const;
    /// Every declared key with its type, default, unit, range and description, in
    /// declaration order.
    const std::vector<ParamInfo>& params() const { return infos_; }
    /// Whether `key` is declared (a full key, not a table).
    bool has(const std::string& key) const { return entries_.count(key) != 0; }
    /// The current value of the declared `key` as TOML text ("" if `key` is not declared).
    std::string valueText(const std::string& key) const {
        const auto it = entries_.find(key);
        return it == entries_.end() ? std::string() : it->second.current();
    }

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
                    const std::string& unit, const std::string& description,
                    const IntRule& rule);
    /// " (did you mean 'K'?)" for the key nearest an unknown `key`, or "" if none is near.
    std::string didYouMean(const std::string& key) const;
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
