// `rtsim run [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: simulate one frame
// on the chip, render it with the golden model, compare the images and write the results.
// Exit status: 0 the chip's image equals the golden image bit for bit; 1 it differs; 2 bad
// input (configuration, scene, arguments); 3 the simulation failed (deadlock, unit error).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "golden/tracer.h"
#include "rtl_model/stats.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "sim/chip.h"
#include "sim/chip_frame.h"
#include "sim/cli_commands.h"
#include "sim/fidelity_analytic_run.h"
#include "sim/image_compare.h"
#include "sim/image_io.h"
#include "sim/output_files.h"
#include "sim/progress.h"
#include "sim/report_json.h"
#include "sim/run_report.h"
#include "sim/sampled_run.h"
#include "sim/sampling.h"
#include "shading_unit/tile_walk.h"
#include "traces/time_series.h"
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

/// The framebuffer section decoded as linear RGB (alpha dropped).
std::vector<glm::vec3> readFramebuffer(const MemoryImage& image, int width, int height) {
    const MemorySection& fb = image.section("framebuffer");
    std::vector<glm::vec3> rgb(size_t(width) * size_t(height));
    for (size_t i = 0; i < rgb.size(); ++i) {
        float px[4];
        std::memcpy(px, &image.bytes[fb.base + 16 * i], sizeof px);
        rgb[i] = glm::vec3(px[0], px[1], px[2]);
    }
    return rgb;
}

LoadedImage asLoaded(int width, int height, const std::vector<glm::vec3>& rgb) {
    LoadedImage img;
    img.width = width;
    img.height = height;
    img.channels = 3;
    img.channel_names = {"R", "G", "B"};
    img.format = "float";
    img.pixels.reserve(rgb.size() * 3);
    for (const glm::vec3& c : rgb) {
        img.pixels.push_back(c.x);
        img.pixels.push_back(c.y);
        img.pixels.push_back(c.z);
    }
    return img;
}

int runRun(const RunArgs& a) {
    ChipTraceOptions trace_opts = traceOptions(a);
    if (a.fidelity != "cycle") {
        if (!a.mem_trace.empty() || !a.vcd.empty() || !a.record_rays.empty())
            throw std::invalid_argument("--mem-trace, --vcd and --record-rays need --fidelity cycle");
        return runModelFidelity({a.scene, a.config, a.sets, a.out, a.max_depth, a.golden_threads,
                                 a.fidelity, {a.sample, a.seed, a.sample_chunk, a.sample_warmup}});
    }
    ConfiguredChip cc;
    configureChip(cc, a.config, a.sets);
    const ChipConfig& cfg = cc.chip;

    const TriangleTestKind test = cfg.intersection.test;
    FrameSetup setup = setupFrame(a.scene, a.max_depth, test);
    const PreparedScene& p = setup.prepared;
    const std::vector<uint32_t> pixel_pos = pixelTilePositions(cfg, p.camera);
    const uint32_t frame_tiles = frameTiles(pixel_pos);
    const std::optional<SamplePlan> plan =
        samplePlan({a.sample, a.seed, a.sample_chunk, a.sample_warmup}, cfg, frame_tiles);
    if (plan) trace_opts.phase_starts = plan->phaseStarts();
    const Effects& fx = setup.effects;
    const KdTree& tree = setup.tree;
    MemoryImage& image = setup.image;
    nlohmann::json image_json = toJson(image);
    trace_opts.rays_identity = rayTraceIdentity(cfg, image, uint32_t(p.camera.width),
                                                uint32_t(p.camera.height), p.scene.name);

    // The golden model first: its image is the reference and its time the host's figure.
    GoldenOptions opt;
    opt.threads = a.golden_threads;
    opt.max_depth = a.max_depth;
    opt.test = test;
    opt.work = plan.has_value();  // the sampled estimate's auxiliary variable
    // The chip's datapath formats, emulated by the golden model too (none: the float path).
    opt.formats = DatapathFormats::chip(cfg.traversal.format, cfg.intersection.format);
    GoldenImage golden;
    {
        ProgressBar bar("golden " + p.scene.name);
        opt.progress = [&](double f) { bar.update(f); };
        golden = renderGolden(p.scene, tree, p.camera, fx, opt);
        bar.finish();
    }

    rgs::ShadingFrame frame = makeShadingFrame(p.scene, p.camera, fx, a.max_depth, image,
                                               cfg.intersection.format);
    if (plan) frame.sample_positions = plan->positions;
    ensureDirectory(a.out);
    writeFileAtomic(a.out + "/config.toml", cc.registry.resolvedToml());
    Chip chip(cfg, image, frame, trace_opts);
    rtl::StatsRegistry stats;
    ChipOutcome outcome;
    {
        ProgressBar bar("chip " + p.scene.name);
        outcome = chip.run([&](double f) { bar.update(f); });
        bar.finish();
    }
    chip.registerStats(stats);

    nlohmann::json j = runHeaderJson(p, fx, tree, image_json, cc);
    j["hardware"] = chip.hardware();
    j["outcome"] = {{"completed", outcome.completed},
                    {"deadlock", outcome.deadlock},
                    {"error", outcome.error}};
    std::vector<std::string> files = {"config.toml"};
    const double golden_seconds = golden.seconds;
    const uint64_t golden_rays = golden.rays.total();
    j["golden"] = {{"wall_seconds", golden_seconds},
                   {"threads", golden.threads_used},
                   {"rays", toJson(golden.rays)},
                   {"rays_per_second", golden_seconds > 0 ? double(golden_rays) / golden_seconds : 0.0},
                   {"fps", golden_seconds > 0 ? 1.0 / golden_seconds : 0.0}};
    int status = 3;
    if (outcome.completed) {
        j.update(headlineJson(stats, cfg, chip.cacheKinds()));
        const uint64_t chip_rays = j["rays"]["total"].get<uint64_t>();
        j["simulator"] = {
            {"wall_seconds", outcome.wall_seconds},
            {"cycles_per_second", outcome.wall_seconds > 0 ? double(outcome.cycles) / outcome.wall_seconds : 0.0},
            {"rays_per_second", outcome.wall_seconds > 0 ? double(chip_rays) / outcome.wall_seconds : 0.0},
            {"wall_over_golden", golden_seconds > 0 ? outcome.wall_seconds / golden_seconds : 0.0}};
        j["fidelity"] = {{"mode", plan ? "cycle-sampled" : "cycle"},
                         {"wall_seconds", outcome.wall_seconds}};
        j["rays_match_golden"] = raysMatchGolden(j["rays"], golden.rays);
        std::vector<glm::vec3> chip_rgb = readFramebuffer(image, p.camera.width, p.camera.height);
        // A sampled frame is compared on the tiles it rendered: both images are zeroed
        // elsewhere (in a copy of the golden one; golden.png keeps the whole frame).
        std::vector<glm::vec3> masked_golden;
        if (plan) {
            masked_golden = golden.rgb;
            std::vector<char> rendered(frame_tiles, 0);
            for (uint32_t k : plan->positions) rendered[k] = 1;
            for (size_t i = 0; i < pixel_pos.size(); ++i)
                if (!rendered[pixel_pos[i]]) chip_rgb[i] = masked_golden[i] = glm::vec3(0.0f);
            j["rays_match_golden"] = nullptr;
            applyEstimate(j, estimateFrame(*plan, chip.phaseSnapshots(), chip.finalSnapshot(),
                                           cfg.clock_mhz, cacheNames(chip.cacheKinds()),
                                           tileWork(golden.work, pixel_pos, frame_tiles),
                                           tilePixels(pixel_pos, frame_tiles)),
                          *plan);
        }
        ImageComparison cmp = compareImages(
            asLoaded(golden.width, golden.height, plan ? masked_golden : golden.rgb),
                                            asLoaded(p.camera.width, p.camera.height, chip_rgb),
                                            0.0);
        j["comparison"] = {{"bit_exact", cmp.bit_exact},
                           {"differing_pixels", cmp.differing_pixels},
                           {"rmse", cmp.rmse},
                           {"psnr_db", std::isfinite(cmp.psnr_db) ? nlohmann::json(cmp.psnr_db)
                                                                   : nlohmann::json()},
                           {"max_abs_diff", cmp.max_abs_diff}};
        writePng(a.out + "/chip.png", p.camera.width, p.camera.height, chip_rgb);
        writeExr(a.out + "/chip.exr", p.camera.width, p.camera.height, chip_rgb);
        writePng(a.out + "/golden.png", golden.width, golden.height, golden.rgb);
        writeExr(a.out + "/golden.exr", golden.width, golden.height, golden.rgb);
        writePng8(a.out + "/diff.png", cmp.width, cmp.height, cmp.diff_map);
        for (const char* f : {"chip.png", "chip.exr", "golden.png", "golden.exr", "diff.png"})
            files.push_back(f);
        status = cmp.bit_exact ? 0 : 1;
        const rgs::TileCycles tiles = chip.tileCycles();
        j["tiles"] = {{"tile_size", tiles.tile_size},
                      {"columns", tiles.columns},
                      {"rows", tiles.rows},
                      {"cycles", tiles.cycles}};
    }
    addRunResults(j, a.out, chip, stats, files, status);
    writeRunResults(a.out, j, runSummaryText(j));
    if (!outcome.completed)
        std::fprintf(stderr, "rtsim run: the simulation failed:\n%s\n", outcome.error.c_str());
    else if (status == 1)
        std::fprintf(stderr, "rtsim run: the chip's image differs from the golden image\n");
    return status;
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
