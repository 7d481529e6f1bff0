// The configuration-parameter registry (rtl_model/params.h): TOML files, --set overrides,
// error messages naming file, line and key, and the resolved configuration round trip.
#include "rtl_model/params.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "support/test_support.h"

namespace rtsim::rtl {
namespace {

enum class Policy { Lru, Fifo, Random };

/// A small chip configuration bound to a registry.
struct Config {
    uint32_t pipelines = 0;
    uint32_t threads = 0;
    uint32_t node_kib = 0;
    Policy node_policy = Policy::Fifo;
    double latency_ns = 0;
    double clock_mhz = 0;
    bool trace = true;
    int64_t offset = 0;
    ParamRegistry reg;

    Config() {
        reg.addUInt("pipelines", pipelines, 4, 1, 64, "", "Ray tracing pipelines (RTCs)");
        reg.addUInt("traversal.threads", threads, 16, 1, 65536, "packets",
                    "Packets in flight per traversal unit");
        reg.addUInt("caches.node.size_kib", node_kib, 16, 1, 4096, "KiB", "Node cache size");
        reg.addEnum("caches.node.policy", node_policy, Policy::Lru,
                    {{"lru", Policy::Lru}, {"fifo", Policy::Fifo}, {"random", Policy::Random}},
                    "Node cache replacement policy");
        reg.addFloat("dram.latency_ns", latency_ns, 60.0, 0.0, 1000.0, "ns", "DRAM access latency");
        reg.addFloat("clock_mhz", clock_mhz, 400.0, 1.0, 5000.0, "MHz", "Chip clock");
        reg.addBool("trace.enabled", trace, false, "Write a memory trace");
        reg.addInt("dram.offset", offset, -3, -100, 100, "bytes", "Address offset (test)");
    }
};

std::string errorOf(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(RtlParams, DefaultsAreAppliedAtDeclaration) {
    Config c;
    EXPECT_EQ(c.pipelines, 4u);
    EXPECT_EQ(c.threads, 16u);
    EXPECT_EQ(c.node_kib, 16u);
    EXPECT_EQ(c.node_policy, Policy::Lru);
    EXPECT_DOUBLE_EQ(c.latency_ns, 60.0);
    EXPECT_FALSE(c.trace);
    EXPECT_EQ(c.offset, -3);
    EXPECT_TRUE(c.reg.has("caches.node.size_kib"));
    EXPECT_FALSE(c.reg.has("caches.node"));
    EXPECT_EQ(c.reg.params().size(), 8u);
}

TEST(RtlParams, NestedTablesAndDottedKeys) {
    Config c;
    c.reg.loadTomlText(
        "pipelines = 2\n"
        "caches.node.size_kib = 32\n"
        "caches.node.policy = \"random\"\n"
        "[traversal]\n"
        "threads = 64\n"
        "[dram]\n"
        "latency_ns = 45.5\n"
        "offset = -7\n"
        "[trace]\n"
        "enabled = true\n",
        "cfg.toml");
    EXPECT_EQ(c.pipelines, 2u);
    EXPECT_EQ(c.node_kib, 32u);
    EXPECT_EQ(c.threads, 64u);
    EXPECT_DOUBLE_EQ(c.latency_ns, 45.5);
    EXPECT_EQ(c.offset, -7);
    EXPECT_EQ(c.node_policy, Policy::Random);
    EXPECT_TRUE(c.trace);
    c.reg.loadTomlText("dram.latency_ns = 12  # an integer is a number too\n", "b.toml");
    EXPECT_DOUBLE_EQ(c.latency_ns, 12.0);
    EXPECT_EQ(c.threads, 64u);  // untouched keys keep their values
}

TEST(RtlParams, ResolvedTomlRoundTrip) {
    Config a;
    a.reg.set("pipelines=7");
    a.reg.set("traversal.threads=1000");
    a.reg.set("caches.node.policy=fifo");
    a.reg.set("dram.latency_ns=0.1");
    a.reg.set("clock_mhz=123.456789012345");
    a.reg.set("trace.enabled=true");
    a.reg.set("dram.offset=99");
    std::string text = a.reg.resolvedToml();
    // Nested tables in key order, each key preceded by its description.
    EXPECT_NE(text.find("[caches.node]\n"), std::string::npos) << text;
    EXPECT_NE(text.find("# Node cache size (KiB; 1..4096; default 16)\nsize_kib = 16\n"),
              std::string::npos)
        << text;
    EXPECT_LT(text.find("clock_mhz = "), text.find("[caches.node]")) << text;
    EXPECT_LT(text.find("[caches.node]"), text.find("[dram]")) << text;
    EXPECT_LT(text.find("[dram]"), text.find("[trace]")) << text;
    EXPECT_LT(text.find("[trace]"), text.find("[traversal]")) << text;
    EXPECT_NE(text.find("policy = \"fifo\""), std::string::npos) << text;

    Config b;
    b.reg.loadTomlText(text, "resolved.toml");
    EXPECT_EQ(b.pipelines, 7u);
    EXPECT_EQ(b.threads, 1000u);
    EXPECT_EQ(b.node_kib, 16u);
    EXPECT_EQ(b.node_policy, Policy::Fifo);
    EXPECT_EQ(b.latency_ns, 0.1);              // bit-exact
    EXPECT_EQ(b.clock_mhz, 123.456789012345);  // bit-exact
    EXPECT_TRUE(b.trace);
    EXPECT_EQ(b.offset, 99);
    EXPECT_EQ(b.reg.resolvedToml(), text);
}

TEST(RtlParams, ResolvedJsonIsTyped) {
    Config c;
    c.reg.set("caches.node.policy=random");
    nlohmann::json j = c.reg.resolvedJson();
    EXPECT_EQ(j["pipelines"], 4);
    EXPECT_TRUE(j["pipelines"].is_number_integer());
    EXPECT_EQ(j["caches"]["node"]["size_kib"], 16);
    EXPECT_EQ(j["caches"]["node"]["policy"], "random");
    EXPECT_TRUE(j["dram"]["latency_ns"].is_number_float());
    EXPECT_DOUBLE_EQ(j["dram"]["latency_ns"].get<double>(), 60.0);
    EXPECT_EQ(j["dram"]["offset"], -3);
    EXPECT_EQ(j["trace"]["enabled"], false);
}

TEST(RtlParams, UnknownKeysNameFileLineAndSuggest) {
    Config c;
    EXPECT_EQ(errorOf([&] {
                  c.reg.loadTomlText("pipelines = 2\n\n[caches.node]\nsize_kb = 8\n", "cfg.toml");
              }),
              "cfg.toml:4: unknown key 'caches.node.size_kb' (did you mean "
              "'caches.node.size_kib'?)");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("\nfrobnicate = 1\n", "cfg.toml"); }),
              "cfg.toml:2: unknown key 'frobnicate'");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("[cashes]\nx = 1\n", "cfg.toml"); }),
              "cfg.toml:1: unknown key 'cashes'");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("traversal.thread = 3\n", "t.toml"); }),
              "t.toml:1: unknown key 'traversal.thread' (did you mean 'traversal.threads'?)");
    // All or nothing: the valid key before the error is not applied.
    EXPECT_EQ(c.pipelines, 4u);
}

TEST(RtlParams, WrongTypesAndRangesNameKeyAndLine) {
    Config c;
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("\n[traversal]\nthreads = 0\n", "cfg.toml"); }),
              "cfg.toml:3: traversal.threads: expected an integer in 1..65536, got 0");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("pipelines = 2.5\n", "cfg.toml"); }),
              "cfg.toml:1: pipelines: expected an integer in 1..64, got 2.5");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("pipelines = \"four\"\n", "cfg.toml"); }),
              "cfg.toml:1: pipelines: expected an integer in 1..64, got \"four\"");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("pipelines = 65\n", "cfg.toml"); }),
              "cfg.toml:1: pipelines: expected an integer in 1..64, got 65");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("dram.latency_ns = -1.5\n", "cfg.toml"); }),
              "cfg.toml:1: dram.latency_ns: expected a number in 0.0..1000.0, got -1.5");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("dram.latency_ns = nan\n", "cfg.toml"); }),
              "cfg.toml:1: dram.latency_ns: expected a number in 0.0..1000.0, got nan");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("trace.enabled = 1\n", "cfg.toml"); }),
              "cfg.toml:1: trace.enabled: expected a boolean (true or false), got 1");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("dram.offset = -101\n", "cfg.toml"); }),
              "cfg.toml:1: dram.offset: expected an integer in -100..100, got -101");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("[pipelines]\nx = 1\n", "cfg.toml"); }),
              "cfg.toml:1: pipelines: expected an integer in 1..64, got a table");
    std::string syntax = errorOf([&] { c.reg.loadTomlText("a = 1\npipelines = = 3\n", "s.toml"); });
    EXPECT_EQ(syntax.rfind("s.toml:2: ", 0), 0u) << syntax;
    EXPECT_EQ(c.pipelines, 4u);
}

TEST(RtlParams, Enums) {
    Config c;
    c.reg.loadTomlText("[caches.node]\npolicy = \"fifo\"\n", "e.toml");
    EXPECT_EQ(c.node_policy, Policy::Fifo);
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("[caches.node]\n\npolicy = \"mru\"\n", "e.toml"); }),
              "e.toml:3: caches.node.policy: 'mru' is not one of lru | fifo | random");
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlText("caches.node.policy = 3\n", "e.toml"); }),
              "e.toml:1: caches.node.policy: '3' is not one of lru | fifo | random");
    EXPECT_EQ(c.node_policy, Policy::Fifo);
    c.reg.set("caches.node.policy=random");  // a bare word
    EXPECT_EQ(c.node_policy, Policy::Random);
    c.reg.set("caches.node.policy = 'lru'");  // a TOML literal string
    EXPECT_EQ(c.node_policy, Policy::Lru);
    c.reg.set("caches.node.policy=\"fifo\"");
    EXPECT_EQ(c.node_policy, Policy::Fifo);
}

TEST(RtlParams, SetOverrides) {
    Config c;
    c.reg.set("traversal.threads=32");
    c.reg.set(" dram.latency_ns = 12 ");
    c.reg.set("trace.enabled=true");
    c.reg.set("dram.offset=-100");
    EXPECT_EQ(c.threads, 32u);
    EXPECT_DOUBLE_EQ(c.latency_ns, 12.0);
    EXPECT_TRUE(c.trace);
    EXPECT_EQ(c.offset, -100);
    EXPECT_EQ(errorOf([&] { c.reg.set("pipelines=0"); }),
              "--set: pipelines: expected an integer in 1..64, got 0");
    EXPECT_EQ(errorOf([&] { c.reg.set("pipelines=many"); }),
              "--set: pipelines: expected an integer in 1..64, got many");
    EXPECT_EQ(errorOf([&] { c.reg.set("pipeline=3"); }),
              "--set: unknown key 'pipeline' (did you mean 'pipelines'?)");
    EXPECT_EQ(errorOf([&] { c.reg.set("pipelines"); }),
              "--set: expected key=value, got 'pipelines'");
    EXPECT_EQ(errorOf([&] { c.reg.set("pipelines="); }), "--set: pipelines: missing value");
    EXPECT_EQ(errorOf([&] { c.reg.set("trace.enabled=yes"); }),
              "--set: trace.enabled: expected a boolean (true or false), got yes");
    EXPECT_EQ(c.pipelines, 4u);
}

TEST(RtlParams, FilesNameTheirPath) {
    std::string dir = test::makeTempDir("rtl_params");
    std::string path = dir + "/chip.toml";
    {
        std::ofstream f(path);
        f << "# a chip\npipelines = 8\n\n[caches.node]\nsize_kib = 0\n";
    }
    Config c;
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlFile(path); }),
              path + ":5: caches.node.size_kib: expected an integer in 1..4096, got 0");
    EXPECT_EQ(c.pipelines, 4u);
    {
        std::ofstream f(path);
        f << "pipelines = 8\n";
    }
    c.reg.loadTomlFile(path);
    EXPECT_EQ(c.pipelines, 8u);
    EXPECT_EQ(errorOf([&] { c.reg.loadTomlFile(dir + "/missing.toml"); }),
              dir + "/missing.toml: cannot open configuration file");
}

TEST(RtlParams, ExplainIsAnAlignedTable) {
    Config c;
    std::string text = c.reg.explain();
    std::istringstream lines(text);
    std::string header;
    std::getline(lines, header);
    size_t desc_col = header.find("description");
    size_t range_col = header.find("range");
    ASSERT_NE(desc_col, std::string::npos);
    EXPECT_EQ(header.rfind("key", 0), 0u);
    int rows = 0;
    for (std::string line; std::getline(lines, line); ++rows) {
        EXPECT_EQ(line[desc_col - 1], ' ') << line;
        EXPECT_NE(line[desc_col], ' ') << line;
        EXPECT_NE(line[range_col], ' ') << line;
    }
    EXPECT_EQ(rows, 8);
    EXPECT_NE(text.find("caches.node.policy"), std::string::npos);
    EXPECT_NE(text.find("lru | fifo | random"), std::string::npos);
    EXPECT_NE(text.find("Node cache replacement policy"), std::string::npos);
    size_t row = text.find("caches.node.size_kib");
    std::string line = text.substr(row, text.find('\n', row) - row);
    EXPECT_NE(line.find(" int "), std::string::npos) << line;
    EXPECT_NE(line.find(" KiB "), std::string::npos) << line;
    EXPECT_NE(line.find(" 1..4096 "), std::string::npos) << line;
}

TEST(RtlParams, IntegerRulesAreDeclaredWithTheKey) {
    ParamRegistry reg;
    uint32_t line = 0, rays = 0;
    int64_t step = 0;
    reg.addUInt("cache.line_bytes", line, 64, 16, 256, "bytes", "line size", powerOfTwo());
    reg.addUInt("packet.rays", rays, 64, 1, 64, "rays", "rays per packet", oneOf({1, 4, 16, 64}));
    reg.addInt("step", step, 2, -8, 8, "", "a step",
               {"even", [](int64_t v) { return v % 2 == 0; }});
    EXPECT_EQ(line, 64u);
    reg.set("cache.line_bytes=16");
    reg.set("packet.rays=4");
    reg.set("step=-8");
    EXPECT_EQ(line, 16u);
    EXPECT_EQ(rays, 4u);
    EXPECT_EQ(step, -8);
    EXPECT_EQ(errorOf([&] { reg.set("cache.line_bytes=48"); }),
              "--set: cache.line_bytes: expected an integer in 16..256 (a power of two), got 48");
    EXPECT_EQ(errorOf([&] { reg.set("cache.line_bytes=512"); }),
              "--set: cache.line_bytes: expected an integer in 16..256 (a power of two), got 512");
    EXPECT_EQ(errorOf([&] { reg.set("packet.rays=8"); }),
              "--set: packet.rays: expected an integer in 1..64 (1, 4, 16 or 64), got 8");
    EXPECT_EQ(errorOf([&] { reg.loadTomlText("step = 3\n", "s.toml"); }),
              "s.toml:1: step: expected an integer in -8..8 (even), got 3");
    EXPECT_EQ(line, 16u);
    EXPECT_EQ(rays, 4u);
    EXPECT_EQ(step, -8);
    // The rule is part of the key's range, in --explain and in ParamInfo.
    EXPECT_NE(reg.explain().find(" 16..256 (a power of two) "), std::string::npos) << reg.explain();
    const ParamInfo& info = reg.params().at(0);
    EXPECT_EQ(info.range, "16..256 (a power of two)");
    EXPECT_EQ(info.int_lo, 16);
    EXPECT_EQ(info.int_hi, 256);
    ASSERT_TRUE(info.int_rule.accepts);
    EXPECT_TRUE(info.int_rule.accepts(128));
    EXPECT_FALSE(info.int_rule.accepts(96));
    // A default the rule refuses is a declaration bug.
    uint32_t bad = 0;
    EXPECT_THROW(reg.addUInt("bad", bad, 48, 16, 256, "", "x", powerOfTwo()), std::logic_error);
}

TEST(RtlParams, RuleTexts) {
    EXPECT_EQ(powerOfTwo().text, "a power of two");
    EXPECT_FALSE(powerOfTwo().accepts(0));
    EXPECT_TRUE(powerOfTwo().accepts(1));
    EXPECT_FALSE(powerOfTwo().accepts(-4));
    EXPECT_TRUE(powerOfTwo().accepts(int64_t(1) << 40));
    EXPECT_EQ(oneOf({1, 4, 16, 64}).text, "1, 4, 16 or 64");
    EXPECT_EQ(oneOf({2, 3}).text, "2 or 3");
    EXPECT_EQ(oneOf({7}).text, "7");
    EXPECT_EQ(intRangeText(1, 64), "1..64");
    EXPECT_EQ(intRangeText(-3, 3, powerOfTwo()), "-3..3 (a power of two)");
}

TEST(RtlParams, BoundsAreInTheInfo) {
    Config c;
    const std::vector<ParamInfo>& params = c.reg.params();
    auto info = [&params](const std::string& key) {
        for (const ParamInfo& p : params)
            if (p.key == key) return p;
        ADD_FAILURE() << key << " not declared";
        return ParamInfo{};
    };
    EXPECT_EQ(info("dram.latency_ns").float_lo, 0.0);
    EXPECT_EQ(info("dram.latency_ns").float_hi, 1000.0);
    EXPECT_EQ(info("dram.offset").int_lo, -100);
    EXPECT_EQ(info("dram.offset").int_hi, 100);
    EXPECT_FALSE(info("dram.offset").int_rule.accepts);
    EXPECT_EQ(info("dram.offset").range, "-100..100");
}

TEST(RtlParams, FieldErrorsNamePrefixAndField) {
    EXPECT_EQ(
        errorOf([] { throwFieldError("traversal", "nodes_base", "expected a multiple of 8"); }),
        "traversal.nodes_base: expected a multiple of 8");
    EXPECT_EQ(errorOf([] { checkField("tu", "lanes", 65, 1, 64); }),
              "tu.lanes: expected 1..64, got 65");
    EXPECT_EQ(errorOf([] { checkField("tu", "lanes", 64, 1, 64); }), "(no error)");
    EXPECT_EQ(errorOf([] { checkLineBytesField("iu", "line_bytes", 48); }),
              "iu.line_bytes: expected 16..256 (a power of two), got 48");
    EXPECT_EQ(errorOf([] { checkLineBytesField("iu", "line_bytes", 8); }),
              "iu.line_bytes: expected 16..256 (a power of two), got 8");
    EXPECT_EQ(errorOf([] { checkLineBytesField("iu", "line_bytes", 256); }), "(no error)");
}

TEST(RtlParams, DeclarationMistakesAreCaught) {
    ParamRegistry reg;
    uint32_t a = 0, b = 0;
    reg.addUInt("x.y", a, 1, 1, 2, "", "x");
    EXPECT_THROW(reg.addUInt("x.y", b, 1, 1, 2, "", "dup"), std::logic_error);
    EXPECT_THROW(reg.addUInt("x", b, 1, 1, 2, "", "table and value"), std::logic_error);
    EXPECT_THROW(reg.addUInt("x.y.z", b, 1, 1, 2, "", "value and table"), std::logic_error);
    // Deeper tables and names that extend another's (the check walks prefixes at dots and the
    // keys just after "KEY." in order, not every key).
    uint32_t c = 0, d = 0, e = 0, f = 0;
    reg.addUInt("caches.node.size_kib", c, 1, 1, 8, "KiB", "x");
    reg.addUInt("caches.nodes", d, 1, 1, 8, "", "a sibling whose name extends another's");
    EXPECT_THROW(reg.addUInt("caches.node", e, 1, 1, 8, "", "a table's name as a value"), std::logic_error);
    EXPECT_THROW(reg.addUInt("caches", e, 1, 1, 8, "", "a table's name as a value"), std::logic_error);
    EXPECT_THROW(reg.addUInt("caches.node.size_kib.low", e, 1, 1, 8, "", "under a value"), std::logic_error);
    EXPECT_THROW(reg.addUInt("caches.nodes.x", e, 1, 1, 8, "", "under a value"), std::logic_error);
    EXPECT_NO_THROW(reg.addUInt("caches.node.ways", e, 1, 1, 8, "", "a second key of the table"));
    EXPECT_NO_THROW(reg.addUInt("caches.no", f, 1, 1, 8, "", "a prefix of a name, not at a dot"));
    EXPECT_THROW(reg.addUInt("w", b, 3, 1, 2, "", "default out of range"), std::logic_error);
    EXPECT_THROW(reg.addUInt("a..b", b, 1, 1, 2, "", "malformed"), std::logic_error);
}

}  // namespace
}  // namespace rtsim::rtl
