// The frame's cycle bounds (contract in frame_bounds.h).
#include "sim/fidelity/frame_bounds.h"

#include "intersection_unit/intersection_timing.h"
#include "rtl_model/stats.h"

namespace rtsim {

double dramPeakBytesPerSecond(const mem::DramConfig& d) {
    if (d.model == mem::DramModel::Simple) return double(d.channels) * d.bandwidth_gbps * 1e9;
    return double(d.channels) * double(d.bus_bytes) * 2.0 * d.clock_mhz * 1e6;
}

nlohmann::json frameCycleBounds(const rtl::StatsRegistry& s, const ChipConfig& cfg) {
    auto v = [&](const std::string& name) { return s.value(name); };
    // Each pipeline starts at most one traversal step per cycle, iu.lanes tests per cycle and
    // generates rays_per_cycle primary rays per cycle; the pipelines' average work bounds the
    // busiest one from below. DRAM moves at most its peak.
    double steps = 0, tests = 0;
    for (uint32_t p = 0; p < cfg.pipelines; ++p) {
        const std::string n = "pipeline" + std::to_string(p) + ".";
        steps += v(n + "tu.traversal_steps");
        tests += v(n + "iu.lane_tests");
    }
    const double n = cfg.pipelines;
    const double peak = dramPeakBytesPerSecond(cfg.dram);
    nlohmann::json b;
    b["dram_bandwidth"] =
        (v("dram.bytes_read") + v("dram.bytes_written")) / (peak / (cfg.clock_mhz * 1e6));
    b["traversal_steps"] = steps / n;
    b["intersection_tests"] = tests / (n * iu::testsPerBeat(cfg.intersection));
    b["ray_generation"] = v("rays.primary") / (n * cfg.shading.rays_per_cycle);
    return b;
}

std::pair<std::string, double> tightestBound(const nlohmann::json& bounds) {
    std::string bound = "dram_bandwidth";
    double best = 0;
    for (auto it = bounds.begin(); it != bounds.end(); ++it)
        if (it.value().get<double>() > best) {
            best = it.value().get<double>();
            bound = it.key();
        }
    return {bound, best};
}

}  // namespace rtsim
