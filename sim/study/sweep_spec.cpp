// Parsing the sweep file, expanding its axes into runs and validating every run against the
// chip's configuration registry.
#include "sim/study/sweep_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_set>

#include <toml++/toml.h>

#include "rtl_model/params.h"
#include "scene/loader.h"
#include "sim/config/chip_config.h"

namespace rtsim {

namespace fs = std::filesystem;

std::string SweepRun::value(const std::string& key) const {
    for (const auto& [k, v] : settings)
        if (k == key) return v;
    return "";
}

namespace {

/// The most runs a sweep may have (its cross product without a sample, a sample's count):
/// beyond it a file is refused before anything is expanded.
constexpr int64_t kMaxRuns = 1000000;
/// The most steps of one range (every value is checked against its key's range, ~10 us each).
constexpr int64_t kMaxSteps = 100000;

/// One point of a dimension: the settings it applies (and, for `combine`, its label/base).
struct Point {
    std::vector<SweepSetting> settings;
    std::string combination;  ///< the combine entry ("" for axes)
    std::string base;         ///< a preset/file term of the combine entry, "" for none
};

/// A dimension of the cross product: its points, stepped through together.
using Dimension = std::vector<Point>;

class Parser {
public:
    Parser(std::string source, std::string base_dir)
        : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

    SweepSpec parse(const toml::table& root);

private:
    [[noreturn]] void fail(const toml::node* n, const std::string& key,
                           const std::string& what) const {
        std::string where = source_;
        if (n && n->source().begin.line > 0) where += ":" + std::to_string(n->source().begin.line);
        throw rtl::ConfigError(where + ": " + (key.empty() ? "" : key + ": ") + what);
    }
    /// A scalar as TOML text, or an error naming the key.
    std::string valueText(const toml::node& n, const std::string& key) const;
    /// Check one configuration key and value on a fresh registry (type and range).
    void checkValue(const toml::node& n, const std::string& key, const std::string& text) const;
    const rtl::ParamInfo& paramInfo(const toml::node* n, const std::string& key) const;
    /// The values of one axis: an array of scalars, or a range table.
    std::vector<std::string> axisValues(const toml::node& n, const std::string& key) const;
    std::vector<std::string> rangeValues(const toml::table& t, const std::string& key) const;
    /// Flatten nested tables into dotted keys; a range table ({ from = ..}) is a leaf.
    void flatten(const toml::table& t, const std::string& prefix,
                 std::vector<std::pair<std::string, const toml::node*>>& out) const;
    void parseScenes(const toml::node& n, SweepSpec& spec, int width, int height) const;
    Dimension parseCombine(const toml::node& n,
                           const std::map<std::string, std::vector<SweepSetting>>& deltas) const;
    std::string resolvePath(const std::string& p) const;

    std::string source_;
    std::string base_dir_;
    /// The registry the keys are looked up in, and each value is set in to check it against its
    /// key's range (its values are never read: one registry for all, not one per value).
    mutable ConfiguredChip keys_;
};

std::string Parser::resolvePath(const std::string& p) const {
    fs::path path(p);
    if (path.is_absolute() || base_dir_.empty()) return p;
    fs::path rel = fs::path(base_dir_) / path;
    if (fs::exists(rel)) return fs::absolute(rel).lexically_normal().string();
    return p;
}

std::string Parser::valueText(const toml::node& n, const std::string& key) const {
    if (auto v = n.as_integer()) return std::to_string(v->get());
    if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
    if (auto v = n.as_string()) return "\"" + v->get() + "\"";
    if (auto v = n.as_floating_point()) {
        char buf[64];
        for (int prec = 15; prec <= 17; ++prec) {
            std::snprintf(buf, sizeof buf, "%.*g", prec, v->get());
            if (std::strtod(buf, nullptr) == v->get()) break;
        }
        std::string s = buf;
        if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
        return s;
    }
    fail(&n, key, "expected a number, boolean or string value");
}

const rtl::ParamInfo& Parser::paramInfo(const toml::node* n, const std::string& key) const {
    for (const rtl::ParamInfo& p : keys_.registry.params())
        if (p.key == key) return p;
    fail(n, key, "not a configuration key (see rtsim config --explain)");
}

void Parser::checkValue(const toml::node& n, const std::string& key,
                        const std::string& text) const {
    paramInfo(&n, key);
    try {
        keys_.registry.set(key + "=" + text);
    } catch (const rtl::ConfigError& e) {
        fail(&n, key, std::string("value ") + text + " rejected: " + e.what());
    }
}

std::vector<std::string> Parser::rangeValues(const toml::table& t, const std::string& key) const {
    for (auto&& [k, v] : t)
        if (k.str() != "from" && k.str() != "to" && k.str() != "steps" && k.str() != "scale")
            fail(&v, key, "unknown range field '" + std::string(k.str()) +
                              "' (expected from, to, steps, scale)");
    auto number = [&](const char* field) -> double {
        const toml::node* n = t.get(field);
        if (!n) fail(&t, key, std::string("range needs '") + field + "'");
        if (auto i = n->as_integer()) return double(i->get());
        if (auto f = n->as_floating_point()) return f->get();
        fail(n, key, std::string("range '") + field + "' must be a number");
    };
    const double from = number("from"), to = number("to");
    const toml::node* sn = t.get("steps");
    if (!sn || !sn->as_integer() || sn->as_integer()->get() < 1 || sn->as_integer()->get() > kMaxSteps)
        fail(sn ? sn : &t, key, "range needs 'steps', an integer in 1.." + std::to_string(kMaxSteps));
    const int64_t steps = sn->as_integer()->get();
    std::string scale = "linear";
    if (const toml::node* sc = t.get("scale")) {
        if (!sc->as_string()) fail(sc, key, "range 'scale' must be \"linear\" or \"log\"");
        scale = sc->as_string()->get();
        if (scale == "lin") scale = "linear";
        if (scale != "linear" && scale != "log")
            fail(sc, key, "range 'scale' must be \"linear\" or \"log\", not '" + scale + "'");
    }
    if (scale == "log" && (from <= 0 || to <= 0))
        fail(&t, key, "a log range needs from > 0 and to > 0");
    const rtl::ParamInfo& info = paramInfo(&t, key);
    if (info.type != rtl::ParamType::Int && info.type != rtl::ParamType::Float)
        fail(&t, key, "a range needs a numeric key (this one is not)");
    std::vector<std::string> out;
    std::unordered_set<std::string> seen;  // values that round alike are one run
    for (int64_t i = 0; i < steps; ++i) {
        const double f = steps == 1 ? 0.0 : double(i) / double(steps - 1);
        double v = scale == "log" ? from * std::pow(to / from, f) : from + (to - from) * f;
        if (i == steps - 1) v = to;
        std::string text;
        if (info.type == rtl::ParamType::Int) {
            text = std::to_string(int64_t(std::llround(v)));
        } else {
            toml::value<double> dv(v);
            text = valueText(dv, key);
        }
        if (seen.insert(text).second) out.push_back(std::move(text));
    }
    return out;
}

std::vector<std::string> Parser::axisValues(const toml::node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (auto t = n.as_table()) {
        out = rangeValues(*t, key);
    } else if (auto a = n.as_array()) {
        if (a->empty()) fail(&n, key, "empty axis (expected at least one value)");
        for (const toml::node& v : *a) out.push_back(valueText(v, key));
    } else {
        fail(&n, key, "an axis must be a list of values or a range table "
                      "{ from, to, steps, scale }");
    }
    for (const std::string& v : out) checkValue(n, key, v);
    return out;
}

void Parser::flatten(const toml::table& t, const std::string& prefix,
                     std::vector<std::pair<std::string, const toml::node*>>& out) const {
    for (auto&& [k, v] : t) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        const toml::table* sub = v.as_table();
        if (sub && !sub->contains("from") && !keys_.registry.has(key))
            flatten(*sub, key, out);
        else
            out.emplace_back(key, &v);
    }
}

void Parser::parseScenes(const toml::node& n, SweepSpec& spec, int width, int height) const {
    const toml::array* a = n.as_array();
    if (!a) fail(&n, "scenes", "expected a list of scene names or { scene, width, height }");
    if (a->empty()) fail(&n, "scenes", "empty list (expected at least one scene)");
    for (const toml::node& e : *a) {
        SweepScene s;
        s.width = width;
        s.height = height;
        if (auto str = e.as_string()) {
            s.scene = str->get();
        } else if (auto t = e.as_table()) {
            for (auto&& [k, v] : *t) {
                const std::string field(k.str());
                if (field == "scene" && v.as_string()) {
                    s.scene = v.as_string()->get();
                } else if ((field == "width" || field == "height") && v.as_integer()) {
                    const int64_t x = v.as_integer()->get();
                    if (x < 1 || x > 16384) fail(&v, "scenes", field + " must be in 1..16384");
                    (field == "width" ? s.width : s.height) = int(x);
                } else {
                    fail(&v, "scenes", "unexpected field '" + field +
                                           "' (expected scene = string, width/height = integer)");
                }
            }
            if (s.scene.empty()) fail(&e, "scenes", "an entry needs scene = \"...\"");
        } else {
            fail(&e, "scenes", "expected a scene name or { scene, width, height }");
        }
        if (!isBuiltinScene(s.scene)) {
            s.scene = resolvePath(s.scene);
            if (!fs::exists(s.scene))
                fail(&e, "scenes", "'" + s.scene + "' is neither a built-in scene nor a file");
        }
        spec.scenes.push_back(s);
    }
}

std::string trimmed(const std::string& s) {
    size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

/// Set key = value in `settings`, replacing an earlier value of the key in place.
void putSetting(std::vector<SweepSetting>& settings, const SweepSetting& s) {
    for (SweepSetting& o : settings)
        if (o.first == s.first) {
            o.second = s.second;
            return;
        }
    settings.push_back(s);
}

Dimension Parser::parseCombine(
    const toml::node& n, const std::map<std::string, std::vector<SweepSetting>>& deltas) const {
    const toml::array* a = n.as_array();
    if (!a) fail(&n, "combine", "expected a list of strings like \"base + small-caches\"");
    if (a->empty()) fail(&n, "combine", "empty list (expected at least one combination)");
    Dimension dim;
    for (const toml::node& e : *a) {
        if (!e.as_string()) fail(&e, "combine", "expected a string like \"base + small-caches\"");
        Point p;
        p.combination = e.as_string()->get();
        std::stringstream ss(p.combination);
        std::string term;
        bool first = true;
        while (std::getline(ss, term, '+')) {
            term = trimmed(term);
            if (term.empty()) fail(&e, "combine", "empty term in '" + p.combination + "'");
            auto it = deltas.find(term);
            if (it != deltas.end()) {
                for (const SweepSetting& s : it->second) putSetting(p.settings, s);
            } else if (term == "base") {
                if (!first) fail(&e, "combine", "'base' must be the first term");
            } else if (first && (!chipPresetPath(term).empty() || fs::exists(resolvePath(term)))) {
                p.base = chipPresetPath(term).empty() ? resolvePath(term) : term;
            } else {
                std::string names;
                for (const auto& [k, v] : deltas) names += (names.empty() ? "" : ", ") + k;
                fail(&e, "combine", "'" + term + "' is not a delta (deltas: " +
                                        (names.empty() ? "none" : names) +
                                        "), 'base', or (as the first term) a preset or file");
            }
            first = false;
        }
        if (first) fail(&e, "combine", "empty combination");
        dim.push_back(p);
    }
    return dim;
}

/// splitmix64: a portable generator, so that a seed gives the same sample everywhere.
uint64_t nextRandom(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// Uniform in [0, n) without modulo bias.
uint64_t uniformBelow(uint64_t& state, uint64_t n) {
    const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    uint64_t r;
    do r = nextRandom(state);
    while (r >= limit);
    return r % n;
}

SweepSpec Parser::parse(const toml::table& root) {
    SweepSpec spec;
    int width = 0, height = 0;
    const toml::node* scenes = nullptr;
    const toml::node* combine = nullptr;
    const toml::node* sample = nullptr;
    const toml::table* axes = nullptr;
    const toml::array* zips = nullptr;
    std::map<std::string, std::vector<SweepSetting>> deltas;
    for (auto&& [k, v] : root) {
        const std::string key(k.str());
        if (key == "base") {
            if (!v.as_string()) fail(&v, key, "expected a preset name or a TOML file");
            spec.base = v.as_string()->get();
            if (chipPresetPath(spec.base).empty()) {
                spec.base = resolvePath(spec.base);
                if (!fs::exists(spec.base))
                    fail(&v, key, "'" + spec.base + "' is neither a preset nor a file");
            }
        } else if (key == "scenes") {
            scenes = &v;
        } else if (key == "width" || key == "height") {
            if (!v.as_integer() || v.as_integer()->get() < 1 || v.as_integer()->get() > 16384)
                fail(&v, key, "expected an integer in 1..16384");
            (key == "width" ? width : height) = int(v.as_integer()->get());
        } else if (key == "max_depth") {
            if (!v.as_integer() || v.as_integer()->get() < 1 || v.as_integer()->get() > 64)
                fail(&v, key, "expected an integer in 1..64");
            spec.max_depth = int(v.as_integer()->get());
        } else if (key == "combine") {
            combine = &v;
        } else if (key == "sample") {
            sample = &v;
        } else if (key == "axes") {
            if (!(axes = v.as_table())) fail(&v, key, "expected a table [axes]");
        } else if (key == "zip") {
            if (!(zips = v.as_array())) fail(&v, key, "expected tables [[zip]]");
        } else if (key == "deltas") {
            const toml::table* t = v.as_table();
            if (!t) fail(&v, key, "expected tables [deltas.NAME]");
            for (auto&& [dn, dv] : *t) {
                const std::string name(dn.str());
                const std::string dkey = "deltas." + name;
                if (!dv.as_table()) fail(&dv, dkey, "expected a table of key = value");
                if (name == "base" || name.find('+') != std::string::npos)
                    fail(&dv, dkey, "a delta may not be called 'base' or contain '+'");
                std::vector<std::pair<std::string, const toml::node*>> flat;
                flatten(*dv.as_table(), "", flat);
                if (flat.empty()) fail(&dv, dkey, "empty delta (expected key = value)");
                auto& settings = deltas[name];
                for (const auto& [fk, fv] : flat) {
                    const std::string text = valueText(*fv, dkey + "." + fk);
                    checkValue(*fv, fk, text);
                    settings.emplace_back(fk, text);
                }
            }
        } else {
            fail(&v, key, "unknown sweep field (expected base, scenes, width, height, max_depth, "
                          "axes, zip, deltas, combine, sample)");
        }
    }
    if (!scenes) fail(nullptr, "scenes", "missing (expected a list of scenes)");
    parseScenes(*scenes, spec, width, height);

    std::vector<std::pair<std::string, Dimension>> dims;  // name (for errors) and points
    std::set<std::string> axis_keys;
    auto claim = [&](const std::string& key, const toml::node* n) {
        if (!axis_keys.insert(key).second) fail(n, key, "swept by more than one axis or zip");
    };
    if (axes) {
        std::vector<std::pair<std::string, const toml::node*>> flat;
        flatten(*axes, "", flat);
        for (const auto& [key, node] : flat) {
            if (key == "combine") {
                if (combine) fail(node, key, "given both at the top level and in [axes]");
                combine = node;
                continue;
            }
            claim(key, node);
            Dimension d;
            for (const std::string& v : axisValues(*node, key)) d.push_back({{{key, v}}, "", ""});
            dims.emplace_back(key, d);
        }
    }
    if (zips) {
        for (const toml::node& z : *zips) {
            const toml::table* t = z.as_table();
            if (!t) fail(&z, "zip", "expected a table of key = value list");
            std::vector<std::pair<std::string, const toml::node*>> flat;
            flatten(*t, "", flat);
            if (flat.size() < 1) fail(&z, "zip", "empty zip (expected keys with value lists)");
            Dimension d;
            std::string names;
            for (const auto& [key, node] : flat) {
                claim(key, node);
                std::vector<std::string> values = axisValues(*node, key);
                if (d.empty()) d.resize(values.size());
                if (values.size() != d.size())
                    fail(node, key, "zip of " + std::to_string(values.size()) +
                                        " values, but the zip's first key has " +
                                        std::to_string(d.size()));
                for (size_t i = 0; i < values.size(); ++i) d[i].settings.push_back({key, values[i]});
                names += (names.empty() ? "" : "+") + key;
            }
            dims.emplace_back(names, d);
        }
    }
    for (const auto& [name, settings] : deltas)
        for (const SweepSetting& s : settings) axis_keys.insert(s.first);
    if (combine) {
        spec.has_combine = true;
        dims.insert(dims.begin(), {"combine", parseCombine(*combine, deltas)});
    }
    spec.swept_keys.assign(axis_keys.begin(), axis_keys.end());

    // The product: scenes outermost, then combine, axes (key order), zips (file order); the
    // last dimension steps fastest.
    uint64_t product = spec.scenes.size();
    for (const auto& [name, d] : dims) {
        if (product > (uint64_t(1) << 40) / d.size())
            fail(nullptr, name, "the cross product is too large (over 2^40 runs)");
        product *= d.size();
    }
    spec.product_size = product;
    std::vector<uint64_t> chosen;
    if (sample) {
        const toml::table* t = sample->as_table();
        if (!t) fail(sample, "sample", "expected { count = N, seed = S }");
        const toml::node* c = t->get("count");
        const toml::node* s = t->get("seed");
        for (auto&& [k, v] : *t)
            if (k.str() != "count" && k.str() != "seed")
                fail(&v, "sample", "unknown field '" + std::string(k.str()) +
                                       "' (expected count, seed)");
        if (!c || !c->as_integer() || c->as_integer()->get() < 1 || c->as_integer()->get() > kMaxRuns)
            fail(c ? c : sample, "sample.count", "expected an integer in 1.." + std::to_string(kMaxRuns));
        if (s && !s->as_integer()) fail(s, "sample.seed", "expected an integer");
        const uint64_t count = uint64_t(c->as_integer()->get());
        uint64_t state = s ? uint64_t(s->as_integer()->get()) : 0;
        if (count >= product) {
            for (uint64_t i = 0; i < product; ++i) chosen.push_back(i);
        } else {
            // Floyd's algorithm: `count` distinct indices of [0, product).
            std::set<uint64_t> picked;
            for (uint64_t j = product - count; j < product; ++j) {
                const uint64_t r = uniformBelow(state, j + 1);
                if (!picked.insert(r).second) picked.insert(j);
            }
            chosen.assign(picked.begin(), picked.end());
        }
    } else {
        if (product > uint64_t(kMaxRuns))
            fail(nullptr, "axes", "the cross product has " + std::to_string(product) +
                                      " runs; add sample = { count, seed } to take a subset");
        for (uint64_t i = 0; i < product; ++i) chosen.push_back(i);
    }

    for (uint64_t pi : chosen) {
        SweepRun run;
        run.index = int(spec.runs.size());
        run.product_index = pi;
        run.base = spec.base;
        uint64_t rest = pi;
        std::vector<size_t> digits(dims.size());
        for (size_t d = dims.size(); d-- > 0;) {
            digits[d] = size_t(rest % dims[d].second.size());
            rest /= dims[d].second.size();
        }
        run.scene = spec.scenes[size_t(rest)];
        for (size_t d = 0; d < dims.size(); ++d) {
            const Point& p = dims[d].second[digits[d]];
            if (!p.base.empty()) run.base = p.base;
            if (!p.combination.empty()) run.combination = p.combination;
            for (const SweepSetting& s : p.settings) putSetting(run.settings, s);
        }
        // The whole configuration, cross-unit checks included, before any run starts.
        ConfiguredChip cc;
        std::vector<std::string> sets;
        for (const auto& [k, v] : run.settings) sets.push_back(k + "=" + v);
        try {
            configureChip(cc, run.base, sets);
        } catch (const rtl::ConfigError& e) {
            std::string desc;
            for (const std::string& s : sets) desc += (desc.empty() ? "" : ", ") + s;
            if (!run.combination.empty()) desc = run.combination + (desc.empty() ? "" : "; ") + desc;
            throw rtl::ConfigError(source_ + ": run " + std::to_string(run.index) + " (" + desc +
                                   "): invalid configuration: " + e.what());
        }
        spec.runs.push_back(std::move(run));
    }
    return spec;
}

}  // namespace

SweepSpec parseSweepText(const std::string& text, const std::string& source_name,
                         const std::string& base_dir) {
    toml::table root;
    try {
        root = toml::parse(text, source_name);
    } catch (const toml::parse_error& e) {
        throw rtl::ConfigError(source_name + ":" + std::to_string(e.source().begin.line) + ": " +
                               std::string(e.description()));
    }
    Parser p(source_name, base_dir);
    SweepSpec spec = p.parse(root);
    return spec;
}

SweepSpec loadSweepFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw rtl::ConfigError(path + ": cannot read the sweep file");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string dir = fs::path(path).parent_path().string();
    if (dir.empty()) dir = ".";
    SweepSpec spec = parseSweepText(ss.str(), path, dir);
    spec.path = fs::absolute(path).lexically_normal().string();
    return spec;
}

std::vector<std::string> sweepRunArguments(const SweepSpec& spec, const SweepRun& run) {
    std::vector<std::string> args = {run.scene.scene};
    if (run.scene.width > 0) args.insert(args.end(), {"--width", std::to_string(run.scene.width)});
    if (run.scene.height > 0)
        args.insert(args.end(), {"--height", std::to_string(run.scene.height)});
    if (!run.base.empty()) args.insert(args.end(), {"--config", run.base});
    if (spec.max_depth > 0) args.insert(args.end(), {"--max-depth", std::to_string(spec.max_depth)});
    for (const auto& [k, v] : run.settings) args.insert(args.end(), {"--set", k + "=" + v});
    return args;
}

}  // namespace rtsim
