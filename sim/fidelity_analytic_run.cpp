#include "sim/fidelity_analytic_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "datapath/chip_formats.h"
#include "golden/tracer.h"
#include "rtl_model/stats.h"
#include "sim/fidelity_analytic.h"
#include "sim/fidelity_tlm.h"
#include "sim/model_frame.h"
#include "sim/image_io.h"
#include "sim/output_files.h"
#include "sim/progress.h"
#include "sim/report_json.h"
#include "sim/run_report.h"

namespace rtsim {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int runModelFidelity(const AnalyticRunArgs& a) {
    const bool tlm = a.mode == "tlm";
    if (!tlm && a.mode != "analytic")
        throw std::invalid_argument("unknown packet-model fidelity mode '" + a.mode + "'");
    ModelFrame mf;
    prepareModelFrame(mf, a.scene, a.config, a.sets, a.max_depth);
    const ConfiguredChip& cc = mf.cc;
    const ChipConfig& cfg = cc.chip;
    FrameSetup& setup = mf.setup;
    const PreparedScene& p = setup.prepared;
    const Effects& fx = setup.effects;
    const std::vector<uint32_t> pixel_pos = pixelTilePositions(cfg, p.camera);
    const uint32_t frame_tiles = frameTiles(pixel_pos);
    const std::optional<SamplePlan> plan = samplePlan(a.sample, cfg, frame_tiles);
    if (plan && !tlm)
        throw std::invalid_argument("--sample samples the cycle and tlm modes; --fidelity "
                                    "analytic estimates the whole frame");

    GoldenOptions opt;
    opt.threads = a.golden_threads;
    opt.max_depth = a.max_depth;
    opt.test = cfg.intersection.test;
    opt.work = plan.has_value();  // the sampled estimate's auxiliary variable
    // The chip's datapath formats, emulated by the golden model too (none: the float path).
    const std::optional<DatapathFormats> formats =
        DatapathFormats::chip(cfg.traversal.format, cfg.intersection.format);
    opt.formats = formats;
    GoldenImage golden;
    {
        ProgressBar bar("golden " + p.scene.name);
        opt.progress = [&](double f) { bar.update(f); };
        golden = renderGolden(p.scene, setup.tree, p.camera, fx, opt);
        bar.finish();
    }

    rgs::ShadingFrame& frame = mf.frame;
    if (plan) frame.sample_positions = plan->positions;
    const std::vector<CacheKind>& kinds = mf.kinds;

    // The model's run, timed on its own; the hit check against the golden model beside it.
    analytic::PacketModel model(cfg, setup.image, frame);
    const GoldenTracer tracer(p.scene, setup.tree, cfg.intersection.test, formats);
    HitCheck check;
    checkHitsAgainstGolden(model, tracer, check);
    const auto t0 = std::chrono::steady_clock::now();
    tlm::TlmTotals timed;
    analytic::AnalyticTotals totals;
    if (tlm) {
        tlm::TlmOptions topt;
        if (plan) topt.phase_starts = plan->phaseStarts();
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
    const double wall = secondsSince(t0) - check.seconds;
    const std::string unit = tlm ? tlm::busiestResource(timed) : analytic::boundingUnit(bound);

    ensureDirectory(a.out);
    writeFileAtomic(a.out + "/config.toml", cc.registry.resolvedToml());
    nlohmann::json j = runHeaderJson(p, fx, setup.tree, toJson(setup.image), cc);
    j["hardware"] = nlohmann::json::array(
        {std::string(tlm ? "tlm model of " : "analytic estimate of ") +
         std::to_string(cfg.pipelines) + " pipeline(s)"});
    j["outcome"] = {{"completed", true}, {"deadlock", false}, {"error", ""}};
    j["golden"] = {{"wall_seconds", golden.seconds},
                   {"threads", golden.threads_used},
                   {"rays", toJson(golden.rays)},
                   {"fps", golden.seconds > 0 ? 1.0 / golden.seconds : 0.0}};
    j.update(headlineJson(stats, cfg, kinds));
    j["bounds"] = boundsJson(bounds, double(cycles));
    j["bounds"]["bounding_unit"] = analytic::boundingUnit(bound);
    j["units"] = nullptr;  // not known without timing
    j["tiles"] = nullptr;
    j["simulator"] = nullptr;  // no simulation: fidelity.wall_seconds is the model's time
    j["rays_match_golden"] = raysMatchGolden(j["rays"], golden.rays);
    j["comparison"] = {{"image", "golden"},
                       {"lanes_checked", check.lanes},
                       {"lanes_differing", check.differing},
                       {"hits_match_golden", check.differing == 0}};
    const std::string mode = plan ? a.mode + "-sampled" : a.mode;
    j["fidelity"] = {{"mode", mode},
                     {"bounding_unit", unit},
                     {"bound", tlm ? "busiest resource" : bound},
                     {"wall_seconds", wall},
                     {"hit_check_seconds", check.seconds},
                     {"dram_latency_cycles", totals.dram_latency_cycles},
                     {"threads_in_flight", cfg.traversal.threads},
                     {"null_fields", {"units", "tiles", "simulator"}}};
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
    if (plan) {
        j["rays_match_golden"] = nullptr;  // the sample's rays, not the frame's
        applyEstimate(j,
                      estimateFrame(*plan, timed.phases, timed.final_snapshot, cfg.clock_mhz,
                                    cacheNames(kinds), tileWork(golden.work, pixel_pos, frame_tiles),
                                    tilePixels(pixel_pos, frame_tiles)),
                      *plan);
    }
    writePng(a.out + "/golden.png", golden.width, golden.height, golden.rgb);
    writeExr(a.out + "/golden.exr", golden.width, golden.height, golden.rgb);
    const int status = check.differing == 0 ? 0 : 1;
    j["stats"] = stats.toJson();
    j["files"] = {"config.toml", "golden.png", "golden.exr", "stats.json", "summary.txt"};
    j["exit_status"] = status;

    std::ostringstream s;
    s << "rtsim run --fidelity " << mode << ": " << p.scene.name << " (" << p.scene.triangles.size()
      << " triangles), " << p.camera.width << "x" << p.camera.height << "\n";
    s << chipFiguresText(j);
    if (j.contains("sampling")) s << sampledFiguresText(j["sampling"]);
    char line[512];
    if (tlm)
        std::snprintf(line, sizeof line,
                      "  estimate         tlm event model, %llu events; busiest %s (%.0f%% "
                      "busy); model %.3f s wall\n",
                      (unsigned long long)timed.events, unit.c_str(),
                      100.0 * j["fidelity"]["occupancy"][unit]["utilisation"].get<double>(), wall);
    else
        std::snprintf(line, sizeof line,
                      "  estimate         the tightest bound, %s (unit %s); model %.3f s wall\n",
                      bound.c_str(), unit.c_str(), wall);
    s << line;
    std::snprintf(line, sizeof line,
                  "  hits vs golden   %llu lanes checked, %llu differ; image: the golden image\n",
                  (unsigned long long)check.lanes, (unsigned long long)check.differing);
    s << line;
    writeRunResults(a.out, j, s.str());
    if (status != 0)
        std::fprintf(stderr, "rtsim run: the packet model's hits differ from the golden model\n");
    return status;
}

}  // namespace rtsim
