// Arithmetic in a NumberFormat: every operation's exact result rounded once to the format
// (emulated in double; the rest of each double operation, from TwoSum or an FMA, makes the
// rounding exact even where rounding to double first would round twice). The reduced-precision
// traversal and triangle tests are written with these operations, so that "fp32 through
// FormatArith" performs exactly the IEEE binary32 operations of the float datapath.
//
// Operands are expected to be values of the format (inputs are converted with round()).
#pragma once

#include <cmath>

#include "datapath/number_format.h"

namespace rtsim {

/// The operations of one format with one default rounding mode; each also comes with an
/// explicit mode for the directed (conservative) rounding of interval ends.
class FormatArith {
public:
    explicit FormatArith(const NumberFormat& format)
        : format_(format), exact_products_(2 * format.significandBits() <= 53) {}

    const NumberFormat& format() const { return format_; }
    /// The default rounding mode (the format's).
    RoundingMode mode() const { return format_.rounding; }

    /// `x` converted to the format.
    double in(double x) const { return format_.round(x); }
    /// `x` converted to the format with `mode`.
    double in(double x, RoundingMode mode) const { return format_.round(x, mode); }

    /// a + b, rounded.
    double add(double a, double b) const { return add(a, b, mode()); }
    double add(double a, double b, RoundingMode m) const {
        const double s = a + b;
        if (format_.isDouble() && m == RoundingMode::NearestEven) return s;
        if (!std::isfinite(s)) return format_.round(s, m);
        // An exact zero of operands of opposite signs is -0 when rounding down, else +0.
        if (s == 0.0 && std::signbit(a) != std::signbit(b))
            return m == RoundingMode::TowardNegative ? -0.0 : 0.0;
        const double bb = s - a;  // TwoSum (Knuth): s + e == a + b exactly
        const double e = (a - (s - bb)) + (b - bb);
        return format_.roundExact(s, e, m);
    }
    /// a - b, rounded.
    double sub(double a, double b) const { return add(a, -b, mode()); }
    double sub(double a, double b, RoundingMode m) const { return add(a, -b, m); }
    /// a * b, rounded.
    double mul(double a, double b) const { return mul(a, b, mode()); }
    double mul(double a, double b, RoundingMode m) const {
        const double p = a * b;
        if (format_.isDouble() && m == RoundingMode::NearestEven) return p;
        // Products of two values of a format of at most 26 significand bits are exact.
        if (exact_products_ || !std::isfinite(p) || p == 0.0) return format_.round(p, m);
        return format_.roundExact(p, std::fma(a, b, -p), m);
    }
    /// a / b, rounded (b == 0 gives ±inf or NaN as in IEEE, then rounded to the format).
    double div(double a, double b) const { return div(a, b, mode()); }
    double div(double a, double b, RoundingMode m) const {
        const double q = a / b;
        if (format_.isDouble() && m == RoundingMode::NearestEven) return q;
        if (!std::isfinite(q) || q == 0.0) return format_.round(q, m);
        // a - q b exactly (q is the correctly rounded quotient); its sign over b's is the
        // sign of the rest a / b - q.
        const double rest = std::fma(-q, b, a);
        return format_.roundExact(q, std::signbit(b) ? -rest : rest, m);
    }

    /// The larger of two values (NaN-free operands; like std::max).
    static double max(double a, double b) { return a < b ? b : a; }
    /// The smaller of two values (NaN-free operands; like std::min).
    static double min(double a, double b) { return b < a ? b : a; }

private:
    NumberFormat format_;
    bool exact_products_;  ///< a * b of two format values is exact in double
};

}  // namespace rtsim
