// pelt/geometry/predicates.hpp - robust geometric predicates in double.
//
// Technique: J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and
// Fast Robust Geometric Predicates" (Discrete & Computational Geometry 18,
// 1997). Each predicate first evaluates the determinant in plain floating
// point together with a forward error bound (Shewchuk's "A" bounds); only when
// the bound cannot certify the sign is the determinant recomputed exactly with
// expansion arithmetic (two_sum, two_product, expansion sums and scaling with
// zero elimination). incircle has two stages in between: a certificate that
// the filter itself was exact (inputs on a small lattice, e.g. integer grids
// with exactly cocircular points), and the determinant of the exact
// differences in double-word arithmetic with a rigorous error bound (Joldes,
// Muller, Popescu, ACM TOMS 2017), which decides nearly cocircular points
// that are not exactly cocircular at about a quarter of the cost of the
// expansions. The sign returned is always the sign of the exact determinant
// of the double inputs; the magnitude is an approximation.
//
// Complexity: O(1); the filter costs a handful of flops, the exact fallback a
// few hundred (orient2d), about two thousand (orient3d) or a few thousand
// (incircle) flops in the worst case.
// Allocation: none; the exact paths use fixed-size stack buffers (at most
// about 30 KB for incircle).
//
// Assumptions: IEEE-754 binary64 with round-to-nearest-even, no extended
// precision (x87) intermediates, and no underflow in products of coordinate
// differences (coordinates whose differences are above ~1e-150 or zero).
// Fused multiply-add, when the target has it, is used for exact products;
// otherwise Dekker's splitting is used.
#ifndef PELT_GEOMETRY_PREDICATES_HPP
#define PELT_GEOMETRY_PREDICATES_HPP

#include "pelt/core/config.hpp"

#include <cmath>
#include <cstdint>

PELT_NAMESPACE_BEGIN

namespace detail {
namespace pred {

constexpr double epsilon = 1.1102230246251565e-16;  // 2^-53
constexpr double splitter = 134217729.0;             // 2^27 + 1
constexpr double ccw_bound_a = (3.0 + 16.0 * epsilon) * epsilon;
constexpr double icc_bound_a = (10.0 + 96.0 * epsilon) * epsilon;
constexpr double o3d_bound_a = (7.0 + 56.0 * epsilon) * epsilon;
constexpr double result_bound = (3.0 + 8.0 * epsilon) * epsilon;
constexpr double ccw_bound_b = (2.0 + 12.0 * epsilon) * epsilon;
constexpr double ccw_bound_c = (9.0 + 64.0 * epsilon) * epsilon * epsilon;
constexpr double icc_bound_b = (4.0 + 48.0 * epsilon) * epsilon;
constexpr double icc_bound_c = (44.0 + 576.0 * epsilon) * epsilon * epsilon;
constexpr double icc_bound_dw = 48.0 * epsilon * epsilon;  // 34u^2 proven (see incircle_dw), with margin

// The compiler must not contract a*b+c into an fma inside the Dekker path, so
// the exact product uses std::fma exactly when the hardware has it (and then
// contraction could only make other sums more accurate, never break these).
PELT_FORCE_INLINE void two_sum(double a, double b, double& x, double& y) {
    x = a + b;
    const double bv = x - a;
    const double av = x - bv;
    y = (a - av) + (b - bv);
}
PELT_FORCE_INLINE void two_diff(double a, double b, double& x, double& y) {
    x = a - b;
    const double bv = a - x;
    const double av = x + bv;
    y = (a - av) + (bv - b);
}
PELT_FORCE_INLINE void two_product(double a, double b, double& x, double& y) {
    x = a * b;
#if defined(__FMA__) || defined(__FP_FAST_FMA) || defined(__ARM_FEATURE_FMA)
    y = std::fma(a, b, -x);
#else
    double c = splitter * a;
    const double ahi = c - (c - a);
    const double alo = a - ahi;
    c = splitter * b;
    const double bhi = c - (c - b);
    const double blo = b - bhi;
    y = alo * blo - (((x - ahi * bhi) - alo * bhi) - ahi * blo);
#endif
}

// h = e + f, both nonoverlapping expansions ordered by increasing magnitude;
// zero components are dropped (Shewchuk's fast_expansion_sum_zeroelim).
// Returns the length of h, which may hold elen + flen components.
inline int expansion_sum(int elen, const double* e, int flen, const double* f, double* h) {
    if (elen == 0) {
        for (int i = 0; i < flen; ++i) h[i] = f[i];
        return flen;
    }
    if (flen == 0) {
        for (int i = 0; i < elen; ++i) h[i] = e[i];
        return elen;
    }
    double q, qnew, hh;
    double enow = e[0], fnow = f[0];
    int ei = 0, fi = 0, hi = 0;
    if ((fnow > enow) == (fnow > -enow)) {
        q = enow;
        enow = ++ei < elen ? e[ei] : 0.0;
    } else {
        q = fnow;
        fnow = ++fi < flen ? f[fi] : 0.0;
    }
    if (ei < elen && fi < flen) {
        if ((fnow > enow) == (fnow > -enow)) {
            // fast_two_sum(enow, q)
            qnew = enow + q;
            hh = q - (qnew - enow);
            enow = ++ei < elen ? e[ei] : 0.0;
        } else {
            qnew = fnow + q;
            hh = q - (qnew - fnow);
            fnow = ++fi < flen ? f[fi] : 0.0;
        }
        q = qnew;
        if (hh != 0.0) h[hi++] = hh;
        while (ei < elen && fi < flen) {
            if ((fnow > enow) == (fnow > -enow)) {
                two_sum(q, enow, qnew, hh);
                enow = ++ei < elen ? e[ei] : 0.0;
            } else {
                two_sum(q, fnow, qnew, hh);
                fnow = ++fi < flen ? f[fi] : 0.0;
            }
            q = qnew;
            if (hh != 0.0) h[hi++] = hh;
        }
    }
    while (ei < elen) {
        two_sum(q, enow, qnew, hh);
        enow = ++ei < elen ? e[ei] : 0.0;
        q = qnew;
        if (hh != 0.0) h[hi++] = hh;
    }
    while (fi < flen) {
        two_sum(q, fnow, qnew, hh);
        fnow = ++fi < flen ? f[fi] : 0.0;
        q = qnew;
        if (hh != 0.0) h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0) h[hi++] = q;
    return hi;
}

// x + y = a * b exactly, with b already split into bhi + blo.
PELT_FORCE_INLINE void two_product_presplit(double a, double b, double bhi, double blo, double& x, double& y) {
    x = a * b;
#if defined(__FMA__) || defined(__FP_FAST_FMA) || defined(__ARM_FEATURE_FMA)
    (void)bhi;
    (void)blo;
    y = std::fma(a, b, -x);
#else
    const double c = splitter * a;
    const double ahi = c - (c - a);
    const double alo = a - ahi;
    y = alo * blo - (((x - ahi * bhi) - alo * bhi) - ahi * blo);
#endif
}

// h = e * b (Shewchuk's scale_expansion_zeroelim); h may hold 2 * elen components.
inline int scale_expansion(int elen, const double* e, double b, double* h) {
    if (elen == 0 || b == 0.0) return 0;
    double q, sum, hh, p1, p0;
    const double cb = splitter * b;
    const double bhi = cb - (cb - b);
    const double blo = b - bhi;
    int hi = 0;
    two_product_presplit(e[0], b, bhi, blo, q, hh);
    if (hh != 0.0) h[hi++] = hh;
    for (int i = 1; i < elen; ++i) {
        two_product_presplit(e[i], b, bhi, blo, p1, p0);
        two_sum(q, p0, sum, hh);
        if (hh != 0.0) h[hi++] = hh;
        // fast_two_sum(p1, sum)
        q = p1 + sum;
        hh = sum - (q - p1);
        if (hh != 0.0) h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0) h[hi++] = q;
    return hi;
}

// h = e * f; scratch holds 2 * elen + 2 * elen * flen doubles, h 2 * elen * flen.
inline int expansion_product(int elen, const double* e, int flen, const double* f, double* h, double* scratch) {
    int hlen = 0;
    double* part = scratch;
    double* acc = scratch + 2 * elen;
    for (int i = 0; i < flen; ++i) {
        const int plen = scale_expansion(elen, e, f[i], part);
        const int n = expansion_sum(hlen, h, plen, part, acc);
        for (int k = 0; k < n; ++k) h[k] = acc[k];
        hlen = n;
    }
    return hlen;
}

inline void negate(int n, double* e) {
    for (int i = 0; i < n; ++i) e[i] = -e[i];
}

// The exact difference a - b as an expansion of 1 or 2 components.
PELT_FORCE_INLINE int diff_expansion(double a, double b, double* h) {
    double x, y;
    two_diff(a, b, x, y);
    if (y == 0.0) {
        h[0] = x;
        return 1;
    }
    h[0] = y;
    h[1] = x;
    return 2;
}

// The sign-carrying value of an expansion: its largest component (exact sign).
inline double most_significant(int n, const double* e) {
    for (int i = n - 1; i >= 0; --i)
        if (e[i] != 0.0) return e[i];
    return 0.0;
}

// a*d - b*c for expansions of at most 2 components each (result <= 16 components).
inline int cross2(int alen, const double* a, int dlen, const double* d, int blen, const double* b, int clen,
                  const double* c, double* h) {
    double s[16], p[8], q[8];
    const int plen = expansion_product(alen, a, dlen, d, p, s);
    const int qlen = expansion_product(blen, b, clen, c, q, s);
    negate(qlen, q);
    return expansion_sum(plen, p, qlen, q, h);
}

inline double orient2d_exact(const double* a, const double* b, const double* c) {
    double acx[2] = {0, 0}, acy[2] = {0, 0}, bcx[2] = {0, 0}, bcy[2] = {0, 0}, h[16];
    const int nacx = diff_expansion(a[0], c[0], acx);
    const int nacy = diff_expansion(a[1], c[1], acy);
    const int nbcx = diff_expansion(b[0], c[0], bcx);
    const int nbcy = diff_expansion(b[1], c[1], bcy);
    const int n = cross2(nacx, acx, nbcy, bcy, nacy, acy, nbcx, bcx, h);
    return most_significant(n, h);
}

inline double orient2d_exact(const double* a, const double* b, const double* c);
inline double incircle_exact(const double* a, const double* b, const double* c, const double* d);

// The slow paths stay out of line so that the filters inline into the callers' loops.
#if defined(__GNUC__) || defined(__clang__)
#define PELT_PRED_NOINLINE __attribute__((noinline))
#else
#define PELT_PRED_NOINLINE
#endif

PELT_FORCE_INLINE double diff_tail(double a, double b, double x) {
    const double bv = a - x;
    const double av = x + bv;
    return (a - av) + (bv - b);
}

inline double estimate(int n, const double* e) {
    double q = 0.0;
    for (int i = 0; i < n; ++i) q += e[i];
    return q;
}

// a*d - b*c of four doubles, exactly, as an expansion of at most 4 components.
PELT_FORCE_INLINE int cross_exact(double a, double d, double b, double c, double* h) {
    double p[2], q[2];
    two_product(a, d, p[1], p[0]);
    two_product(b, c, q[1], q[0]);
    q[0] = -q[0];
    q[1] = -q[1];
    return expansion_sum(2, p, 2, q, h);
}

// Shewchuk's adaptive stages B and C: exact determinant of the rounded
// differences, then a first-order correction by the difference tails; the
// fully exact evaluation only when both bounds fail.
PELT_PRED_NOINLINE inline double orient2d_adapt(const double* a, const double* b, const double* c, double detsum) {
    const double acx = a[0] - c[0], bcx = b[0] - c[0];
    const double acy = a[1] - c[1], bcy = b[1] - c[1];
    double bb[4];
    const int nb = cross_exact(acx, bcy, acy, bcx, bb);
    double det = estimate(nb, bb);
    double bound = ccw_bound_b * detsum;
    if (det >= bound || -det >= bound) return det;
    const double acxt = diff_tail(a[0], c[0], acx), bcxt = diff_tail(b[0], c[0], bcx);
    const double acyt = diff_tail(a[1], c[1], acy), bcyt = diff_tail(b[1], c[1], bcy);
    if (acxt == 0.0 && acyt == 0.0 && bcxt == 0.0 && bcyt == 0.0) return det;
    bound = ccw_bound_c * detsum + result_bound * std::fabs(det);
    det += (acx * bcyt + bcy * acxt) - (acy * bcxt + bcx * acyt);
    if (det >= bound || -det >= bound) return det;
    return orient2d_exact(a, b, c);
}

// --- incircle between the filter and the expansions ---------------------
//
// Small lattices (integer grids after any power-of-two scale): when the six
// differences are exact and all are integer multiples of g = 2^(e-12), where
// every |difference| < 2^e, each product and sum of the filter is an integer
// multiple of g^4 below 2^52 g^4, so the filter's determinant is exact (zero
// included). Exactly cocircular grid points are decided here.
PELT_FORCE_INLINE bool on_small_lattice(const double* d, double dmax) {
    if (!(dmax >= 0x1.0p-200 && dmax <= 0x1.0p200)) return false;  // g^4 and 2^52 g^4 stay normal
    int e = 0;
    (void)std::frexp(dmax, &e);  // dmax < 2^e
    const double inv_g = std::ldexp(1.0, 12 - e);
    for (int k = 0; k < 6; ++k) {
        const double t = d[k] * inv_g;  // exact: a power of two, |t| < 2^12
        if (static_cast<double>(static_cast<std::int32_t>(t)) != t) return false;
    }
    return true;
}

// Double-word ("double-double") numbers: hi + lo with |lo| <= ulp(hi) / 2.
// Error bounds from Joldes, Muller, Popescu, "Tight and rigorous error bounds
// for basic building blocks of double-word arithmetic" (ACM TOMS 44, 2017):
// dw_add (their AccurateDWPlusDW) has relative error below 3u^2 + 13u^3,
// dw_mul (DWTimesDW1, or DWTimesDW2 with an fma) below 7u^2, u = 2^-53.
struct dw {
    double hi, lo;
};
PELT_FORCE_INLINE void fast_two_sum(double a, double b, double& x, double& y) {  // |a| >= |b| or a == 0
    x = a + b;
    y = b - (x - a);
}
PELT_FORCE_INLINE dw dw_add(dw x, dw y) {
    double sh, sl, th, tl, vh, vl;
    two_sum(x.hi, y.hi, sh, sl);
    two_sum(x.lo, y.lo, th, tl);
    fast_two_sum(sh, sl + th, vh, vl);
    dw z;
    fast_two_sum(vh, tl + vl, z.hi, z.lo);
    return z;
}
PELT_FORCE_INLINE dw dw_mul(dw x, dw y) {
    double ch, cl;
    two_product(x.hi, y.hi, ch, cl);
#if defined(__FMA__) || defined(__FP_FAST_FMA) || defined(__ARM_FEATURE_FMA)
    const double c2 = std::fma(x.lo, y.hi, x.hi * y.lo);
#else
    const double c2 = x.hi * y.lo + x.lo * y.hi;
#endif
    dw z;
    fast_two_sum(ch, cl + c2, z.hi, z.lo);
    return z;
}
PELT_FORCE_INLINE dw dw_neg(dw x) { return {-x.hi, -x.lo}; }
PELT_FORCE_INLINE dw dw_diff(double a, double b) {
    dw z;
    two_diff(a, b, z.hi, z.lo);
    return z;
}

// The in-circle determinant of the exact differences (double words) in
// double-word arithmetic. Every monomial of the determinant passes through
// at most 7 roundings (3 products at 7u^2, 4 sums at 3u^2 + 13u^3), so the
// error is below 34u^2 times the permanent of the exact differences, which
// is within a factor 1 + 10u of the filter's permanent. Underflow in the low
// words adds at most about 2^7 * 2^-1074 * dmax^2 in all, negligible when
// dmax <= 2^60 and the permanent >= 2^-800. True when the sign is certain;
// the determinant is then in det.
PELT_FORCE_INLINE bool incircle_dw(const double* a, const double* b, const double* c, const double* d,
                                   double permanent, double dmax, double& det) {
    if (!(permanent >= 0x1.0p-800 && dmax <= 0x1.0p60)) return false;
    const dw adx = dw_diff(a[0], d[0]), ady = dw_diff(a[1], d[1]);
    const dw bdx = dw_diff(b[0], d[0]), bdy = dw_diff(b[1], d[1]);
    const dw cdx = dw_diff(c[0], d[0]), cdy = dw_diff(c[1], d[1]);
    const dw alift = dw_add(dw_mul(adx, adx), dw_mul(ady, ady));
    const dw blift = dw_add(dw_mul(bdx, bdx), dw_mul(bdy, bdy));
    const dw clift = dw_add(dw_mul(cdx, cdx), dw_mul(cdy, cdy));
    const dw bc = dw_add(dw_mul(bdx, cdy), dw_neg(dw_mul(cdx, bdy)));
    const dw ca = dw_add(dw_mul(cdx, ady), dw_neg(dw_mul(adx, cdy)));
    const dw ab = dw_add(dw_mul(adx, bdy), dw_neg(dw_mul(bdx, ady)));
    const dw sum = dw_add(dw_add(dw_mul(alift, bc), dw_mul(blift, ca)), dw_mul(clift, ab));
    const double bound = icc_bound_dw * permanent;
    det = sum.hi;
    return det > bound || -det > bound;
}

PELT_PRED_NOINLINE inline double incircle_adapt(const double* a, const double* b, const double* c, const double* d,
                                                double permanent, double det_a) {
    const double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    const double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    {
        const double diffs[6] = {adx, ady, bdx, bdy, cdx, cdy};
        const bool exact_diffs = diff_tail(a[0], d[0], adx) == 0.0 && diff_tail(a[1], d[1], ady) == 0.0 &&
                                 diff_tail(b[0], d[0], bdx) == 0.0 && diff_tail(b[1], d[1], bdy) == 0.0 &&
                                 diff_tail(c[0], d[0], cdx) == 0.0 && diff_tail(c[1], d[1], cdy) == 0.0;
        const double dmax = std::fmax(std::fmax(std::fmax(std::fabs(adx), std::fabs(ady)), std::fmax(std::fabs(bdx), std::fabs(bdy))),
                                      std::fmax(std::fabs(cdx), std::fabs(cdy)));
        if (exact_diffs && on_small_lattice(diffs, dmax)) return det_a;
        double det_dw = 0.0;
        if (incircle_dw(a, b, c, d, permanent, dmax, det_dw)) return det_dw;
    }
    double bc[4], ca[4], ab[4];
    const int nbc = cross_exact(bdx, cdy, cdx, bdy, bc);
    const int nca = cross_exact(cdx, ady, adx, cdy, ca);
    const int nab = cross_exact(adx, bdy, bdx, ady, ab);
    double t8[8], xx[16], yy[16], part[3][32];
    int np[3];
    const double dx[3] = {adx, bdx, cdx}, dy[3] = {ady, bdy, cdy};
    const double* m[3] = {bc, ca, ab};
    const int nm[3] = {nbc, nca, nab};
    for (int k = 0; k < 3; ++k) {
        int n8 = scale_expansion(nm[k], m[k], dx[k], t8);
        const int nx = scale_expansion(n8, t8, dx[k], xx);
        n8 = scale_expansion(nm[k], m[k], dy[k], t8);
        const int ny = scale_expansion(n8, t8, dy[k], yy);
        np[k] = expansion_sum(nx, xx, ny, yy, part[k]);
    }
    double s64[64] = {}, fin[96];  // zeroed: g++ -O3 cannot see expansion_sum writes it
    const int n64 = expansion_sum(np[0], part[0], np[1], part[1], s64);
    const int nfin = expansion_sum(n64, s64, np[2], part[2], fin);
    double det = estimate(nfin, fin);
    double bound = icc_bound_b * permanent;
    if (det >= bound || -det >= bound) return det;
    const double adxt = diff_tail(a[0], d[0], adx), adyt = diff_tail(a[1], d[1], ady);
    const double bdxt = diff_tail(b[0], d[0], bdx), bdyt = diff_tail(b[1], d[1], bdy);
    const double cdxt = diff_tail(c[0], d[0], cdx), cdyt = diff_tail(c[1], d[1], cdy);
    if (adxt == 0.0 && bdxt == 0.0 && cdxt == 0.0 && adyt == 0.0 && bdyt == 0.0 && cdyt == 0.0) return det;
    bound = icc_bound_c * permanent + result_bound * std::fabs(det);
    det += ((adx * adx + ady * ady) * ((bdx * cdyt + cdy * bdxt) - (bdy * cdxt + cdx * bdyt)) +
            2.0 * (adx * adxt + ady * adyt) * (bdx * cdy - bdy * cdx)) +
           ((bdx * bdx + bdy * bdy) * ((cdx * adyt + ady * cdxt) - (cdy * adxt + adx * cdyt)) +
            2.0 * (bdx * bdxt + bdy * bdyt) * (cdx * ady - cdy * adx)) +
           ((cdx * cdx + cdy * cdy) * ((adx * bdyt + bdy * adxt) - (ady * bdxt + bdx * adyt)) +
            2.0 * (cdx * cdxt + cdy * cdyt) * (adx * bdy - ady * bdx));
    if (det >= bound || -det >= bound) return det;
    return incircle_exact(a, b, c, d);
}

PELT_PRED_NOINLINE inline double orient3d_exact(const double* a, const double* b, const double* c, const double* d) {
    double ad[3][2] = {}, bd[3][2] = {}, cd[3][2] = {};
    int na[3], nb[3], nc[3];
    for (int k = 0; k < 3; ++k) {
        na[k] = diff_expansion(a[k], d[k], ad[k]);
        nb[k] = diff_expansion(b[k], d[k], bd[k]);
        nc[k] = diff_expansion(c[k], d[k], cd[k]);
    }
    double m1[16], m2[16], m3[16], t1[64], t2[64], t3[64], s12[128], det[192], scratch[96];
    // expansion_sum reads only the k12 components it wrote, but g++ -O3 cannot
    // see that through the inlined sums (-Wmaybe-uninitialized): start s12 at 0.
    s12[0] = 0.0;
    // adx * (bdy*cdz - bdz*cdy) + bdx * (cdy*adz - cdz*ady) + cdx * (ady*bdz - adz*bdy)
    const int n1 = cross2(nb[1], bd[1], nc[2], cd[2], nb[2], bd[2], nc[1], cd[1], m1);
    const int n2 = cross2(nc[1], cd[1], na[2], ad[2], nc[2], cd[2], na[1], ad[1], m2);
    const int n3 = cross2(na[1], ad[1], nb[2], bd[2], na[2], ad[2], nb[1], bd[1], m3);
    const int k1 = expansion_product(n1, m1, na[0], ad[0], t1, scratch);
    const int k2 = expansion_product(n2, m2, nb[0], bd[0], t2, scratch);
    const int k3 = expansion_product(n3, m3, nc[0], cd[0], t3, scratch);
    const int k12 = expansion_sum(k1, t1, k2, t2, s12);
    const int n = expansion_sum(k12, s12, k3, t3, det);
    return most_significant(n, det);
}

inline double incircle_exact(const double* a, const double* b, const double* c, const double* d) {
    double adx[2] = {0, 0}, ady[2] = {0, 0}, bdx[2] = {0, 0}, bdy[2] = {0, 0}, cdx[2] = {0, 0}, cdy[2] = {0, 0};
    const int nadx = diff_expansion(a[0], d[0], adx), nady = diff_expansion(a[1], d[1], ady);
    const int nbdx = diff_expansion(b[0], d[0], bdx), nbdy = diff_expansion(b[1], d[1], bdy);
    const int ncdx = diff_expansion(c[0], d[0], cdx), ncdy = diff_expansion(c[1], d[1], cdy);
    double bc[16], ca[16], ab[16];
    const int nbc = cross2(nbdx, bdx, ncdy, cdy, ncdx, cdx, nbdy, bdy, bc);
    const int nca = cross2(ncdx, cdx, nady, ady, nadx, adx, ncdy, cdy, ca);
    const int nab = cross2(nadx, adx, nbdy, bdy, nbdx, bdx, nady, ady, ab);
    double s[16], xx[8], yy[8];
    double lift[3][16];
    int nlift[3];
    const int* nd[3][2] = {{&nadx, &nady}, {&nbdx, &nbdy}, {&ncdx, &ncdy}};
    const double* dd[3][2] = {{adx, ady}, {bdx, bdy}, {cdx, cdy}};
    for (int k = 0; k < 3; ++k) {
        const int nx = expansion_product(*nd[k][0], dd[k][0], *nd[k][0], dd[k][0], xx, s);
        const int ny = expansion_product(*nd[k][1], dd[k][1], *nd[k][1], dd[k][1], yy, s);
        nlift[k] = expansion_sum(nx, xx, ny, yy, lift[k]);
    }
    double t[3][512], scratch[32 + 512];
    const int k0 = expansion_product(nbc, bc, nlift[0], lift[0], t[0], scratch);
    const int k1 = expansion_product(nca, ca, nlift[1], lift[1], t[1], scratch);
    const int k2 = expansion_product(nab, ab, nlift[2], lift[2], t[2], scratch);
    double s01[1024], det[1536];
    const int k01 = expansion_sum(k0, t[0], k1, t[1], s01);
    const int n = expansion_sum(k01, s01, k2, t[2], det);
    return most_significant(n, det);
}

}  // namespace pred
}  // namespace detail

/// Twice the signed area of triangle (a, b, c): positive when counter-clockwise,
/// negative when clockwise, zero when collinear. The sign is exact.
PELT_FORCE_INLINE double orient2d(const double a[2], const double b[2], const double c[2]) {
    const double detleft = (a[0] - c[0]) * (b[1] - c[1]);
    const double detright = (a[1] - c[1]) * (b[0] - c[0]);
    const double det = detleft - detright;
    const double bound = detail::pred::ccw_bound_a * (std::fabs(detleft) + std::fabs(detright));
    if (det > bound || -det > bound) return det;
    return detail::pred::orient2d_adapt(a, b, c, std::fabs(detleft) + std::fabs(detright));
}

/// Positive when d lies inside the circle through a, b, c (given
/// counter-clockwise), negative outside, zero on it. The sign is exact.
PELT_FORCE_INLINE double incircle(const double a[2], const double b[2], const double c[2], const double d[2]) {
    const double adx = a[0] - d[0], ady = a[1] - d[1];
    const double bdx = b[0] - d[0], bdy = b[1] - d[1];
    const double cdx = c[0] - d[0], cdy = c[1] - d[1];
    const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    const double cdxady = cdx * ady, adxcdy = adx * cdy;
    const double adxbdy = adx * bdy, bdxady = bdx * ady;
    const double alift = adx * adx + ady * ady;
    const double blift = bdx * bdx + bdy * bdy;
    const double clift = cdx * cdx + cdy * cdy;
    const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    const double permanent = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * alift +
                             (std::fabs(cdxady) + std::fabs(adxcdy)) * blift +
                             (std::fabs(adxbdy) + std::fabs(bdxady)) * clift;
    const double bound = detail::pred::icc_bound_a * permanent;
    if (det > bound || -det > bound) return det;
    return detail::pred::incircle_adapt(a, b, c, d, permanent, det);
}

/// Positive when d lies below the plane through a, b, c (a, b, c appear
/// counter-clockwise seen from above), negative above, zero when coplanar:
/// six times the signed volume of tetrahedron (a, b, c, d) with Shewchuk's
/// sign convention. The sign is exact.
inline double orient3d(const double a[3], const double b[3], const double c[3], const double d[3]) {
    const double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    const double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    const double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    const double cdxady = cdx * ady, adxcdy = adx * cdy;
    const double adxbdy = adx * bdy, bdxady = bdx * ady;
    const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    const double permanent = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * std::fabs(adz) +
                             (std::fabs(cdxady) + std::fabs(adxcdy)) * std::fabs(bdz) +
                             (std::fabs(adxbdy) + std::fabs(bdxady)) * std::fabs(cdz);
    const double bound = detail::pred::o3d_bound_a * permanent;
    if (det > bound || -det > bound) return det;
    return detail::pred::orient3d_exact(a, b, c, d);
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_PREDICATES_HPP
