#include "sim/config/random_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rtl_model/params.h"
#include "sim/config/chip_config.h"
#include "sim/config/chip_stats.h"

namespace rtsim {

namespace {

/// SplitMix64: a small, well-mixed generator whose sequence is the same on every platform.
struct Rng {
    uint64_t state;
    uint64_t next() {
        uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
    bool coin() { return next() & 1; }
};

/// log-uniform in [lo, hi] (lo > 0), or uniform when lo <= 0.
double draw(Rng& rng, double lo, double hi) {
    if (lo > 0) return lo * std::pow(hi / lo, rng.uniform());
    return lo + (hi - lo) * rng.uniform();
}

/// Keys drawn only at or above their default: capacities a frame may legitimately need in
/// full (a traversal stack shallower than the kd-tree is deep stops the run by design).
bool atLeastDefault(const std::string& key) { return key == "traversal.stack_depth"; }

/// The narrowed range of `key` with default `def` in [lo, hi].
void narrow(const std::string& key, double def, double& lo, double& hi) {
    if (def > 0 && lo >= 0) {
        lo = std::max(lo, atLeastDefault(key) ? def : def / 16);
        hi = std::min(hi, def * 16);
    }
}

std::vector<std::string> enumNames(const std::string& range) {
    std::vector<std::string> names;
    std::string::size_type start = 0;
    while (true) {
        const auto bar = range.find(" | ", start);
        names.push_back(range.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
        if (bar == std::string::npos) break;
        start = bar + 3;
    }
    return names;
}

/// One draw of every key (an empty string for a key that keeps its default).
std::vector<std::string> drawOnce(Rng& rng, const std::vector<rtl::ParamInfo>& params) {
    std::vector<std::string> sets;
    for (const rtl::ParamInfo& p : params) {
        if (rng.coin()) continue;  // the default
        std::string value;
        switch (p.type) {
            case rtl::ParamType::Bool: value = rng.coin() ? "true" : "false"; break;
            case rtl::ParamType::Enum: {
                const auto names = enumNames(p.range);
                value = "\"" + names[rng.next() % names.size()] + "\"";
                break;
            }
            case rtl::ParamType::Int: {
                double lo = double(p.int_lo), hi = double(p.int_hi);
                narrow(p.key, std::stod(p.default_value), lo, hi);
                for (int attempt = 0; attempt < 64 && value.empty(); ++attempt) {
                    const int64_t v = std::clamp<int64_t>(std::llround(draw(rng, lo, hi)), p.int_lo, p.int_hi);
                    if (!p.int_rule.accepts || p.int_rule.accepts(v)) value = std::to_string(v);
                }
                break;
            }
            case rtl::ParamType::Float: {
                double lo = p.float_lo, hi = p.float_hi;
                narrow(p.key, std::stod(p.default_value), lo, hi);
                std::ostringstream s;
                s.precision(6);
                s << std::clamp(draw(rng, lo, hi), p.float_lo, p.float_hi);
                value = s.str();
                if (value.find_first_of(".e") == std::string::npos) value += ".0";
                break;
            }
            case rtl::ParamType::String: break;  // formats: covered by their own tests
        }
        if (!value.empty()) sets.push_back(p.key + "=" + value);
    }
    return sets;
}

}  // namespace

std::vector<std::string> randomConfigSets(uint64_t seed, const std::string& base) {
    Rng rng{seed * 0x2545f4914f6cdd1dull + 1};
    std::vector<rtl::ParamInfo> params;
    {
        ConfiguredChip keys;
        configureChip(keys, base, {});
        params = keys.registry.params();
        // The draw's defaults are the base's values, not the built-in ones.
        for (rtl::ParamInfo& p : params) {
            const std::string resolved = keys.registry.valueText(p.key);
            if (!resolved.empty()) p.default_value = resolved;
        }
    }
    for (int attempt = 0; attempt < 10000; ++attempt) {
        std::vector<std::string> sets = drawOnce(rng, params);
        try {
            ConfiguredChip c;
            configureChip(c, base, sets);
            // Valid for every frame: the most caches a scene can need and a framebuffer.
            checkMemoryRequesters(c.chip, kCacheKinds, true);
            return sets;
        } catch (const rtl::ConfigError&) {
            // a cross-key rule refused this draw: the next one
        }
    }
    throw rtl::ConfigError("--random " + std::to_string(seed) +
                           ": 10000 draws all broke a cross-key rule of the configuration");
}

}  // namespace rtsim
