// Registration of the `rtsim` sub-commands (one file each: sim/cmd_*.cpp). Each adds its
// sub-command to the app; its callback stores the process exit status in `exit_status`.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/run/scene_setup.h"

namespace rtsim {

void registerGoldenCommand(CLI::App& app, int& exit_status);
void registerCompareCommand(CLI::App& app, int& exit_status);
void registerSceneInfoCommand(CLI::App& app, int& exit_status);
void registerRunCommand(CLI::App& app, int& exit_status);
void registerConfigCommand(CLI::App& app, int& exit_status);
void registerSweepCommand(CLI::App& app, int& exit_status);
void registerPlotCommand(CLI::App& app, int& exit_status);
void registerTraceCommand(CLI::App& app, int& exit_status);
void registerReplayCommand(CLI::App& app, int& exit_status);
void registerReportCommand(CLI::App& app, int& exit_status);
void registerPrecisionCommand(CLI::App& app, int& exit_status);
void registerFidelityCommand(CLI::App& app, int& exit_status);
void registerCacheCommand(CLI::App& app, int& exit_status);

/// The scene options shared by every command that loads a scene: positional SCENE,
/// --tessellation, --camera and (if `with_resolution`) --width/--height.
void addSceneOptions(CLI::App& cmd, SceneArgs& args, bool with_resolution);

/// The arguments that give a child `rtsim run` the same scene: SCENE, --tessellation,
/// --camera and --width/--height (those set).
std::vector<std::string> sceneArguments(const SceneArgs& args);

/// Write DIR/summary.txt (atomically) from a run's stats.json document and print it.
void printRunSummary(const std::string& dir, const nlohmann::json& stats);

/// The chip configuration options of the commands that simulate: --config FILE|PRESET and
/// --set KEY=VALUE (repeatable).
void addChipConfigOptions(CLI::App& cmd, std::string& config, std::vector<std::string>& sets);

}  // namespace rtsim
