// TraversalUnitConfig: range checks and the declaration to the parameter registry.
#include <stdexcept>
#include <string>

#include "datapath/chip_formats.h"

#include "rtl_model/params.h"
#include "traversal_unit/traversal_unit_config.h"

namespace rtsim::tu {

namespace {

/// The accepted values of traversal.format: the formats a float holds exactly
/// (floatHoldsFormat), for messages and `rtsim config --explain`.
const char* const kTraversalFormatNames =
    "float | fp32 | fp24 | fp16 | bf16 | float:eEmM (E <= 8, M <= 23) | fixed:I.F "
    "(I + F <= 25), each with an optional :rn|rz|ru|rd";

}  // namespace

void TraversalUnitConfig::validate(const std::string& prefix) const {
    auto fail = [&](const std::string& field, const std::string& what) {
        throw rtl::ConfigError(prefix + "." + field + ": " + what);
    };
    auto range = [&](const std::string& field, uint32_t v, uint32_t lo, uint32_t hi) {
        if (v < lo || v > hi)
            fail(field, "expected " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                            std::to_string(v));
    };
    range("threads", threads, 1, 64);
    range("stack_depth", stack_depth, 1, 256);
    range("step_latency", step_latency, 1, 64);
    range("lanes", lanes, 1, 64);
    if (line_bytes < 16 || line_bytes > 256 || (line_bytes & (line_bytes - 1)) != 0)
        fail("line_bytes", "expected a power of two in 16..256, got " + std::to_string(line_bytes));
    if (nodes_base % 8 != 0)
        fail("nodes_base", "expected a multiple of 8, got " + std::to_string(nodes_base));
    try {
        checkChipTraversalFormat(format);
    } catch (const std::invalid_argument& e) {
        fail("format", "'" + format + "' is not accepted (" + e.what() + "); expected " +
                           kTraversalFormatNames);
    }
}

void TraversalUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                        TraversalUnitConfig& cfg) {
    const TraversalUnitConfig def;
    const std::string p = prefix + ".";
    reg.addUInt(p + "threads", cfg.threads, def.threads, 1, 64, "packets",
                "ray packets traversed at once (interleaved threads, each with its own stack)");
    reg.addUInt(p + "stack_depth", cfg.stack_depth, def.stack_depth, 1, 256, "entries",
                "entries of each thread's traversal stack (a deeper push is an error)");
    reg.addUInt(p + "step_latency", cfg.step_latency, def.step_latency, 1, 64, "cycles",
                "cycles from a node's arrival to the thread's next request (pipelined step)");
    reg.addString(p + "format", cfg.format, def.format, kTraversalFormatNames,
                  "number format of the per-lane traversal step (float: the chip's own "
                  "datapath; others emulated, conservative; cycle cost unchanged)",
                  checkChipTraversalFormat);
}

}  // namespace rtsim::tu
