#include "traces/mem_trace_text.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

namespace rtsim::traces {

MemTraceTextFormat parseMemTraceTextFormat(const std::string& name) {
    if (name == "text") return MemTraceTextFormat::Text;
    if (name == "dramsim3") return MemTraceTextFormat::DramSim3;
    if (name == "ramulator2") return MemTraceTextFormat::Ramulator2;
    throw std::invalid_argument("--format: '" + name +
                                "' is not a trace format (text, dramsim3, ramulator2)");
}

namespace {

/// The DRAM clock cycle of chip cycle `cycle` (⌊cycle × DRAM MHz / chip MHz⌋); throws
/// std::runtime_error when it does not fit 64 bits (a trace of a frame never comes near).
uint64_t dramCycle(uint64_t cycle, double ratio) {
    const double c = std::floor(double(cycle) * ratio);
    if (!(c < 18446744073709551616.0))
        throw std::runtime_error("memory trace: chip cycle " + std::to_string(cycle) +
                                 " is beyond the DRAM cycles a 64-bit count holds");
    return uint64_t(c);
}

std::string hex(uint64_t v) {
    char b[24];
    std::snprintf(b, sizeof b, "0x%" PRIx64, v);
    return b;
}

}  // namespace

void dumpMemTrace(const MemTrace& t, MemTraceTextFormat format, uint64_t limit,
                  uint32_t burst_bytes, std::ostream& out) {
    if (burst_bytes == 0 || (burst_bytes & (burst_bytes - 1)) != 0)
        throw std::invalid_argument("--burst-bytes: " + std::to_string(burst_bytes) +
                                    " is not a power of two");
    uint64_t lines = 0;
    auto more = [&] { return limit == 0 || lines < limit; };
    if (format == MemTraceTextFormat::Text) {
        out << "# rtsim memory trace: " << t.records.size() << " records, chip " << t.chip_mhz
            << " MHz, DRAM " << t.dram_mhz << " MHz, cache accesses "
            << (t.caches ? "recorded" : "not recorded") << "\n";
        for (size_t r = 0; r < t.requesters.size(); ++r) {
            const MemTraceRequester& q = t.requesters[r];
            out << "# requester " << r << ": " << q.name << " (" << q.kind << ", " << q.unit
                << ", pipeline " << q.pipeline << ")\n";
        }
        out << "# cycle requester unit pipeline type address size\n";
        for (const MemTraceRecord& r : t.records) {
            if (!more()) break;
            const MemTraceRequester& q = t.requesters[r.requester];
            out << r.cycle << ' ' << q.name << ' ' << q.unit << ' ' << q.pipeline << ' '
                << memTraceTypeName(r.type) << ' ' << hex(r.addr) << ' ' << r.size << '\n';
            ++lines;
        }
        return;
    }
    const double ratio = t.chip_mhz > 0 ? t.dram_mhz / t.chip_mhz : 1.0;
    for (const MemTraceRecord& r : t.records) {
        if (!isDram(r.type)) continue;
        const bool write = r.type == MemTraceType::DramWrite;
        const uint64_t first = r.addr & ~uint64_t(burst_bytes - 1);
        const uint64_t end = r.addr + std::max<uint64_t>(r.size, 1);
        for (uint64_t a = first; a < end; a += burst_bytes) {
            if (!more()) return;
            if (format == MemTraceTextFormat::DramSim3)
                out << hex(a) << (write ? " WRITE " : " READ ") << dramCycle(r.cycle, ratio) << '\n';
            else
                out << (write ? "ST " : "LD ") << hex(a) << '\n';
            ++lines;
        }
    }
}

void summariseMemTrace(const MemTrace& t, std::ostream& out) {
    struct Per {
        uint64_t reads = 0, writes = 0, read_bytes = 0, write_bytes = 0;
        uint64_t hits = 0, misses = 0, merged = 0, cache_writes = 0;
    };
    std::vector<Per> per(t.requesters.size());
    struct Sec {
        uint64_t bytes = 0, lo = std::numeric_limits<uint64_t>::max(), hi = 0;
    };
    std::vector<Sec> sec(t.sections.size());
    uint64_t dram_reads = 0, dram_writes = 0, read_bytes = 0, write_bytes = 0, outside = 0;
    uint64_t first = 0, last = 0;
    for (size_t i = 0; i < t.records.size(); ++i) {
        const MemTraceRecord& r = t.records[i];
        if (i == 0 || r.cycle < first) first = r.cycle;
        last = std::max(last, r.cycle);
        Per& p = per[r.requester];
        switch (r.type) {
        case MemTraceType::DramRead:
            ++p.reads, p.read_bytes += r.size, ++dram_reads, read_bytes += r.size;
            break;
        case MemTraceType::DramWrite:
            ++p.writes, p.write_bytes += r.size, ++dram_writes, write_bytes += r.size;
            break;
        case MemTraceType::CacheHit: ++p.hits; break;
        case MemTraceType::CacheMiss: ++p.misses; break;
        case MemTraceType::CacheMerged: ++p.merged; break;
        case MemTraceType::CacheWriteHit:
        case MemTraceType::CacheWriteMiss: ++p.cache_writes; break;
        }
        if (!isDram(r.type)) continue;
        bool found = false;
        for (size_t s = 0; s < t.sections.size(); ++s) {
            const MemTraceSection& m = t.sections[s];
            if (r.addr < m.base || r.addr >= m.base + std::max<uint64_t>(m.size, 1)) continue;
            sec[s].bytes += r.size;
            sec[s].lo = std::min(sec[s].lo, r.addr);
            sec[s].hi = std::max(sec[s].hi, r.addr + r.size);
            found = true;
            break;
        }
        if (!found) ++outside;
    }
    char b[256];
    out << "records: " << t.records.size() << " (record size " << kMemTraceRecordBytes
        << " bytes; cache accesses " << (t.caches ? "recorded" : "not recorded") << ")\n";
    if (!t.records.empty()) out << "cycles: " << first << " .. " << last << "\n";
    out << "DRAM reads: " << dram_reads << " (" << read_bytes << " bytes), writes: " << dram_writes
        << " (" << write_bytes << " bytes)\n";
    out << "per requester (DRAM):\n";
    std::snprintf(b, sizeof b, "  %-24s %-5s %4s %10s %12s %10s %12s\n", "requester", "unit",
                  "pipe", "reads", "read_bytes", "writes", "write_bytes");
    out << b;
    for (size_t r = 0; r < per.size(); ++r) {
        const Per& p = per[r];
        std::snprintf(b, sizeof b, "  %-24s %-5s %4d %10" PRIu64 " %12" PRIu64 " %10" PRIu64
                      " %12" PRIu64 "\n",
                      t.requesters[r].name.c_str(), t.requesters[r].unit.c_str(),
                      t.requesters[r].pipeline, p.reads, p.read_bytes, p.writes, p.write_bytes);
        out << b;
    }
    if (t.caches) {
        out << "per cache (reads):\n";
        std::snprintf(b, sizeof b, "  %-24s %10s %10s %10s %10s %9s %10s\n", "cache", "reads",
                      "hits", "misses", "merged", "hit_rate", "writes");
        out << b;
        for (size_t r = 0; r < per.size(); ++r) {
            const Per& p = per[r];
            const uint64_t reads = p.hits + p.misses + p.merged;
            if (reads == 0 && p.cache_writes == 0) continue;
            std::snprintf(b, sizeof b, "  %-24s %10" PRIu64 " %10" PRIu64 " %10" PRIu64
                          " %10" PRIu64 " %9.4f %10" PRIu64 "\n",
                          t.requesters[r].name.c_str(), reads, p.hits, p.misses, p.merged,
                          reads ? double(p.hits) / double(reads) : 0.0, p.cache_writes);
            out << b;
        }
    }
    out << "per section (DRAM):\n";
    for (size_t s = 0; s < sec.size(); ++s) {
        const MemTraceSection& m = t.sections[s];
        if (sec[s].bytes == 0) {
            std::snprintf(b, sizeof b, "  %-12s [0x%08" PRIx64 ", 0x%08" PRIx64 "): not accessed\n",
                          m.name.c_str(), m.base, m.base + m.size);
        } else {
            std::snprintf(b, sizeof b, "  %-12s [0x%08" PRIx64 ", 0x%08" PRIx64 "): %" PRIu64
                          " bytes, touched [0x%08" PRIx64 ", 0x%08" PRIx64 ")\n",
                          m.name.c_str(), m.base, m.base + m.size, sec[s].bytes, sec[s].lo,
                          sec[s].hi);
        }
        out << b;
    }
    if (outside) out << "  (outside every section: " << outside << " accesses)\n";
}

}  // namespace rtsim::traces
