#include "memory/cache_stats.h"

#include "rtl_model/stats.h"

namespace rtsim::mem {

CacheStats& CacheStats::operator+=(const CacheStats& o) {
    accesses += o.accesses;
    hits += o.hits;
    misses += o.misses;
    merged += o.merged;
    writes += o.writes;
    write_hits += o.write_hits;
    bytes_read_below += o.bytes_read_below;
    bytes_written_below += o.bytes_written_below;
    bytes_returned += o.bytes_returned;
    fills += o.fills;
    evictions += o.evictions;
    stall_mshr_full += o.stall_mshr_full;
    stall_targets_full += o.stall_targets_full;
    stall_output_full += o.stall_output_full;
    stall_downstream_full += o.stall_downstream_full;
    return *this;
}

void CacheStats::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    const std::string p = prefix + ".";
    reg.addCounter(p + "accesses", &accesses, "requests", "read requests accepted");
    reg.addCounter(p + "hits", &hits, "requests", "reads that found their line present");
    reg.addCounter(p + "misses", &misses, "requests",
                   "primary read misses (one line fill each)");
    reg.addCounter(p + "merged", &merged, "requests",
                   "secondary read misses merged into an outstanding MSHR");
    reg.addCounter(p + "writes", &writes, "requests", "writes accepted and written through");
    reg.addCounter(p + "write_hits", &write_hits, "requests",
                   "writes that updated a present or filling line");
    reg.addCounter(p + "bytes_read_below", &bytes_read_below, "bytes",
                   "bytes requested from the next level by line fills");
    reg.addCounter(p + "bytes_written_below", &bytes_written_below, "bytes",
                   "bytes written through to the next level");
    reg.addCounter(p + "bytes_returned", &bytes_returned, "bytes",
                   "read data bytes returned upstream");
    reg.addCounter(p + "fills", &fills, "lines", "line fills received from the next level");
    reg.addCounter(p + "evictions", &evictions, "lines", "valid lines replaced by a fill");
    reg.addCounter(p + "stall_mshr_full", &stall_mshr_full, "cycles",
                   "input stalled: no free MSHR (blocking: miss outstanding)");
    reg.addCounter(p + "stall_targets_full", &stall_targets_full, "cycles",
                   "input stalled: the line's MSHR has no free target");
    reg.addCounter(p + "stall_output_full", &stall_output_full, "cycles",
                   "input stalled: response buffer full or a fill waiting for it");
    reg.addCounter(p + "stall_downstream_full", &stall_downstream_full, "cycles",
                   "input stalled: downstream request channel full");
    reg.addFormula(p + "hit_rate", [this] { return hitRate(); }, "ratio", "hits / accesses");
}

}  // namespace rtsim::mem
