// `rtsim plot RESULTS.csv --x KEY --y STAT [--by KEY] [--kind line|bar|pareto] --out PNG`:
// plot a sweep's results.csv with scripts/rtsim_plot.py (Python 3 and matplotlib).
// Exit status: 0 the PNG was written; 2 bad arguments or columns; 3 python3 or matplotlib
// missing, or the script failed.
#include <memory>
#include <string>
#include <vector>

#include "sim/cli/cli_commands.h"
#include "sim/report/python_script.h"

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

int runPlot(const PlotArgs& a) {
    std::vector<std::string> args = {a.csv, "--kind", a.kind, "--out", a.out};
    if (!a.x.empty()) args.insert(args.end(), {"--x", a.x});
    if (!a.y.empty()) args.insert(args.end(), {"--y", a.y});
    if (!a.by.empty()) args.insert(args.end(), {"--by", a.by});
    if (!a.title.empty()) args.insert(args.end(), {"--title", a.title});
    return runPythonScript("rtsim plot", scriptPath("rtsim_plot.py", "RTSIM_PLOT_SCRIPT"), args);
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
