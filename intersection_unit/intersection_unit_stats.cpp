// The intersection unit's statistics (contract in intersection_unit_stats.h).
#include "intersection_unit/intersection_unit_stats.h"

namespace rtsim::iu {

void registerIntersectionUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                                   const IntersectionUnitStats& s, uint32_t lanes,
                                   bool shared) {
    const std::string p = prefix + ".";
    rtl::registerActivity(reg, p, s, "cycles in which tests issued (a lane-less job: one)");
    reg.addCounter(p + "jobs", &s.jobs, "jobs", "jobs accepted");
    reg.addCounter(p + "results", &s.results, "jobs", "results pushed to the traversal unit");
    reg.addCounter(p + "lane_tests", &s.lane_tests, "tests", "ray-triangle tests performed");
    reg.addCounter(p + "hits", &s.hits, "tests",
                   "tests whose ray crossed the triangle inside its interval");
    reg.addCounter(p + "record_requests", &s.record_requests, "requests",
                   "triangle record pieces requested from the triangle cache");
    reg.addCounter(p + "record_bytes_requested", &s.record_bytes_requested, "bytes",
                   "bytes requested from the triangle cache");
    if (shared)
        reg.addCounter(p + "shared_cycles", &s.shared_cycles, "cycles",
                       "cycles a test beat gave the issue stage to the transformation unit",
                       true);
    reg.addFormula(
        p + "lane_utilisation",
        [&s, lanes]() {
            return s.busy_cycles == 0 ? 0.0 : double(s.lane_tests) / double(s.busy_cycles * lanes);
        },
        "ratio", "lane_tests / (busy_cycles * lanes)", true);
}

}  // namespace rtsim::iu
