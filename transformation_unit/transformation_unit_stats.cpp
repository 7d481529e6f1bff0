// The transformation unit's statistics (contract in transformation_unit_stats.h).
#include "transformation_unit/transformation_unit_stats.h"

namespace rtsim::xu {

void registerTransformationUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                     const TransformationUnitStats& s, uint32_t lanes) {
    const std::string p = prefix + ".";
    rtl::registerActivity(reg, p, s, "cycles in which a beat issued or a result was in flight");
    reg.addCounter(p + "jobs", &s.jobs, "jobs", "instance entries accepted");
    reg.addCounter(p + "results", &s.results, "jobs", "results pushed to the traversal unit");
    reg.addCounter(p + "transforms", &s.transforms, "rays",
                   "rays taken into an object's space");
    reg.addCounter(p + "identity_transforms", &s.identity_transforms, "rays",
                   "rays through an identity instance (passed unchanged)");
    reg.addCounter(p + "beats", &s.beats, "cycles", "issue cycles of the transform datapath");
    reg.addCounter(p + "record_requests", &s.record_requests, "requests",
                   "top-level list entries and instance record pieces requested");
    reg.addCounter(p + "record_bytes_requested", &s.record_bytes_requested, "bytes",
                   "bytes requested from the node cache");
    reg.addFormula(
        p + "lane_utilisation",
        [&s, lanes]() {
            return s.beats == 0 ? 0.0 : double(s.transforms) / double(s.beats * lanes);
        },
        "ratio", "transforms / (beats * lanes)", true);
}

}  // namespace rtsim::xu
