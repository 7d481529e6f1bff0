// `rtsim replay FILE [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: feed the
// ray packets of a ray trace (rtsim run --record-rays FILE) into the chip's traversal,
// list and intersection units, caches, memory interface and DRAM, with ray sources in place
// of the shading units (sim/chip.h ChipReplay), and write stats.json (the run's schema for
// frame, dram, caches, units, rays, packets, traversal, bounds and stats) and summary.txt.
//
// Replaying a recording under the configuration it was recorded with reproduces its work
// counters exactly: packets and rays by kind, traversal steps, lane steps, leaves, node,
// list and triangle cache accesses, intersection tests (a packet's walk depends only on its
// rays and the tree). Cycles, cache hits and DRAM traffic differ: no shading unit competes
// for memory, and packets arrive at another pace.
// Exit status: 0 the replay completed; 2 bad input (not a ray trace, a scene or triangle test
// other than the recording's, packets wider than packet.rays, bad configuration); 3 the
// simulation failed (deadlock, unit error).
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "rtl_model/stats.h"
#include "scene/memory_image.h"
#include "sim/chip.h"
#include "sim/cli_commands.h"
#include "sim/output_files.h"
#include "sim/progress.h"
#include "sim/report_json.h"
#include "sim/run_report.h"
#include "traces/ray_source.h"
#include "traces/ray_trace.h"
#include "traces/time_series.h"

namespace rtsim {

namespace {

struct ReplayArgs {
    std::string file;
    SceneArgs scene;
    std::string config;
    std::vector<std::string> sets;
    std::string out = "out/replay";
    std::string pace = "asap";
    uint64_t sample_every = 10000;
};

std::string hex(uint64_t v) {
    char b[19];
    std::snprintf(b, sizeof b, "0x%016llx", (unsigned long long)v);
    return b;
}

/// Throws std::invalid_argument unless the trace was recorded against this memory image and
/// its packets fit the configuration.
void checkMatches(const std::string& file, const traces::RayTraceIdentity& rec,
                  const traces::RayTraceIdentity& here, const ChipConfig& cfg) {
    if (rec.image_hash != here.image_hash)
        throw std::invalid_argument(
            file + ": recorded against another kd-tree or triangle records (scene '" + rec.scene +
            "', " + triangleTestName(TriangleTestKind(rec.triangle_test)) +
            " test, traversal image hash " + hex(rec.image_hash) + "); scene '" + here.scene +
            "' with intersection.test = " + triangleTestName(cfg.intersection.test) +
            " hashes to " + hex(here.image_hash));
    if (rec.lanes > cfg.shading.packet_rays)
        throw std::invalid_argument(file + ": packets of " + std::to_string(rec.lanes) +
                                    " rays do not fit packet.rays = " +
                                    std::to_string(cfg.shading.packet_rays));
}

int runReplay(const ReplayArgs& a) {
    const traces::RaySourcePace pace = traces::parseRaySourcePace(a.pace);
    const traces::RayTrace trace = traces::readRayTrace(a.file);
    const traces::RayTraceIdentity& rec = trace.identity;
    ConfiguredChip cc;
    configureChip(cc, a.config, a.sets);
    const ChipConfig& cfg = cc.chip;

    // The recording's resolution, so that the memory image is laid out as it was.
    SceneArgs scene = a.scene;
    scene.width = int(rec.width);
    scene.height = int(rec.height);
    FrameSetup setup = setupFrame(scene, 1, cfg.intersection.test);
    MemoryImage& image = setup.image;
    checkMatches(a.file, rec,
                 rayTraceIdentity(cfg, image, rec.width, rec.height, setup.prepared.scene.name),
                 cfg);

    ensureDirectory(a.out);
    writeFileAtomic(a.out + "/config.toml", cc.registry.resolvedToml());
    ChipTraceOptions trace_opts;
    trace_opts.sample_every = a.sample_every;
    Chip chip(cfg, image, ChipReplay{&trace, pace}, trace_opts);
    ChipOutcome outcome;
    {
        ProgressBar bar("replay " + setup.prepared.scene.name);
        outcome = chip.run([&](double f) { bar.update(f); });
        bar.finish();
    }
    rtl::StatsRegistry stats;
    chip.registerStats(stats);

    nlohmann::json j;
    j["command"] = "replay";
    j["scene"] = {{"name", setup.prepared.scene.name},
                  {"source", setup.prepared.scene.source},
                  {"triangles", setup.prepared.scene.triangles.size()}};
    j["ray_trace"] = {{"file", a.file},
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
    j["kdtree"] = toJson(setup.tree.stats);
    j["memory_image"] = toJson(image);
    j["config"] = cc.registry.resolvedJson();
    j["config_sources"] = cc.sources;
    j["hardware"] = chip.hardware();
    j["outcome"] = {{"completed", outcome.completed},
                    {"deadlock", outcome.deadlock},
                    {"error", outcome.error}};
    const int status = outcome.completed ? 0 : 3;
    if (outcome.completed) {
        j.update(headlineJson(stats, cfg, chip.cacheKinds()));
        const double rays = j["rays"]["total"].get<double>();
        const double wall = outcome.wall_seconds;
        j["simulator"] = {{"wall_seconds", wall},
                          {"cycles_per_second", wall > 0 ? double(outcome.cycles) / wall : 0.0},
                          {"rays_per_second", wall > 0 ? rays / wall : 0.0}};
    }
    addRunResults(j, a.out, chip, stats, {"config.toml"}, status);

    std::string text = "rtsim replay: " + a.file + " (" + std::to_string(trace.packets.size()) +
                       " packets, " + std::to_string(trace.rays.size()) + " rays, pace " +
                       traces::raySourcePaceName(pace) + ") on " + setup.prepared.scene.name +
                       "\n";
    for (const auto& h : j["hardware"]) text += "  hardware         " + h.get<std::string>() + "\n";
    if (outcome.completed) {
        text += chipFiguresText(j);
        char line[160];
        std::snprintf(line, sizeof line, "  simulator        %.2f s wall, %.0f cycles/s\n",
                      outcome.wall_seconds, j["simulator"]["cycles_per_second"].get<double>());
        text += line;
    } else {
        text += "  OUTCOME          FAILED: " + outcome.error + "\n";
    }
    writeRunResults(a.out, j, text);
    if (!outcome.completed)
        std::fprintf(stderr, "rtsim replay: the simulation failed:\n%s\n", outcome.error.c_str());
    return status;
}

}  // namespace

void registerReplayCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<ReplayArgs>();
    CLI::App* cmd = app.add_subcommand(
        "replay", "feed a ray trace (rtsim run --record-rays FILE) into the traversal and "
                  "intersection units, caches and DRAM, without shading; exit 0 on success, 2 on "
                  "bad input or a trace of another scene, 3 if the simulation failed");
    cmd->add_option("file", a->file, "ray trace file")->required()->check(CLI::ExistingFile);
    addSceneOptions(*cmd, a->scene, false);
    addChipConfigOptions(*cmd, a->config, a->sets);
    cmd->add_option("--out", a->out, "output directory")->capture_default_str();
    cmd->add_option("--pace", a->pace,
                    "asap: each packet as soon as the traversal unit takes it; recorded: not "
                    "before the cycle it entered traversal in the recording")
        ->check(CLI::IsMember({"asap", "recorded"}))
        ->capture_default_str();
    cmd->add_option("--sample-every", a->sample_every,
                    "time series: sample the counters every K chip cycles (0 = off)")
        ->capture_default_str();
    cmd->callback([a, &exit_status] { exit_status = runReplay(*a); });
}

}  // namespace rtsim
