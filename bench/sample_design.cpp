// sample_design: what the sample design and its estimator make of a frame whose every tile's
// cost is known, without the context error of a real sampled run (a tile's occupancy share
// depending on the tiles in flight with it). It separates the two errors of a sampled run: the
// design's (which blocks are drawn, how the auxiliary predicts the others), measured here, and
// the context's, which is the sampled run's shares against the same tiles' shares in the full
// run.
//
// Input: the stats.json of a run that rendered every tile and measured its shares (`rtsim run
// SCENE --fidelity tlm --sample 1/1`, or `--fidelity cycle --sample 1/1 --sample-calibrate
// none`): tiles.share_cycles are the tiles' costs, tiles.chip_packet_work the design's
// auxiliary (with --aux golden_packet_work the golden model's own 4 x 2 packets' work,
// tiles.golden_packet_work; with --aux golden_work every ray's own work, tiles.golden_work),
// config.packet.tile_order the walk, sampling.block_tiles / warmup_tiles / cooldown_tiles the
// blocks, config.pipelines and config.shading.packets_in_flight the chip. For seeds 1..N it
// draws the plan (planSample) and estimates the frame's cycles (estimateFrame, the shares
// estimator) from a run of the plan's tiles one after another, each costing its share
// (sequentialRun); the truth is the sum of all the shares. `--aux shares` gives the design the
// costs themselves as its auxiliary: the error left with a perfect auxiliary. The estimator also
// fits a slope on tiles.footprint_reads, as a sampled run does, when the sample leaves it the
// degrees of freedom; `--no-reads` leaves them out.
//
//   sample_design STATS.json... [--sample 1/16] [--seeds 20] [--no-reads]
//                 [--aux chip_packet_work|golden_packet_work|golden_work|shares]
//                 [--sample-chunk L] [--sample-warmup W] [--sample-cooldown C] [--json FILE]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/bench_main.h"
#include "shading_unit/tile_walk.h"
#include "sim/fidelity/sampling/sampling.h"
#include "sim/fidelity/sampling/sequential_run.h"

namespace rtsim {
namespace {

/// A frame of known tile costs, by walk position.
struct KnownFrame {
    std::vector<double> cost;      ///< each tile's cycle share in the full run
    std::vector<double> work;      ///< the golden model's work of each tile
    std::vector<double> packet_work;  ///< and its lock-step packet work
    std::vector<double> chip_work;    ///< and the lock-step work of the chip's packets
    std::vector<double> reads;        ///< and the DRAM bytes its footprint reads
    std::vector<double> pixels;    ///< each tile's pixels
    uint32_t pipelines = 1, in_flight = 1;
    SampleSpec blocks;             ///< chunk, warm-up and cool-down of the run
};

/// j's value at the dotted `path` ("tiles.share_cycles"); file `name` lacks it: an error.
const nlohmann::json& key(const nlohmann::json& j, const std::string& path, const char* name) {
    std::string pointer = "/" + path;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const nlohmann::json::json_pointer at(pointer);
    if (!j.contains(at) || j.at(at).is_null())
        throw std::runtime_error(std::string(name) + ": no key '" + path +
                                 "' (expected the stats.json of a run with --sample 1/1)");
    return j.at(at);
}

KnownFrame loadFrame(const std::string& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(file + ": cannot be read");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(file + ": not JSON: " + e.what());
    }
    const char* f = file.c_str();
    if (key(j, "sampling.fraction_rendered", f).get<double>() != 1.0)
        throw std::runtime_error(file + ": sampling.fraction_rendered is not 1 (expected a run "
                                        "that rendered every tile: --sample 1/1)");
    const auto share = key(j, "tiles.share_cycles", f).get<std::vector<double>>();
    const auto work = key(j, "tiles.golden_work", f).get<std::vector<double>>();
    const auto packet_work = key(j, "tiles.golden_packet_work", f).get<std::vector<double>>();
    const auto chip_work = key(j, "tiles.chip_packet_work", f).get<std::vector<double>>();
    const auto reads = key(j, "tiles.footprint_reads", f).get<std::vector<double>>();
    const auto cols = key(j, "tiles.columns", f).get<uint32_t>();
    const auto rows = key(j, "tiles.rows", f).get<uint32_t>();
    const auto side = key(j, "tiles.tile_size", f).get<uint32_t>();
    const auto width = key(j, "camera.width", f).get<uint32_t>();
    const auto height = key(j, "camera.height", f).get<uint32_t>();
    if (share.size() != size_t(cols) * rows || work.size() != share.size() ||
        packet_work.size() != share.size() || chip_work.size() != share.size() ||
        reads.size() != share.size())
        throw std::runtime_error(file + ": tiles.share_cycles, golden_work, golden_packet_work, "
                                        "chip_packet_work and footprint_reads must hold columns "
                                        "x rows tiles");
    const std::string order_name = key(j, "config.packet.tile_order", f).get<std::string>();
    if (order_name != "scanline" && order_name != "morton")
        throw std::runtime_error(file + ": config.packet.tile_order '" + order_name +
                                 "' (expected scanline or morton)");
    const std::vector<uint32_t> order = rgs::tileOrder(
        order_name == "scanline" ? rgs::TileOrder::Scanline : rgs::TileOrder::Morton, cols, rows);
    KnownFrame k;
    for (const uint32_t t : order) {  // walk position -> scanline tile t
        k.cost.push_back(share[t]);
        k.work.push_back(work[t]);
        k.packet_work.push_back(packet_work[t]);
        k.chip_work.push_back(chip_work[t]);
        k.reads.push_back(reads[t]);
        const uint32_t x = t % cols * side, y = t / cols * side;
        k.pixels.push_back(double(std::min(side, width - x)) * std::min(side, height - y));
    }
    k.pipelines = key(j, "config.pipelines", f).get<uint32_t>();
    k.in_flight = key(j, "config.shading.packets_in_flight", f).get<uint32_t>() * k.pipelines;
    k.blocks.chunk = key(j, "sampling.block_tiles", f).get<uint32_t>();
    k.blocks.warmup = key(j, "sampling.warmup_tiles", f).get<int32_t>();
    k.blocks.cooldown = key(j, "sampling.cooldown_tiles", f).get<int32_t>();
    return k;
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

int run(int argc, char** argv) {
    CLI::App app{"The sample design's own error on frames of known tile costs"};
    std::vector<std::string> files;
    std::string sample = "1/16", aux = "chip_packet_work", json_path;
    int seeds = 20;
    app.add_option("stats", files, "stats.json of runs with --sample 1/1")->required();
    app.add_option("--sample", sample, "the sample (as rtsim run --sample)");
    app.add_option("--seeds", seeds, "seeds 1..N")->check(CLI::Range(1, 100000));
    app.add_option("--aux", aux, "the design's auxiliary")
        ->check(CLI::IsMember({"golden_work", "golden_packet_work", "chip_packet_work", "shares"}));
    app.add_option("--json", json_path, "also write every run's figures as JSON");
    bool no_reads = false;
    app.add_flag("--no-reads", no_reads, "no slope on the footprint reads (the auxiliary's only)");
    int chunk = 0, warmup = -1, cooldown = -1;
    app.add_option("--sample-chunk", chunk, "tiles per block (default: the run's)")
        ->check(CLI::Range(1, 1 << 20));
    app.add_option("--sample-warmup", warmup, "warm-up tiles (default: the run's)")
        ->check(CLI::Range(0, 1 << 20));
    app.add_option("--sample-cooldown", cooldown, "cool-down tiles (default: the run's)")
        ->check(CLI::Range(0, 1 << 20));
    CLI11_PARSE(app, argc, argv);

    std::vector<KnownFrame> frames;  // every input read before any output
    for (const std::string& file : files) frames.push_back(loadFrame(file));
    nlohmann::json out = nlohmann::json::array();
    std::vector<double> all;
    int all_held = 0, all_runs = 0;
    std::printf("%-52s %6s %8s %8s %8s %9s %6s\n", "frame", "runs", "median", "p90", "worst",
                "within 3%", "held");
    for (size_t i = 0; i < files.size(); ++i) {
        const std::string& file = files[i];
        const KnownFrame& k = frames[i];
        const std::vector<double>& x = aux == "shares"               ? k.cost
                                       : aux == "golden_packet_work" ? k.packet_work
                                       : aux == "chip_packet_work"   ? k.chip_work
                                                                     : k.work;
        double truth = 0;
        for (const double c : k.cost) truth += c;
        std::vector<double> errors;
        int held = 0, whole = 0;
        for (int s = 1; s <= seeds; ++s) {
            SampleSpec spec = parseSampleSpec(sample);
            spec.seed = uint64_t(s);
            spec.chunk = chunk > 0 ? uint32_t(chunk) : k.blocks.chunk;
            spec.warmup = warmup >= 0 ? warmup : k.blocks.warmup;
            spec.cooldown = cooldown >= 0 ? cooldown : k.blocks.cooldown;
            const SamplePlan plan = planSample(x, spec, k.pipelines, k.in_flight);
            if (plan.positions.size() == plan.frame_tiles) {
                ++whole;  // the drawn sample rendered more than half: the whole frame, exact
                continue;
            }
            const SequentialRun r = sequentialRun(plan, k.cost, k.pixels, 0.0);
            const SampleEstimate e = estimateFrame(plan, r.sampledRun(), x, k.pixels,
                                                   no_reads ? std::vector<double>{} : k.reads);
            const double err = e.cycles.value / truth - 1.0;
            const double slack = 1e-6 * truth;  // an exact estimate's interval of no width holds it
            const bool in = e.cycles.low - slack <= truth && truth <= e.cycles.high + slack;
            errors.push_back(err);
            held += in;
            out.push_back({{"file", file}, {"seed", s}, {"error", err}, {"held", in},
                           {"half_width", e.cycles.relativeHalfWidth()},
                           {"rendered", double(plan.positions.size()) / plan.frame_tiles}});
        }
        std::vector<double> a;
        for (const double e : errors) a.push_back(std::fabs(e));
        const auto within = std::count_if(a.begin(), a.end(), [](double e) { return e <= 0.03; });
        double worst = 0;
        for (const double e : errors) worst = std::fabs(e) > std::fabs(worst) ? e : worst;
        std::printf("%-52s %6zu %7.2f%% %7.2f%% %+7.1f%% %5ld/%-3zu %3d/%-3zu%s\n", file.c_str(),
                    errors.size(), 100 * quantile(a, 0.5), 100 * quantile(a, 0.9), 100 * worst,
                    long(within), errors.size(), held, errors.size(),
                    whole ? (" (" + std::to_string(whole) + " seeds: the whole frame)").c_str()
                          : "");
        all.insert(all.end(), a.begin(), a.end());
        all_held += held;
        all_runs += int(errors.size());
    }
    const auto within = std::count_if(all.begin(), all.end(), [](double e) { return e <= 0.03; });
    std::printf("%-52s %6d %7.2f%% %7.2f%% %7.1f%% %5ld/%-3d %3d/%-3d\n", "all", all_runs,
                100 * quantile(all, 0.5), 100 * quantile(all, 0.9),
                100 * (all.empty() ? 0.0 : *std::max_element(all.begin(), all.end())),
                long(within), all_runs, all_held, all_runs);
    if (!json_path.empty()) {
        std::ofstream o(json_path);
        o << out.dump(1) << "\n";
        if (!o) throw std::runtime_error(json_path + ": cannot be written");
    }
    return 0;
}

}  // namespace
}  // namespace rtsim

int main(int argc, char** argv) { return rtsim::benchMain("sample_design", rtsim::run, argc, argv); }

// libsystemc (linked through the fidelity library) has a main() of its own that refers to
// sc_main; whichever main the linker keeps, the program runs.
extern "C" int sc_main(int argc, char** argv) { return main(argc, argv); }
