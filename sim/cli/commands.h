// The `rtsim` command line: one function per command (sim/cmd_*.cpp).
#pragma once

namespace rtsim {

/// Parse argv, run the chosen command, return the process exit status.
int runCommandLine(int argc, char** argv);

}  // namespace rtsim
