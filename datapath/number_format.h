// Number formats of the reduced-precision datapaths: a description of a binary floating-point
// or fixed-point format, its name, and the exact rounding of a double to it.
//
// Formats (names as parsed and printed by parseNumberFormat / NumberFormat::name):
//
//   name             sign-exponent-mantissa / bits   notes
//   fp64             1-11-52                          the exact reference; rounding is identity
//   fp32             1-8-23                           IEEE binary32: round() equals (float) on RN
//   fp24             1-8-15                           AMD/ATI-style 24-bit float
//   fp16             1-5-10                           IEEE binary16
//   bf16             1-8-7                            bfloat16
//   float:eEmM       1-E-M (2 <= E <= 11, 1 <= M <= 52)
//   fixed:I.F        two's complement, I integer bits (sign included), F fraction bits,
//                    I + F <= 53; range [-2^(I-1), 2^(I-1) - 2^-F]
//
// Every name may end in a rounding mode: ":rn" (to nearest, ties to even; the default and
// never printed), ":rz" (toward zero), ":ru" (toward +inf), ":rd" (toward -inf), e.g.
// "fp16:rz", "float:e6m9:rd", "fixed:16.16:rz".
//
// Rounding follows IEEE 754 for the float formats: gradual underflow to the format's
// subnormals, signed zeros kept, overflow to ±inf when the mode rounds away from zero past the
// largest finite value (RN, and RU/RD on their side) and to ±max otherwise. Fixed point has no
// infinities: overflow (and ±inf) saturate to the range ends, -0 becomes +0. NaN is kept as NaN
// in every format (fixed point included, so that emulation shows where a NaN arose).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

namespace rtsim {

/// IEEE 754 rounding directions.
enum class RoundingMode : uint8_t {
    NearestEven = 0,     ///< to nearest, ties to even ("rn")
    TowardZero = 1,      ///< truncation ("rz")
    TowardPositive = 2,  ///< up, toward +inf ("ru")
    TowardNegative = 3,  ///< down, toward -inf ("rd")
};

/// The short name of a rounding mode: "rn", "rz", "ru", "rd".
const char* roundingModeName(RoundingMode mode);

/// A number format of the traversal and intersection datapaths.
struct NumberFormat {
    /// Binary floating point or two's complement fixed point.
    enum class Kind : uint8_t { Float, Fixed };

    Kind kind = Kind::Float;
    int exponent_bits = 8;   ///< Float: width of the biased exponent
    int mantissa_bits = 23;  ///< Float: stored fraction bits (the significand has one more)
    int integer_bits = 0;    ///< Fixed: integer bits, the sign bit included
    int fraction_bits = 0;   ///< Fixed: fraction bits
    RoundingMode rounding = RoundingMode::NearestEven;  ///< mode of round(x)

    /// IEEE binary64, the exact reference of the emulation.
    static NumberFormat fp64() { return floating(11, 52); }
    /// IEEE binary32, the chip's default.
    static NumberFormat fp32() { return floating(8, 23); }
    /// 1-8-15.
    static NumberFormat fp24() { return floating(8, 15); }
    /// IEEE binary16, 1-5-10.
    static NumberFormat fp16() { return floating(5, 10); }
    /// bfloat16, 1-8-7.
    static NumberFormat bf16() { return floating(8, 7); }
    /// A float with `exponent` exponent bits and `mantissa` stored fraction bits.
    static NumberFormat floating(int exponent, int mantissa,
                                 RoundingMode mode = RoundingMode::NearestEven);
    /// Fixed point with `integer` bits (sign included) and `fraction` fraction bits.
    static NumberFormat fixed(int integer, int fraction,
                              RoundingMode mode = RoundingMode::NearestEven);

    /// This format with rounding mode `mode`.
    NumberFormat withRounding(RoundingMode mode) const;

    /// The canonical name ("fp16", "float:e6m9:rz", "fixed:16.16"); parseNumberFormat(name())
    /// gives this format back.
    std::string name() const;

    /// True for fp64 (any rounding mode): every double is representable, round() is identity.
    bool isDouble() const {
        return kind == Kind::Float && exponent_bits == 11 && mantissa_bits == 52;
    }
    /// Bits of the significand (float: mantissa + 1 hidden bit; fixed: all bits).
    int significandBits() const;
    /// Total width in bits (float: 1 + exponent + mantissa; fixed: integer + fraction).
    int widthBits() const;
    /// Largest finite value.
    double maxFinite() const;
    /// Unit roundoff of round-to-nearest: relative (2^-(mantissa+1)) for floats, absolute
    /// (2^-(fraction+1)) for fixed point.
    double unitRoundoff() const;

    /// `x` rounded to the format with its own rounding mode.
    double round(double x) const { return round(x, rounding); }
    /// `x` rounded to the format with `mode` (directed modes give conservative bounds).
    double round(double x, RoundingMode mode) const;
    /// Largest format value <= x (fixed: saturated at the range ends).
    double roundDown(double x) const { return round(x, RoundingMode::TowardNegative); }
    /// Smallest format value >= x (fixed: saturated at the range ends).
    double roundUp(double x) const { return round(x, RoundingMode::TowardPositive); }
    /// True if `x` is a value of the format (NaN and the infinities of floats included).
    bool representable(double x) const;
    /// The exact real s + e rounded with `mode`, where s = RN_double(s + e) is a double and
    /// e the (signed) rest, e.g. from TwoSum or an FMA: the correct rounding of the exact
    /// result of an operation, even where rounding first to double then to the format would
    /// round twice. Only the sign of e matters.
    double roundExact(double s, double e, RoundingMode mode) const;

    /// round(x, mode), also saying (in `tie`, if not null) whether x lay exactly halfway
    /// between two neighbours of the format.
    double roundTie(double x, RoundingMode mode, bool* tie) const;

    bool operator==(const NumberFormat& o) const;
    bool operator!=(const NumberFormat& o) const { return !(*this == o); }
};

namespace detail {

/// NumberFormat::roundExact's algorithm over a rounding `round(x, mode, tie)` of the format
/// (NumberFormat::roundTie, or FormatRounder::round which equals it).
template <class Round>
double roundExactWith(const Round& round, double s, double e, RoundingMode mode) {
    if (e == 0.0 || !std::isfinite(s)) return round(s, mode, nullptr);
    const bool up = e > 0.0;  // the exact value lies above s
    if (mode == RoundingMode::NearestEven) {
        // Double rounding can only go wrong when s is exactly halfway between two neighbours
        // of the format (every midpoint is a double): the rest then decides.
        bool tie = false;
        const double n = round(s, mode, &tie);
        if (!tie) return n;
        return round(s, up ? RoundingMode::TowardPositive : RoundingMode::TowardNegative,
                     nullptr);
    }
    const double r = round(s, mode, nullptr);
    if (r != s) return r;  // s is not in the format: s + e rounds the same way
    // s is in the format; the exact value lies just beside it.
    const bool toward_exact_side =
        mode == RoundingMode::TowardPositive  ? up
        : mode == RoundingMode::TowardNegative ? !up
                                               : (s > 0.0) != up;  // toward zero
    if (!toward_exact_side) return s;  // the exact value is on the side rounded back to s
    // The neighbour of s on the exact value's side.
    const double beside = std::nextafter(s, up ? HUGE_VAL : -HUGE_VAL);
    return round(beside, up ? RoundingMode::TowardPositive : RoundingMode::TowardNegative,
                 nullptr);
}

}  // namespace detail

/// A NumberFormat's rounding with the format's parameters decoded once: the hot path of the
/// emulation (FormatArith holds one). It equals NumberFormat::roundTie and roundExact bit for
/// bit (tests/number_format_test.cpp compares them on random values of every kind): inside
/// a float format's normal range the rounding is integer arithmetic on the bits of the double
/// (drop the low 52 - M bits, add one unit in the last place where the mode rounds away);
/// everything else (zeros, subnormals of the format, values beyond its range, NaN and the
/// infinities, fixed point, fp64) takes NumberFormat::roundTie itself.
class FormatRounder {
public:
    /// `reference`: always take NumberFormat::roundTie (the reference of the tests).
    explicit FormatRounder(const NumberFormat& format, bool reference = false);

    const NumberFormat& format() const { return format_; }

    /// NumberFormat::roundTie(x, mode, tie).
    double round(double x, RoundingMode mode, bool* tie = nullptr) const {
        uint64_t bits;
        std::memcpy(&bits, &x, 8);
        const uint64_t mag = bits & ~kSignBit;
        // The biased double exponent within [emin, emax] of the format (unsigned wrap-around
        // makes it one comparison; never true for fixed point, fp64 and the reference).
        if (uint32_t(mag >> 52) - lo_biased_ > span_) return format_.roundTie(x, mode, tie);
        const uint64_t low = mag & low_mask_;
        uint64_t r = mag - low;  // truncated toward zero
        const bool negative = (bits >> 63) != 0;
        bool away = false;
        switch (mode) {
            case RoundingMode::NearestEven:
                away = low > half_ || (low == half_ && (r & unit_) != 0);
                break;
            case RoundingMode::TowardZero: break;
            case RoundingMode::TowardPositive: away = low != 0 && !negative; break;
            case RoundingMode::TowardNegative: away = low != 0 && negative; break;
        }
        if (tie) *tie = low == half_;
        if (away) r += unit_;  // a carry into the exponent is the next binade, as it should
        if (r > max_bits_) {   // rounded up past the largest finite value
            const bool to_inf = mode == RoundingMode::NearestEven ||
                                mode == (negative ? RoundingMode::TowardNegative
                                                  : RoundingMode::TowardPositive);
            r = to_inf ? kInfBits : max_bits_;
        }
        bits = (bits & kSignBit) | r;
        double out;
        std::memcpy(&out, &bits, 8);
        return out;
    }
    /// NumberFormat::roundExact(s, e, mode).
    double roundExact(double s, double e, RoundingMode mode) const;

private:
    static constexpr uint64_t kSignBit = uint64_t(1) << 63;
    static constexpr uint64_t kInfBits = uint64_t(0x7ff) << 52;

    NumberFormat format_;
    uint32_t lo_biased_ = 0x800;  ///< biased double exponent of 2^emin (0x800: no fast path)
    uint32_t span_ = 0;           ///< emax - emin
    uint64_t low_mask_ = 0;       ///< the 52 - M dropped bits
    uint64_t half_ = 0;           ///< half a unit in the last place
    uint64_t unit_ = 0;           ///< one unit in the last place
    uint64_t max_bits_ = 0;       ///< bits of the largest finite value
};

inline double FormatRounder::roundExact(double s, double e, RoundingMode mode) const {
    return detail::roundExactWith(
        [this](double x, RoundingMode m, bool* tie) { return round(x, m, tie); }, s, e, mode);
}

/// Parse a format name (see the table above). Throws std::invalid_argument naming the text
/// and what was expected.
NumberFormat parseNumberFormat(const std::string& text);

}  // namespace rtsim
