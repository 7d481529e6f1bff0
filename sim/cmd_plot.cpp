// `rtsim plot RESULTS.csv --x KEY --y STAT [--by KEY] [--kind line|bar|pareto] --out PNG`:
// plot a sweep's results.csv with scripts/rtsim_plot.py (Python 3 and matplotlib).
// Exit status: 0 the PNG was written; 2 bad arguments or columns; 3 python3 or matplotlib
// missing, or the script failed.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/cli_commands.h"
#include "sim/sweep_slurm.h"

#ifndef RTSIM_CONFIG_DIR
#define RTSIM_CONFIG_DIR "configs"
#endif

namespace rtsim {

namespace {

struct PlotArgs {
    std::string csv;
    std::string x;
    std::string y;
    std::string by;
    std::string kind = "line";
    std::string out;
    std::string title;
};

/// The plotting script: $RTSIM_PLOT_SCRIPT, else the source tree's scripts/rtsim_plot.py.
std::string plotScriptPath() {
    if (const char* env = std::getenv("RTSIM_PLOT_SCRIPT")) return env;
    return (std::filesystem::path(RTSIM_CONFIG_DIR) / ".." / "scripts" / "rtsim_plot.py")
        .lexically_normal()
        .string();
}

/// The Python that runs the script: $RTSIM_PYTHON, else Debian's /usr/bin/python3 (where
/// python3-matplotlib installs), else python3 from $PATH; "" if none.
std::string pythonPath() {
    if (const char* env = std::getenv("RTSIM_PYTHON")) return env;
    if (access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
    return findInPath("python3");
}

int runPlot(const PlotArgs& a) {
    const std::string script = plotScriptPath();
    if (!std::filesystem::exists(script)) {
        std::fprintf(stderr, "rtsim plot: error: %s: the plotting script is missing (set "
                             "RTSIM_PLOT_SCRIPT)\n", script.c_str());
        return 3;
    }
    const std::string python = pythonPath();
    if (python.empty()) {
        std::fprintf(stderr, "rtsim plot: error: python3: not found in PATH (install python3 "
                             "and python3-matplotlib)\n");
        return 3;
    }
    std::vector<std::string> args = {python, script, a.csv, "--kind", a.kind, "--out", a.out};
    if (!a.x.empty()) args.insert(args.end(), {"--x", a.x});
    if (!a.y.empty()) args.insert(args.end(), {"--y", a.y});
    if (!a.by.empty()) args.insert(args.end(), {"--by", a.by});
    if (!a.title.empty()) args.insert(args.end(), {"--title", a.title});
    std::vector<char*> argv;
    for (std::string& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) {
        std::perror("rtsim plot: fork");
        return 3;
    }
    if (pid == 0) {
        execv(python.c_str(), argv.data());
        _exit(127);
    }
    int wstatus = 0;
    waitpid(pid, &wstatus, 0);
    if (!WIFEXITED(wstatus)) return 3;
    return WEXITSTATUS(wstatus);
}

}  // namespace

void registerPlotCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<PlotArgs>();
    CLI::App* cmd = app.add_subcommand(
        "plot", "plot a sweep's results.csv as a PNG (line, bar or Pareto plot; python3 with "
                "matplotlib); exit 0 written, 2 bad arguments or columns, 3 tool missing");
    cmd->add_option("results", a->csv, "results.csv of `rtsim sweep`")->required();
    cmd->add_option("--x", a->x, "column on the x axis (line, bar); pareto: default the total "
                                 "cache KiB");
    cmd->add_option("--y", a->y, "column on the y axis (e.g. frame.fps); pareto: default frame.fps");
    cmd->add_option("--by", a->by, "column whose values give one series (line) or bar group each");
    cmd->add_option("--kind", a->kind, "line, bar or pareto (fps against total cache KiB, with "
                                       "the Pareto front marked)")
        ->check(CLI::IsMember({"line", "bar", "pareto"}))
        ->capture_default_str();
    cmd->add_option("--title", a->title, "plot title (default: from the columns)");
    cmd->add_option("--out", a->out, "the PNG file to write")->required();
    cmd->callback([a, &exit_status] { exit_status = runPlot(*a); });
}

}  // namespace rtsim
