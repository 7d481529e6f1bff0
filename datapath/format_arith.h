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
    /// `reference`: none of the shortcuts below, every rounding by NumberFormat::roundTie
    /// (the reference the tests compare the shortcuts with, bit for bit).
    explicit FormatArith(const NumberFormat& format, bool reference = false)
        : rounder_(format, reference),
          exact_products_(2 * format.significandBits() <= 53),
          direct_nearest_(!reference && format.kind == NumberFormat::Kind::Float &&
                          format.exponent_bits <= 10 && 2 * format.significandBits() + 2 <= 53),
          fast_intervals_(!reference && exact_products_) {}

    const NumberFormat& format() const { return rounder_.format(); }
    /// The default rounding mode (the format's).
    RoundingMode mode() const { return format().rounding; }
    /// a * b of two format values is exact in double (at most 26 significand bits), and the
    /// interval product may round only its extreme end products (FormatTraversalRay::mul).
    bool fastIntervalProducts() const { return fast_intervals_; }

    /// `x` converted to the format.
    double in(double x) const { return rounder_.round(x, mode()); }
    /// `x` converted to the format with `mode`.
    double in(double x, RoundingMode mode) const { return rounder_.round(x, mode); }

    /// a + b, rounded.
    double add(double a, double b) const { return add(a, b, mode()); }
    double add(double a, double b, RoundingMode m) const {
        const double s = a + b;
        if (m == RoundingMode::NearestEven) {
            if (format().isDouble()) return s;
            // At most 25 significand bits and 10 exponent bits: rounding the double sum again
            // to nearest is the correct rounding of the exact sum (double rounding of +, -, *,
            // / is innocuous when the wider format has at least 2p + 2 bits, Figueroa 1995,
            // and every midpoint of the format is a normal double), signed zeros included.
            if (direct_nearest_) return rounder_.round(s, m);
        }
        if (!std::isfinite(s)) return rounder_.round(s, m);
        // An exact zero of operands of opposite signs is -0 when rounding down, else +0.
        if (s == 0.0 && std::signbit(a) != std::signbit(b))
            return m == RoundingMode::TowardNegative ? -0.0 : 0.0;
        const double bb = s - a;  // TwoSum (Knuth): s + e == a + b exactly
        const double e = (a - (s - bb)) + (b - bb);
        return rounder_.roundExact(s, e, m);
    }
    /// a - b, rounded.
    double sub(double a, double b) const { return add(a, -b, mode()); }
    double sub(double a, double b, RoundingMode m) const { return add(a, -b, m); }
    /// a * b, rounded.
    double mul(double a, double b) const { return mul(a, b, mode()); }
    double mul(double a, double b, RoundingMode m) const {
        const double p = a * b;
        if (format().isDouble() && m == RoundingMode::NearestEven) return p;
        // Products of two values of a format of at most 26 significand bits are exact.
        if (exact_products_ || !std::isfinite(p) || p == 0.0) return rounder_.round(p, m);
        return rounder_.roundExact(p, std::fma(a, b, -p), m);
    }
    /// a / b, rounded (b == 0 gives ±inf or NaN as in IEEE, then rounded to the format).
    double div(double a, double b) const { return div(a, b, mode()); }
    double div(double a, double b, RoundingMode m) const {
        const double q = a / b;
        if (m == RoundingMode::NearestEven) {
            if (format().isDouble()) return q;
            if (direct_nearest_) return rounder_.round(q, m);  // innocuous, as for add
        }
        if (!std::isfinite(q) || q == 0.0) return rounder_.round(q, m);
        // a - q b exactly (q is the correctly rounded quotient); its sign over b's is the
        // sign of the rest a / b - q.
        const double rest = std::fma(-q, b, a);
        return rounder_.roundExact(q, std::signbit(b) ? -rest : rest, m);
    }

    /// The larger of two values (NaN-free operands; like std::max).
    static double max(double a, double b) { return a < b ? b : a; }
    /// The smaller of two values (NaN-free operands; like std::min).
    static double min(double a, double b) { return b < a ? b : a; }

private:
    FormatRounder rounder_;
    bool exact_products_;  ///< a * b of two format values is exact in double
    bool direct_nearest_;  ///< round to nearest may round the double result again
    bool fast_intervals_;  ///< see fastIntervalProducts()
};

}  // namespace rtsim
