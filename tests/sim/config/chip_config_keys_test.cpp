// Every key of the chip's configuration (`rtsim config --explain`) is declared once, with its
// range, to the registry: a value just outside the range is refused naming the key, the range's
// ends are accepted, a value its rule refuses is refused, and the defaults pass validate().
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "rtl_model/params.h"
#include "sim/config/chip_config.h"

namespace rtsim {
namespace {

/// The error of `--set key=value` on a fresh configuration, or "" when it is accepted.
std::string setError(const std::string& key, const std::string& value) {
    ConfiguredChip cc;
    try {
        cc.registry.set(key + "=" + value);
    } catch (const rtl::ConfigError& e) {
        return e.what();
    }
    return "";
}

/// The shortest text of `v` that reads back as `v` (a TOML float: with '.' or exponent).
std::string floatText(double v) {
    char buf[64];
    for (int prec = 1; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

/// A double just beyond `bound`, away from the range: one part in 1e9 of the bound (or 1e-9).
double justOutside(double bound, bool below) {
    const double step = std::max(std::fabs(bound), 1.0) * 1e-9;
    return below ? bound - step : bound + step;
}

/// Expects `--set key=value` to be refused with a ConfigError naming the key and its range.
void expectRefused(const rtl::ParamInfo& p, const std::string& value) {
    const std::string e = setError(p.key, value);
    EXPECT_NE(e, "") << p.key << " = " << value << " accepted";
    EXPECT_NE(e.find(p.key + ": "), std::string::npos) << e;
    EXPECT_NE(e.find(p.range), std::string::npos) << e;
}

TEST(ChipConfigKeys, DefaultsPassValidate) {
    const ChipConfig plain;
    EXPECT_NO_THROW(plain.validate());
    ConfiguredChip cc;
    EXPECT_NO_THROW(cc.chip.validate());
    EXPECT_NO_THROW(configureChip(cc, "", {}));
}

TEST(ChipConfigKeys, EveryKeyIsExplained) {
    ConfiguredChip cc;
    ASSERT_GT(cc.registry.params().size(), 50u);
    const std::string explain = cc.registry.explain();
    for (const rtl::ParamInfo& p : cc.registry.params()) {
        EXPECT_FALSE(p.default_value.empty()) << p.key;
        EXPECT_FALSE(p.range.empty()) << p.key;
        EXPECT_FALSE(p.description.empty()) << p.key;
        EXPECT_NE(explain.find(p.key + " "), std::string::npos) << p.key;
        EXPECT_NE(explain.find(p.range), std::string::npos) << p.key;
        EXPECT_NE(explain.find(p.description), std::string::npos) << p.key;
    }
}

TEST(ChipConfigKeys, EveryNumericKeyRefusesJustOutsideItsRange) {
    ConfiguredChip cc;
    int numeric = 0;
    for (const rtl::ParamInfo& p : cc.registry.params()) {
        SCOPED_TRACE(p.key);
        if (p.type == rtl::ParamType::Int) {
            ++numeric;
            expectRefused(p, std::to_string(p.int_lo - 1));
            expectRefused(p, std::to_string(p.int_hi + 1));
            // The ends are the range's own (where the key's rule takes them).
            for (int64_t end : {p.int_lo, p.int_hi}) {
                if (!p.int_rule.accepts || p.int_rule.accepts(end)) {
                    EXPECT_EQ(setError(p.key, std::to_string(end)), "");
                }
            }
        } else if (p.type == rtl::ParamType::Float) {
            ++numeric;
            expectRefused(p, floatText(justOutside(p.float_lo, true)));
            expectRefused(p, floatText(justOutside(p.float_hi, false)));
            EXPECT_EQ(setError(p.key, floatText(p.float_lo)), "");
            EXPECT_EQ(setError(p.key, floatText(p.float_hi)), "");
            expectRefused(p, "nan");
        }
    }
    EXPECT_GT(numeric, 50);
}

TEST(ChipConfigKeys, EveryIntegerRuleRefusesAValueOfTheRange) {
    ConfiguredChip cc;
    int ruled = 0;
    for (const rtl::ParamInfo& p : cc.registry.params()) {
        if (p.type != rtl::ParamType::Int || !p.int_rule.accepts) continue;
        SCOPED_TRACE(p.key);
        ++ruled;
        EXPECT_NE(p.range.find("(" + p.int_rule.text + ")"), std::string::npos) << p.range;
        int64_t refused = p.int_lo;
        while (refused <= p.int_hi && p.int_rule.accepts(refused)) ++refused;
        ASSERT_LE(refused, p.int_hi) << "the rule accepts the whole range";
        expectRefused(p, std::to_string(refused));
    }
    // packet.rays, the five caches' line_bytes, dram.row_bytes, bus_bytes, burst_length and
    // interleave_bytes.
    EXPECT_EQ(ruled, 10);
}

TEST(ChipConfigKeys, OutOfRangeSetIsAConfigErrorNamingKeyAndRange) {
    ConfiguredChip cc;
    try {
        configureChip(cc, "", {"traversal.threads=0"});
        ADD_FAILURE() << "traversal.threads=0 accepted";
    } catch (const rtl::ConfigError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "--set: traversal.threads: expected an integer in 1..64, got 0");
    }
    EXPECT_EQ(setError("packet.rays", "8"),
              "--set: packet.rays: expected an integer in 1..64 (1, 4, 16 or 64), got 8");
}

TEST(ChipConfigKeys, CrossKeyRulesStayInValidate) {
    ConfiguredChip cc;
    // Each value is in its range, but a 128-byte line spans two 64-byte interleave blocks.
    try {
        configureChip(cc, "", {"caches.node.line_bytes=128"});
        ADD_FAILURE() << "a line larger than the interleave block accepted";
    } catch (const rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("caches.node.line_bytes"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("dram.interleave_bytes"), std::string::npos);
    }
    ConfiguredChip sets;
    EXPECT_THROW(configureChip(sets, "", {"caches.list.size_kib=12"}), rtl::ConfigError);
    ConfiguredChip burst;
    EXPECT_THROW(configureChip(burst, "", {"dram.interleave_bytes=32"}), rtl::ConfigError);
    // A triangle record on 16-byte lines is three requests pushed in one cycle.
    ConfiguredChip shallow;
    try {
        configureChip(shallow, "", {"caches.triangle.line_bytes=16", "chip.channel_depth=2"});
        ADD_FAILURE() << "a channel shallower than a record's pieces accepted";
    } catch (const rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("chip.channel_depth: 2 items cannot hold the 3 line pieces"),
                  std::string::npos) << e.what();
    }
    ConfiguredChip deep;
    EXPECT_NO_THROW(configureChip(deep, "", {"caches.triangle.line_bytes=16", "chip.channel_depth=3"}));
    ConfiguredChip wide;
    EXPECT_NO_THROW(configureChip(wide, "", {"caches.triangle.line_bytes=32", "chip.channel_depth=2"}));
}

}  // namespace
}  // namespace rtsim
