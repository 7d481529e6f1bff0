// Child processes: the one place rtsim forks, execs and waits (sweeps' and `rtsim fidelity`'s
// child runs, plots through Python, sbatch). Each chip simulation needs its own process
// (SystemC elaborates one design per process), so everything that simulates several frames
// comes through here.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace rtsim {

/// How a child is started.
struct ChildOptions {
    std::string log;                 ///< stdout and stderr to this file (""; inherit the parent's)
    bool own_process_group = false;  ///< its own process group: a terminal's Ctrl-C reaches
                                     ///< only the parent, and kill(-pid) reaches its children
    bool default_signals = false;    ///< SIGINT and SIGTERM reset to their default action
    std::vector<std::pair<std::string, std::string>> env;  ///< variables set in the child
    std::string who;  ///< prefix of the message printed if exec fails (exit 127)
};

/// fork + exec argv[0] (a path) with `argv`; stdout is flushed first. Throws
/// std::runtime_error if fork fails; a failed exec exits the child with status 127.
pid_t spawnChild(const std::vector<std::string>& argv, const ChildOptions& options = {});

/// The exit status of a waitpid status: the child's own, or 128 + N if signal N ended it.
int childExitStatus(int wait_status);

/// Wait for `pid` (retrying on EINTR): childExitStatus of how it ended. Throws
/// std::runtime_error if waitpid fails.
int waitChild(pid_t pid);

/// The wait status of `pid` if it has ended, nothing while it runs (waitpid WNOHANG).
std::optional<int> pollChild(pid_t pid);

/// spawnChild and waitChild.
int runChild(const std::vector<std::string>& argv, const ChildOptions& options = {});

/// The full path of `program` found in $PATH, or "" if it is not there.
std::string findInPath(const std::string& program);

/// The path of this process's executable (/proc/self/exe), for children of the same binary.
std::string selfExecutable();

}  // namespace rtsim
