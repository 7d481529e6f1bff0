// The glue of a sampled run shared by the cycle and tlm modes (contract in sampled_run.h).
#include "sim/run/sampled_run.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "shading_unit/tile_walk.h"

namespace rtsim {

std::vector<uint32_t> pixelTilePositions(const ChipConfig& cfg, const Camera& cam) {
    const uint32_t side = rgs::tileSide(cfg.shading.packet_rays);
    const uint32_t cols = (uint32_t(cam.width) + side - 1) / side;
    const uint32_t rows = (uint32_t(cam.height) + side - 1) / side;
    const std::vector<uint32_t> order = rgs::tileOrder(cfg.shading.tile_order, cols, rows);
    std::vector<uint32_t> position_of_tile(order.size());
    for (uint32_t k = 0; k < order.size(); ++k) position_of_tile[order[k]] = k;
    std::vector<uint32_t> pos(size_t(cam.width) * size_t(cam.height));
    for (uint32_t y = 0; y < uint32_t(cam.height); ++y)
        for (uint32_t x = 0; x < uint32_t(cam.width); ++x)
            pos[size_t(y) * cam.width + x] = position_of_tile[(y / side) * cols + x / side];
    return pos;
}

uint32_t frameTiles(const std::vector<uint32_t>& pixel_pos) {
    return pixel_pos.empty() ? 0 : *std::max_element(pixel_pos.begin(), pixel_pos.end()) + 1;
}

std::optional<SampleSpec> sampleSpec(const SampleArgs& a, uint32_t tiles) {
    if (a.sample.empty()) {
        if (a.chunk || a.warmup >= 0 || a.warming >= 0 || a.cooldown >= 0 ||
            a.calibrate != "auto" || !a.phase_one.empty())
            throw std::invalid_argument("--sample-chunk, --sample-warmup, --sample-cooldown, "
                                        "--sample-warming, --sample-calibrate and "
                                        "--sample-phase-one need --sample");
        return std::nullopt;
    }
    SampleSpec spec = parseSampleSpec(a.sample);
    spec.seed = a.seed;
    spec.chunk = a.chunk;
    spec.warmup = a.warmup;
    spec.warming = a.warming;
    spec.cooldown = a.cooldown;
    if (spec.tiles > tiles)
        throw std::invalid_argument("--sample: " + std::to_string(spec.tiles) +
                                    " tiles asked, the frame has " + std::to_string(tiles));
    return spec;
}

std::string sampleCalibration(const SampleArgs& a, const std::string& fidelity) {
    if (a.calibrate != "auto" && a.calibrate != "tlm" && a.calibrate != "none")
        throw std::invalid_argument("--sample-calibrate: expected auto, tlm or none, got '" +
                                    a.calibrate + "'");
    if (a.calibrate == "tlm" && fidelity == "tlm")
        throw std::invalid_argument("--sample-calibrate tlm: the tlm mode would calibrate "
                                    "itself; use it with --fidelity cycle");
    const std::string model =
        a.calibrate == "auto" ? (fidelity == "cycle" ? "tlm" : "none") : a.calibrate;
    if (!a.phase_one.empty() && model != "tlm")
        throw std::invalid_argument("--sample-phase-one: only a run calibrated by the tlm model "
                                    "(the cycle mode's default) has a phase one");
    return model;
}

std::vector<double> tilePixels(const std::vector<uint32_t>& pixel_pos, uint32_t tiles) {
    std::vector<double> px(tiles, 0.0);
    for (uint32_t k : pixel_pos) px[k] += 1.0;
    return px;
}

std::vector<std::string> cacheNames(const std::vector<CacheKind>& kinds) {
    std::vector<std::string> names;
    for (CacheKind k : kinds) names.push_back(cacheKindName(k));
    return names;
}

void applyEstimate(nlohmann::json& j, const SampleEstimate& e, const SamplePlan& plan) {
    nlohmann::json s = e.toJson(plan);
    s["simulated"] = {{"frame", j["frame"]}, {"dram", j["dram"]}, {"caches", j["caches"]}};
    j["frame"]["cycles"] = uint64_t(std::llround(e.cycles.value));
    j["frame"]["fps"] = e.fps.value;
    j["frame"]["seconds"] = e.cycles.value / (j["frame"]["clock_mhz"].get<double>() * 1e6);
    j["dram"]["bytes_read"] = uint64_t(std::llround(e.dram_bytes_read.value));
    j["dram"]["bytes_written"] = uint64_t(std::llround(e.dram_bytes_written.value));
    j["dram"]["read_gbps"] = e.dram_read_gbps.value;
    j["dram"]["write_gbps"] = e.dram_write_gbps.value;
    const double peak = j["dram"]["peak_gbps"].get<double>();
    j["dram"]["utilisation"] = peak > 0 ? (e.dram_read_gbps.value + e.dram_write_gbps.value) / peak : 0.0;
    for (size_t k = 0; k < e.cache_names.size(); ++k) {
        // Hits from the hit-rate estimate; misses, merged and bytes scale with the accesses.
        // A cache the measured windows never read keeps the sampled run's own hit rate.
        nlohmann::json& c = j["caches"][e.cache_names[k]];
        const double sim_accesses = std::max(1.0, c["accesses"].get<double>());
        const double accesses = e.cache_reads[k].value;
        const double hit_rate = std::isfinite(e.hit_rate[k].value) ? e.hit_rate[k].value
                                                                   : c["hit_rate"].get<double>();
        c["hit_rate"] = hit_rate;
        c["accesses"] = uint64_t(std::llround(accesses));
        c["hits"] = uint64_t(std::llround(accesses * hit_rate));
        for (const char* f : {"misses", "merged", "bytes_from_below"})
            c[f] = uint64_t(std::llround(c[f].get<double>() * accesses / sim_accesses));
    }
    j["sampling"] = s;
}

}  // namespace rtsim
