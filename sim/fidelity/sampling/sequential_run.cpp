// A sampled run of tiles of known costs, one after another (contract in sequential_run.h).
#include "sim/fidelity/sampling/sequential_run.h"

#include <cmath>
#include <stdexcept>

namespace rtsim {

SampledRun SequentialRun::sampledRun() const {
    SampledRun run;
    run.shares = shares.get();
    run.final_snapshot = final_snapshot;
    run.pipelines = 1;
    run.clock_mhz = 100.0;
    run.cache_names = {"node"};
    return run;
}

SequentialRun sequentialRun(const SamplePlan& plan, const std::vector<double>& cost,
                            const std::vector<double>& written_bytes,
                            double read_bytes_per_cycle) {
    if (cost.size() != plan.frame_tiles || written_bytes.size() != plan.frame_tiles)
        throw std::invalid_argument("sequentialRun: costs for " + std::to_string(cost.size()) +
                                    " tiles, the plan's frame has " +
                                    std::to_string(plan.frame_tiles));
    SequentialRun r;
    r.shares = std::make_unique<traces::TileShares>(uint32_t(plan.positions.size()), 1, 4);
    double t = 0;
    uint64_t bytes = 0, written = 0;
    for (uint32_t j = 0; j < plan.positions.size(); ++j) {
        const uint32_t k = plan.positions[j];
        r.shares->start(j, 0, t, {bytes, written, 0, 0});
        t += cost[k];
        bytes += uint64_t(std::llround(read_bytes_per_cycle * cost[k]));
        written += uint64_t(written_bytes[k]);
        r.shares->finish(j, t, {bytes, written, 0, 0});
    }
    r.final_snapshot.cycle = uint64_t(std::llround(t));
    r.final_snapshot.dram_bytes_read = bytes;
    r.final_snapshot.dram_bytes_written = written;
    r.final_snapshot.cache_reads = {0};
    r.final_snapshot.cache_hits = {0};
    return r;
}

}  // namespace rtsim
