// The list unit's statistics: the counters the unit keeps and their one declaration (names, units,
// descriptions), used by the unit itself and by every fidelity mode, which fills the same
// counters from its own model (sim/fidelity/). SystemC-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::tu {

/// The unit's counters; every one is declared by registerListUnitStats. Every cycle is
/// exactly one of busy, stall_memory, stall_output or idle.
struct ListUnitStats : rtl::UnitActivity {
    uint64_t leaf_requests = 0;         ///< leaf requests accepted
    uint64_t ids = 0;                   ///< intersection jobs pushed (one per list entry)
    uint64_t line_requests = 0;         ///< memory requests sent (one per list line touched)
    uint64_t list_bytes_requested = 0;  ///< bytes requested from the list cache (4 per id)

    /// Add `o` (sums over packets or pipelines).
    ListUnitStats& operator+=(const ListUnitStats& o) {
        rtl::UnitActivity::operator+=(o);
        leaf_requests += o.leaf_requests;
        ids += o.ids;
        line_requests += o.line_requests;
        list_bytes_requested += o.list_bytes_requested;
        return *this;
    }
};

/// Register `s` under `prefix` (e.g. "pipeline0.lu"); the counters must outlive the
/// registry's use. The activity counters (rtl::registerActivity) and the figures derived from
/// them are clocked: a registration with rtl::Measured::Unclocked declares them unmeasured.
void registerListUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                           const ListUnitStats& s);

}  // namespace rtsim::tu
