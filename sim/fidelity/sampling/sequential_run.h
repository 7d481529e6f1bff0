// A sampled run of tiles whose costs are known, rendered one after another on one pipeline, so
// that every tile's occupancy share is exactly its own cost. It is what a sample design and its
// estimator make of a frame without the context error of a real sampled run (a tile's share
// depending on the tiles in flight with it): the oracle of the estimator's tests on synthetic
// frames and of the design study (bench/sample_design), which feeds it a full run's own shares.
#pragma once

#include <memory>
#include <vector>

#include "sim/fidelity/sampling/sampling.h"
#include "traces/tile_shares.h"
#include "traces/time_series.h"

namespace rtsim {

/// The run and its totals (one pipeline at 100 MHz, one cache kind, "node", never read).
struct SequentialRun {
    std::unique_ptr<traces::TileShares> shares;  ///< per rendered tile of the plan
    traces::SeriesSnapshot final_snapshot;       ///< cycle = the sum of the rendered costs
    /// The run as the estimator reads it (it points into this object).
    SampledRun sampledRun() const;
};

/// `plan`'s rendered tiles in walk order, tile k (walk position) costing cost[k] cycles,
/// reading `read_bytes_per_cycle` DRAM bytes per cycle (rounded per tile) and writing
/// written_bytes[k] bytes. `cost` and `written_bytes` hold every walk position of the frame.
SequentialRun sequentialRun(const SamplePlan& plan, const std::vector<double>& cost,
                            const std::vector<double>& written_bytes,
                            double read_bytes_per_cycle);

}  // namespace rtsim
