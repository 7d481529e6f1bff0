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

#include <cstdint>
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

/// Parse a format name (see the table above). Throws std::invalid_argument naming the text
/// and what was expected.
NumberFormat parseNumberFormat(const std::string& text);

}  // namespace rtsim
