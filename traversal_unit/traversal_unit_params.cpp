// TraversalUnitConfig: the declaration of its keys to the parameter registry (type, default,
// unit, range, description) and the checks of the fields the builder copies.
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
    // The keys (threads, stack_depth, step_latency, format) are checked by the registry; here
    // only the fields the builder copies.
    rtl::checkField(prefix, "lanes", lanes, 1, 64);
    rtl::checkLineBytesField(prefix, "line_bytes", line_bytes);
    if (nodes_base % 8 != 0)
        rtl::throwFieldError(prefix, "nodes_base",
                             "expected a multiple of 8, got " + std::to_string(nodes_base));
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
