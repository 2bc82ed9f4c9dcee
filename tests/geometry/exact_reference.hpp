// Exact reference evaluation of the predicates for tests: doubles are turned
// into big integers (after one common power-of-two scale) and the
// determinants are evaluated with schoolbook multi-precision arithmetic.
#ifndef PELT_TESTS_GEOMETRY_EXACT_REFERENCE_HPP
#define PELT_TESTS_GEOMETRY_EXACT_REFERENCE_HPP

#include <cmath>
#include <cstdint>
#include <cstring>

namespace pelt_test {

// Sign-magnitude integer of 32 x 32 bits.
struct big {
    static constexpr int n = 32;
    bool neg = false;
    std::uint32_t m[n] = {};

    static big from_double(double x, int shift) {  // x * 2^shift, must be an integer
        big r;
        if (x == 0) return r;
        r.neg = x < 0;
        int e = 0;
        const double f = std::frexp(std::fabs(x), &e);  // |x| = f * 2^e, f in [0.5, 1)
        std::uint64_t mant = static_cast<std::uint64_t>(std::ldexp(f, 53));
        int s = e - 53 + shift;
        while (s < 0) {  // the value must stay an integer
            if (mant & 1u) return r.poison();
            mant >>= 1;
            ++s;
        }
        r.m[0] = static_cast<std::uint32_t>(mant);
        r.m[1] = static_cast<std::uint32_t>(mant >> 32);
        r.shl(s);
        return r;
    }
    big& poison() {
        m[n - 1] = 0xFFFFFFFFu;  // makes tests fail loudly
        return *this;
    }
    void shl(int s) {
        const int limbs = s / 32, bits = s % 32;
        for (int i = n - 1; i >= 0; --i) {
            std::uint64_t v = 0;
            const int src = i - limbs;
            if (src >= 0) v = static_cast<std::uint64_t>(m[src]) << bits;
            if (bits && src - 1 >= 0) v |= static_cast<std::uint64_t>(m[src - 1]) >> (32 - bits);
            m[i] = static_cast<std::uint32_t>(v);
        }
    }
    static int cmp_mag(const big& a, const big& b) {
        for (int i = n - 1; i >= 0; --i)
            if (a.m[i] != b.m[i]) return a.m[i] < b.m[i] ? -1 : 1;
        return 0;
    }
    static big add_mag(const big& a, const big& b) {
        big r;
        std::uint64_t c = 0;
        for (int i = 0; i < n; ++i) {
            c += static_cast<std::uint64_t>(a.m[i]) + b.m[i];
            r.m[i] = static_cast<std::uint32_t>(c);
            c >>= 32;
        }
        return r;
    }
    static big sub_mag(const big& a, const big& b) {  // |a| >= |b|
        big r;
        std::int64_t c = 0;
        for (int i = 0; i < n; ++i) {
            c += static_cast<std::int64_t>(a.m[i]) - b.m[i];
            r.m[i] = static_cast<std::uint32_t>(c);
            c = c < 0 ? -1 : 0;
        }
        return r;
    }
    friend big operator+(const big& a, const big& b) {
        if (a.neg == b.neg) {
            big r = add_mag(a, b);
            r.neg = a.neg;
            return r;
        }
        const int c = cmp_mag(a, b);
        if (c == 0) return big();
        big r = c > 0 ? sub_mag(a, b) : sub_mag(b, a);
        r.neg = c > 0 ? a.neg : b.neg;
        return r;
    }
    friend big operator-(const big& a, const big& b) {
        big nb = b;
        nb.neg = !b.neg;
        return a + nb;
    }
    friend big operator*(const big& a, const big& b) {
        big r;
        for (int i = 0; i < n; ++i) {
            if (!a.m[i]) continue;
            std::uint64_t c = 0;
            for (int j = 0; i + j < n; ++j) {
                c += static_cast<std::uint64_t>(a.m[i]) * b.m[j] + r.m[i + j];
                r.m[i + j] = static_cast<std::uint32_t>(c);
                c >>= 32;
            }
        }
        r.neg = (a.neg != b.neg) && r.sign() != 0;
        return r;
    }
    int sign() const {
        for (int i = 0; i < n; ++i)
            if (m[i]) return neg ? -1 : 1;
        return 0;
    }
};

// Common shift for test inputs: every coordinate times 2^shift is an integer.
constexpr int reference_shift = 80;  // inputs must be multiples of 2^-80 and below 2^100

inline int orient2d_sign(const double* a, const double* b, const double* c) {
    auto B = [](double x) { return big::from_double(x, reference_shift); };
    const big d = (B(a[0]) - B(c[0])) * (B(b[1]) - B(c[1])) - (B(a[1]) - B(c[1])) * (B(b[0]) - B(c[0]));
    return d.sign();
}

inline int incircle_sign(const double* a, const double* b, const double* c, const double* d) {
    auto B = [](double x) { return big::from_double(x, reference_shift); };
    const big adx = B(a[0]) - B(d[0]), ady = B(a[1]) - B(d[1]);
    const big bdx = B(b[0]) - B(d[0]), bdy = B(b[1]) - B(d[1]);
    const big cdx = B(c[0]) - B(d[0]), cdy = B(c[1]) - B(d[1]);
    const big det = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
                    (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
    return det.sign();
}

inline int orient3d_sign(const double* a, const double* b, const double* c, const double* d) {
    auto B = [](double x) { return big::from_double(x, reference_shift); };
    const big adx = B(a[0]) - B(d[0]), ady = B(a[1]) - B(d[1]), adz = B(a[2]) - B(d[2]);
    const big bdx = B(b[0]) - B(d[0]), bdy = B(b[1]) - B(d[1]), bdz = B(b[2]) - B(d[2]);
    const big cdx = B(c[0]) - B(d[0]), cdy = B(c[1]) - B(d[1]), cdz = B(c[2]) - B(d[2]);
    const big det = adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy) + cdz * (adx * bdy - bdx * ady);
    return det.sign();
}

}  // namespace pelt_test

#endif
