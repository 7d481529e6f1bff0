// The list unit's statistics (contract in list_unit_stats.h).
#include "traversal_unit/list_unit_stats.h"

namespace rtsim::tu {

void registerListUnitStats(rtl::StatsRegistry& reg, const std::string& prefix,
                           const ListUnitStats& s) {
    const std::string p = prefix + ".";
    rtl::registerActivity(reg, p, s, "cycles in which at least one job was pushed");
    reg.addCounter(p + "leaf_requests", &s.leaf_requests, "leaves", "leaf requests accepted");
    reg.addCounter(p + "ids", &s.ids, "jobs", "intersection jobs pushed (list entries)");
    reg.addCounter(p + "line_requests", &s.line_requests, "requests",
                   "list pieces requested from the list cache (one per line touched)");
    reg.addCounter(p + "list_bytes_requested", &s.list_bytes_requested, "bytes",
                   "bytes requested from the list cache");
    reg.addFormula(
        p + "ids_per_busy_cycle",
        [&s]() { return s.busy_cycles == 0 ? 0.0 : double(s.ids) / double(s.busy_cycles); },
        "jobs/cycle", "ids / busy_cycles", true);
}

}  // namespace rtsim::tu
