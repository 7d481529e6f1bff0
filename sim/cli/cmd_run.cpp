// `rtsim run [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: simulate one frame
// on the chip, render it with the golden model, compare the images and write the results.
// Exit status: 0 the chip's image equals the golden image bit for bit; 1 it differs; 2 bad
// input (configuration, scene, arguments); 3 the simulation failed (deadlock, unit error).
#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/cli/cli_commands.h"
#include "sim/fidelity/sampling/sampling.h"
#include "sim/run/phase_one.h"
#include "sim/run/run_frame.h"
#include "sim/study/child_run.h"
#include "sim/study/sweep_runs.h"
#include "sim/util/child_process.h"
#include "sim/util/output_files.h"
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
    int model_threads = 0;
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
    std::string sample_warming;  ///< --sample-warming (empty: not given; all or a tile count)
    int32_t sample_cooldown = -1;  ///< --sample-cooldown (-1: automatic)
    std::string sample_calibrate = "auto";  ///< --sample-calibrate
    std::string sample_phase_one;  ///< --sample-phase-one FILE (sim/run/phase_one.h)
    std::string fidelity = "cycle";  ///< --fidelity
    double sample_ci = 0.0;  ///< --sample-ci: the cycles' 95% half-width wanted, % (0: off)
    int frames = 0;          ///< --frames: simulate a sequence of this many frames (0: one)
    double frame_time = 1.0 / 24.0;  ///< --frame-time: seconds between a sequence's frames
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
    r.model_threads = a.model_threads;
    r.fidelity = a.fidelity;
    r.sample = {a.sample, a.seed, a.sample_chunk, a.sample_warmup,
                a.sample_warming.empty()  ? -1
                : a.sample_warming == "all" ? kWarmTheGap
                                            : std::stoi(a.sample_warming),  // checked below
                a.sample_cooldown, a.sample_calibrate, a.sample_phase_one};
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

/// The arguments of a child `rtsim run` of this run for the scene `scene` (its mode,
/// configuration, sampling and time series; not its outputs or traces).
std::vector<std::string> childArguments(const RunArgs& a, const SceneArgs& scene) {
    std::vector<std::string> v = sceneArguments(scene);
    if (!a.config.empty()) v.insert(v.end(), {"--config", a.config});
    for (const std::string& s : a.sets) v.insert(v.end(), {"--set", s});
    v.insert(v.end(), {"--max-depth", std::to_string(a.max_depth), "--sample-every",
                       std::to_string(a.sample_every), "--fidelity", a.fidelity, "--seed",
                       std::to_string(a.seed)});
    if (a.sample_chunk) v.insert(v.end(), {"--sample-chunk", std::to_string(a.sample_chunk)});
    if (a.sample_warmup >= 0) v.insert(v.end(), {"--sample-warmup", std::to_string(a.sample_warmup)});
    if (!a.sample_warming.empty()) v.insert(v.end(), {"--sample-warming", a.sample_warming});
    if (a.sample_cooldown >= 0) v.insert(v.end(), {"--sample-cooldown", std::to_string(a.sample_cooldown)});
    if (a.sample_calibrate != "auto") v.insert(v.end(), {"--sample-calibrate", a.sample_calibrate});
    if (!a.sample_phase_one.empty())
        v.insert(v.end(), {"--sample-phase-one", a.sample_phase_one});
    return v;
}

/// `--frames N`: frame k of the scene's animation, posed at T0 + k · frame_time (T0: --time,
/// default 0), simulated in a child `rtsim run` (one chip design per process) into
/// OUT/frames/KKKK/. OUT/sequence.json lists each frame's time, cycles, fps, DRAM traffic,
/// the time to obtain its kd-tree, whether its image was bit-exact and its exit status, and
/// the sequence's totals; the exit status is the worst frame's.
int runSequence(const RunArgs& a) {
    if (!a.mem_trace.empty() || !a.vcd.empty() || !a.record_rays.empty() || a.sample_ci > 0)
        throw std::invalid_argument("--frames: --mem-trace, --vcd, --record-rays and --sample-ci "
                                    "are for one frame; run the frame you want with --time");
    const std::string exe = selfExecutable();
    ensureDirectory(a.out);
    nlohmann::json frames = nlohmann::json::array();
    int worst = 0;
    uint64_t cycles = 0, dram_bytes = 0;
    double chip_seconds = 0.0, build_seconds = 0.0, wall_total = 0.0;
    std::string table =
        "frame      time      cycles        fps   DRAM MB   tree ms  form       exact\n";
    for (int k = 0; k < a.frames; ++k) {
        SceneArgs scene = a.scene;
        scene.time = a.scene.time.value_or(0.0) + double(k) * a.frame_time;
        char name[16];
        std::snprintf(name, sizeof name, "%04d", k);
        const std::string dir = a.out + "/frames/" + name;
        std::filesystem::create_directories(dir);
        std::fprintf(stderr, "rtsim run --frames: frame %d of %d (t = %.4g s)\n", k + 1, a.frames,
                     *scene.time);
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<std::string> args = childArguments(a, scene);
        if (!a.sample.empty()) args.insert(args.end(), {"--sample", a.sample});
        const int status = runChildAndWait(exe, args, dir, "rtsim run --frames");
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        wall_total += wall;
        worst = std::max(worst, status);
        const nlohmann::json j = readJsonOrNull(dir + "/stats.json");
        if (!j.is_object() || !j.contains("frame")) {
            std::fprintf(stderr, "rtsim run --frames: frame %d failed (exit status %d):\n%s", k,
                         status, fileTail(dir + "/log.txt", 5).c_str());
            frames.push_back({{"frame", k}, {"time", *scene.time}, {"exit_status", status}});
            worst = std::max(worst, 3);
            continue;
        }
        const nlohmann::json& f = j["frame"];
        const nlohmann::json& d = j["dram"];
        const uint64_t c = f["cycles"].get<uint64_t>();
        const uint64_t bytes = d["bytes_read"].get<uint64_t>() + d["bytes_written"].get<uint64_t>();
        // The cost of the frame's tree: a two-level frame rebuilds only its top level (the
        // objects' trees are a pose's invariant), a flattened one obtains the whole kd-tree.
        const bool two_level = j.contains("two_level");
        const double build =
            two_level ? j["two_level"].value("top_build_seconds", 0.0)
                      : (j.contains("timing") ? j["timing"].value("build_seconds", 0.0) : 0.0);
        const std::string cache =
            j.contains("kdtree") ? j["kdtree"].value("cache", "off") : std::string("off");
        // The cycle mode compares images; the approximate modes show the golden image.
        const bool exact = j.contains("comparison") ? j["comparison"].value("bit_exact", false)
                                                    : status == 0;
        frames.push_back({{"frame", k}, {"time", *scene.time}, {"cycles", c}, {"fps", f["fps"]},
                          {"seconds", f["seconds"]}, {"dram_bytes", bytes},
                          {"dram_read_gbps", d["read_gbps"]}, {"dram_write_gbps", d["write_gbps"]},
                          {"form", two_level ? "two-level" : "flattened"},
                          {"build_seconds", build}, {"kdtree_cache", cache},
                          {"image_exact", exact}, {"exit_status", status},
                          {"wall_seconds", wall}, {"dir", std::string("frames/") + name}});
        cycles += c;
        dram_bytes += bytes;
        chip_seconds += f["seconds"].get<double>();
        build_seconds += build;
        char row[160];
        std::snprintf(row, sizeof row, "%5d %9.4f %11llu %10.2f %9.2f %9.3f  %-9s  %s\n", k,
                      *scene.time, (unsigned long long)c, f["fps"].get<double>(),
                      double(bytes) / 1e6, 1e3 * build, two_level ? "two-level" : "flattened",
                      exact ? "yes" : "NO");
        table += row;
    }
    nlohmann::json out;
    out["command"] = "run";
    out["sequence"] = {{"frames", a.frames}, {"frame_time", a.frame_time},
                       {"start_time", a.scene.time.value_or(0.0)}, {"per_frame", frames},
                       {"totals", {{"cycles", cycles}, {"chip_seconds", chip_seconds},
                                   {"fps", chip_seconds > 0 ? double(a.frames) / chip_seconds : 0.0},
                                   {"dram_bytes", dram_bytes},
                                   {"dram_gbps", chip_seconds > 0 ? double(dram_bytes) / chip_seconds / 1e9 : 0.0},
                                   {"build_seconds", build_seconds},
                                   {"wall_seconds", wall_total}}},
                       {"exit_status", worst}};
    char total[256];
    std::snprintf(total, sizeof total,
                  "sequence: %d frames, %llu cycles, %.2f fps over the sequence, %.2f GB/s DRAM, "
                  "trees %.3f ms, simulated in %.1f s\n",
                  a.frames, (unsigned long long)cycles,
                  chip_seconds > 0 ? double(a.frames) / chip_seconds : 0.0,
                  chip_seconds > 0 ? double(dram_bytes) / chip_seconds / 1e9 : 0.0,
                  1e3 * build_seconds, wall_total);
    const std::string text = "rtsim run " + a.scene.scene + " --frames " +
                             std::to_string(a.frames) + "\n" + table + total;
    writeFileAtomic(a.out + "/sequence.json", out.dump(2) + "\n");
    writeFileAtomic(a.out + "/summary.txt", text);
    std::fputs(text.c_str(), stdout);
    return worst;
}

/// `--sample-ci P`: sampled runs (child processes: one chip design each) of growing samples
/// until the 95% interval of the frame's cycles is within +-P % of the estimate, or every tile
/// is measured. Attempt k goes to OUT/sample-ci/k/; the last one's files are copied to OUT and
/// its stats.json gets "sample_ci": the target, every attempt's sample and interval, the wall
/// time of them all.
int runToInterval(const RunArgs& a) {
    if (!a.mem_trace.empty() || !a.vcd.empty() || !a.record_rays.empty())
        throw std::invalid_argument("--sample-ci: --mem-trace, --vcd and --record-rays record one "
                                    "run; use them with --sample instead");
    const std::string sample = a.sample.empty() ? "1/16" : a.sample;
    parseSampleSpec(sample);  // bad input before any run
    std::vector<std::string> common = childArguments(a, a.scene);
    const std::string exe = selfExecutable();
    ensureDirectory(a.out);
    nlohmann::json attempts = nlohmann::json::array();
    std::string next = sample, last_dir;
    double total_wall = 0.0;
    int status = 0;
    bool met = false;
    for (int k = 1; k <= 12; ++k) {
        const std::string dir = a.out + "/sample-ci/" + std::to_string(k);
        std::filesystem::create_directories(dir);
        std::vector<std::string> args = common;
        args.insert(args.end(), {"--sample", next});
        std::fprintf(stderr, "rtsim run --sample-ci: attempt %d, --sample %s\n", k, next.c_str());
        const auto t0 = std::chrono::steady_clock::now();
        status = runChildAndWait(exe, args, dir, "rtsim run --sample-ci");
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        total_wall += wall;
        const nlohmann::json j = readJsonOrNull(dir + "/stats.json");
        if (!j.is_object() || !j.contains("sampling")) {
            std::fprintf(stderr, "rtsim run --sample-ci: attempt %d failed (exit status %d):\n%s",
                         k, status, fileTail(dir + "/log.txt", 5).c_str());
            return status == 0 ? 3 : status;
        }
        last_dir = dir;
        // The calibration's phase one depends on the frame, not the sample: the later
        // attempts reuse the first one's (sim/run/phase_one.h).
        const std::string stored = storedPhaseOne(dir);
        if (a.sample_phase_one.empty() && k == 1 && !stored.empty())
            common.insert(common.end(), {"--sample-phase-one", stored});
        const nlohmann::json& sm = j["sampling"];
        const nlohmann::json& c = sm["estimates"]["cycles"];
        const double value = c["value"].get<double>();
        const double half = value > 0 ? (c["ci95_high"].get<double>() - c["ci95_low"].get<double>()) / 2 / value : 0.0;
        const uint64_t measured = sm["measured_tiles"].get<uint64_t>();
        const uint64_t tiles = sm["frame_tiles"].get<uint64_t>();
        attempts.push_back({{"sample", next},
                            {"measured_tiles", measured},
                            {"fraction_measured", sm["fraction_measured"]},
                            {"fraction_rendered", sm["fraction_rendered"]},
                            {"ci95_half_width", half},
                            {"wall_seconds", wall}});
        met = half * 100.0 <= a.sample_ci;
        if (met || measured >= tiles) break;
        // The half-width shrinks as 1 / sqrt(n): ask for what the target needs, with a margin,
        // and at least half as many again.
        const double grow = std::max(1.5, std::pow(half * 100.0 / a.sample_ci, 2.0) * 1.2);
        next = std::to_string(std::min<uint64_t>(tiles, uint64_t(std::ceil(double(measured) * grow))));
    }
    for (const auto& e : std::filesystem::directory_iterator(last_dir))
        if (e.is_regular_file())
            std::filesystem::copy_file(e.path(), a.out + "/" + e.path().filename().string(),
                                       std::filesystem::copy_options::overwrite_existing);
    nlohmann::json j = readJsonOrNull(a.out + "/stats.json");
    j["sample_ci"] = {{"target_percent", a.sample_ci},
                      {"met", met},
                      {"attempts", attempts},
                      {"wall_seconds", total_wall}};
    writeFileAtomic(a.out + "/stats.json", j.dump(2) + "\n");
    printRunSummary(a.out, j);
    std::fprintf(stderr, "rtsim run --sample-ci: %s +-%.2f%% after %zu attempt(s), %.1f s in all\n",
                 met ? "interval within" : "every tile measured before reaching",
                 a.sample_ci, attempts.size(), total_wall);
    return status;
}

}  // namespace

void registerRunCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<RunArgs>();
    CLI::App* cmd = app.add_subcommand(
        "run", "simulate a frame on the chip, beside the golden model; exit 0 if the images are "
               "bit-exact, 1 if they differ, 2 on bad input, 3 if the simulation failed");
    addSceneOptions(*cmd, a->scene, true);
    cmd->add_flag("--flatten", a->scene.flatten,
                  "simulate a scene with instances flattened (one kd-tree over every placed "
                  "triangle, no transformation unit) instead of in two-level form");
    addChipConfigOptions(*cmd, a->config, a->sets);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--max-depth", a->max_depth, "bound on the ray tree depth (1 = primary only)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--golden-threads", a->golden_threads,
                    "threads of the golden render (0 = all cores; 1 = the single-thread figure)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    cmd->add_option("--model-threads", a->model_threads,
                    "threads of the tlm and analytic modes' packet model: they walk the frame's "
                    "ray trees ahead, the results the same for any count (0 = all cores; 1 = "
                    "the single-thread figure)")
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
                    "comma-separated units to trace: rgs, tu, lu, iu, xu, cache, memif "
                    "(default all)");
    cmd->add_option("--record-rays", a->record_rays,
                    "write every ray packet entering traversal to FILE (binary; see rtsim replay)");
    cmd->add_option("--sample", a->sample,
                    "sampled simulation: simulate a random sample of the frame's blocks of tiles, "
                    "stratified by their cost (the tlm model's shares when calibrated, else "
                    "the golden model's lock-step packet work; a fraction like 1/16, or a tile "
                    "count), and "
                    "estimate cycles, DRAM bandwidth and hit rates with 95% "
                    "confidence intervals (stats.json \"sampling\"); the image is compared on "
                    "the tiles rendered");
    cmd->add_option("--seed", a->seed, "seed of the --sample draw")->capture_default_str();
    cmd->add_option("--sample-chunk", a->sample_chunk,
                    "--sample: consecutive tiles per block, the unit measured (default the "
                    "ray trees in flight, packets_in_flight x pipelines)")
        ->check(CLI::Range(1u, 1u << 24));
    cmd->add_option("--sample-warmup", a->sample_warmup,
                    "--sample: tiles simulated before each measured block, unmeasured, so "
                    "that it starts among its neighbours (default half a block)")
        ->check(CLI::Range(0, 1 << 24));
    cmd->add_option("--sample-cooldown", a->sample_cooldown,
                    "--sample: tiles simulated after each measured block, unmeasured, so that "
                    "its last tiles share the chip with their neighbours (default half a "
                    "block)")
        ->check(CLI::Range(0, 1 << 24));
    cmd->add_option("--sample-warming", a->sample_warming,
                    "--sample: the skipped tiles before each rendered segment whose reads warm "
                    "the caches functionally, without time: all (the whole gap since the "
                    "segment before), a count, or 0 (none, the default; README, \"Fidelity "
                    "modes\", says what each was measured to do)")
        ->check(CLI::IsMember({"all"}) | CLI::Range(0, kWarmTheGap - 1));
    cmd->add_option("--sample-calibrate", a->sample_calibrate,
                    "--sample: the model that calibrates the estimate (two-phase sampling): "
                    "tlm runs the tlm model on the whole frame (its tiles' shares draw the "
                    "sample) and on the sample, and scales the sampled run as the model scales; none extrapolates the tiles' shares "
                    "by the golden model's packet work; auto: tlm for --fidelity cycle, none for tlm")
        ->check(CLI::IsMember({"auto", "tlm", "none"}))
        ->capture_default_str();
    cmd->add_option("--sample-phase-one", a->sample_phase_one,
                    "--sample, calibrated by tlm: take the calibration's phase one (the tlm "
                    "model of the whole frame) from FILE, the phase_one.json an earlier sampled "
                    "run of the same frame wrote, instead of running it; a file of another "
                    "frame, configuration or build of rtsim is refused");
    cmd->add_option("--fidelity", a->fidelity,
                    "cycle: simulate the clocked chip; tlm: time the chip's packets as "
                    "transactions through the units with resource occupancy, no clock; "
                    "analytic: estimate the frame from a functional packet run, cache models "
                    "and bounds (tlm and analytic show the golden image)")
        ->check(CLI::IsMember({"cycle", "tlm", "analytic"}))
        ->capture_default_str();
    cmd->add_option("--sample-ci", a->sample_ci,
                    "sampled simulation to a precision: repeat the sampled run (from --sample, "
                    "default 1/16) with larger samples until the 95% interval of the frame's "
                    "cycles is within +-P % (stats.json \"sample_ci\": every attempt's sample, "
                    "interval and wall time)")
        ->check(CLI::Range(0.01, 100.0));
    cmd->add_option("--frames", a->frames,
                    "simulate a sequence of N frames of the scene's animation, each in its own "
                    "child run (OUT/frames/KKKK/, OUT/sequence.json; 0: one frame)")
        ->check(CLI::Range(0, 100000));
    cmd->add_option("--frame-time", a->frame_time, "seconds between the frames of a sequence")
        ->check(CLI::Range(0.0, 1e6))
        ->capture_default_str();
    cmd->callback([a, &exit_status] {
        // The runs made of child runs refuse bad combinations of options as bad input.
        int (*parent)(const RunArgs&) =
            a->frames > 0 ? runSequence : a->sample_ci > 0 ? runToInterval : nullptr;
        if (parent) {
            try {
                exit_status = parent(*a);
            } catch (const std::invalid_argument& e) {
                std::fprintf(stderr, "rtsim run: error: %s\n", e.what());
                exit_status = 2;
            }
            return;
        }
        exit_status = runRun(*a);
    });
}

}  // namespace rtsim
