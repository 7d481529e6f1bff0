#include "datapath/number_format.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace rtsim {
namespace {

/// `y` rounded to an integer with `mode` (|y| < 2^53, so every step is exact). `tie` (if
/// not null) is set when y lies exactly halfway between two integers.
double roundToInteger(double y, RoundingMode mode, bool* tie) {
    // floor by conversion to a 64-bit integer (one instruction, where std::floor is a call
    // on x86-64 without SSE4.1); exact since |y| < 2^53.
    const double t = double(int64_t(y));  // truncation
    const double f = t > y ? t - 1.0 : t;
    const double d = y - f;
    if (tie) *tie = d == 0.5;
    switch (mode) {
        case RoundingMode::TowardZero: return t == 0.0 ? std::copysign(0.0, y) : t;
        case RoundingMode::TowardPositive: return d == 0.0 ? f : f + 1.0;
        case RoundingMode::TowardNegative: return f;
        case RoundingMode::NearestEven: break;
    }
    if (d > 0.5 || (d == 0.5 && (int64_t(f) & 1) != 0)) return f + 1.0;
    return f;
}

/// 2^k, exactly; by the bit pattern where k is a normal exponent, else ldexp.
double pow2(int k) {
    if (k < -1022 || k > 1023) return std::ldexp(1.0, k);
    const uint64_t bits = uint64_t(k + 1023) << 52;
    double d;
    std::memcpy(&d, &bits, 8);
    return d;
}

/// The unbiased binary exponent of a finite non-zero x (floor(log2 |x|)).
int binaryExponent(double x) {
    uint64_t bits;
    std::memcpy(&bits, &x, 8);
    const int biased = int((bits >> 52) & 0x7ff);
    return biased == 0 ? std::ilogb(x) : biased - 1023;  // a subnormal double: the slow way
}

/// Does `mode` round a value of sign `negative` away from zero?
bool roundsAwayFromZero(RoundingMode mode, bool negative) {
    return mode == (negative ? RoundingMode::TowardNegative : RoundingMode::TowardPositive);
}

[[noreturn]] void badFormat(const std::string& text, const std::string& why) {
    throw std::invalid_argument("number format '" + text + "': " + why +
                                " (expected fp64, fp32, fp24, fp16, bf16, float:eEmM or "
                                "fixed:I.F, optionally followed by :rn, :rz, :ru or :rd)");
}

/// A non-negative decimal integer filling all of `s`, or -1.
int parseCount(const std::string& s) {
    if (s.empty() || s.size() > 3) return -1;
    for (char c : s)
        if (c < '0' || c > '9') return -1;
    return std::atoi(s.c_str());
}

}  // namespace

const char* roundingModeName(RoundingMode mode) {
    switch (mode) {
        case RoundingMode::NearestEven: return "rn";
        case RoundingMode::TowardZero: return "rz";
        case RoundingMode::TowardPositive: return "ru";
        case RoundingMode::TowardNegative: return "rd";
    }
    return "?";
}

NumberFormat NumberFormat::floating(int exponent, int mantissa, RoundingMode mode) {
    if (exponent < 2 || exponent > 11 || mantissa < 1 || mantissa > 52)
        throw std::invalid_argument("float format: exponent bits must be 2..11 and mantissa "
                                    "bits 1..52, got e" + std::to_string(exponent) + "m" +
                                    std::to_string(mantissa));
    NumberFormat f;
    f.kind = Kind::Float;
    f.exponent_bits = exponent;
    f.mantissa_bits = mantissa;
    f.rounding = mode;
    return f;
}

NumberFormat NumberFormat::fixed(int integer, int fraction, RoundingMode mode) {
    if (integer < 1 || fraction < 0 || integer + fraction > 53)
        throw std::invalid_argument("fixed format: need integer bits >= 1, fraction bits >= 0 "
                                    "and at most 53 bits in all, got " + std::to_string(integer) +
                                    "." + std::to_string(fraction));
    NumberFormat f;
    f.kind = Kind::Fixed;
    f.exponent_bits = 0;
    f.mantissa_bits = 0;
    f.integer_bits = integer;
    f.fraction_bits = fraction;
    f.rounding = mode;
    return f;
}

NumberFormat NumberFormat::withRounding(RoundingMode mode) const {
    NumberFormat f = *this;
    f.rounding = mode;
    return f;
}

std::string NumberFormat::name() const {
    std::string base;
    if (kind == Kind::Fixed) {
        base = "fixed:" + std::to_string(integer_bits) + "." + std::to_string(fraction_bits);
    } else {
        struct Alias { const char* name; int e, m; };
        static const Alias kAliases[] = {
            {"fp64", 11, 52}, {"fp32", 8, 23}, {"fp24", 8, 15}, {"fp16", 5, 10}, {"bf16", 8, 7}};
        for (const Alias& a : kAliases)
            if (a.e == exponent_bits && a.m == mantissa_bits) base = a.name;
        if (base.empty())
            base = "float:e" + std::to_string(exponent_bits) + "m" + std::to_string(mantissa_bits);
    }
    if (rounding != RoundingMode::NearestEven)
        base += std::string(":") + roundingModeName(rounding);
    return base;
}

int NumberFormat::significandBits() const {
    return kind == Kind::Fixed ? integer_bits + fraction_bits : mantissa_bits + 1;
}

int NumberFormat::widthBits() const {
    return kind == Kind::Fixed ? integer_bits + fraction_bits : 1 + exponent_bits + mantissa_bits;
}

double NumberFormat::maxFinite() const {
    if (kind == Kind::Fixed) return pow2(integer_bits - 1) - pow2(-fraction_bits);
    const int emax = (1 << (exponent_bits - 1)) - 1;
    return (2.0 - pow2(-mantissa_bits)) * pow2(emax);
}

double NumberFormat::unitRoundoff() const {
    return kind == Kind::Fixed ? std::ldexp(1.0, -fraction_bits - 1)
                               : std::ldexp(1.0, -mantissa_bits - 1);
}

double NumberFormat::round(double x, RoundingMode mode) const { return roundTie(x, mode, nullptr); }

double NumberFormat::roundTie(double x, RoundingMode mode, bool* tie) const {
    if (tie) *tie = false;
    if (std::isnan(x)) return x;
    if (kind == Kind::Fixed) {
        const double max = maxFinite(), min = -pow2(integer_bits - 1);
        if (x >= max) return max;  // +inf included
        if (x <= min) return min;
        const double r =
            roundToInteger(x * pow2(fraction_bits), mode, tie) * pow2(-fraction_bits);
        return std::min(max, std::max(min, r)) + 0.0;  // + 0.0: no -0 in fixed point
    }
    if (isDouble() || x == 0.0 || std::isinf(x)) return x;
    const bool negative = std::signbit(x);
    const int emin = 2 - (1 << (exponent_bits - 1));
    const int exp = std::max(binaryExponent(x), emin);  // quantum 2^(exp - mantissa)
    const int shift = mantissa_bits - exp;
    // Scaling by powers of two is exact here: x * 2^shift has about mantissa + 1 bits
    // before the point, and the result is a value of the format (a double).
    const double y = shift >= -1022 && shift <= 1023 ? x * pow2(shift) : std::ldexp(x, shift);
    const double n = roundToInteger(y, mode, tie);
    const double r = -shift >= -1022 && -shift <= 1023 ? n * pow2(-shift) : std::ldexp(n, -shift);
    const int emax = (1 << (exponent_bits - 1)) - 1;
    if (exp >= emax && std::fabs(r) > maxFinite()) {
        const bool to_inf = mode == RoundingMode::NearestEven || roundsAwayFromZero(mode, negative);
        return std::copysign(to_inf ? HUGE_VAL : maxFinite(), x);
    }
    return std::copysign(r, x);  // keeps the sign of a zero result
}

bool NumberFormat::representable(double x) const {
    if (std::isnan(x)) return true;
    if (kind == Kind::Fixed && std::isinf(x)) return false;
    return round(x, RoundingMode::TowardZero) == x;
}

double NumberFormat::roundExact(double s, double e, RoundingMode mode) const {
    return detail::roundExactWith(
        [this](double x, RoundingMode m, bool* tie) { return roundTie(x, m, tie); }, s, e, mode);
}

FormatRounder::FormatRounder(const NumberFormat& format, bool reference) : format_(format) {
    // M = 52 (fp64 and its narrower-exponent kin) rounds only outside the normal range.
    if (reference || format.kind != NumberFormat::Kind::Float || format.mantissa_bits == 52)
        return;
    const int emax = (1 << (format.exponent_bits - 1)) - 1, emin = 1 - emax;
    const int drop = 52 - format.mantissa_bits;  // 1..51: M >= 1 keeps a mantissa bit
    lo_biased_ = uint32_t(emin + 1023);
    span_ = uint32_t(emax - emin);
    unit_ = uint64_t(1) << drop;
    low_mask_ = unit_ - 1;
    half_ = unit_ >> 1;
    const double max = format.maxFinite();
    std::memcpy(&max_bits_, &max, 8);
}

bool NumberFormat::operator==(const NumberFormat& o) const {
    return kind == o.kind && exponent_bits == o.exponent_bits &&
           mantissa_bits == o.mantissa_bits && integer_bits == o.integer_bits &&
           fraction_bits == o.fraction_bits && rounding == o.rounding;
}

NumberFormat parseNumberFormat(const std::string& text) {
    std::string body = text;
    RoundingMode mode = RoundingMode::NearestEven;
    const size_t colon = text.rfind(':');
    if (colon != std::string::npos && text.size() - colon == 3) {
        const std::string suffix = text.substr(colon + 1);
        const char* const names[] = {"rn", "rz", "ru", "rd"};
        for (int m = 0; m < 4; ++m)
            if (suffix == names[m]) {
                mode = RoundingMode(m);
                body = text.substr(0, colon);
            }
    }
    if (body == "fp64") return NumberFormat::fp64().withRounding(mode);
    if (body == "fp32") return NumberFormat::fp32().withRounding(mode);
    if (body == "fp24") return NumberFormat::fp24().withRounding(mode);
    if (body == "fp16") return NumberFormat::fp16().withRounding(mode);
    if (body == "bf16") return NumberFormat::bf16().withRounding(mode);
    try {
        if (body.rfind("float:e", 0) == 0) {
            const std::string spec = body.substr(7);
            const size_t m = spec.find('m');
            if (m == std::string::npos) badFormat(text, "missing 'm' in float:eEmM");
            const int e = parseCount(spec.substr(0, m)), mb = parseCount(spec.substr(m + 1));
            if (e < 0 || mb < 0) badFormat(text, "E and M must be decimal bit counts");
            return NumberFormat::floating(e, mb, mode);
        }
        if (body.rfind("fixed:", 0) == 0) {
            const std::string spec = body.substr(6);
            const size_t dot = spec.find('.');
            if (dot == std::string::npos) badFormat(text, "missing '.' in fixed:I.F");
            const int i = parseCount(spec.substr(0, dot)), f = parseCount(spec.substr(dot + 1));
            if (i < 0 || f < 0) badFormat(text, "I and F must be decimal bit counts");
            return NumberFormat::fixed(i, f, mode);
        }
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        if (what.rfind("number format", 0) == 0) throw;
        badFormat(text, what);
    }
    badFormat(text, "unknown format");
}

}  // namespace rtsim
