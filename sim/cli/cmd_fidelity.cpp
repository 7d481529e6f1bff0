// `rtsim fidelity [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: simulate
// the same frame in every fidelity mode, one child `rtsim run` each (DIR/<mode>/, one
// SystemC design per process), one after the other so that their wall times compare, and
// write the table (sim/study/fidelity_table.h) as DIR/fidelity.txt (also printed), fidelity.json,
// fidelity.csv and fidelity.png (scripts/rtsim_fidelity_plot.py; a missing python3 or
// matplotlib is a warning). Exit status: 0 every mode ran; 1 a mode failed or the cycle
// mode's image differs from the golden one; 2 bad input.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim/study/child_run.h"
#include "sim/cli/cli_commands.h"
#include "sim/util/child_process.h"
#include "sim/study/fidelity_table.h"
#include "sim/util/output_files.h"
#include "sim/report/python_script.h"
#include "sim/run/phase_one.h"
#include "sim/fidelity/sampling/sampling.h"
#include "sim/study/sweep_executor.h"
#include "sim/study/sweep_runs.h"

namespace rtsim {

namespace {

struct FidelityArgs {
    SceneArgs scene;
    std::string config;
    std::vector<std::string> sets;
    std::string out = "out/fidelity";
    std::string modes = "cycle,cycle-sampled,tlm,tlm-sampled,analytic";
    std::string sample = "1/16";
    uint64_t seed = 1;
    uint32_t seeds = 1;
    uint32_t chunk = 0;     ///< --sample-chunk (0: rtsim run's default)
    int32_t warmup = -1;    ///< --sample-warmup (-1: rtsim run's default)
    int32_t cooldown = -1;  ///< --sample-cooldown (-1: rtsim run's default)
    int max_depth = 5;
};

int runFidelity(const FidelityArgs& a) {
    std::vector<std::string> design;  // the sample's blocks, warm-up and cool-down
    if (a.chunk) design.insert(design.end(), {"--sample-chunk", std::to_string(a.chunk)});
    if (a.warmup >= 0) design.insert(design.end(), {"--sample-warmup", std::to_string(a.warmup)});
    if (a.cooldown >= 0)
        design.insert(design.end(), {"--sample-cooldown", std::to_string(a.cooldown)});
    const std::vector<FidelityMode> modes =
        fidelityModes(a.modes, a.sample, a.seed, a.seeds, design);
    parseSampleSpec(a.sample);  // a bad --sample is bad input here, not a failed mode
    // Every mode on one form of the scene: the flattened one, the only form the approximate
    // modes model (a two-level scene's cycle reference would otherwise be another chip).
    SceneArgs scene = a.scene;
    scene.flatten = true;
    std::vector<std::string> common = sceneArguments(scene);
    if (!a.config.empty()) common.insert(common.end(), {"--config", a.config});
    for (const std::string& s : a.sets) common.insert(common.end(), {"--set", s});
    common.insert(common.end(), {"--max-depth", std::to_string(a.max_depth), "--sample-every", "0"});
    const std::string exe = selfExecutable();
    ensureDirectory(a.out);

    std::vector<FidelityRow> rows;
    nlohmann::json context;
    // The calibration's phase one depends on the frame, not the seed: the first calibrated
    // sampled run stores it and the others reuse it (sim/run/phase_one.h); each row is still
    // charged its time.
    std::string phase_one;
    for (const FidelityMode& m : modes) {
        const std::string dir = a.out + "/" + m.name;
        ensureDirectory(dir);
        std::vector<std::string> args = common;
        args.insert(args.end(), m.args.begin(), m.args.end());
        if (m.calibrated && !phase_one.empty())
            args.insert(args.end(), {"--sample-phase-one", phase_one});
        std::fprintf(stderr, "rtsim fidelity: %s ...\n", m.name.c_str());
        const auto start = std::chrono::steady_clock::now();
        const int status = runChildAndWait(exe, args, dir, "rtsim fidelity");
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const nlohmann::json j = readJsonOrNull(dir + "/stats.json");
        if (m.calibrated && phase_one.empty()) phase_one = storedPhaseOne(dir);
        FidelityRow r = fidelityRow(m.name, j, status, seconds, rows.empty() ? nullptr : &rows[0]);
        if (!r.ok) r.error = "see " + dir + "/log.txt: " + fileTail(dir + "/log.txt", 1);
        if (status == 2 && rows.empty()) {
            std::fprintf(stderr, "rtsim fidelity: error: the cycle run rejected its input:\n%s",
                         fileTail(dir + "/log.txt", 5).c_str());
            return 2;
        }
        if (context.is_null() && j.is_object())
            context = {{"scene", j["scene"]}, {"camera", j["camera"]}, {"config", j["config"]},
                       {"config_sources", j["config_sources"]}, {"sample", a.sample},
                       {"seed", a.seed}, {"seeds", a.seeds}};
        rows.push_back(r);
    }
    if (context.is_null()) context = nlohmann::json::object();
    std::string title = "rtsim fidelity";
    if (context.contains("scene"))
        title += ": " + context["scene"]["name"].get<std::string>() + " " +
                 std::to_string(context["camera"]["width"].get<int>()) + "x" +
                 std::to_string(context["camera"]["height"].get<int>());
    const std::vector<FidelitySeedSummary> sums = fidelitySeedSummaries(rows);
    const std::string text = fidelityText(rows, title) + fidelitySeedText(sums);
    nlohmann::json out = fidelityJson(rows, context);
    out["seed_summaries"] = fidelitySeedJson(sums);
    writeFileAtomic(a.out + "/fidelity.txt", text);
    writeFileAtomic(a.out + "/fidelity.json", out.dump(2) + "\n");
    writeFileAtomic(a.out + "/fidelity.csv", fidelityCsv(rows));
    std::fputs(text.c_str(), stdout);
    const int plot = runPythonScript(
        "rtsim fidelity", scriptPath("rtsim_fidelity_plot.py", "RTSIM_FIDELITY_PLOT_SCRIPT"),
        {a.out + "/fidelity.csv", "--out", a.out + "/fidelity.png", "--title", title});
    if (plot != 0)
        std::fprintf(stderr, "rtsim fidelity: warning: fidelity.png not written (plot exit "
                             "status %d)\n", plot);
    bool all_ok = true;
    for (const FidelityRow& r : rows) all_ok = all_ok && r.ok;
    const bool cycle_exact = rows[0].ok && rows[0].image_exact.is_boolean() &&
                             rows[0].image_exact.get<bool>();
    return all_ok && cycle_exact ? 0 : 1;
}

}  // namespace

void registerFidelityCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<FidelityArgs>();
    CLI::App* cmd = app.add_subcommand(
        "fidelity", "simulate one frame in every fidelity mode (cycle, sampled cycle, tlm, sampled tlm, analytic) "
                    "and tabulate wall time, speed-up and the error of each against cycle; "
                    "exit 0 all ran, 1 a mode failed, 2 bad input");
    addSceneOptions(*cmd, a->scene, true);
    addChipConfigOptions(*cmd, a->config, a->sets);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--modes", a->modes,
                    "comma-separated modes: cycle (the reference, always run first), "
                    "cycle-sampled, tlm, tlm-sampled, analytic")
        ->capture_default_str();
    cmd->add_option("--sample", a->sample, "cycle-sampled and tlm-sampled: the share of tiles (see rtsim run --sample)")
        ->capture_default_str();
    cmd->add_option("--seed", a->seed, "cycle-sampled and tlm-sampled: seed of the (first) draw")->capture_default_str();
    cmd->add_option("--seeds", a->seeds,
                    "cycle-sampled and tlm-sampled: run each with N seeds (--seed .. --seed + N - "
                    "1) against the one cycle run, and summarise their errors, the worst and how "
                    "many intervals held the cycle mode's value")
        ->check(CLI::Range(1u, 1000u))
        ->capture_default_str();
    cmd->add_option("--sample-chunk", a->chunk,
                    "cycle-sampled and tlm-sampled: tiles per block (see rtsim run --sample-chunk)")
        ->check(CLI::Range(1u, 1u << 24));
    cmd->add_option("--sample-warmup", a->warmup,
                    "cycle-sampled and tlm-sampled: tiles simulated before each block")
        ->check(CLI::Range(0, 1 << 24));
    cmd->add_option("--sample-cooldown", a->cooldown,
                    "cycle-sampled and tlm-sampled: tiles simulated after each block")
        ->check(CLI::Range(0, 1 << 24));
    cmd->add_option("--max-depth", a->max_depth, "bound on the ray tree depth")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    cmd->callback([a, &exit_status] {
        try {
            exit_status = runFidelity(*a);
        } catch (const std::invalid_argument& e) {
            std::fprintf(stderr, "rtsim fidelity: error: %s\n", e.what());
            exit_status = 2;
        }
    });
}

}  // namespace rtsim
