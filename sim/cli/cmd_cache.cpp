// `rtsim cache info|clear`: what the kd-tree cache holds, and emptying it.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "sim/cli/cli_commands.h"
#include "sim/run/kdtree_cache.h"

namespace rtsim {

void registerCacheCommand(CLI::App& app, int& exit_status) {
    CLI::App* cmd = app.add_subcommand(
        "cache", "the kd-tree cache ($RTSIM_CACHE_DIR, $XDG_CACHE_HOME/rtsim or ~/.cache/rtsim)");
    cmd->require_subcommand(1);
    auto json = std::make_shared<bool>(false);
    CLI::App* info = cmd->add_subcommand("info", "print the cache folder, its entries and their size");
    info->add_flag("--json", *json, "print JSON instead of text");
    info->callback([json, &exit_status] {
        const KdCacheInfo i = kdCacheInfo(defaultCacheDir());
        if (*json) {
            std::cout << nlohmann::json{{"dir", i.dir}, {"entries", i.entries}, {"bytes", i.bytes},
                                        {"format_version", kKdCacheVersion}}
                             .dump(2)
                      << "\n";
        } else {
            std::printf("kd-tree cache  %s\n", i.dir.c_str());
            std::printf("entries        %llu, %.1f MiB (format version %u)\n",
                        (unsigned long long)i.entries, double(i.bytes) / (1024.0 * 1024.0),
                        kKdCacheVersion);
        }
        exit_status = 0;
    });
    CLI::App* clear = cmd->add_subcommand("clear", "remove every entry of the cache");
    clear->callback([&exit_status] {
        const std::string dir = defaultCacheDir();
        const uint64_t n = clearKdCache(dir);
        std::printf("removed %llu kd-tree cache entries from %s\n", (unsigned long long)n, dir.c_str());
        exit_status = 0;
    });
}

}  // namespace rtsim
