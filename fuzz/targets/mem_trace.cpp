// Fuzz target 'mem_trace': a memory-trace file read as `rtsim trace mem` reads it, then
// summarised and dumped in every text format.
#include <sstream>

#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"
#include "traces/mem_trace.h"
#include "traces/mem_trace_text.h"

namespace rtsim::fuzz::mem_trace {

int fuzzOne(const uint8_t* data, size_t size) {
    const std::string path = writeScratch({{"mem.rtmt", std::string(reinterpret_cast<const char*>(data), size)}});
    expectAcceptedOrRefused([&] {
        const traces::MemTrace t = traces::readMemTrace(path);
        std::ostringstream out;
        traces::summariseMemTrace(t, out);
        for (const char* format : {"text", "dramsim3", "ramulator2"})
            traces::dumpMemTrace(t, traces::parseMemTraceTextFormat(format), 64, 64, out);
    });
    return 0;
}

}  // namespace rtsim::fuzz::mem_trace
