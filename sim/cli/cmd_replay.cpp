// `rtsim replay FILE [SCENE] [--config FILE|PRESET] [--set key=value]... --out DIR`: feed the
// ray packets of a ray trace (rtsim run --record-rays FILE) into the chip's traversal,
// list and intersection units, caches, memory interface and DRAM, with ray sources in place
// of the shading units (sim/chip/chip.h ChipReplay), and write stats.json (the run's schema for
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
#include <string>
#include <vector>

#include "sim/cli/cli_commands.h"
#include "sim/run/run_frame.h"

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

int runReplay(const ReplayArgs& a) {
    RunRequest r;
    r.replay_file = a.file;
    r.replay_pace = a.pace;
    r.scene = a.scene;
    r.config = a.config;
    r.sets = a.sets;
    r.out = a.out;
    r.traces.sample_every = a.sample_every;
    const RunResult res = runFrame(r);
    printRunSummary(r.out, res.stats);
    if (res.status == 3)
        std::fprintf(stderr, "rtsim replay: the simulation failed:\n%s\n", res.error.c_str());
    return res.status;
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
