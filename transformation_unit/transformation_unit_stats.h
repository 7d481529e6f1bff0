// The transformation unit's statistics: its counters and their one declaration. SystemC-free.
#pragma once

#include <cstdint>
#include <string>

#include "rtl_model/stats.h"
#include "rtl_model/unit_activity.h"

namespace rtsim::xu {

/// The unit's counters; every one is declared by registerTransformationUnitStats.
struct TransformationUnitStats : rtl::UnitActivity {
    uint64_t jobs = 0;              ///< instance entries accepted (packet-level instance visits)
    uint64_t results = 0;           ///< results pushed to the traversal unit
    uint64_t transforms = 0;        ///< rays taken into an object's space (lane transforms)
    uint64_t identity_transforms = 0;  ///< of those, through an identity instance
    uint64_t beats = 0;             ///< issue cycles (at most `lanes` rays each)
    uint64_t record_requests = 0;   ///< memory requests sent (list entries and record pieces)
    uint64_t record_bytes_requested = 0;  ///< bytes requested from the node cache

    TransformationUnitStats& operator+=(const TransformationUnitStats& o) {
        rtl::UnitActivity::operator+=(o);
        jobs += o.jobs;
        results += o.results;
        transforms += o.transforms;
        identity_transforms += o.identity_transforms;
        beats += o.beats;
        record_requests += o.record_requests;
        record_bytes_requested += o.record_bytes_requested;
        return *this;
    }
};

/// Register `s` under `prefix` (e.g. "pipeline0.xu"); the counters must outlive the registry.
void registerTransformationUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                     const TransformationUnitStats& s, uint32_t lanes);

}  // namespace rtsim::xu
