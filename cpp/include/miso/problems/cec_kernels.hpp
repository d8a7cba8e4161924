// The vectorised CEC kernels of one instruction set. This file is included once per variant by
// cec_kernel_variants.hpp, with MISO_CEC_ISA naming the namespace (generic, avx2, avx512) and
// MISO_CEC_ISA_LEVEL (0, 1, 2) the instruction set the including code enabled for it (a target
// pragma): every function below is compiled for that instruction set, and every helper is
// either always inlined into the entry points or itself compiled here, so no kernel calls
// code built for another ISA (only libm and the scalar fallback for far-out arguments).
// No include guard on purpose. Nothing here uses Eigen or another inline function shared with
// other variants, so the variants cannot be merged by the linker.
//
// The same source at every level: the kernels run over the lanes of a block, one lane per
// point, so a point's value is computed by the same operations in the same order whatever the
// vector width. The levels differ only in FMA: at levels >= 1 the rotation uses it explicitly and
// the compiler contracts a*b + c into one rounding where the source allows, except in
// cos2pi_row, where contraction is pinned off so that its value cannot depend on inlining
// decisions. AVX2 and AVX-512 therefore give identical bits; Generic differs from them by
// rounding (docs/cec.md gives the bounds).

#if !defined(MISO_CEC_ISA) || !defined(MISO_CEC_ISA_LEVEL)
#error "cec_kernels.hpp is included by cec_kernel_variants.hpp only"
#endif
// The AVX2 and AVX-512 rotations use their intrinsics: a variant compiled without its ISA
// enabled does not compile.

namespace miso::detail::cec::MISO_CEC_ISA {

/// cos(2*pi*t) for |t| < 2^50 (larger |t| are patched by the callers with std::cos).
MISO_CEC_INLINE double cos2pi(double t) {
    constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: (t + kRound) - kRound = rint(t)
    const double n = (t + kRound) - kRound;
    const double r = t - n;                         // exact, |r| <= 1/2
    const double q = (4.0 * r + kRound) - kRound;  // quadrant in {-2, ..., 2}
    const double x = (r - 0.25 * q) * (2.0 * kPi);  // r - q/4 is exact, |x| <= pi/4
    const double x2 = x * x;
    const double c =
        1.0 + x2 * (-1.0 / 2 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
        x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200.0 + x2 * (1.0 / 20922789888000.0))))))));
    const double sn =
        x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 +
        x2 * (1.0 / 6227020800.0 + x2 * (-1.0 / 1307674368000.0 + x2 * (1.0 / 355687428096000.0)))))))));
    // cos(x + q*pi/2): q = 0 -> c, +-1 -> -+sn, +-2 -> -c (integer weights keep it exact).
    const double a = std::fabs(q);
    return (1.0 - a) * c - q * a * (2.0 - a) * sn;
}

// The one place where FMA contraction is pinned off: cos2pi's reduction and polynomials are
// evaluated with one rounding per operation at every width, so that its value is the same
// wherever the compiler places it (inlined into a kernel or not) and whatever ISA the kernel is
// compiled for. Called once per row of lanes; the loop inside is vectorised.
MISO_CEC_ENTRY MISO_CEC_EXACT_NOINLINE void cos2pi_row(const double* src, double mult, Index w, double* out) {
    MISO_CEC_EXACT_BODY
    for (Index j = 0; j < w; ++j) out[j] = cos2pi(mult * src[j]);
    int huge = 0;
    for (Index j = 0; j < w; ++j) huge |= std::fabs(mult * src[j]) < 1125899906842624.0 ? 0 : 1;
    if (huge)
        for (Index j = 0; j < w; ++j)
            if (!(std::fabs(mult * src[j]) < 1125899906842624.0)) out[j] = std::cos(2.0 * kPi * (mult * src[j]));
}


// The Weierstrass kernel's cosines: cos2pi inlined into the kernel, where (levels >= 1) the
// compiler contracts a*b + c into FMA as in the rest of the kernels: the bits the seeded
// results were computed with for Weierstrass. Every other kernel calls cos2pi_row.
MISO_CEC_INLINE void cos2pi_row_fused(const double* src, double mult, Index w, double* out) {
    for (Index j = 0; j < w; ++j) out[j] = cos2pi(mult * src[j]);
    int huge = 0;
    for (Index j = 0; j < w; ++j) huge |= std::fabs(mult * src[j]) < 1125899906842624.0 ? 0 : 1;
    if (huge)
        for (Index j = 0; j < w; ++j)
            if (!(std::fabs(mult * src[j]) < 1125899906842624.0)) out[j] = std::cos(2.0 * kPi * (mult * src[j]));
}

// Branch-free helpers: written so that the compiler vectorises them (a conditional subtraction
// such as `x - (c ? 1 : 0)` becomes a branch under the default -ftrapping-math).
/// 1.0 if a < b, else 0.0 (exact; a - b has the sign of the exact difference and is never -0
/// for a == b).
MISO_CEC_INLINE double below(double a, double b) { return 0.5 - std::copysign(0.5, a - b); }
/// c ? a : b by bit masks.
MISO_CEC_INLINE double select(bool c, double a, double b) {
    std::uint64_t ua, ub;
    std::memcpy(&ua, &a, 8);
    std::memcpy(&ub, &b, 8);
    const std::uint64_t m = std::uint64_t(0) - std::uint64_t(c);
    const std::uint64_t r = (ua & m) | (ub & ~m);
    double out;
    std::memcpy(&out, &r, 8);
    return out;
}

MISO_CEC_INLINE std::uint64_t bits_of(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    return u;
}
MISO_CEC_INLINE double from_bits(std::uint64_t u) {
    double x;
    std::memcpy(&x, &u, 8);
    return x;
}

/// exp(x) for |x| <= 700, branch-free: x = n ln2 + r (Cody-Waite, n*ln2_hi exact), Taylor
/// polynomial of degree 13 on |r| <= ln2/2 (truncation < 5e-18), 2^n built in the exponent
/// bits. Error ~1 ulp; other arguments are patched with std::exp by exp_row.
MISO_CEC_INLINE double exp_poly(double x) {
    constexpr double kRound = 6755399441055744.0;
    constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
    const double n = (x * 1.4426950408889634 + kRound) - kRound;
    const double r = (x - n * kLn2Hi) - n * kLn2Lo;
    double p = 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // 2^n: n + 1023 sits in the low bits of (n + 1023) + 2^52; shift it into the exponent field.
    const double scale = from_bits(bits_of(n + (1023.0 + 4503599627370496.0)) << 52);
    return p * scale;
}

/// log(x) for normal positive finite x, branch-free: x = m 2^e with m in [sqrt(1/2), sqrt(2)),
/// log m = 2 atanh(s), s = (m - 1)/(m + 1), |s| < 0.172, odd series to s^23 (truncation
/// < 1e-19). Error ~1 ulp; other arguments are patched with std::log by log_row.
MISO_CEC_INLINE double log_poly(double x) {
    constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
    const std::uint64_t u = bits_of(x);
    // Exponent field as a double: (2^52 + field) - 2^52.
    double e = from_bits((u >> 52) | 0x4330000000000000ULL) - 4503599627370496.0 - 1023.0;
    double m = from_bits((u & 0x000FFFFFFFFFFFFFULL) | 0x3FF0000000000000ULL);  // [1, 2)
    const bool big = m > 1.4142135623730951;
    m = select(big, m * 0.5, m);
    e = select(big, e + 1.0, e);
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    double p = 1.0 / 23;
    p = p * s2 + 1.0 / 21;
    p = p * s2 + 1.0 / 19;
    p = p * s2 + 1.0 / 17;
    p = p * s2 + 1.0 / 15;
    p = p * s2 + 1.0 / 13;
    p = p * s2 + 1.0 / 11;
    p = p * s2 + 1.0 / 9;
    p = p * s2 + 1.0 / 7;
    p = p * s2 + 1.0 / 5;
    p = p * s2 + 1.0 / 3;
    p = p * s2 + 1.0;
    return e * kLn2Hi + (2.0 * s * p + e * kLn2Lo);
}

/// out[j] = exp(mult * src[j]) for j < w <= kMaxBlock (src may equal out).
MISO_CEC_INLINE void exp_row(const double* src, double mult, Index w, double* out) {
    double x[kMaxBlock];
    int bad = 0;
    for (Index j = 0; j < w; ++j) {
        x[j] = mult * src[j];
        bad |= std::fabs(x[j]) <= 700.0 ? 0 : 1;
    }
    for (Index j = 0; j < w; ++j) out[j] = exp_poly(x[j]);
    if (bad)
        for (Index j = 0; j < w; ++j)
            if (!(std::fabs(x[j]) <= 700.0)) out[j] = std::exp(x[j]);
}

/// out[j] = log(src[j]) for j < w (src may equal out).
MISO_CEC_INLINE void log_row(const double* src, Index w, double* out) {
    int bad = 0;
    for (Index j = 0; j < w; ++j) bad |= src[j] >= 2.2250738585072014e-308 && src[j] <= 1.7976931348623157e308 ? 0 : 1;
    if (!bad) {
        for (Index j = 0; j < w; ++j) out[j] = log_poly(src[j]);
        return;
    }
    for (Index j = 0; j < w; ++j) {
        const double x = src[j];
        out[j] = x >= 2.2250738585072014e-308 && x <= 1.7976931348623157e308 ? log_poly(x) : std::log(x);
    }
}

MISO_CEC_INLINE void k_bent_cigar(const BaseArgs& a) {
    double* f = a.out;
    for (Index j = 0; j < a.w; ++j) f[j] = a.z[j] * a.z[j];
    for (int i = 1; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) f[j] += 1.0e6 * z[j] * z[j];
    }
}

MISO_CEC_INLINE void k_discus(const BaseArgs& a) {
    double* f = a.out;
    for (Index j = 0; j < a.w; ++j) f[j] = 1.0e6 * a.z[j] * a.z[j];
    for (int i = 1; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) f[j] += z[j] * z[j];
    }
}

MISO_CEC_INLINE void k_ellips(const BaseArgs& a) {
    double* f = a.out;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        const double e = a.c->ellips[std::size_t(i)];
        for (Index j = 0; j < a.w; ++j) f[j] += e * z[j] * z[j];
    }
}

// |z_i|^(i+1) by binary powering (the exponent is the same for every lane of column i):
// at most 2 log2(D) + 1 multiplications, relative error < 2e-15, inf where pow overflows too.
MISO_CEC_INLINE void k_sum_diff_pow(const BaseArgs& a) {
    double* f = a.out;
    double* b = a.tmp;
    double* p = a.tmp + a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            b[j] = std::fabs(z[j]);
            p[j] = 1.0;
        }
        for (unsigned e = unsigned(i + 1);; ) {
            if (e & 1u)
                for (Index j = 0; j < a.w; ++j) p[j] *= b[j];
            e >>= 1;
            if (!e) break;
            for (Index j = 0; j < a.w; ++j) b[j] *= b[j];
        }
        for (Index j = 0; j < a.w; ++j) f[j] = f[j] + p[j];
    }
}

MISO_CEC_INLINE void k_zakharov(const BaseArgs& a) {
    double* s1 = a.out;
    double* s2 = a.tmp;
    for (Index j = 0; j < a.w; ++j) s1[j] = s2[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        const double h = 0.5 * (i + 1);
        for (Index j = 0; j < a.w; ++j) {
            s1[j] = s1[j] + z[j] * z[j];
            s2[j] = s2[j] + h * z[j];
        }
    }
    for (Index j = 0; j < a.w; ++j) s1[j] = s1[j] + std::pow(s2[j], 2) + std::pow(s2[j], 4);
}

// Their z[0] += 1 and z[i+1] += 1 before each use: every coordinate is read as z + 1.
MISO_CEC_INLINE void k_rosenbrock(const BaseArgs& a) {
    double* f = a.out;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i + 1 < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        const double* zn = z + a.ld;
        for (Index j = 0; j < a.w; ++j) {
            const double zi = z[j] + 1.0, zj = zn[j] + 1.0;
            const double tmp1 = zi * zi - zj;
            const double tmp2 = zi - 1.0;
            f[j] += 100.0 * tmp1 * tmp1 + tmp2 * tmp2;
        }
    }
}

MISO_CEC_INLINE void k_rastrigin(const BaseArgs& a) {
    double* f = a.out;
    double* cs = a.tmp;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        cos2pi_row(z, 1.0, a.w, cs);
        for (Index j = 0; j < a.w; ++j) f[j] += (z[j] * z[j] - 10.0 * cs[j] + 10.0);
    }
}

// Pairs of the unrotated y: r = sqrt(y_i^2 + y_{i+1}^2), term sqrt(r)(1 + sin^2(50 r^0.2)).
MISO_CEC_INLINE void k_schaffer_f7(const BaseArgs& a) {
    double* f = a.out;
    double* r = a.tmp;
    double* p = a.tmp + a.ld;
    double* s = a.tmp + 2 * a.ld;
    double* q = a.tmp + 3 * a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i + 1 < a.n; ++i) {
        const double* y0 = a.aux + i * a.ld;
        const double* y1 = y0 + a.ld;
        for (Index j = 0; j < a.w; ++j) r[j] = y0[j] * y0[j] + y1[j] * y1[j];
        for (Index j = 0; j < a.w; ++j) r[j] = std::sqrt(r[j]);
        log_row(r, a.w, p);
        exp_row(p, 0.2, a.w, p);
        for (Index j = 0; j < a.w; ++j) p[j] = p[j] * (50.0 / (2.0 * kPi)) - 0.25;
        cos2pi_row(p, 1.0, a.w, s);
        for (Index j = 0; j < a.w; ++j) q[j] = std::sqrt(r[j]);
        for (Index j = 0; j < a.w; ++j) f[j] += q[j] + q[j] * s[j] * s[j];
    }
    const double m = a.n - 1;
    for (Index j = 0; j < a.w; ++j) f[j] = f[j] * f[j] / m / m;
}

MISO_CEC_INLINE void k_bi_rastrigin(const BaseArgs& a) {
    const int n = a.n;
    const double mu0 = 2.5, d = 1.0;
    const double s = 1.0 - 1.0 / (2.0 * std::pow(n + 20.0, 0.5) - 8.2);
    const double mu1 = -std::pow((mu0 * mu0 - d) / s, 0.5);
    double* t1 = a.out;
    double* t2 = a.tmp;
    double* cs = a.tmp + a.ld;
    double* cz = a.tmp + 2 * a.ld;
    for (Index j = 0; j < a.w; ++j) t1[j] = t2[j] = cz[j] = 0.0;
    for (int i = 0; i < n; ++i) {
        const double* zf = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            const double t = zf[j] + mu0;
            double tmp = t - mu0;
            t1[j] += tmp * tmp;
            tmp = t - mu1;
            t2[j] += tmp * tmp;
        }
        cos2pi_row(a.aux + i * a.ld, 1.0, a.w, cs);
        for (Index j = 0; j < a.w; ++j) cz[j] += cs[j];
    }
    for (Index j = 0; j < a.w; ++j) {
        double tmp2 = t2[j] * s;
        tmp2 += d * n;
        t1[j] = (t1[j] < tmp2 ? t1[j] : tmp2) + 10.0 * (n - cz[j]);
    }
}

// `minus` is 1 for CEC2017 (w = 1 + (z - 1)/4), 0 for CEC2022.
MISO_CEC_INLINE void k_levy(const BaseArgs& a, double minus) {
    double* f = a.out;
    double* p = a.tmp;
    double* sn = a.tmp + a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i + 1 < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) p[j] = (kPi * (1.0 + (z[j] - minus) / 4.0) + 1) * (1.0 / (2.0 * kPi)) - 0.25;
        cos2pi_row(p, 1.0, a.w, sn);  // sin(pi w + 1)
        for (Index j = 0; j < a.w; ++j) {
            const double wi = 1.0 + (z[j] - minus) / 4.0;
            f[j] = f[j] + (wi - 1) * (wi - 1) * (1 + 10 * (sn[j] * sn[j]));
        }
    }
    // term1 = sin^2(pi w_0) and term3's sin^2(2 pi w_{n-1}), the sines again as cos2pi.
    const double* z0 = a.z;
    const double* zl = a.z + (a.n - 1) * a.ld;
    double* s0 = a.tmp + 2 * a.ld;
    double* sl = a.tmp + 3 * a.ld;
    for (Index j = 0; j < a.w; ++j) {
        p[j] = (1.0 + (z0[j] - minus) / 4.0) * 0.5 - 0.25;
        sn[j] = (1.0 + (zl[j] - minus) / 4.0) - 0.25;
    }
    cos2pi_row(p, 1.0, a.w, s0);
    cos2pi_row(sn, 1.0, a.w, sl);
    for (Index j = 0; j < a.w; ++j) {
        const double wl = 1.0 + (zl[j] - minus) / 4.0;
        f[j] = s0[j] * s0[j] + f[j] + (wl - 1) * (wl - 1) * (1 + sl[j] * sl[j]);
    }
}

// Every branch of their code is coef * sin(sqrt(m)). fmod(|z|, 500) is computed exactly as
// |z| - 500 q with q = floor(|z|/500) (the rounded quotient is never below the true one, so q is
// at most one too large, which the r < 0 correction undoes; |z| - 500 q is then exact).
MISO_CEC_INLINE void k_schwefel(const BaseArgs& a) {
    constexpr double kRound = 6755399441055744.0;
    const int n = a.n;
    double* f = a.out;
    double* cf = a.tmp;
    double* am = a.tmp + a.ld;
    double* sn = a.tmp + 2 * a.ld;
    int bad[kMaxBlock];
    for (Index j = 0; j < a.w; ++j) {
        f[j] = 0.0;
        bad[j] = 0;
    }
    for (int i = 0; i < n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            const double zz = z[j] + 4.209687462275036e+002;
            const double az = std::fabs(zz);
            bad[j] |= az < 1.0e15 ? 0 : 1;
            const double v = az / 500.0;
            const double rn = (v + kRound) - kRound;
            const double q = rn - below(v, rn);
            double r = az - 500.0 * q;
            r += 500.0 * below(r, 0.0);
            const bool hi = zz > 500, lo = zz < -500;
            const double m = select(hi | lo, 500.0 - r, az);
            cf[j] = select(hi, m, select(lo, -500.0 + r, zz));
            am[j] = m;
        }
        for (Index j = 0; j < a.w; ++j) am[j] = std::sqrt(am[j]) * (1.0 / (2.0 * kPi)) - 0.25;
        cos2pi_row(am, 1.0, a.w, sn);
        for (Index j = 0; j < a.w; ++j) {
            const double zz = z[j] + 4.209687462275036e+002;
            double g = f[j] - cf[j] * sn[j];
            const double tmp = select(zz > 500, (zz - 500.0) / 100, (zz + 500.0) / 100);
            f[j] = select((zz > 500) | (zz < -500), g + tmp * tmp / n, g);
        }
    }
    for (Index j = 0; j < a.w; ++j) f[j] += 4.189828872724338e+002 * n;
    patch_lanes(Base::Schwefel, a, bad);
}

MISO_CEC_INLINE void k_ackley(const BaseArgs& a) {
    double* s1 = a.out;
    double* s2 = a.tmp;
    double* cs = a.tmp + a.ld;
    for (Index j = 0; j < a.w; ++j) s1[j] = s2[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        cos2pi_row(z, 1.0, a.w, cs);
        for (Index j = 0; j < a.w; ++j) {
            s1[j] += z[j] * z[j];
            s2[j] += cs[j];
        }
    }
    const double n = a.n;
    for (Index j = 0; j < a.w; ++j) {
        const double sum1 = -0.2 * std::sqrt(s1[j] / n);
        const double sum2 = s2[j] / n;
        s1[j] = kE - 20.0 * std::exp(sum1) - std::exp(sum2) + 20.0;
    }
}

// HGBat and HappyCat read z - 1 (their z[i] = z[i] - 1).
MISO_CEC_INLINE void k_hgbat_happycat(const BaseArgs& a, bool hgbat) {
    double* r2 = a.out;
    double* sz = a.tmp;
    for (Index j = 0; j < a.w; ++j) r2[j] = sz[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            const double v = z[j] - 1.0;
            r2[j] += v * v;
            sz[j] += v;
        }
    }
    const int n = a.n;
    for (Index j = 0; j < a.w; ++j) {
        const double r = r2[j], s = sz[j];
        r2[j] = hgbat ? std::pow(std::fabs(std::pow(r, 2.0) - std::pow(s, 2.0)), 2 * (1.0 / 4.0)) + (0.5 * r + s) / n + 0.5
                      : std::pow(std::fabs(r - n), 2 * (1.0 / 8.0)) + (0.5 * r + s) / n + 0.5;
    }
}

// Pairs (z_i, z_{i+1}) and the closing pair (z_{n-1}, z_0).
MISO_CEC_INLINE void k_escaffer6(const BaseArgs& a) {
    double* f = a.out;
    double* s2 = a.tmp;
    double* p = a.tmp + a.ld;
    double* sn = a.tmp + 2 * a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* x = a.z + i * a.ld;
        const double* y = a.z + ((i + 1) % a.n) * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            s2[j] = x[j] * x[j] + y[j] * y[j];
            p[j] = s2[j];
        }
        for (Index j = 0; j < a.w; ++j) p[j] = std::sqrt(p[j]) * (1.0 / (2.0 * kPi)) - 0.25;
        cos2pi_row(p, 1.0, a.w, sn);
        for (Index j = 0; j < a.w; ++j) {
            const double t1 = sn[j] * sn[j];
            const double t2 = 1.0 + 0.001 * s2[j];
            f[j] += 0.5 + (t1 - 0.5) / (t2 * t2);
        }
    }
}

// floor(y) as rint(y) - (rint(y) > y), exact for |y| < 2^51, so the 32-term sums vectorise.
MISO_CEC_INLINE void k_katsuura(const BaseArgs& a) {
    const Tables& t = tables();
    constexpr double kRound = 6755399441055744.0;
    double* f = a.out;
    double* temp = a.tmp;
    int bad[kMaxBlock];
    for (Index j = 0; j < a.w; ++j) {
        f[j] = 1.0;
        bad[j] = 0;
    }
    const double e = 10.0 / std::pow(1.0 * a.n, 1.2);
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            temp[j] = 0.0;
            bad[j] |= std::fabs(z[j]) < 1.0e5 ? 0 : 1;
        }
        for (int jj = 1; jj <= 32; ++jj) {
            const double p2 = t.pow2[jj], inv = 1.0 / p2;  // a power of two: x*inv == x/p2 exactly
            for (Index j = 0; j < a.w; ++j) {
                const double tmp2 = p2 * z[j];
                const double y = tmp2 + 0.5;
                const double rn = (y + kRound) - kRound;
                const double fl = rn - below(y, rn);
                temp[j] += std::fabs(tmp2 - fl) * inv;
            }
        }
        for (Index j = 0; j < a.w; ++j) temp[j] = 1.0 + (i + 1) * temp[j];
        log_row(temp, a.w, temp);
        exp_row(temp, e, a.w, temp);
        for (Index j = 0; j < a.w; ++j) f[j] *= temp[j];
    }
    const double tmp1 = 10.0 / a.n / a.n;
    for (Index j = 0; j < a.w; ++j) f[j] = f[j] * tmp1 - tmp1;
    patch_lanes(Base::Katsuura, a, bad);
}

// temp can reach 1e6 and more, where libm's cos takes its slow path; cos(temp) =
// cos2pi(temp/(2 pi)) (phase error ~ temp*1e-16, negligible next to temp^2/4000).
MISO_CEC_INLINE void k_grie_rosen(const BaseArgs& a) {
    double* f = a.out;
    double* tp = a.tmp;
    double* cs = a.tmp + a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* x = a.z + i * a.ld;
        const double* y = a.z + ((i + 1) % a.n) * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            const double u = x[j] + 1.0, v = y[j] + 1.0;  // their z += 1
            const double tmp1 = u * u - v;
            const double tmp2 = u - 1.0;
            tp[j] = 100.0 * tmp1 * tmp1 + tmp2 * tmp2;
        }
        cos2pi_row(tp, 1.0 / (2.0 * kPi), a.w, cs);
        for (Index j = 0; j < a.w; ++j) f[j] += (tp[j] * tp[j]) / 4000.0 - cs[j] + 1.0;
    }
}

MISO_CEC_INLINE void k_weierstrass(const BaseArgs& a) {
    const Tables& t = tables();
    double* f = a.out;
    double* u = a.tmp;
    double* s = a.tmp + a.ld;
    double* cs = a.tmp + 2 * a.ld;
    for (Index j = 0; j < a.w; ++j) f[j] = 0.0;
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        for (Index j = 0; j < a.w; ++j) {
            u[j] = z[j] + 0.5;
            s[j] = 0.0;
        }
        double p3 = 1.0;
        for (int k = 0; k <= 20; ++k, p3 *= 3.0) {
            // (2*pi*3^k)*(z + 0.5) in their code: here 3^k*(z + 0.5) turns.
            cos2pi_row_fused(u, p3, a.w, cs);
            for (Index j = 0; j < a.w; ++j) s[j] += t.weier_a[k] * cs[j];
        }
        for (Index j = 0; j < a.w; ++j) f[j] += s[j];
    }
    for (Index j = 0; j < a.w; ++j) f[j] = f[j] - a.n * t.weier_sum2;
}

MISO_CEC_INLINE void k_griewank(const BaseArgs& a) {
    double* s = a.out;
    double* p = a.tmp;
    double* q = a.tmp + a.ld;
    double* cs = a.tmp + 2 * a.ld;
    for (Index j = 0; j < a.w; ++j) {
        s[j] = 0.0;
        p[j] = 1.0;
    }
    for (int i = 0; i < a.n; ++i) {
        const double* z = a.z + i * a.ld;
        const double g = a.c->griewank[std::size_t(i)];
        for (Index j = 0; j < a.w; ++j) q[j] = z[j] / g;
        cos2pi_row(q, 1.0 / (2.0 * kPi), a.w, cs);
        for (Index j = 0; j < a.w; ++j) {
            s[j] += z[j] * z[j];
            p[j] *= cs[j];
        }
    }
    for (Index j = 0; j < a.w; ++j) s[j] = 1.0 + s[j] / 4000.0 - p[j];
}

/// Basic function `b` on a block (every lane), by its kernel.
MISO_CEC_INLINE void base_kernels(Base b, const BaseArgs& a) {
    switch (b) {
        case Base::BentCigar: k_bent_cigar(a); return;
        case Base::SumDiffPow: k_sum_diff_pow(a); return;
        case Base::Zakharov: k_zakharov(a); return;
        case Base::Rosenbrock: k_rosenbrock(a); return;
        case Base::Rastrigin: k_rastrigin(a); return;
        case Base::SchafferF7: k_schaffer_f7(a); return;
        case Base::BiRastrigin: k_bi_rastrigin(a); return;
        case Base::Levy2017: k_levy(a, 1.0); return;
        case Base::Levy2022: k_levy(a, 0.0); return;
        case Base::Schwefel: k_schwefel(a); return;
        case Base::Ellips: k_ellips(a); return;
        case Base::Ackley: k_ackley(a); return;
        case Base::HGBat: k_hgbat_happycat(a, true); return;
        case Base::HappyCat: k_hgbat_happycat(a, false); return;
        case Base::EScaffer6: k_escaffer6(a); return;
        case Base::Katsuura: k_katsuura(a); return;
        case Base::GrieRosen: k_grie_rosen(a); return;
        case Base::Discus: k_discus(a); return;
        case Base::Weierstrass: k_weierstrass(a); return;
        case Base::Griewank: k_griewank(a); return;
    }
}

// ---- the rotation --------------------------------------------------------------------------
//
// Z(:, i) = sum_k M(i, k) Y(:, k) on point-minor blocks: for each point the sum over k runs in
// the organisers' order starting from 0, so every lane computes exactly their z_i (with FMA on
// the AVX2 / AVX-512 paths: one rounding per term instead of two). Blocks of ld >= JB points go
// through register blocks of 4 output coordinates x JB points (at the FMA units' throughput on
// the development machine); fewer points go coordinate-vector-wise, point by point.

template <bool Fma>
MISO_CEC_INLINE double madd(double a, double b, double c) {
#if defined(__GNUC__)
    if constexpr (Fma) return __builtin_fma(a, b, c);
#endif
    return a * b + c;
}

/// One point at a time: z += y_k * M(:, k) over k (vectorised over the coordinates).
template <bool Fma>
MISO_CEC_INLINE void rotate_points(const double* M, Index d, const double* Y, Index ld, Index np, double* Z) {
    double zc[128];
    for (Index j = 0; j < np; ++j) {
        for (Index i = 0; i < d; ++i) zc[i] = 0.0;
        for (Index k = 0; k < d; ++k) {
            const double yk = Y[k * ld + j];
            const double* m = M + k * d;
            for (Index i = 0; i < d; ++i) zc[i] = madd<Fma>(yk, m[i], zc[i]);
        }
        for (Index i = 0; i < d; ++i) Z[i * ld + j] = zc[i];
    }
}

#if MISO_CEC_ISA_LEVEL == 0
inline constexpr Index kRotBlock = 4;
inline constexpr bool kFma = false;
/// Plain C++ register blocks (the baseline build; the compiler vectorises the lanes).
template <int R>
MISO_CEC_INLINE void rotate_rows(const double* M, Index d, const double* Y, Index ld, double* Z, Index i, Index j0) {
    constexpr int JB = 4;
    double acc[R][JB];
    for (int r = 0; r < R; ++r)
        for (int l = 0; l < JB; ++l) acc[r][l] = 0.0;
    for (Index k = 0; k < d; ++k) {
        const double* y = Y + k * ld + j0;
        const double* m = M + k * d + i;
        for (int r = 0; r < R; ++r)
            for (int l = 0; l < JB; ++l) acc[r][l] = madd<false>(y[l], m[r], acc[r][l]);
    }
    for (int r = 0; r < R; ++r)
        for (int l = 0; l < JB; ++l) Z[(i + r) * ld + j0 + l] = acc[r][l];
}

#elif MISO_CEC_ISA_LEVEL == 1
inline constexpr Index kRotBlock = 8;
inline constexpr bool kFma = true;
template <int R>
MISO_CEC_INLINE void rotate_rows(const double* M, Index d, const double* Y, Index ld, double* Z, Index i, Index j0) {
    __m256d acc[R][2];
    for (int r = 0; r < R; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_pd();
    for (Index k = 0; k < d; ++k) {
        const __m256d y0 = _mm256_loadu_pd(Y + k * ld + j0), y1 = _mm256_loadu_pd(Y + k * ld + j0 + 4);
        const double* m = M + k * d + i;
        for (int r = 0; r < R; ++r) {
            const __m256d mr = _mm256_broadcast_sd(m + r);
            acc[r][0] = _mm256_fmadd_pd(y0, mr, acc[r][0]);
            acc[r][1] = _mm256_fmadd_pd(y1, mr, acc[r][1]);
        }
    }
    for (int r = 0; r < R; ++r) {
        _mm256_storeu_pd(Z + (i + r) * ld + j0, acc[r][0]);
        _mm256_storeu_pd(Z + (i + r) * ld + j0 + 4, acc[r][1]);
    }
}

#else
inline constexpr Index kRotBlock = 16;
inline constexpr bool kFma = true;
template <int R>
MISO_CEC_INLINE void rotate_rows(const double* M, Index d, const double* Y, Index ld, double* Z, Index i, Index j0) {
    __m512d acc[R][2];
    for (int r = 0; r < R; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_pd();
    for (Index k = 0; k < d; ++k) {
        const __m512d y0 = _mm512_loadu_pd(Y + k * ld + j0), y1 = _mm512_loadu_pd(Y + k * ld + j0 + 8);
        const double* m = M + k * d + i;
        for (int r = 0; r < R; ++r) {
            const __m512d mr = _mm512_set1_pd(m[r]);
            acc[r][0] = _mm512_fmadd_pd(y0, mr, acc[r][0]);
            acc[r][1] = _mm512_fmadd_pd(y1, mr, acc[r][1]);
        }
    }
    for (int r = 0; r < R; ++r) {
        _mm512_storeu_pd(Z + (i + r) * ld + j0, acc[r][0]);
        _mm512_storeu_pd(Z + (i + r) * ld + j0 + 8, acc[r][1]);
    }
}

#endif

/// Z = M Y on a point-minor block (kRotBlock points per register block; fewer points, or an ld
/// that is not a multiple of it, go point by point with the same per-point operations).
MISO_CEC_ENTRY void rotate(const double* M, Index d, const double* Y, Index ld, Index np, double* Z) {
    if (np < kRotBlock || ld % kRotBlock != 0) {
        rotate_points<kFma>(M, d, Y, ld, np, Z);
        return;
    }
    for (Index j0 = 0; j0 < ld; j0 += kRotBlock) {
        Index i = 0;
        for (; i + 4 <= d; i += 4) rotate_rows<4>(M, d, Y, ld, Z, i, j0);
        for (; i < d; ++i) rotate_rows<1>(M, d, Y, ld, Z, i, j0);
    }
}

/// Basic function `b` on a block.
MISO_CEC_ENTRY void base(Base b, const BaseArgs& a) { base_kernels(b, a); }

/// What this variant was compiled for: the instruction set its target pragma enabled and the
/// source file that compiled it (the translation unit, not this header).
MISO_CEC_ENTRY KernelBuild build() {
    static const char* const isa = MISO_CEC_ISA_LEVEL == 2 ? "avx512f avx2 fma" : MISO_CEC_ISA_LEVEL == 1 ? "avx2 fma" : "baseline";
    return KernelBuild{isa, __BASE_FILE__};
}

}  // namespace miso::detail::cec::MISO_CEC_ISA
