// `rtsim run [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: simulate one frame
// on the chip, render it with the golden model, compare the images and write the results.
// Exit status: 0 the chip's image equals the golden image bit for bit; 1 it differs; 2 bad
// input (configuration, scene, arguments); 3 the simulation failed (deadlock, unit error).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/cli/cli_commands.h"
#include "sim/run/run_frame.h"
#include "traces/vcd_trace.h"

namespace rtsim {

namespace {

struct RunArgs {
    SceneArgs scene;
    std::string config;
    std::vector<std::string> sets;
    std::string out = "out/run";
    int max_depth = 5;
    int golden_threads = 1;
    uint64_t sample_every = 10000;
    std::string mem_trace;
    bool mem_trace_caches = false;
    std::string vcd;
    std::string vcd_window;
    std::string vcd_units;
    std::string record_rays;
    std::string sample;        ///< --sample (empty: the whole frame)
    uint64_t seed = 1;         ///< --seed
    uint32_t sample_chunk = 0;  ///< --sample-chunk (0: automatic)
    int32_t sample_warmup = -1;  ///< --sample-warmup (-1: automatic)
    std::string fidelity = "cycle";  ///< --fidelity
};

/// The trace options, checked before anything is simulated.
ChipTraceOptions traceOptions(const RunArgs& a) {
    ChipTraceOptions t;
    t.sample_every = a.sample_every;
    t.mem_trace = a.mem_trace;
    t.mem_trace_caches = a.mem_trace_caches;
    if (a.mem_trace_caches && a.mem_trace.empty())
        throw std::invalid_argument("--mem-trace-caches needs --mem-trace FILE");
    t.vcd = a.vcd;
    if (a.vcd.empty() && (!a.vcd_window.empty() || !a.vcd_units.empty()))
        throw std::invalid_argument("--vcd-window and --vcd-units need --vcd FILE");
    if (!a.vcd_window.empty()) traces::parseVcdWindow(a.vcd_window, t.vcd_start, t.vcd_end);
    t.vcd_units = traces::parseVcdUnits(a.vcd_units);
    t.record_rays = a.record_rays;
    return t;
}

int runRun(const RunArgs& a) {
    RunRequest r;
    r.scene = a.scene;
    r.config = a.config;
    r.sets = a.sets;
    r.out = a.out;
    r.max_depth = a.max_depth;
    r.golden_threads = a.golden_threads;
    r.fidelity = a.fidelity;
    r.sample = {a.sample, a.seed, a.sample_chunk, a.sample_warmup};
    r.traces = traceOptions(a);
    const RunResult res = runFrame(r);
    printRunSummary(r.out, res.stats);
    if (res.status == 3)
        std::fprintf(stderr, "rtsim run: the simulation failed:\n%s\n", res.error.c_str());
    else if (res.status == 1)
        std::fprintf(stderr, a.fidelity == "cycle"
                                 ? "rtsim run: the chip's image differs from the golden image\n"
                                 : "rtsim run: the packet model's hits differ from the golden model\n");
    return res.status;
}

}  // namespace

void registerRunCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<RunArgs>();
    CLI::App* cmd = app.add_subcommand(
        "run", "simulate a frame on the chip, beside the golden model; exit 0 if the images are "
               "bit-exact, 1 if they differ, 2 on bad input, 3 if the simulation failed");
    addSceneOptions(*cmd, a->scene, true);
    addChipConfigOptions(*cmd, a->config, a->sets);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--max-depth", a->max_depth, "bound on the ray tree depth (1 = primary only)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--golden-threads", a->golden_threads,
                    "threads of the golden render (0 = all cores; 1 = the single-thread figure)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    cmd->add_option("--sample-every", a->sample_every,
                    "time series: sample the counters every K chip cycles into timeseries.csv "
                    "and stats.json \"timeseries\" (0 = off; it costs one wake-up per K cycles)")
        ->capture_default_str();
    cmd->add_option("--mem-trace", a->mem_trace,
                    "write every DRAM access to FILE (binary; see rtsim trace dump|stats)");
    cmd->add_flag("--mem-trace-caches", a->mem_trace_caches,
                  "with --mem-trace: record every cache access too (hit, miss, merged)");
    cmd->add_option("--vcd", a->vcd, "write a VCD waveform of channels, caches and units to FILE");
    cmd->add_option("--vcd-window", a->vcd_window,
                    "START:END: trace chip cycles START <= c < END only (either may be empty)");
    cmd->add_option("--vcd-units", a->vcd_units,
                    "comma-separated units to trace: rgs, tu, lu, iu, cache, memif (default all)");
    cmd->add_option("--record-rays", a->record_rays,
                    "write every ray packet entering traversal to FILE (binary; see rtsim replay)");
    cmd->add_option("--sample", a->sample,
                    "sampled simulation: simulate a stratified random subset of the tiles "
                    "(a fraction like 1/16, or a tile count) and extrapolate cycles, DRAM "
                    "bandwidth and hit rates with 95% confidence intervals (stats.json "
                    "\"sampling\"); the image is compared on the tiles rendered");
    cmd->add_option("--seed", a->seed, "seed of the --sample draw")->capture_default_str();
    cmd->add_option("--sample-chunk", a->sample_chunk,
                    "--sample: consecutive tiles per measured chunk (default 4 x the ray trees "
                    "in flight, packets_in_flight x pipelines)")
        ->check(CLI::Range(1u, 1u << 24));
    cmd->add_option("--sample-warmup", a->sample_warmup,
                    "--sample: tiles simulated before each chunk to warm the caches and fill "
                    "the pipeline (default 2 x the ray trees in flight)")
        ->check(CLI::Range(0, 1 << 24));
    cmd->add_option("--fidelity", a->fidelity,
                    "cycle: simulate the clocked chip; tlm: time the chip's packets as "
                    "transactions through the units with resource occupancy, no clock; "
                    "analytic: estimate the frame from a functional packet run, cache models "
                    "and bounds (tlm and analytic show the golden image)")
        ->check(CLI::IsMember({"cycle", "tlm", "analytic"}))
        ->capture_default_str();
    cmd->callback([a, &exit_status] { exit_status = runRun(*a); });
}

}  // namespace rtsim
