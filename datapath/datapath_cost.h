// A first-order area model of the traversal and intersection datapaths in a NumberFormat,
// relative to the chip's fp32 datapath.
//
// Model: an array multiplier's area grows with the square of its significand width p
// (mantissa + 1 for floats, all bits for fixed point); an adder's (with its alignment and
// normalisation shifters) linearly with the word width w; a reciprocal is counted as two
// multipliers (one Newton-Raphson step on a table seed). The datapath's area is the sum over
// the operations of one traversal step or one triangle test, each a unit of its own (fully
// pipelined, one result per cycle); registers, muxes and control are left out. Conservative
// traversal rounds every interval end the other way too: it needs both ends of each plane
// distance, twice the multipliers and adders of the exact-rounding step. The operation counts
// are those of the emulated functions (datapath/kd_traversal_format.h,
// datapath/triangle_test_format.h). The figures are for comparing formats with each other, not
// gate counts.
#pragma once

#include "datapath/number_format.h"
#include "datapath/triangle_test.h"

namespace rtsim {

/// Arithmetic units of one datapath operation (a traversal step or a triangle test).
struct DatapathOps {
    int multipliers = 0;
    int adders = 0;       ///< adders and subtractors (comparisons are not counted)
    int reciprocals = 0;
};

/// A traversal step: (split - org) * inv_dir and the two margins.
inline constexpr DatapathOps kTraversalStepOps{1, 3, 0};

/// One triangle test, by kind.
inline constexpr DatapathOps triangleTestOps(TriangleTestKind k) {
    return k == TriangleTestKind::Watertight       ? DatapathOps{21, 22, 1}
           : k == TriangleTestKind::MollerTrumbore ? DatapathOps{27, 24, 1}
                                                   : DatapathOps{20, 18, 1};
}

/// Area of `ops` in `f`, in units of a 1-bit adder (see the model above).
inline double datapathArea(const DatapathOps& ops, const NumberFormat& f) {
    const double p = f.significandBits(), w = f.widthBits();
    return (ops.multipliers + 2.0 * ops.reciprocals) * p * p + ops.adders * w;
}

/// Area of `ops` in `f` relative to fp32; `conservative` doubles the units (both interval ends).
inline double relativeDatapathArea(const DatapathOps& ops, const NumberFormat& f,
                                   bool conservative = false) {
    return (conservative ? 2.0 : 1.0) * datapathArea(ops, f) /
           datapathArea(ops, NumberFormat::fp32());
}

}  // namespace rtsim
