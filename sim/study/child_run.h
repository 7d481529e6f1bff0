// Child `rtsim run` processes: the sweeps' and `rtsim fidelity`'s way of simulating several
// frames, each chip in its own process (SystemC elaborates one design per process).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace rtsim {

/// fork + exec `exe run ARGS --out DIR --golden-threads 1 --model-threads 1` (single-thread
/// figures, comparable between modes and with children running side by side), its stdout and
/// stderr to DIR/log.txt (DIR must exist); the child gets its own process group so that a terminal's
/// Ctrl-C reaches only the parent. `who` prefixes the message if exec fails (exit 127).
/// Throws std::runtime_error if fork fails.
pid_t launchRunChild(const std::string& exe, const std::vector<std::string>& run_args,
                     const std::string& dir, const std::string& who);

/// launchRunChild and wait for it: the child's exit status, or 128 + N if signal N killed it.
int runChildAndWait(const std::string& exe, const std::vector<std::string>& run_args,
                    const std::string& dir, const std::string& who);

}  // namespace rtsim
