// Registration of the `rtsim` sub-commands (one file each: sim/cmd_*.cpp). Each adds its
// sub-command to the app; its callback stores the process exit status in `exit_status`.
#pragma once

#include <CLI/CLI.hpp>

#include "sim/scene_setup.h"

namespace rtsim {

void registerGoldenCommand(CLI::App& app, int& exit_status);
void registerCompareCommand(CLI::App& app, int& exit_status);
void registerSceneInfoCommand(CLI::App& app, int& exit_status);
void registerRunCommand(CLI::App& app, int& exit_status);
void registerConfigCommand(CLI::App& app, int& exit_status);
void registerSweepCommand(CLI::App& app, int& exit_status);
void registerPlotCommand(CLI::App& app, int& exit_status);
void registerTraceCommand(CLI::App& app, int& exit_status);

/// The scene options shared by every command that loads a scene: positional SCENE,
/// --tessellation, --camera and (if `with_resolution`) --width/--height.
void addSceneOptions(CLI::App& cmd, SceneArgs& args, bool with_resolution);

}  // namespace rtsim
