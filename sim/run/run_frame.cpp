// One frame end to end in every mode (contract in run_frame.h).
#include "sim/run/run_frame.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <future>
#include <optional>
#include <stdexcept>
#include <thread>

#include "datapath/chip_formats.h"
#include "golden/tracer.h"
#include "intersection_unit/intersection_timing.h"
#include "rtl_model/stats.h"
#include "sim/fidelity/analytic/analytic_model.h"
#include "sim/fidelity/frame_bounds.h"
#include "sim/fidelity/sampling/footprint_reads.h"
#include "sim/fidelity/sampling/functional_warming.h"
#include "sim/fidelity/tlm/tlm_model.h"
#include "sim/run/phase_one.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/scene_json.h"
#include "sim/run/stats_json.h"
#include "sim/util/image_compare.h"
#include "sim/util/image_io.h"
#include "sim/util/output_files.h"
#include "sim/util/progress.h"
#include "shading_unit/tile_walk.h"
#include "traces/ray_source.h"
#include "traces/ray_trace.h"
#include "traces/time_series.h"

namespace rtsim {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Everything every mode of a frame starts from: the prepared frame, the sample plan, the
/// golden render and the memory image's figures before the frame writes the framebuffer.
struct Frame {
    PreparedFrame pf;
    std::vector<uint32_t> pixel_pos;  ///< each pixel's tile position in the walk
    uint32_t frame_tiles = 0;
    std::optional<SampleSpec> spec;  ///< --sample
    std::optional<SamplePlan> plan;  ///< --sample
    std::vector<double> tile_work;   ///< the golden model's work per walk position (--sample)
    /// The golden model's lock-step packet work per walk position (GoldenImage::packet_work).
    std::vector<double> tile_packet_work;
    /// The lock-step work of the chip's own packets per walk position
    /// (GoldenImage::chip_packet_work).
    std::vector<double> tile_chip_work;
    /// The DRAM bytes each tile's footprint reads through the caches, per walk position
    /// (sim/fidelity/sampling/footprint_reads.h).
    std::vector<double> tile_reads;
    double reads_seconds = 0.0;  ///< footprintReads' wall time
    /// The plan's auxiliary per walk position: tile_chip_work, or a calibrated run's phase-one
    /// shares (drawPlan).
    std::vector<double> design_aux;
    CacheWarming warming;            ///< the sample's functional warming
    GoldenImage golden;
    nlohmann::json image_json;  ///< toJson(memory image), before the frame runs
};

/// Draw `f`'s sample plan from the per-tile auxiliary `aux` (by walk position; `name` says
/// which in stats.json) and point the shading units' walk at its tiles.
void drawPlan(Frame& f, std::vector<double> aux, const char* name) {
    const ChipConfig& cfg = f.pf.cc.chip;
    const uint32_t in_flight = cfg.shading.packets_in_flight * cfg.pipelines;
    f.plan = planSample(aux, *f.spec, cfg.pipelines, in_flight);
    f.plan->auxiliary = name;
    f.design_aux = std::move(aux);
    f.pf.frame.sample_positions = f.plan->positions;
}

/// The functional warming of `f`'s final plan, when asked (--sample-warming): once, after a
/// calibrated run has drawn its plan again from the phase one.
void warmPlan(Frame& f, const RunRequest& r) {
    if (!f.plan || f.spec->warming <= 0) return;
    f.warming = functionalWarming(*f.plan, uint32_t(f.spec->warming), f.pf.cc.chip,
                                  f.pf.setup.image, f.pf.frame, f.pf.kinds,
                                  unsigned(r.model_threads));
}

/// The frame's tile grid (tile side, columns, rows), as the shading units cut it.
rgs::TileCycles tileGrid(const Frame& f) {
    const ChipConfig& cfg = f.pf.cc.chip;
    const Camera& cam = f.pf.setup.prepared.camera;
    rgs::TileCycles g;
    g.tile_size = rgs::tileSide(cfg.shading.packet_rays);
    g.columns = (uint32_t(cam.width) + g.tile_size - 1) / g.tile_size;
    g.rows = (uint32_t(cam.height) + g.tile_size - 1) / g.tile_size;
    g.cycles.assign(size_t(g.columns) * g.rows, 0);
    return g;
}

/// Prepare the frame, render the golden model in the chip's formats and plan the sample (from
/// the lock-step work of the chip's packets, which the golden render measures; a calibrated
/// run draws it again from its phase one).
void startFrame(Frame& f, const RunRequest& r) {
    // Only the full cycle model simulates the two-level form (the packet models, sampling and
    // ray recording work on the flattened scene).
    const bool two_level = r.fidelity == "cycle" && r.sample.sample.empty() &&
                           r.replay_file.empty() && r.traces.record_rays.empty();
    prepareFrame(f.pf, r.scene, r.config, r.sets, r.max_depth, two_level);
    const ChipConfig& cfg = f.pf.cc.chip;
    const PreparedScene& p = f.pf.setup.prepared;
    f.pixel_pos = pixelTilePositions(cfg, p.camera);
    f.frame_tiles = frameTiles(f.pixel_pos);
    f.spec = sampleSpec(r.sample, f.frame_tiles);
    const std::optional<SampleSpec>& spec = f.spec;
    if (spec) sampleCalibration(r.sample, r.fidelity);  // a bad choice before any work
    f.image_json = toJson(f.pf.setup.image);

    // The golden model first: its image is the reference and its time the host's figure.
    GoldenOptions opt;
    opt.threads = r.golden_threads;
    opt.max_depth = r.max_depth;
    opt.test = cfg.intersection.test;
    opt.work = spec.has_value();  // the sample design's auxiliary variable
    opt.chip_packet_side = spec ? int(rgs::tileSide(cfg.shading.packet_rays)) : 0;
    opt.chip_test_lanes = int(iu::testsPerBeat(cfg.intersection));
    // The chip's datapath formats, emulated by the golden model too (none: the float path).
    opt.formats = DatapathFormats::chip(cfg.traversal.format, cfg.intersection.format);
    ProgressBar bar("golden " + p.scene.name);
    opt.progress = [&](double x) { bar.update(x); };
    const std::optional<InstancedTree>& instanced = f.pf.setup.instanced;
    const Effects& effects = f.pf.setup.effects;
    f.golden = instanced ? renderGolden(p.scene, *instanced, p.camera, effects, opt)
                         : renderGolden(p.scene, f.pf.setup.tree, p.camera, effects, opt);
    bar.finish();
    if (spec) {
        f.tile_work = tileWork(f.golden.work, f.pixel_pos, f.frame_tiles);
        f.tile_packet_work = tileWork(f.golden.packet_work, f.pixel_pos, f.frame_tiles);
        f.tile_chip_work = tileWork(f.golden.chip_packet_work, f.pixel_pos, f.frame_tiles);
        const rgs::TileCycles grid = tileGrid(f);  // the chip tiles the golden render listed
        const auto t_reads = std::chrono::steady_clock::now();
        f.tile_reads = footprintReads(cfg, f.pf.kinds, f.pf.setup.image, f.pf.setup.tree,
                                      f.golden.chip_tile_nodes,
                                      rgs::tileOrder(cfg.shading.tile_order, grid.columns, grid.rows));
        f.reads_seconds = secondsSince(t_reads);
        // The node lists are the frame's largest golden output (tree.nff under rpu: about
        // 130 bytes a pixel); the chip does not need them.
        std::vector<std::vector<uint32_t>>().swap(f.golden.chip_tile_nodes);
        drawPlan(f, f.tile_chip_work, "chip_packet_work");
    }
}

/// The first sections of a frame's stats.json, common to every mode.
nlohmann::json frameHeader(const Frame& f) {
    const FrameSetup& s = f.pf.setup;
    nlohmann::json j = runHeaderJson("run", s.prepared, s.effects, s.tree, f.image_json, f.pf.cc);
    if (s.instanced) {  // the two-level form: its structure in place of the flattened tree's
        j["scene"]["form"] = "two-level";
        j["two_level"] = toJson(s.prepared.scene, *s.instanced);
        j["timing"]["build_seconds"] = s.instanced->build_seconds;
        j.erase("kdtree");
    } else if (!s.prepared.scene.instances.empty() && wantsTwoLevel(s.prepared.scene)) {
        j["scene"]["form"] = "flattened";
    }
    j["golden"] = goldenJson(f.golden);
    if (f.plan) j["timing"]["footprint_reads_seconds"] = f.reads_seconds;
    return j;
}

/// A sampled run of `f`: its shares and totals as the estimator reads them.
SampledRun sampledRun(const Frame& f, const traces::TileShares* shares,
                      const traces::SeriesSnapshot& final_snapshot,
                      const std::vector<CacheKind>& kinds) {
    SampledRun run;
    run.shares = shares;
    run.final_snapshot = final_snapshot;
    run.pipelines = f.pf.cc.chip.pipelines;
    run.clock_mhz = f.pf.cc.chip.clock_mhz;
    run.cache_names = cacheNames(kinds);
    return run;
}

/// The phase one of `f`'s calibration: the tlm model of the whole frame on `threads` model
/// threads, its totals and every tile's occupancy share.
PhaseOne runPhaseOne(const Frame& f, int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    const ChipConfig& cfg = f.pf.cc.chip;
    ProgressBar bar("tlm phase one");
    rgs::ShadingFrame whole = f.pf.frame;
    whole.sample_positions.clear();
    fidelity::PacketModel model(cfg, f.pf.setup.image, whole, unsigned(threads));
    tlm::TlmOptions opt;
    opt.tile_shares = f.frame_tiles;
    const tlm::TlmTotals t = tlm::runTlm(cfg, f.pf.kinds, model, opt);
    bar.finish();
    PhaseOne p;
    p.totals = t.final_snapshot;
    p.tile_cycles = t.shares->cycles();
    p.seconds = secondsSince(t0);
    return p;
}

/// Two-phase sampling's model runs (sim/fidelity/sampling/sampling.h, estimateCalibrated): the
/// tlm model of the whole frame and of the sampled run's own tiles, in the same order.
struct TlmCalibration {
    PhaseOne phase_one;     ///< the tlm model's totals over the whole frame
    bool reused = false;    ///< phase_one came from --sample-phase-one (else it ran here)
    tlm::TlmTotals sample;  ///< of the sampled run's tiles, with their shares (phase two)
    Calibration cal;        ///< both as the estimator reads them (cal.sample.shares: sample's)
};

/// The phase two of `f`'s calibration on `threads` model threads, with a progress bar when
/// `bar_shown`; `phase_one` is the frame's (run here, or `reused` from a file: its time is then
/// not this run's). It reads the scene's sections of the memory image only (not the
/// framebuffer the chip writes), so it may run beside the chip.
std::unique_ptr<TlmCalibration> calibrateWithTlm(const Frame& f, int threads, bool bar_shown,
                                                 const PhaseOne& phase_one, bool reused) {
    const auto t0 = std::chrono::steady_clock::now();
    const ChipConfig& cfg = f.pf.cc.chip;
    auto c = std::make_unique<TlmCalibration>();
    std::optional<ProgressBar> bar;
    if (bar_shown) bar.emplace("tlm calibration");
    c->phase_one = phase_one;
    c->reused = reused;
    {
        fidelity::PacketModel model(cfg, f.pf.setup.image, f.pf.frame, unsigned(threads));
        tlm::TlmOptions opt;
        opt.tile_shares = uint32_t(f.plan->positions.size());
        opt.warming = f.warming;
        c->sample = tlm::runTlm(cfg, f.pf.kinds, model, opt);
    }
    if (bar) bar->finish();
    c->cal.model = "tlm";
    c->cal.sample = sampledRun(f, c->sample.shares.get(), c->sample.final_snapshot, f.pf.kinds);
    c->cal.frame = c->phase_one.totals;
    c->cal.seconds = secondsSince(t0) + (reused ? 0.0 : phase_one.seconds);
    return c;
}

/// A sampled run's headline figures become the frame's extrapolation (sim/run/sampled_run.h),
/// calibrated by `cal` when there is one.
void applySampleEstimate(nlohmann::json& j, const Frame& f, const traces::TileShares* shares,
                         const traces::SeriesSnapshot& final_snapshot,
                         const std::vector<CacheKind>& kinds, const Calibration* cal = nullptr) {
    j["rays_match_golden"] = nullptr;  // the sample's rays, not the frame's
    const SampledRun run = sampledRun(f, shares, final_snapshot, kinds);
    const std::vector<double> pixels = tilePixels(f.pixel_pos, f.frame_tiles);
    applyEstimate(j,
                  cal ? estimateCalibrated(*f.plan, run, *cal, f.design_aux, pixels)
                      : estimateFrame(*f.plan, run, f.design_aux, pixels, f.tile_reads),
                  *f.plan);
}


/// Values by walk position (`values[j]` of position positions[j], or of position j when
/// `positions` is empty) laid out by scanline tile like TileCycles::cycles (0 elsewhere).
std::vector<double> byScanlineTile(const Frame& f, const std::vector<double>& values,
                                   const std::vector<uint32_t>& positions) {
    const rgs::TileCycles g = tileGrid(f);
    const std::vector<uint32_t> order = rgs::tileOrder(f.pf.cc.chip.shading.tile_order, g.columns, g.rows);
    std::vector<double> by_tile(g.cycles.size(), 0.0);
    for (size_t j = 0; j < values.size(); ++j) by_tile[order[positions.empty() ? j : positions[j]]] = values[j];
    return by_tile;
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

/// Simulate the frame on `chip` with a progress bar labelled `label`; its statistics into
/// `stats` (valid whether or not the frame completed).
ChipOutcome simulate(Chip& chip, const std::string& label, rtl::StatsRegistry& stats) {
    ChipOutcome outcome;
    {
        ProgressBar bar(label);
        outcome = chip.run([&](double x) { bar.update(x); });
        bar.finish();
    }
    chip.registerStats(stats);
    return outcome;
}

nlohmann::json outcomeJson(const ChipOutcome& o) {
    return {{"completed", o.completed}, {"deadlock", o.deadlock}, {"error", o.error}};
}

/// The clocked chip: simulate, compare the framebuffer with the golden image, write the images.
RunResult runCycle(const RunRequest& r) {
    Frame f;
    ChipTraceOptions trace_opts = r.traces;
    startFrame(f, r);
    const ChipConfig& cfg = f.pf.cc.chip;
    const PreparedScene& p = f.pf.setup.prepared;
    MemoryImage& image = f.pf.setup.image;
    trace_opts.tile_shares = true;  // the sampled estimate's measure, and every tile's cost
    // The ray trace's header hashes the image's traversal sections (a full pass over them):
    // only when rays are recorded.
    if (!trace_opts.record_rays.empty())
        trace_opts.rays_identity = rayTraceIdentity(cfg, image, uint32_t(p.camera.width),
                                                    uint32_t(p.camera.height), p.scene.name);

    // (A plan of the whole frame needs no calibration: its figures are the run's own.)
    bool calibrated = f.plan && f.plan->positions.size() < f.plan->frame_tiles &&
                      sampleCalibration(r.sample, r.fidelity) == "tlm";
    // The phase one's key, over the image before the chip writes its framebuffer; a stored
    // phase one of this frame (--sample-phase-one) is read before any result is written.
    nlohmann::json j = frameHeader(f);  // stats.json's header; it names the frame's phase one
    const std::string phase_one_key = calibrated ? phaseOneKey(j, image) : "";
    std::optional<PhaseOne> reuse;
    if (calibrated && !r.sample.phase_one.empty())
        reuse = readPhaseOne(r.sample.phase_one, phase_one_key);
    if (reuse && reuse->tile_cycles.size() != f.frame_tiles)
        throw std::invalid_argument("--sample-phase-one " + r.sample.phase_one + ": the shares of " +
                                    std::to_string(reuse->tile_cycles.size()) +
                                    " tiles, the frame has " + std::to_string(f.frame_tiles));
    startRunResults(r.out, f.pf.cc);
    // The phase one comes first: the plan is drawn again from its tiles' shares, which follow
    // the chip's cost where the golden model's work does not (DRAM and cache behaviour).
    const auto t_models = std::chrono::steady_clock::now();
    PhaseOne phase_one;
    if (calibrated) {
        phase_one = reuse ? *reuse : runPhaseOne(f, r.model_threads);
        drawPlan(f, phase_one.tile_cycles, "tlm_share_cycles");
        // Drawn so, the sample may render more than half the frame: the whole frame then, exact
        // and uncalibrated (the phase one is not needed).
        calibrated = f.plan->positions.size() < f.plan->frame_tiles;
    }
    warmPlan(f, r);
    trace_opts.warming = f.warming;
    // With more than one model thread the phase two runs on a thread of its own beside the
    // chip (one model thread: the command's time is the chip's plus the calibration's), else
    // before it.
    const bool beside =
        calibrated && r.model_threads != 1 && std::thread::hardware_concurrency() > 1;
    const bool reused = reuse.has_value();
    std::unique_ptr<TlmCalibration> calibration;
    std::future<std::unique_ptr<TlmCalibration>> pending;
    if (calibrated && !beside)
        calibration = calibrateWithTlm(f, r.model_threads, true, phase_one, reused);
    if (beside)
        pending = std::async(std::launch::async, [&f, &phase_one, reused] {
            return calibrateWithTlm(f, 1, false, phase_one, reused);
        });
    Chip chip(cfg, image, f.pf.frame, trace_opts);
    rtl::StatsRegistry stats;
    const ChipOutcome outcome = simulate(chip, "chip " + p.scene.name, stats);
    if (beside) calibration = pending.get();
    const double model_seconds =
        beside ? secondsSince(t_models)
               : outcome.wall_seconds + (calibration ? calibration->cal.seconds : 0.0);

    j["hardware"] = chip.hardware();
    j["outcome"] = outcomeJson(outcome);
    std::vector<std::string> files = {"config.toml"};
    RunResult res;
    res.status = 3;
    if (outcome.completed) {
        j.update(headlineJson(stats, cfg, chip.cacheKinds()));
        j["simulator"] =
            simulatorJson(outcome, j["rays"]["total"].get<uint64_t>(), f.golden.seconds);
        // A calibrated sample's time is the chip's and its model runs' (run beside it: the
        // time both took).
        j["fidelity"] = {{"mode", f.plan ? "cycle-sampled" : "cycle"},
                         {"wall_seconds", model_seconds}};
        if (calibration) {
            j["fidelity"]["calibration_seconds"] = calibration->cal.seconds;
            j["fidelity"]["calibration_beside_chip"] = beside;
            // What the phase one took when it ran (here, or in the run that stored it).
            j["fidelity"]["phase_one"] = {{"reused", calibration->reused},
                                          {"file", calibration->reused ? r.sample.phase_one
                                                                       : kPhaseOneFile},
                                          {"seconds", calibration->phase_one.seconds}};
            if (!calibration->reused) {
                calibration->phase_one.key = phase_one_key;
                writePhaseOne(r.out + "/" + kPhaseOneFile, calibration->phase_one);
                files.push_back(kPhaseOneFile);
            }
        }
        j["rays_match_golden"] = raysMatchGolden(j["rays"], f.golden.rays);
        std::vector<glm::vec3> chip_rgb = readFramebuffer(image, p.camera.width, p.camera.height);
        // A sampled frame is compared on the tiles it rendered: both images are zeroed
        // elsewhere (in a copy of the golden one; golden.png keeps the whole frame).
        std::vector<glm::vec3> masked_golden;
        if (f.plan) {
            masked_golden = f.golden.rgb;
            std::vector<char> rendered(f.frame_tiles, 0);
            for (uint32_t k : f.plan->positions) rendered[k] = 1;
            for (size_t i = 0; i < f.pixel_pos.size(); ++i)
                if (!rendered[f.pixel_pos[i]]) chip_rgb[i] = masked_golden[i] = glm::vec3(0.0f);
            applySampleEstimate(j, f, chip.tileShares(), chip.finalSnapshot(), chip.cacheKinds(),
                                calibration ? &calibration->cal : nullptr);
        }
        const GoldenImage& g = f.golden;
        ImageComparison cmp =
            compareImages(asLoaded(g.width, g.height, f.plan ? masked_golden : g.rgb),
                          asLoaded(p.camera.width, p.camera.height, chip_rgb), 0.0);
        j["comparison"] = {{"bit_exact", cmp.bit_exact},
                           {"differing_pixels", cmp.differing_pixels},
                           {"rmse", cmp.rmse},
                           {"psnr_db", std::isfinite(cmp.psnr_db) ? nlohmann::json(cmp.psnr_db)
                                                                  : nlohmann::json()},
                           {"max_abs_diff", cmp.max_abs_diff}};
        writePng(r.out + "/chip.png", p.camera.width, p.camera.height, chip_rgb);
        writeExr(r.out + "/chip.exr", p.camera.width, p.camera.height, chip_rgb);
        writePng(r.out + "/golden.png", g.width, g.height, g.rgb);
        writeExr(r.out + "/golden.exr", g.width, g.height, g.rgb);
        writePng8(r.out + "/diff.png", cmp.width, cmp.height, cmp.diff_map);
        for (const char* name : {"chip.png", "chip.exr", "golden.png", "golden.exr", "diff.png"})
            files.push_back(name);
        res.status = cmp.bit_exact ? 0 : 1;
        const rgs::TileCycles tiles = chip.tileCycles();
        j["tiles"] = {{"tile_size", tiles.tile_size},
                      {"columns", tiles.columns},
                      {"rows", tiles.rows},
                      {"cycles", tiles.cycles},
                      {"share_cycles",
                       byScanlineTile(f, chip.tileShares()->cycles(),
                                      f.plan ? f.plan->positions : std::vector<uint32_t>{})}};
        if (f.plan) {
            j["tiles"]["golden_work"] = byScanlineTile(f, f.tile_work, {});
            j["tiles"]["golden_packet_work"] = byScanlineTile(f, f.tile_packet_work, {});
            j["tiles"]["chip_packet_work"] = byScanlineTile(f, f.tile_chip_work, {});
            j["tiles"]["footprint_reads"] = byScanlineTile(f, f.tile_reads, {});
        }
        // A calibrated plan's auxiliary: the phase one's share of each tile.
        if (f.plan && f.plan->auxiliary == "tlm_share_cycles")
            j["tiles"]["tlm_share_cycles"] = byScanlineTile(f, f.design_aux, {});
    }
    writeRunResults(j, r.out, chip.timeSeries(), stats, files, res.status);
    if (!outcome.completed) res.error = outcome.error;
    res.stats = std::move(j);
    return res;
}

/// The tlm and analytic modes: the packet model, timed (tlm) or bounded (analytic), its every
/// lane checked against the golden model; the image is the golden one.
RunResult runModel(const RunRequest& r) {
    const bool tlm = r.fidelity == "tlm";
    Frame f;
    startFrame(f, r);
    warmPlan(f, r);
    const ChipConfig& cfg = f.pf.cc.chip;
    const std::vector<CacheKind>& kinds = f.pf.kinds;
    const FrameSetup& setup = f.pf.setup;

    // The model's run, timed on its own; the hit check against the golden model beside it.
    fidelity::PacketModel model(cfg, setup.image, f.pf.frame, unsigned(r.model_threads));
    const GoldenTracer tracer(setup.prepared.scene, setup.tree, cfg.intersection.test,
                              DatapathFormats::chip(cfg.traversal.format, cfg.intersection.format));
    HitCheck check;
    checkHitsAgainstGolden(model, tracer, check);
    const auto t0 = std::chrono::steady_clock::now();
    tlm::TlmTotals timed;
    analytic::AnalyticTotals totals;
    if (tlm) {
        tlm::TlmOptions topt;
        if (f.plan) topt.tile_shares = uint32_t(f.plan->positions.size());
        topt.warming = f.warming;
        timed = tlm::runTlm(cfg, kinds, model, topt);
        totals = std::move(timed.totals);
    } else {
        totals = analytic::runAnalytic(cfg, kinds, model);
    }
    rtl::StatsRegistry stats;
    analytic::registerAnalyticStats(stats, cfg, kinds, totals);
    const nlohmann::json bounds = analytic::analyticBounds(stats, cfg, totals);
    const auto [bound, best] = tightestBound(bounds);
    // analytic: the tightest bound is the estimate; tlm: the simulated frame, beside which the
    // bounds say how close to each limit it runs.
    const uint64_t cycles = tlm ? totals.frame.frame_cycles : uint64_t(std::ceil(best));
    totals.frame.frame_cycles = cycles;
    // The check's share of the wall: its thread-seconds spread over the model's threads
    // (exact with one thread; with more, exact when they are evenly loaded).
    const double wall = secondsSince(t0) - check.seconds / double(model.threads());
    const std::string unit = tlm ? tlm::busiestResource(timed) : analytic::boundingUnit(bound);

    startRunResults(r.out, f.pf.cc);
    nlohmann::json j = frameHeader(f);
    j["hardware"] =
        nlohmann::json::array({std::string(tlm ? "tlm model of " : "analytic estimate of ") +
                               std::to_string(cfg.pipelines) + " pipeline(s)"});
    j["outcome"] = {{"completed", true}, {"deadlock", false}, {"error", ""}};
    j.update(headlineJson(stats, cfg, kinds));
    j["bounds"] = boundsJson(bounds, double(cycles));
    j["bounds"]["bounding_unit"] = analytic::boundingUnit(bound);
    if (!tlm) {
        const auto [low, high] = analytic::analyticBand(bounds);
        j["bounds"]["band_cycles"] = {low, high};
    }
    j["tiles"] = nullptr;      // the units' activity and the tiles' cycles need a clock
    if (timed.shares) {        // a sampled tlm run: its tiles' occupancy shares
        const rgs::TileCycles grid = tileGrid(f);
        j["tiles"] = {{"tile_size", grid.tile_size},
                      {"columns", grid.columns},
                      {"rows", grid.rows},
                      {"share_cycles", byScanlineTile(f, timed.shares->cycles(), f.plan->positions)},
                      {"golden_work", byScanlineTile(f, f.tile_work, {})},
                      {"golden_packet_work", byScanlineTile(f, f.tile_packet_work, {})},
                      {"chip_packet_work", byScanlineTile(f, f.tile_chip_work, {})},
                      {"footprint_reads", byScanlineTile(f, f.tile_reads, {})}};
    }
    j["simulator"] = nullptr;  // no simulation: fidelity.wall_seconds is the model's time
    j["rays_match_golden"] = raysMatchGolden(j["rays"], f.golden.rays);
    j["comparison"] = {{"image", "golden"},
                       {"lanes_checked", check.lanes},
                       {"lanes_differing", check.differing},
                       {"hits_match_golden", check.differing == 0}};
    const std::string mode = f.plan ? r.fidelity + "-sampled" : r.fidelity;
    j["fidelity"] = {{"mode", mode},
                     {"bounding_unit", unit},
                     {"bound", tlm ? "busiest resource" : bound},
                     {"wall_seconds", wall},
                     {"hit_check_seconds", check.seconds},
                     {"model_threads", model.threads()},
                     {"dram_latency_cycles", totals.dram_latency_cycles},
                     {"threads_in_flight", cfg.traversal.threads},
                     {"null_fields", {"units.*", "tiles", "simulator"}}};
    if (tlm) {
        nlohmann::json occ = nlohmann::json::object();
        for (const tlm::Occupancy& o : timed.occupancy)
            occ[o.unit] = {{"busy_cycles", o.busy},
                           {"servers", o.servers},
                           {"utilisation", o.utilisation(timed.cycles)}};
        const mem::DramTlmStats& d = timed.dram;
        j["fidelity"]["occupancy"] = occ;
        j["fidelity"]["events"] = timed.events;
        j["fidelity"]["dram"] = {
            {"reads", d.reads},
            {"writes", d.writes},
            {"row_hits", d.row_hits},
            {"row_misses", d.row_misses},
            {"row_conflicts", d.row_conflicts},
            {"mean_read_latency_cycles", d.reads ? d.read_latency / double(d.reads) : 0.0}};
    }
    if (f.plan) applySampleEstimate(j, f, timed.shares.get(), timed.final_snapshot, kinds);
    const GoldenImage& g = f.golden;
    writePng(r.out + "/golden.png", g.width, g.height, g.rgb);
    writeExr(r.out + "/golden.exr", g.width, g.height, g.rgb);
    RunResult res;
    res.status = check.differing == 0 ? 0 : 1;
    writeRunResults(j, r.out, nullptr, stats, {"config.toml", "golden.png", "golden.exr"},
                    res.status);
    res.stats = std::move(j);
    return res;
}

std::string hex(uint64_t v) {
    char b[19];
    std::snprintf(b, sizeof b, "0x%016llx", (unsigned long long)v);
    return b;
}

/// Throws std::invalid_argument unless the trace was recorded against this memory image and
/// its packets fit the configuration.
void checkReplayMatches(const std::string& file, const traces::RayTraceIdentity& rec,
                        const traces::RayTraceIdentity& here, const ChipConfig& cfg) {
    if (rec.image_hash != here.image_hash)
        throw std::invalid_argument(
            file + ": recorded against another kd-tree or triangle records (scene '" + rec.scene +
            "', " + triangleTestName(TriangleTestKind(rec.triangle_test)) +
            " test, traversal image hash " + hex(rec.image_hash) + "); scene '" + here.scene +
            "' with intersection.test = " + triangleTestName(cfg.intersection.test) +
            " hashes to " + hex(here.image_hash));
    if (rec.lanes > cfg.shading.packet_rays)
        throw std::invalid_argument(
            file + ": packets of " + std::to_string(rec.lanes) +
            " rays do not fit packet.rays = " + std::to_string(cfg.shading.packet_rays));
}

/// A replay: the recorded packets through the chip's traversal side.
RunResult runReplay(const RunRequest& r) {
    const traces::RaySourcePace pace = traces::parseRaySourcePace(r.replay_pace);
    const traces::RayTrace trace = traces::readRayTrace(r.replay_file);
    const traces::RayTraceIdentity& rec = trace.identity;
    // The recording's resolution, so that the memory image is laid out as it was.
    RunRequest req = r;
    req.scene.width = int(rec.width);
    req.scene.height = int(rec.height);
    PreparedFrame pf;
    prepareFrame(pf, req.scene, req.config, req.sets, 1);
    const ChipConfig& cfg = pf.cc.chip;
    MemoryImage& image = pf.setup.image;
    const PreparedScene& p = pf.setup.prepared;
    checkReplayMatches(r.replay_file, rec,
                       rayTraceIdentity(cfg, image, rec.width, rec.height, p.scene.name), cfg);
    const nlohmann::json image_json = toJson(image);

    startRunResults(r.out, pf.cc);
    ChipTraceOptions trace_opts;
    trace_opts.sample_every = r.traces.sample_every;
    Chip chip(cfg, image, ChipReplay{&trace, pace}, trace_opts);
    rtl::StatsRegistry stats;
    const ChipOutcome outcome = simulate(chip, "replay " + p.scene.name, stats);

    nlohmann::json j =
        runHeaderJson("replay", p, pf.setup.effects, pf.setup.tree, image_json, pf.cc);
    j["ray_trace"] = {{"file", r.replay_file},
                      {"packets", trace.packets.size()},
                      {"rays", trace.rays.size()},
                      {"pace", traces::raySourcePaceName(pace)},
                      {"recorded",
                       {{"scene", rec.scene},
                        {"width", rec.width},
                        {"height", rec.height},
                        {"pipelines", rec.pipelines},
                        {"lanes", rec.lanes},
                        {"triangle_test", triangleTestName(TriangleTestKind(rec.triangle_test))},
                        {"traversal_image_hash", hex(rec.image_hash)}}}};
    j["hardware"] = chip.hardware();
    j["outcome"] = outcomeJson(outcome);
    RunResult res;
    res.status = outcome.completed ? 0 : 3;
    if (outcome.completed) {
        j.update(headlineJson(stats, cfg, chip.cacheKinds()));
        j["simulator"] = simulatorJson(outcome, j["rays"]["total"].get<uint64_t>(), -1.0);
    }
    writeRunResults(j, r.out, chip.timeSeries(), stats, {"config.toml"}, res.status);
    if (!outcome.completed) res.error = outcome.error;
    res.stats = std::move(j);
    return res;
}

}  // namespace

RunResult runFrame(const RunRequest& r) {
    if (!r.replay_file.empty()) return runReplay(r);
    if (r.fidelity == "cycle") return runCycle(r);
    if (r.fidelity == "tlm" || r.fidelity == "analytic") {
        if (r.fidelity == "analytic" && !r.sample.sample.empty())
            throw std::invalid_argument(
                "--sample samples the cycle and tlm modes; --fidelity "
                "analytic estimates the whole frame");
        const ChipTraceOptions& t = r.traces;
        if (!t.mem_trace.empty() || !t.vcd.empty() || !t.record_rays.empty())
            throw std::invalid_argument(
                "--mem-trace, --vcd and --record-rays need --fidelity cycle");
        return runModel(r);
    }
    throw std::invalid_argument("unknown fidelity mode '" + r.fidelity +
                                "' (expected cycle, tlm or analytic)");
}

}  // namespace rtsim
