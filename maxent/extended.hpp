#pragma once
// A double mantissa with an exponent of its own: m * 2^e with a 64-bit e, for path sums far
// below a double's range (a trip whose -log Z is in the thousands or more), at a few times the
// cost of a double.
//
// Why not long double. x87's 15-bit exponent reaches e^-11355, but its arithmetic is scalar
// and its 80-bit loads and stores are slow: on Porto a block solved in long double took six
// times its double solve, and long trips made those solves most of a training run. With a
// mantissa in [0.5, 1) and an integer exponent per value, every update of a triangular solve
// is two double multiplies, an add and integer exponent arithmetic, vectorised over the
// block's columns (triangular_solves.cpp), and no trip is out of range. The precision is a
// double's.
//
// Zero is m = 0 with e = kZeroExponent, far below any value, so that exponent arithmetic on
// it needs no branch: every scale 2^(e - e_max) with it comes out 0.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace routepref::maxent {

struct Extended {
    static constexpr std::int64_t kZeroExponent = -(std::int64_t{1} << 40);
    double m = 0;
    std::int64_t e = kZeroExponent;

    constexpr Extended() = default;
    Extended(long double x) {  // NOLINT: converts implicitly, as a number would
        int ex = 0;
        const long double f = std::frexp(x, &ex);
        if (x == 0 || !std::isfinite(x)) {
            m = static_cast<double>(x), e = x == 0 ? kZeroExponent : 0;
            return;
        }
        m = static_cast<double>(f), e = ex;
        if (std::abs(m) == 1) m /= 2, ++e;  // a mantissa just below 1 can round up to it
    }
    Extended(double x) : Extended(static_cast<long double>(x)) {}       // NOLINT
    Extended(int x) : Extended(static_cast<long double>(x)) {}          // NOLINT
    Extended(std::size_t x) : Extended(static_cast<long double>(x)) {}  // NOLINT
    explicit operator double() const;
    static constexpr Extended raw(double m, std::int64_t e) {
        Extended x;
        x.m = m, x.e = e;
        return x;
    }
};

// 2^k as a double for k <= 1024 (2^1024 is +inf), 0 below 2^-1022: built from its bits, no
// call and no branch.
inline double pow2(std::int64_t k) {
    k = std::clamp<std::int64_t>(k, -1023, 1024);
    return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}
// The same for k <= 0, where only the lower clamp is needed (the solves' alignments).
inline double pow2_at_most_1(std::int64_t k) {
    k = std::max<std::int64_t>(k, -1023);
    return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}

// m in [0.5, 1) (or 0) with the exponent moved into e. Subnormal m counts as 0: the values it
// is built from were 2^1022 times larger. Inf and NaN stay as they are (m, for the checks).
inline Extended normalised(double m, std::int64_t e) {
    const auto bits = std::bit_cast<std::uint64_t>(m);
    const auto biased = static_cast<std::int64_t>((bits >> 52) & 0x7ff);
    if (biased == 0) return Extended{};
    if (biased == 0x7ff) return Extended::raw(m, 0);
    const double mant =
        std::bit_cast<double>((bits & ~(std::uint64_t{0x7ff} << 52)) | (std::uint64_t{1022} << 52));
    return Extended::raw(mant, e + biased - 1022);
}

inline double to_double(Extended x) { return x.m * pow2(x.e); }
inline Extended::operator double() const { return to_double(*this); }
inline double log(Extended x) {  // natural log
    return std::log(x.m) + static_cast<double>(x.e) * 0.69314718055994530942;
}
inline bool isfinite(Extended x) { return std::isfinite(x.m); }

inline Extended operator*(Extended a, Extended b) { return normalised(a.m * b.m, a.e + b.e); }
inline Extended operator/(Extended a, Extended b) { return normalised(a.m / b.m, a.e - b.e); }
inline Extended operator+(Extended a, Extended b) {
    const auto e = std::max(a.e, b.e);
    return normalised(a.m * pow2(a.e - e) + b.m * pow2(b.e - e), e);
}
inline Extended operator-(Extended a) { return Extended::raw(-a.m, a.e); }
inline Extended operator-(Extended a, Extended b) { return a + -b; }
inline Extended& operator*=(Extended& a, Extended b) { return a = a * b; }
inline Extended& operator+=(Extended& a, Extended b) { return a = a + b; }
inline Extended& operator-=(Extended& a, Extended b) { return a = a - b; }
// Comparisons through the sign and the difference: exact, whatever the exponents.
inline bool operator<(Extended a, Extended b) { return (a - b).m < 0; }
inline bool operator>(Extended a, Extended b) { return b < a; }
inline bool operator>=(Extended a, Extended b) { return !(a < b); }
inline bool operator==(Extended a, Extended b) { return (a - b).m == 0; }

}  // namespace routepref::maxent
