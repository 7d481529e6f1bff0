// `rtsim report DIR [--out FILE]`: write DIR/report.html (or FILE), a self-contained HTML page
// for the run in DIR (sim/report/report_html.h). Exit status 0, or 2 if DIR is not a run directory
// (no stats.json) or its files are malformed; no report file is left then.
#include <cstdio>

#include "sim/cli/cli_commands.h"
#include "sim/util/output_files.h"
#include "sim/report/report_html.h"

namespace rtsim {

void registerReportCommand(CLI::App& app, int& exit_status) {
    struct Args {
        std::string dir;
        std::string out;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "report", "write a self-contained HTML page for a run directory (images, summary, "
                  "time series, cycles per tile): DIR/report.html");
    cmd->add_option("dir", a->dir, "run directory (rtsim run --out DIR)")->required();
    cmd->add_option("--out", a->out, "the HTML file (default: DIR/report.html)");
    cmd->callback([a, &exit_status] {
        const std::string html = runReportHtml(a->dir);
        const std::string out = a->out.empty() ? a->dir + "/report.html" : a->out;
        writeFileAtomic(out, html);
        std::printf("rtsim report: wrote %s (%zu bytes)\n", out.c_str(), html.size());
        exit_status = 0;
    });
}

}  // namespace rtsim
