// The statistics registry (rtl_model/stats.h): counters read at dump time, formulas derived
// from them, nested JSON, text summary and explain table.
#include "rtl_model/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace rtsim::rtl {
namespace {

TEST(RtlStats, CountersAndFormulasAreReadWhenDumping) {
    uint64_t hits = 0, misses = 0, cycles = 0;
    StatsRegistry reg;
    reg.addCounter("caches.node.hits", &hits, "requests", "Node cache hits");
    reg.addCounter("caches.node.misses", &misses, "requests", "Node cache misses");
    reg.addCounter("cycles", &cycles, "cycles", "Simulated chip cycles");
    reg.addFormula(
        "caches.node.hit_rate", [&] { return double(hits) / double(hits + misses); }, "ratio",
        "Hits over accesses");
    hits = 30;
    misses = 10;
    cycles = 1234567890123ull;
    EXPECT_EQ(reg.value("caches.node.hits"), 30.0);
    EXPECT_DOUBLE_EQ(reg.value("caches.node.hit_rate"), 0.75);
    EXPECT_THROW(reg.value("caches.node.nope"), std::out_of_range);

    nlohmann::json j = reg.toJson();
    EXPECT_EQ(j["caches"]["node"]["hits"], 30);
    EXPECT_TRUE(j["caches"]["node"]["hits"].is_number_unsigned());
    EXPECT_EQ(j["cycles"].get<uint64_t>(), 1234567890123ull);
    EXPECT_DOUBLE_EQ(j["caches"]["node"]["hit_rate"].get<double>(), 0.75);
    ASSERT_EQ(reg.stats().size(), 4u);
    EXPECT_TRUE(reg.stats()[3].derived);
    EXPECT_FALSE(reg.stats()[0].derived);

    hits = 31;  // a later dump sees the new value
    EXPECT_EQ(reg.toJson()["caches"]["node"]["hits"], 31);
}

TEST(RtlStats, UndefinedFormulaIsNull) {
    uint64_t a = 0, b = 0;
    StatsRegistry reg;
    reg.addCounter("u.a", &a, "requests", "A");
    reg.addFormula(
        "u.rate", [&] { return double(a) / double(b); }, "ratio", "A over B");
    nlohmann::json j = reg.toJson();
    EXPECT_TRUE(j["u"]["rate"].is_null());
    EXPECT_TRUE(std::isnan(reg.value("u.rate")));
    EXPECT_NE(reg.summary().find("n/a"), std::string::npos) << reg.summary();
}

TEST(RtlStats, SummaryAndExplainAreAlignedLines) {
    uint64_t steps = 42, rays = 7;
    StatsRegistry reg;
    reg.addCounter("pipeline0.tu.steps", &steps, "steps", "Traversal steps");
    reg.addCounter("rays", &rays, "rays", "Rays finished");
    reg.addFormula(
        "pipeline0.tu.steps_per_ray", [&] { return double(steps) / rays; }, "steps",
        "Traversal steps per ray");
    std::string s = reg.summary();
    EXPECT_EQ(s,
              "pipeline0.tu.steps          42  steps\n"
              "rays                         7  rays\n"
              "pipeline0.tu.steps_per_ray   6  steps\n");
    std::string e = reg.explain();
    EXPECT_NE(e.find("pipeline0.tu.steps_per_ray  steps  Traversal steps per ray (derived)"),
              std::string::npos)
        << e;
    EXPECT_EQ(e.rfind("name ", 0), 0u) << e;
}

TEST(RtlStats, NamesAreUniqueAndNestable) {
    uint64_t v = 0;
    StatsRegistry reg;
    reg.addCounter("a.b", &v, "x", "x");
    EXPECT_THROW(reg.addCounter("a.b", &v, "x", "dup"), std::logic_error);
    EXPECT_THROW(reg.addCounter("a", &v, "x", "value and group"), std::logic_error);
    EXPECT_THROW(reg.addCounter("a.b.c", &v, "x", "group and value"), std::logic_error);
    EXPECT_THROW(reg.addCounter("a..c", &v, "x", "malformed"), std::logic_error);
    EXPECT_THROW(reg.addCounter("z", nullptr, "x", "null"), std::logic_error);
    EXPECT_THROW(reg.addFormula("f", nullptr, "x", "empty"), std::logic_error);
    reg.addCounter("a.c", &v, "x", "sibling is fine");
    EXPECT_EQ(reg.stats().size(), 2u);
}

}  // namespace
}  // namespace rtsim::rtl
