// `rtsim precision [SCENE] [--width W --height H] [--out DIR] [--formats LIST] [--work-cap X]`:
// what reduced number formats in the traversal and intersection datapaths do to a frame
// (sim/study/precision_study.h).
// Writes DIR/precision.txt (the table, also printed), precision.json, precision.csv and
// precision.png (scripts/rtsim_precision_plot.py; a missing python3 or matplotlib is a warning).
// Exit status: 0 written; 2 bad input (unknown format, bad scene).
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "sim/cli/cli_commands.h"
#include "sim/util/output_files.h"
#include "sim/study/precision_study.h"
#include "sim/report/python_script.h"

namespace rtsim {

namespace {

struct PrecisionArgs {
    SceneArgs scene;
    std::string out = "out/precision";
    std::string formats;  ///< comma-separated; empty = PrecisionOptions' default list
    std::string test = "watertight";
    int max_depth = 5;
    int threads = 0;
    bool no_hard_cases = false;
    double work_cap = kDefaultPrecisionWorkCap;
};

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

int runPrecision(const PrecisionArgs& a) {
    const auto test = parseTriangleTest(a.test);
    if (!test) {
        std::fprintf(stderr, "rtsim precision: error: --test: expected watertight, "
                             "moller-trumbore or unit-triangle, got '%s'\n", a.test.c_str());
        return 2;
    }
    PrecisionOptions o;
    if (!a.formats.empty()) o.formats = splitList(a.formats);
    o.test = *test;
    o.max_depth = a.max_depth;
    o.threads = a.threads;
    o.hard_cases = !a.no_hard_cases;
    o.work_cap = a.work_cap;
    for (const std::string& f : o.formats) {
        if (f == "float") continue;
        try {
            parseNumberFormat(f);
        } catch (const std::invalid_argument& e) {
            std::fprintf(stderr, "rtsim precision: error: --formats: %s\n", e.what());
            return 2;
        }
    }
    FrameSetup setup = setupFrame(a.scene, a.max_depth, *test, FrameUse::Golden);
    const PrecisionStudy study = runPrecisionStudy(setup.prepared.scene, setup.tree,
                                                   setup.prepared.camera, setup.effects, o);
    ensureDirectory(a.out);
    const std::string table = precisionTable(study);
    writeFileAtomic(a.out + "/precision.txt", table);
    writeFileAtomic(a.out + "/precision.json", toJson(study).dump(2) + "\n");
    writeFileAtomic(a.out + "/precision.csv", precisionCsv(study));
    std::fputs(table.c_str(), stdout);
    const int plot = runPythonScript(
        "rtsim precision", scriptPath("rtsim_precision_plot.py", "RTSIM_PRECISION_PLOT_SCRIPT"),
        {a.out + "/precision.csv", "--out", a.out + "/precision.png", "--title",
         "rtsim precision: " + study.scene});
    if (plot != 0)
        std::fprintf(stderr, "rtsim precision: warning: precision.png not written (plot exit "
                             "status %d)\n", plot);
    return 0;
}

}  // namespace

void registerPrecisionCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<PrecisionArgs>();
    CLI::App* cmd = app.add_subcommand(
        "precision", "render a frame with the traversal and intersection datapaths in reduced "
                     "number formats and compare with fp64: image error, visibility, extra "
                     "work, hard cases, datapath area; exit 0 written, 2 bad input");
    addSceneOptions(*cmd, a->scene, true);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--formats", a->formats,
                    "comma-separated formats: float (the chip's float datapath), fp64, fp32, "
                    "fp24, fp16, bf16, float:eEmM[:rn|rz|ru|rd], fixed:I.F[:mode] (default "
                    "float,fp32,fp24,fp16,bf16,float:e6m9,fixed:16.16)");
    cmd->add_option("--test", a->test, "ray/triangle test of the renders: watertight, "
                                       "moller-trumbore, unit-triangle")
        ->capture_default_str();
    cmd->add_option("--max-depth", a->max_depth, "bound on the ray tree depth")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--threads", a->threads, "render threads (0 = all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    cmd->add_option("--work-cap", a->work_cap,
                    "per-ray work cap of the emulated formats: a ray is stopped after this many "
                    "times the traversal steps + intersection tests of the chip's float datapath "
                    "for it (at least this many times the tree depth), so that coarse formats, "
                    "whose "
                    "conservative intervals visit most of the tree, finish; rows with stopped "
                    "rays say so (work cap hit) and their work figures are lower bounds; 0 = "
                    "no cap")
        ->check(CLI::Range(0.0, 1e9))
        ->capture_default_str();
    cmd->add_flag("--no-hard-cases", a->no_hard_cases, "skip the hard-case suite");
    cmd->callback([a, &exit_status] { exit_status = runPrecision(*a); });
}

}  // namespace rtsim
