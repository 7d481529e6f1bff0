// The configuration-parameter registry (see params.h), on toml++ 3.3.
//
// Every value travels as TOML text between the loaders and the per-key `assign` functions, so a
// file, a --set override and the resolved configuration written beside results all go through
// the same parse and range check.
#include "rtl_model/params.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

#include "rtl_model/payloads.h"

namespace rtsim::rtl {
namespace {

/// The shortest decimal text that reads back as exactly `v`, always with a '.' or exponent so
/// TOML reads it as a float.
std::string floatText(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    double mag = std::fabs(v);
    if (v == 0 || (mag >= 1e-5 && mag < 1e16)) {
        // Plain decimals (1000.0, not 1e+03) for every value a configuration sensibly holds.
        for (int decimals = 0; decimals <= 24; ++decimals) {
            std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
            if (std::strtod(buf, nullptr) == v) break;
        }
    } else {
        for (int prec = 1; prec <= 17; ++prec) {
            std::snprintf(buf, sizeof buf, "%.*g", prec, v);
            if (std::strtod(buf, nullptr) == v) break;
        }
    }
    std::string s = buf;
    if (s.find_first_of(".en") == std::string::npos) s += ".0";
    return s;
}

/// TOML text of one leaf node as the user wrote it (strings quoted).
std::string nodeText(const toml::node& node) {
    if (node.is_table()) return "a table";
    std::ostringstream os;
    if (auto f = node.as_floating_point()) {
        os << floatText(f->get());
    } else {
        node.visit([&os](const auto& v) { os << v; });
    }
    return os.str();
}

/// Parses `text` as one TOML value; nullopt if it is not exactly one valid value.
std::optional<toml::table> parseValueText(const std::string& text) {
    if (text.find_first_of("\r\n") != std::string::npos) return std::nullopt;
    try {
        toml::table t = toml::parse("v = " + text);
        if (t.size() != 1 || !t.contains("v")) return std::nullopt;
        return t;
    } catch (const toml::parse_error&) {
        return std::nullopt;
    }
}

/// The edit distance of a and b if it is below `limit`, else `limit`: rows stop once every
/// entry has reached the limit, and strings whose lengths differ by the limit are not compared
/// (a "did you mean" over a few hundred keys is then a few thousand steps, not a million).
size_t editDistanceBelow(const std::string& a, const std::string& b, size_t limit) {
    const size_t gap = a.size() > b.size() ? a.size() - b.size() : b.size() - a.size();
    if (gap >= limit) return limit;
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        size_t row_min = cur[0];
        for (size_t j = 1; j <= b.size(); ++j) {
            size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
            row_min = std::min(row_min, cur[j]);
        }
        if (row_min >= limit) return limit;
        std::swap(prev, cur);
    }
    return std::min(prev[b.size()], limit);
}

bool isBareKey(const std::string& k) {
    if (k.empty()) return false;
    for (char c : k)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return true;
}

std::string keyPartText(const std::string& k) {
    return isBareKey(k) ? k : "\"" + k + "\"";
}

std::vector<std::string> splitKey(const std::string& key) {
    std::vector<std::string> parts;
    size_t start = 0;
    while (true) {
        size_t dot = key.find('.', start);
        parts.push_back(key.substr(start, dot - start));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    return parts;
}

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return "";
    size_t e = s.find_last_not_of(" \t");
    return s.substr(b, e - b + 1);
}

const char* typeName(ParamType t) {
    switch (t) {
        case ParamType::Bool:
            return "bool";
        case ParamType::Int:
            return "int";
        case ParamType::Float:
            return "float";
        case ParamType::Enum:
            return "enum";
        case ParamType::String:
            return "string";
    }
    return "?";
}

}  // namespace

// ---- rules and field errors ----

IntRule powerOfTwo() {
    return {"a power of two", [](int64_t v) { return v > 0 && (v & (v - 1)) == 0; }};
}

IntRule oneOf(const std::vector<int64_t>& values) {
    std::string text;
    for (size_t i = 0; i < values.size(); ++i) {
        if (i > 0) text += i + 1 == values.size() ? " or " : ", ";
        text += std::to_string(values[i]);
    }
    return {text, [values](int64_t v) {
                return std::find(values.begin(), values.end(), v) != values.end();
            }};
}

std::string intRangeText(int64_t lo, int64_t hi, const IntRule& rule) {
    std::string text = std::to_string(lo) + ".." + std::to_string(hi);
    if (!rule.text.empty()) text += " (" + rule.text + ")";
    return text;
}

void throwFieldError(const std::string& prefix, const std::string& field, const std::string& what) {
    throw ConfigError(prefix + "." + field + ": " + what);
}

void checkField(const std::string& prefix, const std::string& field, int64_t value, int64_t lo,
                int64_t hi, const IntRule& rule) {
    if (value < lo || value > hi || (rule.accepts && !rule.accepts(value)))
        throwFieldError(
            prefix, field,
            "expected " + intRangeText(lo, hi, rule) + ", got " + std::to_string(value));
}

void checkLineBytesField(const std::string& prefix, const std::string& field, int64_t value) {
    checkField(prefix, field, value, kMinLineBytes, kMaxLineBytes, powerOfTwo());
}

// ---- declaration ----

void ParamRegistry::declare(ParamInfo info, Entry entry) {
    const std::string key = info.key;
    if (key.empty() || key.front() == '.' || key.back() == '.' ||
        key.find("..") != std::string::npos)
        throw std::logic_error("parameter key '" + key + "' is malformed");
    if (entries_.count(key)) throw std::logic_error("parameter '" + key + "' declared twice");
    // A key cannot be both a value and a table ("a" and "a.b"): no declared key is a prefix
    // of this one at a dot, and none starts with this one and a dot (the first key at or after
    // "key." in the map's order would).
    for (size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1))
        if (entries_.count(key.substr(0, dot)))
            throw std::logic_error("parameter '" + key + "' conflicts with '" + key.substr(0, dot) + "'");
    const std::string table = key + ".";
    const auto after = entries_.lower_bound(table);
    if (after != entries_.end() && after->first.compare(0, table.size(), table) == 0)
        throw std::logic_error("parameter '" + key + "' conflicts with '" + after->first + "'");
    entry.info_index = infos_.size();
    infos_.push_back(std::move(info));
    entries_.emplace(key, std::move(entry));
}

template <class T>
void ParamRegistry::addInteger(const std::string& key, T& field, int64_t def, int64_t lo,
                               int64_t hi, const std::string& unit, const std::string& description,
                               const IntRule& rule) {
    if (lo > hi || def < lo || def > hi)
        throw std::logic_error("parameter '" + key + "': default outside its range");
    if (rule.accepts && !rule.accepts(def))
        throw std::logic_error("parameter '" + key + "': default refused by its rule");
    field = T(def);
    ParamInfo info;
    info.key = key;
    info.type = ParamType::Int;
    info.default_value = std::to_string(def);
    info.unit = unit;
    info.range = intRangeText(lo, hi, rule);
    info.description = description;
    info.int_lo = lo;
    info.int_hi = hi;
    info.int_rule = rule;
    Entry e;
    e.assign = [&field, key, lo, hi, accepts = rule.accepts, range = info.range](
                   const std::string& text, const std::string& where) {
        auto t = parseValueText(text);
        const toml::node* n = t ? t->get("v") : nullptr;
        if (n && n->is_integer()) {
            int64_t v = n->as_integer()->get();
            if (v >= lo && v <= hi && (!accepts || accepts(v))) {
                field = T(v);
                return;
            }
        }
        throw ConfigError(where + ": " + key + ": expected an integer in " + range + ", got " +
                          text);
    };
    e.current = [&field]() { return std::to_string(field); };
    declare(std::move(info), std::move(e));
}

void ParamRegistry::addInt(const std::string& key, int64_t& field, int64_t def, int64_t lo,
                           int64_t hi, const std::string& unit, const std::string& description,
                           const IntRule& rule) {
    addInteger(key, field, def, lo, hi, unit, description, rule);
}

void ParamRegistry::addUInt(const std::string& key, uint32_t& field, uint32_t def, uint32_t lo,
                            uint32_t hi, const std::string& unit, const std::string& description,
                            const IntRule& rule) {
    addInteger(key, field, int64_t(def), int64_t(lo), int64_t(hi), unit, description, rule);
}

void ParamRegistry::addFloat(const std::string& key, double& field, double def, double lo,
                             double hi, const std::string& unit, const std::string& description) {
    if (!(lo <= hi) || !(def >= lo) || !(def <= hi))
        throw std::logic_error("parameter '" + key + "': default outside its range");
    field = def;
    ParamInfo info;
    info.key = key;
    info.type = ParamType::Float;
    info.default_value = floatText(def);
    info.unit = unit;
    info.range = floatText(lo) + ".." + floatText(hi);
    info.description = description;
    info.float_lo = lo;
    info.float_hi = hi;
    Entry e;
    e.assign = [&field, key, lo, hi, range = info.range](const std::string& text,
                                                         const std::string& where) {
        auto t = parseValueText(text);
        const toml::node* n = t ? t->get("v") : nullptr;
        std::optional<double> v;
        if (n && n->is_floating_point()) v = n->as_floating_point()->get();
        if (n && n->is_integer()) v = double(n->as_integer()->get());
        if (v && *v >= lo && *v <= hi) {  // NaN fails both comparisons
            field = *v;
            return;
        }
        throw ConfigError(where + ": " + key + ": expected a number in " + range + ", got " + text);
    };
    e.current = [&field]() { return floatText(field); };
    declare(std::move(info), std::move(e));
}

void ParamRegistry::addBool(const std::string& key, bool& field, bool def,
                            const std::string& description) {
    field = def;
    ParamInfo info;
    info.key = key;
    info.type = ParamType::Bool;
    info.default_value = def ? "true" : "false";
    info.range = "true | false";
    info.description = description;
    Entry e;
    e.assign = [&field, key](const std::string& text, const std::string& where) {
        auto t = parseValueText(text);
        const toml::node* n = t ? t->get("v") : nullptr;
        if (n && n->is_boolean()) {
            field = n->as_boolean()->get();
            return;
        }
        throw ConfigError(where + ": " + key + ": expected a boolean (true or false), got " + text);
    };
    e.current = [&field]() { return std::string(field ? "true" : "false"); };
    declare(std::move(info), std::move(e));
}

void ParamRegistry::addString(const std::string& key, std::string& field, const std::string& def,
                              const std::string& range, const std::string& description,
                              std::function<void(const std::string& value)> check) {
    if (check) check(def);  // a default the check refuses is a declaration bug (it throws)
    field = def;
    ParamInfo info;
    info.key = key;
    info.type = ParamType::String;
    info.default_value = "\"" + def + "\"";
    info.range = range;
    info.description = description;
    Entry e;
    e.assign = [&field, key, range, check](const std::string& text, const std::string& where) {
        std::string s = text;
        if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
        if (check) {
            try {
                check(s);
            } catch (const std::invalid_argument& err) {
                throw ConfigError(where + ": " + key + ": '" + s + "' is not accepted (" +
                                  err.what() + "); expected " + range);
            }
        }
        field = s;
    };
    e.current = [&field]() { return "\"" + field + "\""; };
    declare(std::move(info), std::move(e));
}

// ---- loading ----

namespace {

/// What loading a table needs from the registry, without exposing its private Entry type.
struct LoadContext {
    std::string file;
    std::function<bool(const std::string&)> is_leaf;
    std::function<bool(const std::string&)> is_prefix;
    std::function<std::string(const std::string&)> unknown_message;
    std::function<void(const std::string&, const std::string&, const std::string&)> assign;
};

std::string where(const LoadContext& ctx, const toml::source_region& src) {
    return ctx.file + ":" + std::to_string(src.begin.line);
}

void loadTable(const LoadContext& ctx, const toml::table& table, const std::string& prefix) {
    for (const auto& [k, node] : table) {
        std::string full =
            prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        const toml::source_region& src = node.source().begin.line != 0 ? node.source() : k.source();
        if (ctx.is_leaf(full)) {
            std::string text = nodeText(node);
            if (auto s = node.as_string()) text = "\"" + s->get() + "\"";
            ctx.assign(full, text, where(ctx, src));
        } else if (node.is_table() && ctx.is_prefix(full)) {
            loadTable(ctx, *node.as_table(), full);
        } else {
            const toml::source_region& ksrc = k.source().begin.line != 0 ? k.source() : src;
            throw ConfigError(where(ctx, ksrc) + ": " + ctx.unknown_message(full));
        }
    }
}

}  // namespace

void ParamRegistry::loadTomlText(const std::string& text, const std::string& source_name) {
    toml::table table;
    try {
        table = toml::parse(text, source_name);
    } catch (const toml::parse_error& e) {
        throw ConfigError(source_name + ":" + std::to_string(e.source().begin.line) + ": " +
                          std::string(e.description()));
    }
    // Apply all or nothing: on an error every parameter gets its previous value back.
    std::map<std::string, std::string> saved;
    for (const auto& [k, e] : entries_) saved[k] = e.current();
    LoadContext ctx;
    ctx.file = source_name;
    ctx.is_leaf = [this](const std::string& k) { return entries_.count(k) != 0; };
    ctx.is_prefix = [this](const std::string& k) {
        auto it = entries_.lower_bound(k + ".");
        return it != entries_.end() && it->first.compare(0, k.size() + 1, k + ".") == 0;
    };
    ctx.unknown_message = [this](const std::string& k) {
        std::string msg = "unknown key '" + k + "'";
        return msg + didYouMean(k);
    };
    ctx.assign = [this](const std::string& k, const std::string& value, const std::string& w) {
        entries_.at(k).assign(value, w);
    };
    try {
        loadTable(ctx, table, "");
    } catch (...) {
        for (const auto& [k, v] : saved) entries_.at(k).assign(v, "restore");
        throw;
    }
}

void ParamRegistry::loadTomlFile(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw ConfigError(path + ": cannot open configuration file");
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
    loadTomlText(text, path);
}

std::string ParamRegistry::didYouMean(const std::string& key) const {
    // The nearest key within 3 edits, the first in key order among equals.
    std::string best;
    size_t best_d = 4;
    for (const auto& entry : entries_) {
        const size_t d = editDistanceBelow(key, entry.first, best_d);
        if (d < best_d) {
            best_d = d;
            best = entry.first;
        }
    }
    return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

void ParamRegistry::set(const std::string& key_equals_value) {
    size_t eq = key_equals_value.find('=');
    if (eq == std::string::npos)
        throw ConfigError("--set: expected key=value, got '" + key_equals_value + "'");
    std::string key = trim(key_equals_value.substr(0, eq));
    std::string value = trim(key_equals_value.substr(eq + 1));
    auto it = entries_.find(key);
    if (it == entries_.end()) {
        std::string msg = "--set: unknown key '" + key + "'";
        throw ConfigError(msg + didYouMean(key));
    }
    if (value.empty()) throw ConfigError("--set: " + key + ": missing value");
    // A TOML string ('lru' or "lru") reaches the assign function double-quoted; a bare word
    // (lru) is passed as it is, which the enum parameters accept.
    if (auto t = parseValueText(value)) {
        if (auto s = t->get("v")->as_string()) value = "\"" + s->get() + "\"";
    }
    it->second.assign(value, "--set");
}

// ---- output ----

std::string ParamRegistry::resolvedToml() const {
    // Group leaves by their table (the key without its last part); std::map orders the tables so
    // that a parent precedes its children.
    std::map<std::vector<std::string>, std::vector<std::pair<std::string, const Entry*>>> tables;
    for (const auto& [key, e] : entries_) {
        std::vector<std::string> parts = splitKey(key);
        std::string leaf = parts.back();
        parts.pop_back();
        tables[parts].emplace_back(leaf, &e);
    }
    std::ostringstream os;
    os << "# rtsim configuration: every parameter with its resolved value.\n";
    bool first = true;
    for (const auto& [path, leaves] : tables) {
        if (!path.empty()) {
            os << (first ? "" : "\n") << "[";
            for (size_t i = 0; i < path.size(); ++i) os << (i ? "." : "") << keyPartText(path[i]);
            os << "]\n";
        } else if (!first) {
            os << "\n";
        }
        first = false;
        for (const auto& [leaf, e] : leaves) {
            const ParamInfo& info = infos_[e->info_index];
            os << "# " << info.description;
            std::string detail;
            if (!info.unit.empty()) detail += info.unit + "; ";
            detail += info.range + "; default " + info.default_value;
            os << " (" << detail << ")\n";
            os << keyPartText(leaf) << " = " << e->current() << "\n";
        }
    }
    return os.str();
}

nlohmann::json ParamRegistry::resolvedJson() const {
    nlohmann::json root = nlohmann::json::object();
    for (const auto& [key, e] : entries_) {
        const ParamInfo& info = infos_[e.info_index];
        std::vector<std::string> parts = splitKey(key);
        nlohmann::json* node = &root;
        for (size_t i = 0; i + 1 < parts.size(); ++i) node = &(*node)[parts[i]];
        std::string text = e.current();
        nlohmann::json value;
        switch (info.type) {
            case ParamType::Bool:
                value = (text == "true");
                break;
            case ParamType::Int:
                value = std::stoll(text);
                break;
            case ParamType::Float:
                value = std::strtod(text.c_str(), nullptr);
                break;
            case ParamType::Enum:
            case ParamType::String:
                value = text.size() >= 2 && text.front() == '"' ? text.substr(1, text.size() - 2)
                                                                : text;
                break;
        }
        (*node)[parts.back()] = value;
    }
    return root;
}

std::string ParamRegistry::explain() const {
    std::vector<const ParamInfo*> sorted;
    for (const auto& info : infos_) sorted.push_back(&info);
    std::sort(sorted.begin(), sorted.end(),
              [](const ParamInfo* a, const ParamInfo* b) { return a->key < b->key; });
    const char* headers[6] = {"key", "type", "default", "unit", "range", "description"};
    size_t w[5];
    for (int c = 0; c < 5; ++c) w[c] = std::string(headers[c]).size();
    for (const ParamInfo* p : sorted) {
        w[0] = std::max(w[0], p->key.size());
        w[1] = std::max(w[1], std::string(typeName(p->type)).size());
        w[2] = std::max(w[2], p->default_value.size());
        w[3] = std::max(w[3], p->unit.size());
        w[4] = std::max(w[4], p->range.size());
    }
    std::ostringstream os;
    auto row = [&](const std::string cols[6]) {
        for (int c = 0; c < 5; ++c) os << cols[c] << std::string(w[c] - cols[c].size() + 2, ' ');
        os << cols[5] << "\n";
    };
    std::string head[6];
    for (int c = 0; c < 6; ++c) head[c] = headers[c];
    row(head);
    for (const ParamInfo* p : sorted) {
        std::string cols[6] = {p->key,  typeName(p->type), p->default_value,
                               p->unit, p->range,          p->description};
        row(cols);
    }
    return os.str();
}

}  // namespace rtsim::rtl
