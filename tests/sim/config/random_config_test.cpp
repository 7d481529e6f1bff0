// Random chip configurations (sim/config/random_config.h) and the memory interface's requester
// limit they respect: the same seed gives the same configuration, every one validates and fits
// any frame, and across seeds every non-string key leaves its default.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "rtl_model/params.h"
#include "sim/config/chip_config.h"
#include "sim/config/chip_stats.h"
#include "sim/config/random_config.h"

namespace rtsim {
namespace {

TEST(RandomConfig, SeedsAreReproducibleValidAndCoverEveryKey) {
    EXPECT_EQ(randomConfigSets(7, ""), randomConfigSets(7, ""));
    EXPECT_NE(randomConfigSets(7, ""), randomConfigSets(8, ""));
    std::set<std::string> varied;
    for (uint64_t seed = 0; seed < 40; ++seed) {
        const std::string base = seed % 2 ? "saarcor" : "";
        const std::vector<std::string> sets = randomConfigSets(seed, base);
        ConfiguredChip c;
        ASSERT_NO_THROW(configureChip(c, base, sets)) << "seed " << seed;
        EXPECT_NO_THROW(checkMemoryRequesters(c.chip, kCacheKinds, true)) << "seed " << seed;
        EXPECT_GE(c.chip.traversal.stack_depth, ChipConfig{}.traversal.stack_depth) << "seed " << seed;
        for (const std::string& s : sets) varied.insert(s.substr(0, s.find('=')));
    }
    ConfiguredChip keys;
    for (const rtl::ParamInfo& p : keys.registry.params())
        if (p.type != rtl::ParamType::String) {
            EXPECT_TRUE(varied.count(p.key)) << p.key << " never drawn";
        }
}

TEST(RandomConfig, RequesterLimitNamesTheKeysAndTheMostPipelines) {
    ChipConfig cfg;
    cfg.pipelines = 16;
    cfg.cache_sharing = CacheSharing::PerPipeline;
    EXPECT_NO_THROW(checkMemoryRequesters(cfg, 3, false));  // 48
    try {
        checkMemoryRequesters(cfg, 4, true);  // 80
        ADD_FAILURE() << "80 requesters passed";
    } catch (const rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("pipelines: 16 pipelines with caches.sharing = \"per_pipeline\" need 80"),
                  std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("use at most 12 pipelines"), std::string::npos) << e.what();
    }
    cfg.pipelines = 64;
    cfg.cache_sharing = CacheSharing::Shared;
    EXPECT_THROW(checkMemoryRequesters(cfg, 5, true), rtl::ConfigError);  // 5 + 64
    cfg.pipelines = 59;
    EXPECT_NO_THROW(checkMemoryRequesters(cfg, 5, true));  // 5 + 59 = 64
}

}  // namespace
}  // namespace rtsim
