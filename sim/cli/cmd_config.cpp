// `rtsim config [--config FILE|PRESET] [--random N] [--set k=v]... [--explain | --stats]`: print
// the resolved configuration as TOML (with --random, a random valid one of seed N), every key
// with its type, default, unit and description, or every statistic a run reports.
#include <cstdio>

#include "rtl_model/stats.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "sim/chip/chip.h"
#include "sim/config/chip_config.h"
#include "sim/config/chip_frame.h"
#include "sim/config/random_config.h"
#include "sim/cli/cli_commands.h"

namespace rtsim {

namespace {

/// Every statistic of a chip built from `cfg` (on a tiny frame of the default scene, so that
/// the units register their counters exactly as a run does; the frame is not simulated).
std::string statisticsExplained(const ChipConfig& cfg) {
    SceneArgs args;
    args.width = args.height = 8;
    FrameSetup f = setupFrame(args, 5, cfg.intersection.test);
    Chip chip(cfg, f.image,
              makeShadingFrame(f.prepared.scene, f.prepared.camera, f.effects, 5, f.image));
    rtl::StatsRegistry reg;
    chip.registerStats(reg);
    return reg.explain();
}

}  // namespace

void registerConfigCommand(CLI::App& app, int& exit_status) {
    struct Args {
        std::string config;
        std::vector<std::string> sets;
        bool explain = false, stats = false;
        int64_t random_seed = -1;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "config", "print the resolved chip configuration (TOML), or with --explain every key "
                  "with its type, default, unit and description");
    cmd->add_option("--config", a->config, "a TOML file or a preset (saarcor, saarcor-fpga, rpu)");
    cmd->add_option("--set", a->sets, "override one key (repeatable)")->allow_extra_args(false);
    cmd->add_flag("--explain", a->explain, "list every key: type, default, unit, range, description");
    cmd->add_flag("--stats", a->stats, "list every statistic a run reports: name, unit, description");
    cmd->add_option("--random", a->random_seed,
                    "a random valid configuration of seed N over --config (every key within its "
                    "range and the cross-key rules; --set applies after it)")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([a, &exit_status] {
        ConfiguredChip cc;
        std::vector<std::string> sets = a->sets;
        if (a->random_seed >= 0) {
            std::vector<std::string> random = randomConfigSets(uint64_t(a->random_seed), a->config);
            sets.insert(sets.begin(), random.begin(), random.end());
        }
        configureChip(cc, a->config, sets);
        if (a->explain)
            std::fputs(cc.registry.explain().c_str(), stdout);
        else if (a->stats)
            std::fputs(statisticsExplained(cc.chip).c_str(), stdout);
        else
            std::fputs(cc.registry.resolvedToml().c_str(), stdout);
        exit_status = 0;
    });
}

}  // namespace rtsim
