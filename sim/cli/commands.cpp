#include "sim/cli/commands.h"

#include <cmath>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "scene/loader.h"
#include "sim/run/memory_budget.h"
#include "sim/cli/cli_commands.h"
#include "sim/report/summary_text.h"
#include "sim/util/output_files.h"

namespace rtsim {

void addSceneOptions(CLI::App& cmd, SceneArgs& args, bool with_resolution) {
    std::string builtins;
    for (const std::string& n : builtinSceneNames()) builtins += (builtins.empty() ? "" : ", ") + n;
    cmd.add_option("scene", args.scene,
                   "scene file (.gltf .glb .obj .nff) or built-in name (" + builtins + ")")
        ->capture_default_str();
    cmd.add_option("--tessellation", args.load.tessellation,
                   "tessellation level of NFF spheres/cones and built-in shapes (0-7)")
        ->check(CLI::Range(0, 7))
        ->capture_default_str();
    cmd.add_option("--camera", args.load.camera_index,
                   "glTF: index of the perspective camera to use (default: the first)");
    cmd.add_flag("--no-cache{false}", args.kd_cache,
                 "build the kd-tree instead of taking it from the kd-tree cache ($RTSIM_CACHE_DIR, "
                 "$XDG_CACHE_HOME/rtsim or ~/.cache/rtsim)");
    cmd.add_option_function<std::string>(
        "--max-memory",
        [&args](const std::string& v) { args.max_memory = parseByteSize(v, "--max-memory"); },
        "memory the run may use, e.g. 8G (default: the machine's available memory); a run "
        "estimated above it is refused before the kd-tree and the images are allocated");
    cmd.add_option_function<double>(
           "--time",
           [&args](const double& t) {
               if (!std::isfinite(t)) throw CLI::ValidationError("--time", "not a finite time");
               args.time = t;
           },
           "pose the scene's animation at T seconds (glTF animations, orbit); default: the scene "
           "as loaded");
    if (with_resolution) {
        cmd.add_option("--width", args.width, "image width in pixels (default: the scene's)")
            ->check(CLI::Range(1, 16384));
        cmd.add_option("--height", args.height, "image height in pixels (default: the scene's)")
            ->check(CLI::Range(1, 16384));
    }
}

std::vector<std::string> sceneArguments(const SceneArgs& a) {
    std::vector<std::string> v = {a.scene, "--tessellation", std::to_string(a.load.tessellation)};
    if (a.load.camera_index >= 0) v.insert(v.end(), {"--camera", std::to_string(a.load.camera_index)});
    if (a.width > 0) v.insert(v.end(), {"--width", std::to_string(a.width)});
    if (a.height > 0) v.insert(v.end(), {"--height", std::to_string(a.height)});
    if (!a.kd_cache) v.push_back("--no-cache");
    if (a.max_memory) v.insert(v.end(), {"--max-memory", std::to_string(a.max_memory)});
    if (a.flatten) v.push_back("--flatten");
    if (a.time) {
        char t[32];
        std::snprintf(t, sizeof t, "%.17g", *a.time);  // every bit of the double
        v.insert(v.end(), {"--time", t});
    }
    return v;
}

void addChipConfigOptions(CLI::App& cmd, std::string& config, std::vector<std::string>& sets) {
    cmd.add_option("--config", config,
                   "chip configuration: a TOML file or a preset (saarcor, saarcor-fpga, rpu); "
                   "default: the built-in defaults");
    cmd.add_option("--set", sets, "override one key, e.g. --set caches.node.size_kib=8 "
                                  "(repeatable; see rtsim config --explain)")
        ->allow_extra_args(false);
}

void printRunSummary(const std::string& dir, const nlohmann::json& stats) {
    const std::string text = runSummaryText(stats);
    writeFileAtomic(dir + "/summary.txt", text);
    std::fputs(text.c_str(), stdout);
}

int runCommandLine(int argc, char** argv) {
    CLI::App app{"rtsim: a cycle-level simulator of a SaarCOR-style ray tracing chip, "
                 "with its golden reference tracer"};
    app.require_subcommand(1);
    int exit_status = 0;
    registerGoldenCommand(app, exit_status);
    registerCompareCommand(app, exit_status);
    registerSceneInfoCommand(app, exit_status);
    registerRunCommand(app, exit_status);
    registerConfigCommand(app, exit_status);
    registerSweepCommand(app, exit_status);
    registerPlotCommand(app, exit_status);
    registerTraceCommand(app, exit_status);
    registerReplayCommand(app, exit_status);
    registerReportCommand(app, exit_status);
    registerPrecisionCommand(app, exit_status);
    registerFidelityCommand(app, exit_status);
    registerCacheCommand(app, exit_status);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rtsim: error: %s\n", e.what());
        return 2;
    }
    return exit_status;
}

}  // namespace rtsim
