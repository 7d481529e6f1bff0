// NumberFormat and FormatArith: names, hand-checked bit patterns of fp16 / bf16 / fixed point,
// exhaustive fp16 round trips, and fp32 / fp16 rounding and arithmetic against the hardware's
// (float ops under fesetround, and the compiler's _Float16 conversion) on random values; the
// fast paths (FormatRounder, FormatArith's shortcuts, the interval product of conservative
// traversal) against the reference algorithm bit for bit.
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "datapath/format_arith.h"
#include "datapath/kd_traversal_format.h"
#include "datapath/number_format.h"

namespace rtsim {
namespace {

/// The value of an IEEE binary16 bit pattern, decoded by hand.
double decodeFp16(uint16_t bits) {
    const int sign = bits >> 15, exp = (bits >> 10) & 31, frac = bits & 1023;
    double v;
    if (exp == 31) v = frac ? std::numeric_limits<double>::quiet_NaN() : HUGE_VAL;
    else if (exp == 0) v = std::ldexp(double(frac), -24);
    else v = std::ldexp(double(1024 + frac), exp - 25);
    return sign ? -v : v;
}

/// The value of a bfloat16 bit pattern (the top half of a binary32).
double decodeBf16(uint16_t bits) {
    const uint32_t w = uint32_t(bits) << 16;
    float f;
    std::memcpy(&f, &w, 4);
    return f;
}

TEST(NumberFormat, NamesRoundTrip) {
    for (const char* name :
         {"fp64", "fp32", "fp24", "fp16", "bf16", "float:e6m9", "float:e6m9:rz", "fp16:rd",
          "fp32:ru", "fixed:16.16", "fixed:8.24:rz", "float:e11m30"}) {
        SCOPED_TRACE(name);
        EXPECT_EQ(parseNumberFormat(name).name(), name);
        EXPECT_EQ(parseNumberFormat(parseNumberFormat(name).name()), parseNumberFormat(name));
    }
    EXPECT_EQ(parseNumberFormat("float:e5m10"), NumberFormat::fp16());
    EXPECT_EQ(parseNumberFormat("fp16:rn").name(), "fp16");
    EXPECT_EQ(NumberFormat::fp24().widthBits(), 24);
    EXPECT_EQ(NumberFormat::bf16().significandBits(), 8);
    EXPECT_EQ(NumberFormat::fixed(16, 16).widthBits(), 32);
    for (const char* bad : {"", "fp8", "float:e1m3", "float:e12m3", "float:e5", "float:e5m0",
                            "float:eXm3", "fixed:16", "fixed:40.20", "fixed:0.8", "fp16:rq"}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(parseNumberFormat(bad), std::invalid_argument);
    }
    try {
        parseNumberFormat("float:e5");
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'float:e5'"), std::string::npos) << e.what();
    }
}

TEST(NumberFormat, Fp16HandCheckedValues) {
    const NumberFormat h = NumberFormat::fp16();
    EXPECT_EQ(h.round(1.0 / 3.0), decodeFp16(0x3555));  // 0.333251953125
    EXPECT_EQ(h.round(0.1), decodeFp16(0x2E66));
    EXPECT_EQ(h.round(65504.0), 65504.0);
    EXPECT_EQ(h.maxFinite(), decodeFp16(0x7BFF));
    EXPECT_EQ(h.round(65519.0), 65504.0);
    EXPECT_EQ(h.round(65520.0), HUGE_VAL);  // the midpoint to 2^16 rounds to even: overflow
    EXPECT_EQ(h.round(65520.0, RoundingMode::TowardZero), 65504.0);
    EXPECT_EQ(h.round(1e6, RoundingMode::TowardNegative), 65504.0);
    EXPECT_EQ(h.round(-1e6, RoundingMode::TowardNegative), -HUGE_VAL);
    EXPECT_EQ(h.round(-1e6, RoundingMode::TowardPositive), -65504.0);
    // Subnormals: the smallest is 2^-24; half of it ties to even (zero), keeping the sign.
    EXPECT_EQ(h.round(std::ldexp(1.0, -24)), decodeFp16(0x0001));
    EXPECT_EQ(h.round(std::ldexp(1.0, -25)), 0.0);
    EXPECT_TRUE(std::signbit(h.round(-std::ldexp(1.0, -25))));
    EXPECT_EQ(h.round(std::ldexp(1.0, -25) * 1.0001), std::ldexp(1.0, -24));
    EXPECT_EQ(h.round(std::ldexp(3.0, -25)), std::ldexp(2.0, -24));  // tie to even
    EXPECT_EQ(h.round(std::ldexp(1.0, -30), RoundingMode::TowardPositive), std::ldexp(1.0, -24));
    // Ties to even in the normal range.
    EXPECT_EQ(h.round(1.0 + std::ldexp(1.0, -11)), 1.0);
    EXPECT_EQ(h.round(1.0 + std::ldexp(3.0, -11)), 1.0 + std::ldexp(1.0, -9));
    EXPECT_EQ(h.round(1.0 + std::ldexp(1.0, -11), RoundingMode::TowardPositive),
              1.0 + std::ldexp(1.0, -10));
    EXPECT_TRUE(std::isnan(h.round(std::nan(""))));
    EXPECT_EQ(h.round(-HUGE_VAL), -HUGE_VAL);
    EXPECT_TRUE(std::signbit(h.round(-0.0)));
}

TEST(NumberFormat, Bf16HandCheckedValues) {
    const NumberFormat b = NumberFormat::bf16();
    EXPECT_EQ(b.round(1.0 / 3.0), decodeBf16(0x3EAB));  // 0.333984375
    EXPECT_EQ(b.round(3.14159265), decodeBf16(0x4049));
    EXPECT_EQ(b.round(3.14159265, RoundingMode::TowardPositive), decodeBf16(0x404A));
    EXPECT_EQ(b.round(1e38), decodeBf16(0x7E96));
    EXPECT_EQ(b.maxFinite(), decodeBf16(0x7F7F));
    EXPECT_EQ(b.round(std::ldexp(1.0, -133)), decodeBf16(0x0001));  // smallest subnormal
    EXPECT_EQ(b.round(1e39), HUGE_VAL);
    // Every bf16 pattern (finite) is representable and rounds to itself.
    for (uint32_t bits = 0; bits < 0x10000; ++bits) {
        const double v = decodeBf16(uint16_t(bits));
        if (std::isnan(v)) continue;
        ASSERT_EQ(b.round(v), v) << std::hex << bits;
    }
}

TEST(NumberFormat, Fp16ExhaustiveRoundTripsAndMidpoints) {
    const NumberFormat h = NumberFormat::fp16();
    for (uint32_t bits = 0; bits < 0x7C00; ++bits) {  // every finite non-negative value
        const double v = decodeFp16(uint16_t(bits)), next = decodeFp16(uint16_t(bits + 1));
        ASSERT_EQ(h.round(v), v);
        ASSERT_EQ(h.round(-v), -v);
        ASSERT_TRUE(h.representable(v));
        const double mid = 0.5 * (v + next);
        if (!std::isfinite(next)) continue;
        ASSERT_FALSE(h.representable(mid));
        ASSERT_EQ(h.round(mid), (bits & 1) ? next : v) << bits;  // ties to even
        ASSERT_EQ(h.round(std::nextafter(mid, 0.0)), v);
        ASSERT_EQ(h.round(std::nextafter(mid, HUGE_VAL)), next);
        ASSERT_EQ(h.round(mid, RoundingMode::TowardNegative), v);
        ASSERT_EQ(h.round(mid, RoundingMode::TowardPositive), next);
        ASSERT_EQ(h.round(-mid, RoundingMode::TowardZero), -v);
#ifdef __FLT16_MAX__
        ASSERT_EQ(double(_Float16(mid)), h.round(mid));
#endif
    }
}

TEST(NumberFormat, FixedPointRoundingAndSaturation) {
    const NumberFormat f = NumberFormat::fixed(16, 16);
    EXPECT_EQ(f.name(), "fixed:16.16");
    EXPECT_EQ(f.round(1.0 / 3.0), 21845.0 / 65536.0);
    EXPECT_EQ(f.round(1.0 / 3.0, RoundingMode::TowardPositive), 21846.0 / 65536.0);
    EXPECT_EQ(f.round(-1.0 / 3.0, RoundingMode::TowardZero), -21845.0 / 65536.0);
    EXPECT_EQ(f.round(-1.0 / 3.0, RoundingMode::TowardNegative), -21846.0 / 65536.0);
    EXPECT_EQ(f.round(1.5 / 65536.0), 2.0 / 65536.0);  // tie to even
    EXPECT_EQ(f.round(2.5 / 65536.0), 2.0 / 65536.0);
    EXPECT_EQ(f.maxFinite(), 32768.0 - 1.0 / 65536.0);
    EXPECT_EQ(f.round(1e9), f.maxFinite());
    EXPECT_EQ(f.round(HUGE_VAL), f.maxFinite());
    EXPECT_EQ(f.round(-1e9), -32768.0);
    EXPECT_EQ(f.round(-HUGE_VAL), -32768.0);
    EXPECT_FALSE(std::signbit(f.round(-0.0)));
    EXPECT_FALSE(std::signbit(f.round(-1e-9)));
    EXPECT_TRUE(std::isnan(f.round(std::nan(""))));
    EXPECT_FALSE(f.representable(HUGE_VAL));
}

/// Random doubles over the whole binary32 range and beyond (subnormals, overflow), with
/// values exactly representable in float mixed in.
double randomWideDouble(std::mt19937_64& rng) {
    std::uniform_int_distribution<int> e(-160, 140);
    std::uniform_real_distribution<double> m(1.0, 2.0);
    double x = std::ldexp(m(rng), e(rng));
    if (rng() % 8 == 0) x = double(float(x));
    return (rng() & 1) ? -x : x;
}

/// The binary32 result of `op` under the host's rounding mode `mode`.
template <class Op>
float hostRounded(int mode, Op op) {
    const int saved = std::fegetround();
    std::fesetround(mode);
    const float r = op();
    std::fesetround(saved);
    return r;
}

constexpr struct {
    RoundingMode ours;
    int host;
} kModes[] = {{RoundingMode::NearestEven, FE_TONEAREST},
              {RoundingMode::TowardZero, FE_TOWARDZERO},
              {RoundingMode::TowardPositive, FE_UPWARD},
              {RoundingMode::TowardNegative, FE_DOWNWARD}};

TEST(NumberFormat, Fp32EqualsFloatConversionOnRandomDoubles) {
    const NumberFormat f = NumberFormat::fp32();
    std::mt19937_64 rng(1);
    for (int i = 0; i < 200000; ++i) {
        volatile double x = randomWideDouble(rng);
        for (const auto& m : kModes) {
            const float want = hostRounded(m.host, [&] { return float(x); });
            const double got = f.round(x, m.ours);
            ASSERT_EQ(double(want), got) << std::hexfloat << double(x) << " mode "
                                         << roundingModeName(m.ours);
            ASSERT_EQ(std::signbit(want), std::signbit(got));
        }
    }
}

TEST(FormatArith, Fp32OperationsEqualFloatOperationsInEveryMode) {
    const FormatArith a(NumberFormat::fp32());
    std::mt19937_64 rng(2);
    for (int i = 0; i < 100000; ++i) {
        // Operands of close and of far exponents, to exercise double rounding in the sums.
        volatile float x = float(randomWideDouble(rng));
        volatile float y = (i % 3 == 0) ? float(double(x) * (1.0 + std::ldexp(1.0, -30)))
                                        : float(randomWideDouble(rng));
        for (const auto& m : kModes) {
            SCOPED_TRACE(roundingModeName(m.ours));
            // Equal values with equal signs, or both NaN.
            auto expectSame = [](double got, float want, const char* op) {
                if (std::isnan(want)) {
                    EXPECT_TRUE(std::isnan(got)) << op;
                } else {
                    EXPECT_EQ(got, double(want)) << op;
                    EXPECT_EQ(std::signbit(got), std::signbit(want)) << op;
                }
            };
            expectSame(a.add(x, y, m.ours), hostRounded(m.host, [&] { return x + y; }), "+");
            expectSame(a.sub(x, y, m.ours), hostRounded(m.host, [&] { return x - y; }), "-");
            expectSame(a.mul(x, y, m.ours), hostRounded(m.host, [&] { return x * y; }), "*");
            expectSame(a.div(x, y, m.ours), hostRounded(m.host, [&] { return x / y; }), "/");
            if (HasFailure()) return;
        }
    }
}

TEST(FormatArith, DirectedRoundingBracketsTheExactResult) {
    // fp64 and a wide custom float, where rounding to double first would round twice: the
    // directed results must bracket the nearest one and differ from it by at most one step.
    for (const NumberFormat& f : {NumberFormat::fp64(), NumberFormat::floating(11, 40),
                                  NumberFormat::fp16(), NumberFormat::fixed(12, 20)}) {
        SCOPED_TRACE(f.name());
        const FormatArith a(f);
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> u(-100.0, 100.0);
        for (int i = 0; i < 20000; ++i) {
            const double x = a.in(u(rng)), y = a.in((i % 2) ? u(rng) * 1e-9 : u(rng));
            const double lo = a.add(x, y, RoundingMode::TowardNegative);
            const double hi = a.add(x, y, RoundingMode::TowardPositive);
            const double rn = a.add(x, y);
            ASSERT_LE(lo, rn);
            ASSERT_GE(hi, rn);
            ASSERT_TRUE(f.representable(lo) && f.representable(hi) && f.representable(rn));
            // The sum is exactly representable iff both directions agree.
            const double s = x + y, e = (x - (s - (s - x))) + (y - (s - x));
            const bool in_range = std::fabs(s) < f.maxFinite();
            if (in_range && (e != 0.0 || !f.representable(s))) {
                ASSERT_LT(lo, hi);
            }
            const double pl = a.mul(x, y, RoundingMode::TowardNegative);
            const double ph = a.mul(x, y, RoundingMode::TowardPositive);
            ASSERT_LE(pl, a.mul(x, y));
            ASSERT_GE(ph, a.mul(x, y));
            const double p = x * y;
            if (std::fabs(p) < f.maxFinite() &&
                (std::fma(x, y, -p) != 0.0 || !f.representable(p))) {
                ASSERT_LT(pl, ph);
            }
        }
    }
}

/// Equal bit patterns, or both NaN.
bool sameBits(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, 8) == 0;
}

/// Formats of every kind the fast paths treat differently: fp32 and narrower floats, tiny and
/// wide exponents, mantissas near the 25-bit limit of the round-to-nearest shortcut and of exact
/// products, M = 52 with a narrow exponent, fp64, fixed point.
std::vector<NumberFormat> shortcutFormats() {
    std::vector<NumberFormat> out;
    for (const char* name : {"fp32", "fp24", "fp16", "bf16", "float:e6m9", "float:e2m1",
                             "float:e3m4", "float:e10m24", "float:e8m25", "float:e11m20",
                             "float:e11m51", "float:e9m52", "fp64", "fixed:16.16",
                             "fixed:12.20", "fixed:1.0", "fixed:8.4"})
        out.push_back(parseNumberFormat(name));
    return out;
}

/// A random value for `f`: near its range ends and subnormals, exact values, midpoints between
/// neighbours (ties), and values far outside.
double randomValueFor(const NumberFormat& f, std::mt19937_64& rng) {
    const int top = f.kind == NumberFormat::Kind::Fixed ? f.integer_bits
                                                        : (1 << (f.exponent_bits - 1));
    const int bottom = f.kind == NumberFormat::Kind::Fixed ? -f.fraction_bits - 4
                                                           : 3 - top - f.mantissa_bits - 4;
    std::uniform_int_distribution<int> e(std::max(bottom, -1070), std::min(top + 2, 1023));
    std::uniform_real_distribution<double> m(1.0, 2.0);
    double x = std::ldexp(m(rng), e(rng));
    switch (rng() % 6) {
        case 0: x = f.round(x); break;  // a value of the format
        case 1: {                       // the midpoint above it (a tie, where finite)
            const double lo = f.roundDown(x), hi = f.roundUp(x);
            if (std::isfinite(lo) && std::isfinite(hi)) x = lo + (hi - lo) / 2;
            break;
        }
        case 2: x = double(float(x)); break;
        case 3: x = std::nextafter(f.round(x), HUGE_VAL); break;
        default: break;
    }
    if (rng() % 64 == 0) x = rng() % 2 ? 0.0 : HUGE_VAL;
    return (rng() & 1) ? -x : x;
}

/// `body(format, rng)` for every format of shortcutFormats(), with one generator.
template <class Body>
void forShortcutFormats(uint64_t seed, Body body) {
    std::mt19937_64 rng(seed);
    for (const NumberFormat& f : shortcutFormats()) {
        SCOPED_TRACE(f.name());
        body(f, rng);
        if (testing::Test::HasFatalFailure()) return;
    }
}

TEST(FormatRounder, EqualsTheReferenceRoundingBitForBit) {
    forShortcutFormats(5, [](const NumberFormat& f, std::mt19937_64& rng) {
        const FormatRounder fast(f), ref(f, true);
        for (int i = 0; i < 40000; ++i) {
            double x = randomValueFor(f, rng);
            if (i % 1000 == 0) x = std::nan("");
            // A rest of either sign, below half an ulp of x, or none.
            const double e = (i % 3 == 0) ? 0.0 : std::ldexp(x, -60) * ((i % 2) ? 1 : -1);
            for (const auto& m : kModes) {
                bool tie_fast = false, tie_ref = false;
                const double a = fast.round(x, m.ours, &tie_fast);
                const double b = ref.round(x, m.ours, &tie_ref);
                ASSERT_TRUE(sameBits(a, b)) << std::hexfloat << x << " " << a << " " << b
                                            << " " << roundingModeName(m.ours);
                ASSERT_EQ(tie_fast, tie_ref) << std::hexfloat << x;
                ASSERT_TRUE(sameBits(b, f.round(x, m.ours)));
                const double ea = fast.roundExact(x, e, m.ours);
                ASSERT_TRUE(sameBits(ea, f.roundExact(x, e, m.ours)))
                    << std::hexfloat << x << " + " << e << " " << roundingModeName(m.ours);
            }
        }
    });
}

TEST(FormatArith, ShortcutsEqualTheReferenceBitForBit) {
    forShortcutFormats(6, [](const NumberFormat& f, std::mt19937_64& rng) {
        const FormatArith fast(f), ref(f, true);
        for (int i = 0; i < 30000; ++i) {
            const double x = f.round(randomValueFor(f, rng));
            // Close operands too: cancellation, and sums whose rest decides a tie.
            const double close = x * (1.0 + std::ldexp(1.0, -f.significandBits()));
            const double y = f.round((i % 4 == 0) ? close : randomValueFor(f, rng));
            for (const auto& m : kModes) {
                const RoundingMode r = m.ours;
                ASSERT_TRUE(sameBits(fast.add(x, y, r), ref.add(x, y, r)))
                    << std::hexfloat << x << " + " << y << " " << roundingModeName(r);
                ASSERT_TRUE(sameBits(fast.sub(x, y, r), ref.sub(x, y, r)))
                    << std::hexfloat << x << " - " << y << " " << roundingModeName(r);
                ASSERT_TRUE(sameBits(fast.mul(x, y, r), ref.mul(x, y, r)))
                    << std::hexfloat << x << " * " << y << " " << roundingModeName(r);
                ASSERT_TRUE(sameBits(fast.div(x, y, r), ref.div(x, y, r)))
                    << std::hexfloat << x << " / " << y << " " << roundingModeName(r);
                ASSERT_TRUE(sameBits(fast.in(x * 1.1, r), ref.in(x * 1.1, r)));
            }
        }
    });
}

TEST(FormatArith, IntervalProductShortcutEqualsTheReferenceBitForBit) {
    forShortcutFormats(7, [](const NumberFormat& f, std::mt19937_64& rng) {
        FormatTraversalRay fast, ref;
        fast.arith = FormatArith(f);
        ref.arith = FormatArith(f, true);
        auto randomInterval = [&] {
            double a = f.round(randomValueFor(f, rng)), b = f.round(randomValueFor(f, rng));
            if (rng() % 8 == 0) a = 0.0;
            if (rng() % 8 == 0) b = -b;
            if (rng() % 4 == 0) b = a;
            return FormatInterval{std::min(a, b), std::max(a, b)};
        };
        for (int i = 0; i < 30000; ++i) {
            const FormatInterval a = randomInterval(), b = randomInterval();
            const FormatInterval p = fast.mul(a, b), q = ref.mul(a, b);
            ASSERT_TRUE(sameBits(p.lo, q.lo) && sameBits(p.hi, q.hi))
                << std::hexfloat << "[" << a.lo << ", " << a.hi << "] * [" << b.lo << ", "
                << b.hi << "] = [" << p.lo << ", " << p.hi << "], reference [" << q.lo << ", "
                << q.hi << "]";
        }
    });
}

#ifdef __FLT16_MAX__
TEST(FormatArith, Fp16OperationsEqualFloat16) {
    const FormatArith a(NumberFormat::fp16());
    std::mt19937_64 rng(4);
    for (int i = 0; i < 100000; ++i) {
        const uint16_t bx = uint16_t(rng()), by = uint16_t(rng());
        const double x = decodeFp16(bx), y = decodeFp16(by);
        if (std::isnan(x) || std::isnan(y)) continue;
        const _Float16 hx = _Float16(x), hy = _Float16(y);
        if (std::isnan(double(hx + hy)) || std::isnan(double(hx * hy))) continue;
        ASSERT_EQ(a.add(x, y), double(_Float16(hx + hy))) << x << " " << y;
        ASSERT_EQ(a.mul(x, y), double(_Float16(hx * hy))) << x << " " << y;
        if (y != 0.0) {
            ASSERT_EQ(a.div(x, y), double(_Float16(hx / hy))) << x << " " << y;
        }
    }
}
#endif

}  // namespace
}  // namespace rtsim
