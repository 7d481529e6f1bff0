// The intersection unit's statistics: the counters the unit keeps and their one declaration (names,
// units, descriptions), used by the unit itself and by every fidelity mode, which fills the same
// counters from its own model (sim/fidelity/). SystemC-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::iu {

/// The unit's counters; every one is declared by registerIntersectionUnitStats.
struct IntersectionUnitStats : rtl::UnitActivity {
    uint64_t jobs = 0;                    ///< jobs accepted
    uint64_t results = 0;                 ///< results pushed to result_out
    uint64_t lane_tests = 0;              ///< ray-triangle tests performed
    uint64_t hits = 0;                    ///< tests whose ray crossed the triangle in its interval
    uint64_t record_requests = 0;         ///< memory requests sent (record pieces)
    uint64_t record_bytes_requested = 0;  ///< bytes requested from the triangle cache
    /// Cycles a test beat gave its issue stage to the shared transformation unit (counted as
    /// busy; registered only for a shared unit).
    uint64_t shared_cycles = 0;

    /// Add `o` (sums over packets or pipelines).
    IntersectionUnitStats& operator+=(const IntersectionUnitStats& o) {
        rtl::UnitActivity::operator+=(o);
        jobs += o.jobs;
        results += o.results;
        lane_tests += o.lane_tests;
        hits += o.hits;
        record_requests += o.record_requests;
        record_bytes_requested += o.record_bytes_requested;
        shared_cycles += o.shared_cycles;
        return *this;
    }
};

/// Register `s` under `prefix` (e.g. "pipeline0.iu"); the counters must outlive the
/// registry's use. The activity counters (rtl::registerActivity) and the figures derived from
/// them are clocked: a registration with rtl::Measured::Unclocked declares them unmeasured.
/// `shared`: the issue stage is shared with a transformation unit (shared_cycles registered).
void registerIntersectionUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                   const IntersectionUnitStats& s, uint32_t lanes,
                                   bool shared = false);

}  // namespace rtsim::iu
