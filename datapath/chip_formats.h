// The number formats the chip's datapaths compute in, as configured by the keys
// traversal.format and intersection.format: "float" (the chip's own float datapath,
// datapath/kd_traversal.h and datapath/intersect_triangle.h) or a NumberFormat name
// (datapath/number_format.h), computed by the same emulation the golden model's format path
// uses (datapath/kd_traversal_format.h, datapath/intersect_triangle_format.h).
//
// The traversal in a format follows the precision study (DatapathFormats::both): conservative
// (outward-rounded) intervals, with the slack the triangle test's format needs
// (traversalSlackFor of the intersection format; fp32's when the intersection is "float").
// The traversal unit keeps its t values in 32-bit registers (PacketCell, its stack), so a
// traversal format must have values a float holds exactly (floatHoldsFormat): fp32, fp24,
// fp16, bf16, float:eEmM with E <= 8 and M <= 23, fixed:I.F with I + F <= 25.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "datapath/kd_traversal_format.h"
#include "datapath/number_format.h"

namespace rtsim {

/// The configuration name of the chip's own float datapath.
inline const char* const kChipFloatFormat = "float";

/// The accepted values of a format key, for messages and `rtsim config --explain`.
inline const char* const kChipFormatNames =
    "float | fp64 | fp32 | fp24 | fp16 | bf16 | float:eEmM[:rn|rz|ru|rd] | fixed:I.F[:rn|rz|ru|rd]";

/// A format key's value: std::nullopt for "float", else the parsed format. Throws
/// std::invalid_argument (naming the text) for anything else.
inline std::optional<NumberFormat> parseChipFormat(const std::string& name) {
    if (name == kChipFloatFormat) return std::nullopt;
    return parseNumberFormat(name);
}

/// Every value of `f` (subnormals, range ends) is exactly a float.
inline bool floatHoldsFormat(const NumberFormat& f) {
    if (f.kind == NumberFormat::Kind::Fixed) return f.integer_bits + f.fraction_bits <= 25;
    return f.exponent_bits <= 8 && f.mantissa_bits <= 23;
}

/// The check of traversal.format's value: parseChipFormat, and a format a float holds.
/// Throws std::invalid_argument with the reason.
inline void checkChipTraversalFormat(const std::string& name) {
    const std::optional<NumberFormat> f = parseChipFormat(name);
    if (f && !floatHoldsFormat(*f))
        throw std::invalid_argument("the traversal unit holds t values in 32-bit float "
                                    "registers: " + f->name() + " has values a float does not "
                                    "hold (use a float format with E <= 8 and M <= 23, or "
                                    "fixed:I.F with I + F <= 25)");
}

/// The conservative traversal in `format` beside a triangle test in `intersection` (the
/// precision study's rule, DatapathFormats::both when both are the same).
inline TraversalPrecision conservativeTraversal(const NumberFormat& format,
                                                const NumberFormat& intersection) {
    TraversalPrecision p;
    p.format = format;
    p.conservative = true;
    p.slack = traversalSlackFor(intersection);
    return p;
}

/// The chip's traversal datapath for the two configured names: std::nullopt for the float
/// datapath, else conservativeTraversal (an intersection "float" counts as fp32).
inline std::optional<TraversalPrecision> chipTraversalPrecision(
    const std::string& traversal, const std::string& intersection) {
    const std::optional<NumberFormat> t = parseChipFormat(traversal);
    if (!t) return std::nullopt;
    return conservativeTraversal(*t, parseChipFormat(intersection).value_or(NumberFormat::fp32()));
}

}  // namespace rtsim
