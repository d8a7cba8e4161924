// Building blocks shared by the CEC2017 and CEC2022 suites: the basic functions, the shift /
// scale / rotation step, hybrid and composition functions, and the Problem class.
//
// Every expression follows the organisers' C code (cec17_func.cpp, cec22_test_func.cpp)
// operation by operation, so that values agree to rounding; the quirks of that code that change
// values are reproduced on purpose and listed in docs/cec.md. Batch evaluation shifts and
// scales the whole population at once and rotates it with one matrix product.
#pragma once

#include "miso/core/problem.hpp"
#include "miso/core/types.hpp"
#include "miso/problems/cec_data.hpp"

#include <Eigen/LU>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#endif

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace miso {

/// Which code evaluates the CEC functions. Plain: the organisers' per-point loops and libm calls
/// (bit-identical to their code, the slowest). Generic: the vectorised kernels compiled for the
/// build's baseline instruction set. Avx2, Avx512: the same kernels compiled for AVX2+FMA or
/// AVX-512 (x86 with GCC or Clang), chosen at run time when the CPU has them. Avx2 and Avx512
/// give identical bits; Generic (no FMA) and Plain differ from them by rounding only (docs/cec.md
/// gives the measured bounds); for a given kernel values do not depend on the batch size, the
/// position of a point in it or the thread count.
enum class CecKernel { Plain, Generic, Avx2, Avx512 };

inline const char* cec_kernel_name(CecKernel k) {
    switch (k) {
        case CecKernel::Plain: return "plain";
        case CecKernel::Generic: return "generic";
        case CecKernel::Avx2: return "avx2";
        case CecKernel::Avx512: return "avx512";
    }
    return "?";
}

namespace detail::cec {

// The organisers' constants (PI and E as written in their code round to these doubles).
inline constexpr double kPi = 3.1415926535897932384626433832795029;
inline constexpr double kE = 2.7182818284590452353602874713526625;
inline constexpr double kInf = 1.0e99;  // their INF macro: a finite weight for d_i = 0

/// The basic functions. Each reads the shifted, scaled (and usually rotated) vector z.
enum class Base {
    BentCigar, SumDiffPow, Zakharov, Rosenbrock, Rastrigin, SchafferF7, BiRastrigin, Levy2017,
    Levy2022, Schwefel, Ellips, Ackley, HGBat, HappyCat, EScaffer6, Katsuura, GrieRosen, Discus,
    Weierstrass, Griewank
};

/// The scale each basic function applies to x - o before rotating ("sh_rate" in their code).
inline double base_scale(Base b) {
    switch (b) {
        case Base::Rosenbrock: return 2.048 / 100.0;
        case Base::Rastrigin: return 5.12 / 100.0;
        case Base::BiRastrigin: return 10.0 / 100.0;
        case Base::Schwefel: return 1000.0 / 100.0;
        case Base::HGBat:
        case Base::HappyCat:
        case Base::Katsuura:
        case Base::GrieRosen: return 5.0 / 100.0;
        case Base::Weierstrass: return 0.5 / 100.0;
        case Base::Griewank: return 600.0 / 100.0;
        default: return 1.0;
    }
}

/// Per-dimension constants hoisted out of the loops (the same doubles their code recomputes).
struct Consts {
    explicit Consts(int n) : ellips(n), griewank(n) {
        for (int i = 0; i < n; ++i) {
            ellips[i] = std::pow(10.0, 6.0 * i / (n - 1));
            griewank[i] = std::sqrt(1.0 + i);
        }
    }
    std::vector<double> ellips, griewank;
};

struct Tables {
    Tables() {
        for (int j = 0; j <= 20; ++j) {
            weier_a[j] = std::pow(0.5, j);
            weier_c[j] = 2.0 * kPi * std::pow(3.0, j);
            weier_sum2 += weier_a[j] * std::cos(2.0 * kPi * std::pow(3.0, j) * 0.5);
        }
        for (int j = 1; j <= 32; ++j) pow2[j] = std::pow(2.0, j);
    }
    double weier_a[21]{}, weier_c[21]{}, weier_sum2 = 0.0, pow2[33]{};
};
inline const Tables& tables() {
    static const Tables t;
    return t;
}

// ---- basic functions on one vector z of length n (z may be modified: it is scratch) ----------

inline double bent_cigar(const double* z, int n) {
    double f = z[0] * z[0];
    for (int i = 1; i < n; ++i) f += std::pow(10.0, 6.0) * z[i] * z[i];
    return f;
}

inline double discus(const double* z, int n) {
    double f = std::pow(10.0, 6.0) * z[0] * z[0];
    for (int i = 1; i < n; ++i) f += z[i] * z[i];
    return f;
}

inline double ellips(const double* z, int n, const Consts& c) {
    double f = 0.0;
    for (int i = 0; i < n; ++i) f += c.ellips[i] * z[i] * z[i];
    return f;
}

// Sum of different powers (CEC2017 F2). Their `abs(xi)` resolves to the double overload with
// g++/libstdc++, i.e. fabs.
inline double sum_diff_pow(const double* z, int n) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum = sum + std::pow(std::fabs(z[i]), i + 1);
    return sum;
}

inline double zakharov(const double* z, int n) {
    double sum1 = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
        sum1 = sum1 + z[i] * z[i];
        sum2 = sum2 + 0.5 * (i + 1) * z[i];
    }
    return sum1 + std::pow(sum2, 2) + std::pow(sum2, 4);
}

inline double rosenbrock(double* z, int n) {
    double f = 0.0;
    z[0] += 1.0;  // shift to the origin of the unshifted function
    for (int i = 0; i < n - 1; ++i) {
        z[i + 1] += 1.0;
        const double tmp1 = z[i] * z[i] - z[i + 1];
        const double tmp2 = z[i] - 1.0;
        f += 100.0 * tmp1 * tmp1 + tmp2 * tmp2;
    }
    return f;
}

inline double rastrigin(const double* z, int n) {
    double f = 0.0;
    for (int i = 0; i < n; ++i) f += (z[i] * z[i] - 10.0 * std::cos(2.0 * kPi * z[i]) + 10.0);
    return f;
}

// Schaffer F7 as the organisers compute it: on the *unrotated* vector y (their global y), not
// on z. At top level y = x - o; inside a hybrid y is the start of the shuffled vector.
inline double schaffer_f7(const double* y, int n) {
    double f = 0.0;
    for (int i = 0; i < n - 1; ++i) {
        const double zi = std::pow(y[i] * y[i] + y[i + 1] * y[i + 1], 0.5);
        const double tmp = std::sin(50.0 * std::pow(zi, 0.2));
        const double r = std::pow(zi, 0.5);
        f += r + r * tmp * tmp;
    }
    return f * f / (n - 1) / (n - 1);
}

// Lunacek bi-Rastrigin. `zf` is 2*y with the sign of component i flipped where o[i] < 0 (o the
// full shift vector even inside a hybrid); `c` is what the cosine term reads: M*zf at top level,
// zf itself inside a hybrid (their r_flag = 0).
inline double bi_rastrigin(const double* zf, const double* c, int n) {
    const double mu0 = 2.5, d = 1.0;
    const double s = 1.0 - 1.0 / (2.0 * std::pow(n + 20.0, 0.5) - 8.2);
    const double mu1 = -std::pow((mu0 * mu0 - d) / s, 0.5);
    double tmp1 = 0.0, tmp2 = 0.0;
    for (int i = 0; i < n; ++i) {
        const double t = zf[i] + mu0;
        double tmp = t - mu0;
        tmp1 += tmp * tmp;
        tmp = t - mu1;
        tmp2 += tmp * tmp;
    }
    tmp2 *= s;
    tmp2 += d * n;
    double tmp = 0.0;
    for (int i = 0; i < n; ++i) tmp += std::cos(2.0 * kPi * c[i]);
    return (tmp1 < tmp2 ? tmp1 : tmp2) + 10.0 * (n - tmp);
}

// Levy. CEC2017 uses w = 1 + (z - 1)/4 (so f(o) != F*: the minimum is at z = 1), CEC2022
// w = 1 + (z - 0)/4. `minus` is that 1 or 0.
inline double levy(const double* z, int n, double minus) {
    auto w = [&](int i) { return 1.0 + (z[i] - minus) / 4.0; };
    const double term1 = std::pow(std::sin(kPi * w(0)), 2);
    const double wl = w(n - 1);
    const double term3 = std::pow(wl - 1, 2) * (1 + std::pow(std::sin(2 * kPi * wl), 2));
    double sum = 0.0;
    for (int i = 0; i < n - 1; ++i) {
        const double wi = w(i);
        sum = sum + std::pow(wi - 1, 2) * (1 + 10 * std::pow(std::sin(kPi * wi + 1), 2));
    }
    return term1 + sum + term3;
}

inline double schwefel(double* z, int n) {
    double f = 0.0;
    for (int i = 0; i < n; ++i) {
        z[i] += 4.209687462275036e+002;
        if (z[i] > 500) {
            const double m = 500.0 - std::fmod(z[i], 500);
            f -= m * std::sin(std::pow(m, 0.5));
            const double tmp = (z[i] - 500.0) / 100;
            f += tmp * tmp / n;
        } else if (z[i] < -500) {
            const double r = std::fmod(std::fabs(z[i]), 500);
            f -= (-500.0 + r) * std::sin(std::pow(500.0 - r, 0.5));
            const double tmp = (z[i] + 500.0) / 100;
            f += tmp * tmp / n;
        } else {
            f -= z[i] * std::sin(std::pow(std::fabs(z[i]), 0.5));
        }
    }
    f += 4.189828872724338e+002 * n;
    return f;
}

inline double ackley(const double* z, int n) {
    double sum1 = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
        sum1 += z[i] * z[i];
        sum2 += std::cos(2.0 * kPi * z[i]);
    }
    sum1 = -0.2 * std::sqrt(sum1 / n);
    sum2 /= n;
    return kE - 20.0 * std::exp(sum1) - std::exp(sum2) + 20.0;
}

inline double hgbat(double* z, int n) {
    double r2 = 0.0, sum_z = 0.0;
    for (int i = 0; i < n; ++i) {
        z[i] = z[i] - 1.0;
        r2 += z[i] * z[i];
        sum_z += z[i];
    }
    return std::pow(std::fabs(std::pow(r2, 2.0) - std::pow(sum_z, 2.0)), 2 * (1.0 / 4.0)) +
           (0.5 * r2 + sum_z) / n + 0.5;
}

inline double happycat(double* z, int n) {
    double r2 = 0.0, sum_z = 0.0;
    for (int i = 0; i < n; ++i) {
        z[i] = z[i] - 1.0;
        r2 += z[i] * z[i];
        sum_z += z[i];
    }
    return std::pow(std::fabs(r2 - n), 2 * (1.0 / 8.0)) + (0.5 * r2 + sum_z) / n + 0.5;
}

inline double escaffer6(const double* z, int n) {
    double f = 0.0;
    auto term = [](double a, double b) {
        double t1 = std::sin(std::sqrt(a * a + b * b));
        t1 = t1 * t1;
        const double t2 = 1.0 + 0.001 * (a * a + b * b);
        return 0.5 + (t1 - 0.5) / (t2 * t2);
    };
    for (int i = 0; i < n - 1; ++i) f += term(z[i], z[i + 1]);
    f += term(z[n - 1], z[0]);
    return f;
}

inline double katsuura(const double* z, int n) {
    const Tables& t = tables();
    double f = 1.0;
    const double tmp3 = std::pow(1.0 * n, 1.2);
    for (int i = 0; i < n; ++i) {
        double temp = 0.0;
        for (int j = 1; j <= 32; ++j) {
            const double tmp2 = t.pow2[j] * z[i];
            temp += std::fabs(tmp2 - std::floor(tmp2 + 0.5)) / t.pow2[j];
        }
        f *= std::pow(1.0 + (i + 1) * temp, 10.0 / tmp3);
    }
    const double tmp1 = 10.0 / n / n;
    return f * tmp1 - tmp1;
}

inline double grie_rosen(double* z, int n) {
    double f = 0.0;
    z[0] += 1.0;
    for (int i = 0; i < n - 1; ++i) {
        z[i + 1] += 1.0;
        const double tmp1 = z[i] * z[i] - z[i + 1];
        const double tmp2 = z[i] - 1.0;
        const double temp = 100.0 * tmp1 * tmp1 + tmp2 * tmp2;
        f += (temp * temp) / 4000.0 - std::cos(temp) + 1.0;
    }
    const double tmp1 = z[n - 1] * z[n - 1] - z[0];
    const double tmp2 = z[n - 1] - 1.0;
    const double temp = 100.0 * tmp1 * tmp1 + tmp2 * tmp2;
    f += (temp * temp) / 4000.0 - std::cos(temp) + 1.0;
    return f;
}

inline double weierstrass(const double* z, int n) {
    const Tables& t = tables();
    double f = 0.0;
    for (int i = 0; i < n; ++i) {
        double sum = 0.0;
        for (int j = 0; j <= 20; ++j) sum += t.weier_a[j] * std::cos(t.weier_c[j] * (z[i] + 0.5));
        f += sum;
    }
    return f - n * t.weier_sum2;
}

inline double griewank(const double* z, int n, const Consts& c) {
    double s = 0.0, p = 1.0;
    for (int i = 0; i < n; ++i) {
        s += z[i] * z[i];
        p *= std::cos(z[i] / c.griewank[i]);
    }
    return 1.0 + s / 4000.0 - p;
}

/// A basic function on v (already shifted, scaled, rotated as the function requires; modified).
/// `y` is the unrotated vector Schaffer F7 reads; `osign` the shift vector bi-Rastrigin takes its
/// signs from (used only inside hybrids, where v is not yet scaled for it).
inline double eval_base(Base b, double* v, int n, const Consts& c, const double* y) {
    switch (b) {
        case Base::BentCigar: return bent_cigar(v, n);
        case Base::SumDiffPow: return sum_diff_pow(v, n);
        case Base::Zakharov: return zakharov(v, n);
        case Base::Rosenbrock: return rosenbrock(v, n);
        case Base::Rastrigin: return rastrigin(v, n);
        case Base::SchafferF7: return schaffer_f7(y, n);
        case Base::Levy2017: return levy(v, n, 1.0);
        case Base::Levy2022: return levy(v, n, 0.0);
        case Base::Schwefel: return schwefel(v, n);
        case Base::Ellips: return ellips(v, n, c);
        case Base::Ackley: return ackley(v, n);
        case Base::HGBat: return hgbat(v, n);
        case Base::HappyCat: return happycat(v, n);
        case Base::EScaffer6: return escaffer6(v, n);
        case Base::Katsuura: return katsuura(v, n);
        case Base::GrieRosen: return grie_rosen(v, n);
        case Base::Discus: return discus(v, n);
        case Base::Weierstrass: return weierstrass(v, n);
        case Base::Griewank: return griewank(v, n, c);
        case Base::BiRastrigin: break;  // needs both vectors: handled by the callers
    }
    throw std::logic_error("eval_base: unhandled basic function");
}


// ---- function descriptions -------------------------------------------------------------------

/// A hybrid function: the rotated vector is permuted, cut into groups of ceil(p_k*D) variables
/// (the last group takes the rest) and each group goes to its own basic function.
struct HybridSpec {
    int n = 0;
    double p[6]{};
    Base base[6]{};
};

/// One component of a composition: a basic function (rotated unless `rotate` is false) or a
/// hybrid, times lambda = num/den (their `fit = num*fit/den`; no scaling when den == 0).
struct Part {
    bool hybrid = false;
    Base base = Base::Rastrigin;
    HybridSpec hyb{};
    bool rotate = true;
    double num = 0.0, den = 0.0;
};

struct CompositionSpec {
    int n = 0;
    double delta[6]{};
    double bias[6]{};
    Part part[6];
};

/// What a CEC function is, once its number is known.
struct FunctionSpec {
    enum class Kind { Simple, Hybrid, Composition } kind = Kind::Simple;
    Base base = Base::Rastrigin;  // Simple
    HybridSpec hyb{};             // Hybrid
    CompositionSpec comp{};       // Composition
    double bias = 0.0;            // F*
};

/// Group sizes ceil(p_k*D) (computed in double exactly like their code: 0.3*10 rounds up to 4).
inline std::vector<int> hybrid_sizes(const HybridSpec& h, int dim) {
    std::vector<int> g(h.n);
    int used = 0;
    for (int k = 0; k < h.n - 1; ++k) {
        g[k] = int(std::ceil(h.p[k] * dim));
        used += g[k];
    }
    g[h.n - 1] = dim - used;
    return g;
}

// ---- population kernels -----------------------------------------------------------------------
//
// The vectorised paths lay a block of points out "point-minor": coordinate i of the block's
// points is one contiguous column of `ld` lanes (ld >= the number of points, the extra lanes
// are zero). Every loop then runs over the points, so the sums over coordinates that every basic
// function ends with are vectorised across points while each point's own sum keeps the
// organisers' order. Consequences: a point's value does not depend on which lane, block or thread
// it is evaluated in, and the vector width (AVX2 or AVX-512) does not change any value; only the
// use of FMA (one rounding instead of two: Generic has none) does.
//
// One kernel per basic function (k_<name>, cec_kernels.hpp), compiled three times by
// cec_kernel_variants.hpp: for the build's baseline ISA, for AVX2+FMA and for AVX-512 (x86 with
// GCC or Clang), chosen at run time (see CecKernel). The per-element libm calls of the
// organisers' code are replaced by branch-free code the compiler vectorises: cos(2*pi*t) by
// cos2pi (exact reduction to [-1/8, 1/8] turns, Taylor polynomials, error ~1e-16), sin(a) as
// cos2pi(a/(2*pi) - 1/4), pow(v, 0.5) by sqrt, pow(v, c) by exp(c*log v) (own polynomials),
// floor and fmod by exact round-to-integer tricks. Arguments outside the ranges these are exact
// for (only far outside the box) take the libm kernel.

#if defined(__GNUC__)
#define MISO_CEC_INLINE inline __attribute__((always_inline))
#else
#define MISO_CEC_INLINE inline
#endif

/// Largest block of points a kernel call handles (evaluate_batch cuts populations into blocks).
inline constexpr Index kMaxBlock = 64;
/// The lane multiple of a block with fewer points than a register block of the rotation.
inline constexpr Index kLane = Eigen::internal::packet_traits<double>::size;

/// What a basic-function kernel reads and writes.
struct BaseArgs {
    const double* z;    // n columns of ld lanes: the shifted, scaled (rotated) coordinates
    const double* aux;  // Schaffer F7: the unrotated vectors; bi-Rastrigin: what the cosine term reads
    Index ld;           // column stride
    Index w;            // lanes to compute (a multiple of kLane, <= ld)
    int n;              // coordinates
    const Consts* c;
    double* out;        // w values
    double* tmp;        // scratch, 4*ld doubles, aligned like Eigen's allocations
};

/// The organisers' libm code for lane j (also the fallback for arguments out of range).
inline double libm_lane(Base b, const BaseArgs& a, Index j) {
    double v[128], y[128];
    for (int i = 0; i < a.n; ++i) {
        v[i] = a.z[i * a.ld + j];
        y[i] = a.aux ? a.aux[i * a.ld + j] : 0.0;
    }
    return b == Base::BiRastrigin ? bi_rastrigin(v, y, a.n) : eval_base(b, v, a.n, *a.c, y);
}

/// The organisers' libm code, point by point (the Plain kernel).
inline void k_libm(Base b, const BaseArgs& a) {
    for (Index j = 0; j < a.w; ++j) a.out[j] = libm_lane(b, a, j);
}

/// Lanes flagged in `bad` (arguments the vectorised code is not exact for, far outside the box)
/// are recomputed with libm, so a point's value never depends on the other points of its block.
inline void patch_lanes(Base b, const BaseArgs& a, const int* bad) {
    for (Index j = 0; j < a.w; ++j)
        if (bad[j]) a.out[j] = libm_lane(b, a, j);
}

#if defined(__GNUC__) && defined(__x86_64__)
#define MISO_CEC_X86_KERNELS 1
#endif

// Code whose rounding must not depend on where the compiler puts it: one rounding per operation,
// no FMA contraction, whatever the ISA and the -ffp-contract of the build.
#if defined(__clang__)
#define MISO_CEC_EXACT_NOINLINE __attribute__((noinline))
#define MISO_CEC_EXACT_BODY _Pragma("clang fp contract(off)")
#elif defined(__GNUC__)
#define MISO_CEC_EXACT_NOINLINE __attribute__((noinline, optimize("fp-contract=off")))
#define MISO_CEC_EXACT_BODY
#else
#define MISO_CEC_EXACT_NOINLINE
#define MISO_CEC_EXACT_BODY
#endif

/// What a kernel variant was compiled for (reported by cec_kernel_builds()).
struct KernelBuild {
    const char* isa;   // the instruction-set extensions enabled where it was compiled
    const char* unit;  // the source file that compiled it
};

#if defined(MISO_CEC_KERNELS_EXTERN)
// Defined in one separate source file (see cec_kernel_variants.hpp).
#define MISO_CEC_DECLARE_VARIANT(ns)                                                                  \
    namespace ns {                                                                                    \
    void rotate(const double* M, Index d, const double* Y, Index ld, Index np, double* Z);           \
    void base(Base b, const BaseArgs& a);                                                             \
    KernelBuild build();                                                                              \
    }
MISO_CEC_DECLARE_VARIANT(generic)
#if defined(MISO_CEC_X86_KERNELS)
MISO_CEC_DECLARE_VARIANT(avx2)
MISO_CEC_DECLARE_VARIANT(avx512)
#endif
#undef MISO_CEC_DECLARE_VARIANT
}  // namespace detail::cec
}  // namespace miso
#else
}  // namespace detail::cec
}  // namespace miso
#include "miso/problems/cec_kernel_variants.hpp"
#endif

namespace miso {
namespace detail::cec {


/// The kernels of one instruction set.
struct KernelSet {
    void (*rotate)(const double* M, Index d, const double* Y, Index ld, Index np, double* Z);
    void (*base)(Base b, const BaseArgs& a);
    Index block;  // points per register block of the rotation (ld is rounded up to it)
};

/// The organisers' rotation loop, point by point (the Plain kernel).
inline void rotate_plain(const double* M, Index d, const double* Y, Index ld, Index np, double* Z) {
    for (Index j = 0; j < np; ++j)
        for (Index i = 0; i < d; ++i) {
            double acc = 0.0;
            for (Index k = 0; k < d; ++k) acc = acc + Y[k * ld + j] * M[k * d + i];
            Z[i * ld + j] = acc;
        }
}

inline const KernelSet& kernel_set(CecKernel k) {
    static const KernelSet plain{rotate_plain, k_libm, 1};
    static const KernelSet generic{generic::rotate, generic::base, 4 > kLane ? 4 : kLane};
#if defined(MISO_CEC_X86_KERNELS)
    static const KernelSet avx2{avx2::rotate, avx2::base, 8 > kLane ? 8 : kLane};
    static const KernelSet avx512{avx512::rotate, avx512::base, 16};
    if (k == CecKernel::Avx2) return avx2;
    if (k == CecKernel::Avx512) return avx512;
#endif
    return k == CecKernel::Plain ? plain : generic;
}

inline bool cec_kernel_supported(CecKernel k) {
#if defined(MISO_CEC_X86_KERNELS)
    if (k == CecKernel::Avx2 || k == CecKernel::Avx512) {
        __builtin_cpu_init();
        const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
        return k == CecKernel::Avx2 ? avx2 : avx2 && __builtin_cpu_supports("avx512f");
    }
#else
    if (k == CecKernel::Avx2 || k == CecKernel::Avx512) return false;
#endif
    return true;
}

/// The kernel called `name` (plain, generic, avx2, avx512); std::invalid_argument naming `what`
/// and the bad value otherwise.
inline CecKernel cec_kernel_parse(const std::string& name, const std::string& what) {
    for (CecKernel k : {CecKernel::Plain, CecKernel::Generic, CecKernel::Avx2, CecKernel::Avx512})
        if (name == cec_kernel_name(k)) return k;
    throw std::invalid_argument(what + " must be one of plain, generic, avx2, avx512, got '" + name + "'");
}

inline CecKernel cec_kernel_from_environment() {
    const char* env = std::getenv("MISO_CEC_KERNEL");
    if (env && *env) {
        const std::string s = env;
        const CecKernel k = cec_kernel_parse(s, "MISO_CEC_KERNEL");
        if (!cec_kernel_supported(k))
            throw std::invalid_argument("MISO_CEC_KERNEL=" + s + ": this CPU has no " + s + " support");
        return k;
    }
    if (cec_kernel_supported(CecKernel::Avx512)) return CecKernel::Avx512;
    if (cec_kernel_supported(CecKernel::Avx2)) return CecKernel::Avx2;
    return CecKernel::Generic;
}

inline std::atomic<int>& cec_kernel_slot() {
    static std::atomic<int> slot{int(cec_kernel_from_environment())};
    return slot;
}
// ---- evaluation ------------------------------------------------------------------------------

/// Scratch of one evaluation thread (reused between calls to avoid allocation). The matrices
/// are point-minor blocks: ld rows (lanes), one column per coordinate.
struct Workspace {
    Mat xt, y, z, r, p, seg, comp, dist;
    Vec tmp, fit, total;
};

/// The value of one CEC case (function and dimension, with its data) on a block of points,
/// through the kernels of a chosen instruction set.
class CaseFunction {
public:
    CaseFunction(const FunctionSpec& spec, std::shared_ptr<const CecCaseData> data)
        : m_spec(spec), m_data(std::move(data)), m_dim(m_data->dim) {
        if (m_dim > 128) throw std::invalid_argument("CEC functions are defined up to D = 100");
        for (int n = 1; n <= m_dim; ++n) m_consts.emplace_back(n);
        if (spec.kind == FunctionSpec::Kind::Hybrid) m_sizes = hybrid_sizes(spec.hyb, m_dim);
        if (spec.kind == FunctionSpec::Kind::Composition) {
            for (int c = 0; c < spec.comp.n; ++c) {
                if (spec.comp.part[c].hybrid)
                    m_part_sizes.push_back(hybrid_sizes(spec.comp.part[c].hyb, m_dim));
                else
                    m_part_sizes.emplace_back();
            }
        }
    }

    /// f of the columns of X (at most kMaxBlock of them).
    void operator()(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f, CecKernel kernel) const {
        const Index np = X.cols();
        if (np == 0) return;
        thread_local Workspace ws;
        Run run{kernel_set(kernel), np, lanes_for(np, kernel_set(kernel).block)};
        ws.tmp.resize(4 * run.ld);
        ws.total.resize(run.ld);
        // X point-minor once per block; every component of a composition shifts this copy.
        ws.xt.resize(run.ld, m_dim);
        for (int i = 0; i < m_dim; ++i) {
            double* x = ws.xt.col(i).data();
            for (Index j = 0; j < np; ++j) x[j] = X(i, j);
            for (Index j = np; j < run.ld; ++j) x[j] = 0.0;
        }
        run.xt = ws.xt.data();
        switch (m_spec.kind) {
            case FunctionSpec::Kind::Simple:
                simple(run, m_spec.base, 0, true, ws.total.data(), nullptr, ws);
                break;
            case FunctionSpec::Kind::Hybrid:
                hybrid(run, m_spec.hyb, m_sizes, 0, ws.total.data(), nullptr, ws);
                break;
            case FunctionSpec::Kind::Composition:
                composition(run, ws.total.data(), ws);
                break;
        }
        for (Index j = 0; j < np; ++j) f[j] = ws.total[j] + m_spec.bias;
    }

private:
    struct Run {
        const KernelSet& ks;
        Index np, ld;
        const double* xt = nullptr;  // the block's points, point-minor
    };

    // Lanes per block: np rounded up to the rotation's register block (zero lanes are cheap
    // next to a scalar tail), or to Eigen's packet size when there are fewer points.
    static Index lanes_for(Index np, Index block) {
        if (block == 1) return np;
        const Index m = np >= block ? block : kLane;
        return (np + m - 1) / m * m;
    }

    const Consts& consts(int n) const { return m_consts[std::size_t(n - 1)]; }

    // Y = (X - o)*scale, point-minor; dist (if given) += |x - o|^2. The lanes past np hold
    // (0 - o)*scale: finite, and never read back.
    void shift(const Run& run, const Vec& o, double scale, Mat& Y, double* dist) const {
        const int d = m_dim;
        Y.resize(run.ld, d);
        for (int i = 0; i < d; ++i) {
            double* y = Y.col(i).data();
            const double* x = run.xt + i * run.ld;
            const double oi = o[i];
            if (dist) {
                for (Index j = 0; j < run.ld; ++j) {
                    const double t = x[j] - oi;
                    y[j] = t * scale;
                    dist[j] += t * t;
                }
            } else {
                for (Index j = 0; j < run.ld; ++j) y[j] = (x[j] - oi) * scale;
            }
        }
    }

    void rotate(const Run& run, const Mat& M, const Mat& Y, Mat& Z) const {
        Z.resize(run.ld, m_dim);
        run.ks.rotate(M.data(), m_dim, Y.data(), run.ld, run.np, Z.data());
        if (run.np < run.ld)  // the point-by-point path leaves the extra lanes alone
            for (int i = 0; i < m_dim; ++i) Z.col(i).tail(run.ld - run.np).setZero();
    }

    void base(const Run& run, Base b, const double* z, const double* aux, int n, double* out, Workspace& ws) const {
        const BaseArgs a{z, aux, run.ld, run.ld, n, &consts(n), out, ws.tmp.data()};
        run.ks.base(b, a);
    }

    // A shifted (block k) and scaled basic function, rotated when `rotate`.
    void simple(const Run& run, Base b, int k, bool rotate_it, double* out, double* dist, Workspace& ws) const {
        const Vec& o = m_data->shifts[std::size_t(k)];
        const Mat& M = m_data->rotations[std::size_t(k)];
        const int d = m_dim;
        shift(run, o, base_scale(b), ws.y, dist);
        if (b == Base::BiRastrigin) {
            // zf = 2y with signs flipped where o_i < 0; the cosine term reads M*zf.
            ws.z.resize(run.ld, d);
            for (int i = 0; i < d; ++i) {
                ws.z.col(i) = 2 * ws.y.col(i);
                if (o[i] < 0.0) ws.z.col(i) *= -1.;
            }
            if (rotate_it) rotate(run, M, ws.z, ws.r);
            base(run, b, ws.z.data(), rotate_it ? ws.r.data() : ws.z.data(), d, out, ws);
            return;
        }
        // Schaffer F7 reads only y: skip the rotation it would discard.
        if (rotate_it && b != Base::SchafferF7) {
            rotate(run, M, ws.y, ws.z);
            base(run, b, ws.z.data(), ws.y.data(), d, out, ws);
        } else {
            base(run, b, ws.y.data(), ws.y.data(), d, out, ws);
        }
    }

    // Hybrid function with shift/rotation block k and shuffle k: the permutation is applied
    // once per block (a copy of columns), each group reads its own columns.
    void hybrid(const Run& run, const HybridSpec& h, const std::vector<int>& sizes, int k, double* out, double* dist,
                Workspace& ws) const {
        const Vec& o = m_data->shifts[std::size_t(k)];
        const std::vector<int>& S = m_data->shuffles[std::size_t(k)];
        const int d = m_dim;
        shift(run, o, 1.0, ws.y, dist);
        rotate(run, m_data->rotations[std::size_t(k)], ws.y, ws.z);
        ws.p.resize(run.ld, d);  // their y[i] = z[S[i]-1]
        for (int i = 0; i < d; ++i) ws.p.col(i) = ws.z.col(S[std::size_t(i)]);
        ws.fit.resize(run.ld);
        for (Index j = 0; j < run.ld; ++j) out[j] = 0.0;
        int start = 0;
        for (int g = 0; g < h.n; ++g) {
            const int n = sizes[std::size_t(g)];
            const Base b = h.base[g];
            const double s = base_scale(b);
            if (b == Base::BiRastrigin) {
                // Inside a hybrid: no rotation, and the sign flips come from o[0..n-1].
                ws.seg = 2 * (ws.p.middleCols(start, n).array() * s);
                for (int i = 0; i < n; ++i)
                    if (o[i] < 0.0) ws.seg.col(i) *= -1.;
                base(run, b, ws.seg.data(), ws.seg.data(), n, ws.fit.data(), ws);
            } else if (s == 1.0) {
                // Schaffer F7 reads the start of the shuffled vector, not its own group.
                base(run, b, ws.p.col(start).data(), ws.p.data(), n, ws.fit.data(), ws);
            } else {
                ws.seg = ws.p.middleCols(start, n) * s;
                base(run, b, ws.seg.data(), ws.p.data(), n, ws.fit.data(), ws);
            }
            for (Index j = 0; j < run.ld; ++j) out[j] += ws.fit[j];
            start += n;
        }
    }

    void composition(const Run& run, double* out, Workspace& ws) const {
        const CompositionSpec& cs = m_spec.comp;
        const int d = m_dim;
        ws.comp.resize(run.ld, cs.n);
        ws.dist.setZero(run.ld, cs.n);
        for (int c = 0; c < cs.n; ++c) {
            const Part& p = cs.part[c];
            double* col = ws.comp.col(c).data();
            double* dist = ws.dist.col(c).data();
            if (p.hybrid)
                hybrid(run, p.hyb, m_part_sizes[std::size_t(c)], c, col, dist, ws);
            else
                simple(run, p.base, c, p.rotate, col, dist, ws);
            for (Index j = 0; j < run.np; ++j) {
                if (p.den != 0.0) col[j] = p.num * col[j] / p.den;
                col[j] += cs.bias[c];
            }
        }
        // cf_cal: w_i = d_i^(-1/2) exp(-d_i / (2 D delta_i^2)), d_i = |x - o_i|^2; 1e99 if d_i = 0.
        double w[6];
        for (Index j = 0; j < run.np; ++j) {
            double w_max = 0.0, w_sum = 0.0;
            for (int c = 0; c < cs.n; ++c) {
                const double di = ws.dist(j, c);
                if (di != 0)
                    w[c] = std::pow(1.0 / di, 0.5) * std::exp(-di / 2.0 / d / std::pow(cs.delta[c], 2.0));
                else
                    w[c] = kInf;
                if (w[c] > w_max) w_max = w[c];
            }
            for (int c = 0; c < cs.n; ++c) w_sum = w_sum + w[c];
            if (w_max == 0) {
                for (int c = 0; c < cs.n; ++c) w[c] = 1;
                w_sum = cs.n;
            }
            double acc = 0.0;
            for (int c = 0; c < cs.n; ++c) acc = acc + w[c] / w_sum * ws.comp(j, c);
            out[j] = acc;
        }
    }

    FunctionSpec m_spec;
    std::shared_ptr<const CecCaseData> m_data;
    int m_dim;
    std::vector<Consts> m_consts;
    std::vector<int> m_sizes;
    std::vector<std::vector<int>> m_part_sizes;
};

}  // namespace detail::cec

/// The kernels available on this CPU (Plain and Generic always).
inline std::vector<CecKernel> cec_kernels_available() {
    std::vector<CecKernel> out;
    for (CecKernel k : {CecKernel::Plain, CecKernel::Generic, CecKernel::Avx2, CecKernel::Avx512})
        if (detail::cec::cec_kernel_supported(k)) out.push_back(k);
    return out;
}

/// What each vectorised kernel (Generic, Avx2, Avx512 where compiled) was built for: the
/// instruction set enabled for its code and the source file that compiled it (for the Python
/// module its own kernel source, not the file of the bindings). Independent of the CPU.
inline std::vector<std::pair<CecKernel, detail::cec::KernelBuild>> cec_kernel_builds() {
    std::vector<std::pair<CecKernel, detail::cec::KernelBuild>> out{{CecKernel::Generic, detail::cec::generic::build()}};
#if defined(MISO_CEC_X86_KERNELS)
    out.emplace_back(CecKernel::Avx2, detail::cec::avx2::build());
    out.emplace_back(CecKernel::Avx512, detail::cec::avx512::build());
#endif
    return out;
}

/// The kernel CEC problems evaluate with: the widest the CPU has, unless MISO_CEC_KERNEL
/// (plain, generic, avx2, avx512) or set_cec_kernel chose another.
inline CecKernel cec_kernel() { return CecKernel(detail::cec::cec_kernel_slot().load(std::memory_order_relaxed)); }

/// Chooses the kernel for every CEC problem (process-wide; std::invalid_argument if this CPU
/// lacks it).
inline void set_cec_kernel(CecKernel k) {
    if (!detail::cec::cec_kernel_supported(k))
        throw std::invalid_argument(std::string("CEC kernel ") + cec_kernel_name(k) + " is not supported by this CPU");
    detail::cec::cec_kernel_slot().store(int(k), std::memory_order_relaxed);
}

/// A CEC benchmark function as a Problem: box [-100, 100]^D, optimum() = F* (the bias).
class CecProblem : public Problem {
public:
    Index dim() const override { return m_dim; }
    const Vec& lower() const override { return m_lower; }
    const Vec& upper() const override { return m_upper; }

    /// f(x). NaN entries in x give NaN.
    double evaluate(const Eigen::Ref<const Vec>& x) const override {
        if (x.size() != m_dim)
            throw std::invalid_argument(m_name + ": x has " + std::to_string(x.size()) + " entries, expected " +
                                        std::to_string(m_dim));
        double out = 0.0;
        Eigen::Map<Vec> f(&out, 1);
        m_fn(Eigen::Map<const Mat>(x.data(), m_dim, 1), f, cec_kernel());
        return out;
    }

    /// f of every column of X (D x N), with the kernel cec_kernel() names.
    void evaluate_batch(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const override {
        evaluate_with(cec_kernel(), X, f);
    }

    bool has_batch_evaluation() const override { return true; }

    /// f of every column of X with the given kernel (std::invalid_argument if the CPU lacks it).
    void evaluate_with(CecKernel kernel, const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const {
        check_batch(X, f);
        if (!detail::cec::cec_kernel_supported(kernel))
            throw std::invalid_argument(std::string("CEC kernel ") + cec_kernel_name(kernel) +
                                        " is not supported by this CPU");
        // Blocks of columns keep the scratch in cache; values do not depend on the blocking.
        for (Index j = 0; j < X.cols(); j += detail::cec::kMaxBlock) {
            const Index w = std::min(detail::cec::kMaxBlock, X.cols() - j);
            m_fn(X.middleCols(j, w), f.segment(j, w), kernel);
        }
    }

    /// The organisers' per-point loop (CecKernel::Plain, one point at a time): the
    /// benchmark's baseline, and bit-identical to their code.
    void evaluate_plain(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const {
        check_batch(X, f);
        for (Index j = 0; j < X.cols(); ++j) m_fn(X.col(j), f.segment(j, 1), CecKernel::Plain);
    }

    std::string name() const override { return m_name; }
    std::optional<double> optimum() const override { return m_bias; }
    std::optional<Vec> optimum_x() const override { return m_xstar; }

    int func() const { return m_func; }
    /// The shift vector o (of the first component for compositions).
    const Vec& shift() const { return m_data->shifts[0]; }
    /// The case data as read from the data file.
    const CecCaseData& data() const { return *m_data; }

protected:
    CecProblem(const std::string& suite, int func, int dim, const detail::cec::FunctionSpec& spec,
               std::shared_ptr<const CecCaseData> data)
        : m_func(func), m_dim(dim), m_lower(Vec::Constant(dim, -100.0)), m_upper(Vec::Constant(dim, 100.0)),
          m_name(suite + "-F" + std::to_string(func) + "-D" + std::to_string(dim)), m_bias(spec.bias),
          m_data(data), m_fn(spec, data), m_xstar(data->shifts[0]) {
        cec_kernel();  // a bad MISO_CEC_KERNEL is reported here, before any evaluation
    }

    void set_optimum_x(Vec x) { m_xstar = std::move(x); }

private:
    void check_batch(const Eigen::Ref<const Mat>& X, const Eigen::Ref<Vec>& f) const {
        if (X.rows() != m_dim)
            throw std::invalid_argument(m_name + ": points have " + std::to_string(X.rows()) +
                                        " coordinates, expected " + std::to_string(m_dim));
        if (f.size() != X.cols())
            throw std::invalid_argument(m_name + ": output has " + std::to_string(f.size()) + " entries for " +
                                        std::to_string(X.cols()) + " points");
    }

    int m_func;
    Index m_dim;
    Vec m_lower, m_upper;
    std::string m_name;
    double m_bias;
    std::shared_ptr<const CecCaseData> m_data;
    detail::cec::CaseFunction m_fn;
    Vec m_xstar;
};

namespace detail::cec {

inline std::string join_ints(const std::vector<int>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s;
}

}  // namespace detail::cec
}  // namespace miso
