// Memory traces as text: the records one per line (rtsim's own columns, or the trace input of
// DRAMSim3 and Ramulator 2), and a summary per requester, cache and memory section.
//
// DRAMSim3 (its trace CPU, `dramsim3main CONFIG -t FILE`): one line per transaction,
// "<hex address> READ|WRITE <cycle>", the cycle in DRAM clock cycles; rtsim writes
// floor(chip cycle x dram MHz / chip MHz). Ramulator 2 (frontend "LoadStoreTrace"): one line
// per request, "LD <address>" or "ST <address>", no timing. Both take DRAM records only, each
// split into `burst_bytes`-aligned pieces (one transaction per DRAM burst).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "traces/mem_trace.h"

namespace rtsim::traces {

enum class MemTraceTextFormat { Text, DramSim3, Ramulator2 };

/// "text" / "dramsim3" / "ramulator2"; throws std::invalid_argument naming the accepted ones.
MemTraceTextFormat parseMemTraceTextFormat(const std::string& name);

/// Write at most `limit` lines (0 = all) of `t` in `format` to `out`. Text: a header line
/// with the requester table, then "cycle requester unit pipeline type address size".
/// `burst_bytes` (a power of two) splits DRAM records for DRAMSim3 / Ramulator 2.
void dumpMemTrace(const MemTrace& t, MemTraceTextFormat format, uint64_t limit,
                  uint32_t burst_bytes, std::ostream& out);

/// The summary: records, cycles spanned, DRAM reads / writes and bytes, bytes per requester,
/// hit rate per cache (when cache accesses were recorded) and DRAM bytes and touched address
/// range per memory section.
void summariseMemTrace(const MemTrace& t, std::ostream& out);

}  // namespace rtsim::traces
