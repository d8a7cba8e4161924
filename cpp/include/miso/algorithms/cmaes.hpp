// CMA-ES: the Covariance Matrix Adaptation Evolution Strategy with IPOP restarts.
//
// Hansen, N. (2016). The CMA Evolution Strategy: A Tutorial. arXiv:1604.00772. Equation numbers
// (38)-(58) are those of its Appendix A (the algorithm summary and Table 1 of default
// parameters). Auger, A. & Hansen, N. (2005). A restart CMA evolution strategy with increasing
// population size. IEEE CEC 2005, 1769-1776 (IPOP).
//
// Follows the tutorial's (mu/mu_W, lambda)-CMA-ES with its default strategy parameters, including
// the negative ("active") recombination weights of Table 1, and Hansen's reference codes for
// what the tutorial leaves open: the lazy eigendecomposition of purecma, the termination
// criteria of pycma (cma 4.x: tolfun, tolfunhist, tolx, tolstagnation, tolconditioncov,
// noeffectaxis, noeffectcoord, tolupsigma, tolfacupx, tolflatfitness) with its default
// thresholds, and pycma's default box handling BoundTransform (a piecewise linear-quadratic,
// periodic map from the unbounded genotype into the box). IPOP: when a criterion fires the
// strategy restarts from a uniform random mean with lambda multiplied by incpopsize (2), until
// the budget is spent. docs/algorithms/cmaes.md lists every deviation from pycma and purecma.
//
// Budget and schedule: an "iteration" of the run loop is a block of pop_size evaluations, not a
// generation (lambda changes across restarts and is independent of pop_size by default), so a
// run of T iterations costs pop_size * (T + 1) evaluations (the initialisation is one block), the
// nominal budget of SO and MISO. Generations run across block boundaries; the population the run
// loop reports is the block's pop_size evaluated points.
#pragma once

#include "miso/core/optimizer.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

namespace detail {

/// pycma's BoxConstraintsLinQuadTransformation for one coordinate (its default
/// linquad_margin_width = margin_width2): the identity on [lb + al, ub - au], quadratic next to
/// each bound, mirrored beyond, and periodic with period 2 (ub - lb + al + au), so every real
/// genotype maps into [lb, ub] continuously (C^1). al = min((ub - lb)/2, max(1, |lb|)/20), au alike.
struct LinQuadBound {
    double lb, ub, al, au;
    LinQuadBound(double lo, double hi) : lb(lo), ub(hi) {
        al = std::isfinite(lb) ? std::min((ub - lb) / 2.0, std::max(1.0, std::abs(lb)) / 20.0) : 1.0;
        au = std::isfinite(ub) ? std::min((ub - lb) / 2.0, std::max(1.0, std::abs(ub)) / 20.0) : 1.0;
    }
    double operator()(double y) const {
        const double half = (ub - lb) / 2.0;
        if (y < lb - 2.0 * al - half || y > ub + 2.0 * au + half) {
            const double r = 2.0 * (ub - lb + al + au);  // the period
            const double s = lb - 2.0 * al - half;       // its start
            y -= r * std::floor((y - s) / r);
        }
        if (y > ub + au) y -= 2.0 * (y - ub - au);
        if (y < lb - al) y += 2.0 * (lb - al - y);
        if (y < lb + al) y = lb + (y - (lb - al)) * (y - (lb - al)) / 4.0 / al;
        if (y > ub - au) y = ub - (y - (ub + au)) * (y - (ub + au)) / 4.0 / au;
        return y;
    }
};

}  // namespace detail

struct CMAESParams {
    enum class PopsizeRule { reference, pop_size };
    enum class Boundary { transform, clip };
    enum class Weights { active, positive };
    enum class Restarts { ipop, none };
    // clang-format off
    PopsizeRule popsize_rule = PopsizeRule::reference;  ///< "reference": lambda0 = 4 + floor(3 ln D) (Eq. 48); "pop_size": lambda0 = pop_size
    double sigma0 = 0.3;        ///< initial step size as a fraction of each coordinate's range
    double sigma0_abs = 0.0;    ///< > 0: absolute initial step size in every coordinate (pycma's sigma0), instead of sigma0
    Boundary boundary = Boundary::transform;  ///< "transform" (pycma's BoundTransform), "clip" (evaluate the projection)
    Weights weights = Weights::active;         ///< "active" (Table 1, negative weights), "positive" (mu weights only, purecma)
    Restarts restarts = Restarts::ipop;        ///< "ipop" (restart with lambda *= incpopsize), "none" (a criterion ends the run)
    double incpopsize = 2.0;    ///< IPOP's population increase factor
    double tolfun = 1e-11;      ///< pycma's tolfun: generation and recent-best f ranges below it
    double tolfunhist = 1e-12;  ///< pycma's tolfunhist: recent-best f range below it
    double tolx = 1e-11;        ///< pycma's tolx: every sigma*sqrt(C_ii) and sigma*|p_c,i| below it (box units)
    double tolconditioncov = 1e14; ///< pycma's tolconditioncov: condition number of C above it
    double tolupsigma = 1e20;   ///< pycma's tolupsigma: sigma/sigma0 above it times sqrt(largest eigenvalue)
    double tolfacupx = 1e3;     ///< pycma's tolfacupx: a coordinate's std above sigma0 times it
    double tolflatfitness = 1;  ///< pycma's tolflatfitness: generations with flat fitness tolerated
    // clang-format on

    void check() const {
        if (!(sigma0 > 0.0) || !std::isfinite(sigma0))
            throw std::invalid_argument("sigma0 must be finite and > 0, got " + detail::fmt_double(sigma0));
        if (!(sigma0_abs >= 0.0) || !std::isfinite(sigma0_abs))
            throw std::invalid_argument("sigma0_abs must be finite and >= 0, got " + detail::fmt_double(sigma0_abs));
    }

    static const detail::ParamTable<CMAESParams>& table() {
        static const detail::ParamTable<CMAESParams> t = [] {
            detail::ParamTable<CMAESParams> p;
            p.add_choice(&CMAESParams::popsize_rule, "popsize_rule",
                         "first lambda: the reference 4 + floor(3 ln D) (Eq. 48; pop_size then only sets the "
                         "block of evaluations per iteration) or pop_size itself",
                         {{"reference", PopsizeRule::reference}, {"pop_size", PopsizeRule::pop_size}})
                .add(&CMAESParams::sigma0, "sigma0", "initial step size as a fraction of each coordinate's range",
                     1e-12, 10.0)
                .add(&CMAESParams::sigma0_abs, "sigma0_abs",
                     "absolute initial step size, the same in every coordinate (pycma's sigma0); 0: sigma0 times "
                     "each coordinate's range",
                     0.0, inf)
                .add_choice(&CMAESParams::boundary, "boundary",
                            "box handling: pycma's BoundTransform (periodic linear-quadratic map of the unbounded "
                            "genotype into the box) or clip (the projection is evaluated, the update uses the "
                            "unprojected sample)",
                            {{"transform", Boundary::transform}, {"clip", Boundary::clip}})
                .add_choice(&CMAESParams::weights, "weights",
                            "recombination weights: active (Table 1, negative weights for the worse half) or "
                            "positive (the mu best only, as purecma)",
                            {{"active", Weights::active}, {"positive", Weights::positive}})
                .add_choice(&CMAESParams::restarts, "restarts",
                            "on a termination criterion: IPOP restart with lambda multiplied by incpopsize, or "
                            "end the run (FTOL_REACHED / XTOL_REACHED)",
                            {{"ipop", Restarts::ipop}, {"none", Restarts::none}})
                .add(&CMAESParams::incpopsize, "incpopsize", "IPOP population increase factor per restart", 1.0,
                     100.0)
                .add(&CMAESParams::tolfun, "tolfun", "stop when the f range of a generation and of recent bests is below",
                     0.0, inf)
                .add(&CMAESParams::tolfunhist, "tolfunhist", "stop when the range of recent best f values is below",
                     0.0, inf)
                .add(&CMAESParams::tolx, "tolx", "stop when every sigma*sqrt(C_ii) and sigma*|p_c,i| is below", 0.0,
                     inf)
                .add(&CMAESParams::tolconditioncov, "tolconditioncov",
                     "stop when the condition number of C is above", 1.0, inf)
                .add(&CMAESParams::tolupsigma, "tolupsigma",
                     "stop when sigma/sigma0 exceeds this times the largest sqrt(eigenvalue) of C", 1.0, inf)
                .add(&CMAESParams::tolfacupx, "tolfacupx",
                     "stop when a coordinate's standard deviation exceeds its initial value times this", 1.0, inf)
                .add(&CMAESParams::tolflatfitness, "tolflatfitness",
                     "stop after more than this many generations whose best equals the 75% quantile", 0.0, 1e9,
                     true);
            return p;
        }();
        return t;
    }
};

class CMAES final : public Algorithm<CMAES, CMAESParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "CMAES"; }
    std::string summary() const override {
        return "CMA-ES with IPOP restarts (Hansen's tutorial defaults, active weights, pycma's termination "
               "criteria and BoundTransform)";
    }
    Index min_pop_size() const override { return 2; }
    // One iteration = one block of pop_size evaluations; the initialisation is one block too.
    Index initial_evals(Index n) const override { return n; }
    Index evals_per_iteration(Index n) const override { return n; }
    /// The first block of pop_size evaluations, and at least the first generation (lambda0): a
    /// budget below lambda0 ends before the first update, a random sample around the start.
    InitialPopulation initial_population(Index n, Index dim) const override {
        const Index lambda0 = first_lambda(n, dim);
        if (lambda0 > n)
            return {lambda0, "its first generation, lambda0 = 4 + floor(3 ln D) = " + std::to_string(lambda0) +
                                 " at D = " + std::to_string(dim) + ", more than pop_size " + std::to_string(n)};
        return {n, "pop_size " + std::to_string(n) + ", its first block of evaluations"};
    }

    /// The first lambda of a run with pop_size n in dimension D (popsize_rule).
    Index first_lambda(Index n, Index D) const {
        return m_p.popsize_rule == Params::PopsizeRule::reference ? reference_lambda(D) : n;
    }
    /// 8-byte values CMA-ES keeps per sample of a generation (Z, Y, the genotypes, the phenotypes,
    /// the selected Y, weights, fitness, ranks): the sizing rule's per-member memory.
    static double doubles_per_sample(Index D) { return 5.0 * static_cast<double>(D) + 6.0; }

    /// The reference first population size for dimension D (Eq. 48).
    static Index reference_lambda(Index D) {
        return 4 + static_cast<Index>(std::floor(3.0 * std::log(static_cast<double>(D))));
    }

    /// One run between restarts: its lambda, the evaluations before it started, its
    /// generations and why it ended ("" while running or when the budget ended it).
    struct RunRecord {
        Index lambda = 0;
        Index start_nfev = 0;
        Index generations = 0;
        std::string stop;
    };
    /// One generation's state after its update (tests and studies of the adaptation).
    struct GenerationRecord {
        Index nfev;       ///< evaluations of the whole run after this generation
        Index run;        ///< index into runs()
        double sigma;     ///< step size after the update
        double best_f;    ///< best f of the generation
        double cond;      ///< condition number of C at the last eigendecomposition
    };

    const std::vector<RunRecord>& runs() const { return m_runs; }
    const std::vector<GenerationRecord>& generations() const { return m_gens; }
    /// Distribution after the last update, in box units: mean m, step size sigma times the
    /// per-coordinate scale s (the ranges), covariance sigma^2 diag(s) C diag(s).
    const Vec& mean() const { return m_mean; }
    double sigma() const { return m_sigma; }
    const Vec& scale() const { return m_scale; }
    const Mat& C() const { return m_C; }
    /// Strategy constants of the current run (for tests against Table 1).
    struct Constants {
        Index lambda, mu;
        double mueff, cs, ds, cc, c1, cmu, cm, chiN;
        std::vector<double> w;
    };
    const Constants& constants() const { return m_k; }
    /// The strategy constants of Table 1 for dimension n and population lambda.
    static Constants make_constants(Index n, Index lambda, bool active) {
        Constants k{};
        const double N = static_cast<double>(n);
        k.lambda = lambda;
        k.mu = lambda / 2;                                                         // Eq. (48)
        std::vector<double> wp(static_cast<std::size_t>(lambda));
        for (Index i = 0; i < lambda; ++i)                                         // Eq. (49)
            wp[static_cast<std::size_t>(i)] =
                std::log((static_cast<double>(lambda) + 1.0) / 2.0) - std::log(static_cast<double>(i + 1));
        double sp = 0.0, sp2 = 0.0, sn = 0.0, sn2 = 0.0;
        for (Index i = 0; i < lambda; ++i) {
            const double w = wp[static_cast<std::size_t>(i)];
            if (i < k.mu) sp += w, sp2 += w * w;
            else sn += w, sn2 += w * w;
        }
        k.mueff = sp * sp / sp2;
        const double mueff_neg = sn2 > 0.0 ? sn * sn / sn2 : 0.0;
        const double alpha_cov = 2.0;
        k.cm = 1.0;                                                                // Eq. (54)
        k.cs = (k.mueff + 2.0) / (N + k.mueff + 5.0);                              // Eq. (55)
        k.ds = 1.0 + 2.0 * std::max(0.0, std::sqrt((k.mueff - 1.0) / (N + 1.0)) - 1.0) + k.cs;  // Eq. (55)
        k.cc = (4.0 + k.mueff / N) / (N + 4.0 + 2.0 * k.mueff / N);                // Eq. (56)
        k.c1 = alpha_cov / ((N + 1.3) * (N + 1.3) + k.mueff);                      // Eq. (57)
        k.cmu = std::min(1.0 - k.c1, alpha_cov * (k.mueff - 2.0 + 1.0 / k.mueff) /
                                         ((N + 2.0) * (N + 2.0) + alpha_cov * k.mueff / 2.0));  // Eq. (58)
        const double a_mu = 1.0 + k.c1 / k.cmu;                                    // Eq. (50)
        const double a_mueff = 1.0 + 2.0 * mueff_neg / (k.mueff + 2.0);            // Eq. (51)
        const double a_posdef = (1.0 - k.c1 - k.cmu) / (N * k.cmu);                // Eq. (52)
        const double neg_scale = std::min(a_mu, std::min(a_mueff, a_posdef));
        k.w.resize(static_cast<std::size_t>(lambda));
        for (Index i = 0; i < lambda; ++i) {                                       // Eq. (53)
            const double w = wp[static_cast<std::size_t>(i)];
            double& out = k.w[static_cast<std::size_t>(i)];
            if (i < k.mu) out = w / sp;
            else out = (active && sn < 0.0) ? neg_scale * w / (-sn) : 0.0;
        }
        k.chiN = std::sqrt(N) * (1.0 - 1.0 / (4.0 * N) + 1.0 / (21.0 * N * N));  // E||N(0, I)||
        return k;
    }

protected:
    void check_sizes(const Context& ctx) const override {
        detail::sized("CMAES's covariance matrix and eigenvectors (2 D x D)", "the dimension", ctx.D, 0,
                      2.0 * static_cast<double>(ctx.D));
        detail::sized("CMAES's first generation (lambda0)",
                      m_p.popsize_rule == Params::PopsizeRule::reference ? "the dimension" : "pop_size",
                      first_lambda(ctx.N, ctx.D), 0, doubles_per_sample(ctx.D));
    }

    void initialize(Context& ctx) override {
        const Index D = ctx.D;
        // sigma * scale_i is the initial standard deviation of coordinate i: sigma0 of each range, or
        // sigma0_abs in every coordinate (scale 1, as pycma without scaling); the termination
        // criteria compare with m_sigma0, in the same units.
        const bool absolute = m_p.sigma0_abs > 0.0;
        m_scale = absolute ? Vec(Vec::Ones(D)) : Vec(ctx.ub - ctx.lb);
        m_sigma0 = absolute ? m_p.sigma0_abs : m_p.sigma0;
        m_bounds.clear();
        for (Index i = 0; i < D; ++i) m_bounds.emplace_back(ctx.lb[i], ctx.ub[i]);
        m_runs.clear();
        m_gens.clear();
        m_X.resize(D, ctx.N);
        m_fit.assign(static_cast<std::size_t>(ctx.N), Fitness{});
        const Index lambda0 =
            m_p.popsize_rule == Params::PopsizeRule::reference ? reference_lambda(D) : ctx.N;

        // The user's initial individuals are evaluated first; the best becomes the first mean
        // (pycma's x0). Restarts draw their mean uniformly in the box.
        const Index k = std::min<Index>(ctx.init.cols(), ctx.N);
        Index pos = 0;
        Vec x0;
        if (k > 0) {
            m_X.leftCols(k) = ctx.init.leftCols(k);
            ctx.ev.evaluate_batch(m_X.leftCols(k), m_fit.data());
            Index b = 0;
            for (Index i = 1; i < k; ++i)
                if (m_fit[static_cast<std::size_t>(i)] < m_fit[static_cast<std::size_t>(b)]) b = i;
            x0 = m_X.col(b);
            pos = k;
        }
        start_run(ctx, lambda0, k > 0 ? &x0 : nullptr);
        fill_block(ctx, pos);
    }

    void iterate(Context& ctx) override { fill_block(ctx, 0); }

private:
    // Evaluates the block's columns [pos, N), sampling and updating generations as they fill.
    void fill_block(Context& ctx, Index pos) {
        while (pos < ctx.N) {
            if (!m_sampled) ask(ctx);
            const Index c = std::min(ctx.N - pos, m_k.lambda - m_next);
            m_X.middleCols(pos, c) = m_pheno.middleCols(m_next, c);
            ctx.ev.evaluate_batch(m_X.middleCols(pos, c), m_fit.data() + pos);
            for (Index j = 0; j < c; ++j) m_gfit[static_cast<std::size_t>(m_next + j)] = m_fit[static_cast<std::size_t>(pos + j)];
            pos += c;
            m_next += c;
            if (m_next == m_k.lambda) tell(ctx);
        }
    }

    void start_run(Context& ctx, Index lambda, const Vec* x0) {
        const Index D = ctx.D;
        m_k = make_constants(D, lambda, m_p.weights == Params::Weights::active);
        if (x0) {
            m_mean = *x0;
        } else {
            m_mean.resize(D);
            ctx.rng.uniform_in_box(m_mean, ctx.lb, ctx.ub);
        }
        m_sigma = m_sigma0;
        m_ps = Vec::Zero(D);
        m_pc = Vec::Zero(D);
        m_C = Mat::Identity(D, D);
        m_B = Mat::Identity(D, D);
        m_d = Vec::Ones(D);  // square roots of the eigenvalues of C
        m_eigen_eval = 0;
        m_cond = 1.0;
        // purecma: decompose C when more than this many evaluations passed since the last time.
        m_lazy_gap = 0.5 * static_cast<double>(D) * static_cast<double>(lambda) / (m_k.c1 + m_k.cmu) /
                     (static_cast<double>(D) * static_cast<double>(D));
        m_run_evals = 0;
        m_g = 0;
        m_hist.clear();
        m_histbest.clear();
        m_histmedian.clear();
        m_best_run = inf;
        m_best_run_evals = 0;
        m_flat = 0;
        m_Z.resize(D, lambda);
        m_Y.resize(D, lambda);
        m_geno.resize(D, lambda);
        m_pheno.resize(D, lambda);
        m_gfit.assign(static_cast<std::size_t>(lambda), Fitness{});
        m_sampled = false;
        m_next = 0;
        RunRecord r;
        r.lambda = lambda;
        r.start_nfev = ctx.ev.nfev();
        m_runs.push_back(r);
    }

    void ask(Context& ctx) {
        update_eigensystem();
        const Index D = ctx.D;
        for (Index k = 0; k < m_k.lambda; ++k)
            for (Index i = 0; i < D; ++i) m_Z(i, k) = ctx.rng.normal();          // Eq. (38)
        m_Y.noalias() = m_B * (m_d.asDiagonal() * m_Z);                          // Eq. (39)
        const bool transform = m_p.boundary == Params::Boundary::transform;
        for (Index k = 0; k < m_k.lambda; ++k) {
            m_geno.col(k) = m_mean + m_sigma * m_scale.cwiseProduct(m_Y.col(k));  // Eq. (40)
            for (Index i = 0; i < D; ++i) {
                const double g = m_geno(i, k);
                m_pheno(i, k) = transform ? m_bounds[static_cast<std::size_t>(i)](g)
                                          : std::min(std::max(g, ctx.lb[i]), ctx.ub[i]);
            }
        }
        m_sampled = true;
        m_next = 0;
    }

    void update_eigensystem() {
        if (static_cast<double>(m_run_evals) <= static_cast<double>(m_eigen_eval) + m_lazy_gap) return;
        m_C = (0.5 * (m_C + m_C.transpose())).eval();  // eval(): the transpose aliases m_C
        Eigen::SelfAdjointEigenSolver<Mat> es(m_C);
        m_eigen_eval = m_run_evals;
        const Vec& ev = es.eigenvalues();  // ascending
        if (es.info() != Eigen::Success || !(ev[0] > 0.0) || !ev.allFinite()) {
            m_eigen_failed = true;  // ends the run (a restart) at the next check
            return;
        }
        m_B = es.eigenvectors();
        m_d = ev.cwiseSqrt();
        m_cond = ev[ev.size() - 1] / ev[0];
    }

    void tell(Context& ctx) {
        const Index D = ctx.D;
        const Index lambda = m_k.lambda;
        const double N = static_cast<double>(D);
        m_run_evals += lambda;
        ++m_g;
        m_sampled = false;
        m_next = 0;

        std::vector<Index> idx(static_cast<std::size_t>(lambda));
        std::iota(idx.begin(), idx.end(), Index(0));
        std::stable_sort(idx.begin(), idx.end(), [&](Index a, Index b) {
            return m_gfit[static_cast<std::size_t>(a)] < m_gfit[static_cast<std::size_t>(b)];
        });

        Vec yw = Vec::Zero(D), zw = Vec::Zero(D);
        for (Index i = 0; i < m_k.mu; ++i) {                                       // Eq. (41)
            const double w = m_k.w[static_cast<std::size_t>(i)];
            yw += w * m_Y.col(idx[static_cast<std::size_t>(i)]);
            zw += w * m_Z.col(idx[static_cast<std::size_t>(i)]);
        }
        m_mean += m_k.cm * m_sigma * m_scale.cwiseProduct(yw);                     // Eq. (42)
        // C^(-1/2) <y>_w = B D^-1 B^T B D <z>_w = B <z>_w with the B, D the samples were drawn with.
        m_ps = (1.0 - m_k.cs) * m_ps + std::sqrt(m_k.cs * (2.0 - m_k.cs) * m_k.mueff) * (m_B * zw);  // Eq. (43)
        const double ps_norm = m_ps.norm();
        const double gen = static_cast<double>(m_g);
        const bool hsig = ps_norm / std::sqrt(1.0 - std::pow(1.0 - m_k.cs, 2.0 * gen)) <
                          (1.4 + 2.0 / (N + 1.0)) * m_k.chiN;  // h_sigma (below Eq. 45)
        m_pc = (1.0 - m_k.cc) * m_pc + (hsig ? std::sqrt(m_k.cc * (2.0 - m_k.cc) * m_k.mueff) : 0.0) * yw;  // Eq. (45)

        // Eq. (46): negative weights are rescaled by n / ||C^(-1/2) y||^2 = n / ||z||^2.
        Mat Ysel(D, lambda);
        Vec wo(lambda);
        double wsum = 0.0;
        for (Index i = 0; i < lambda; ++i) {
            const Index j = idx[static_cast<std::size_t>(i)];
            const double w = m_k.w[static_cast<std::size_t>(i)];
            wsum += w;
            Ysel.col(i) = m_Y.col(j);
            if (w >= 0.0) {
                wo[i] = w;
            } else {
                const double z2 = m_Z.col(j).squaredNorm();
                wo[i] = z2 > 0.0 ? w * N / z2 : 0.0;
            }
        }
        const double delta_h = hsig ? 0.0 : m_k.cc * (2.0 - m_k.cc);
        m_C *= 1.0 + m_k.c1 * delta_h - m_k.c1 - m_k.cmu * wsum;                   // Eq. (47)
        m_C.noalias() += m_k.c1 * (m_pc * m_pc.transpose());
        m_C.noalias() += m_k.cmu * (Ysel * wo.asDiagonal() * Ysel.transpose());
        // Eq. (44); the change of ln sigma is capped at 1 as in purecma and pycma.
        m_sigma *= std::exp(std::min(1.0, m_k.cs / m_k.ds * (ps_norm / m_k.chiN - 1.0)));

        record_and_check(ctx, idx);
    }

    // pycma's fitness histories and termination criteria (cma 4.x, CMAEvolutionStrategy and
    // _CMAStopDict), evaluated after each update; a hit restarts (IPOP) or ends the run.
    void record_and_check(Context& ctx, const std::vector<Index>& idx) {
        const Index D = ctx.D;
        const Index lambda = m_k.lambda;
        const double N = static_cast<double>(D);
        std::vector<double> fs(static_cast<std::size_t>(lambda));
        for (Index i = 0; i < lambda; ++i)
            fs[static_cast<std::size_t>(i)] = m_gfit[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])].f;
        const double fbest = fs.front();
        const std::size_t h = static_cast<std::size_t>(lambda) / 2;
        const double median = lambda % 2 ? fs[h] : 0.5 * (fs[h - 1] + fs[h]);
        m_hist.insert(m_hist.begin(), fbest);
        if (static_cast<double>(m_hist.size()) > 10.0 + 30.0 * N / static_cast<double>(lambda)) m_hist.pop_back();
        if (m_g % 5 == 0) {
            m_histbest.insert(m_histbest.begin(), fbest);
            m_histmedian.insert(m_histmedian.begin(), median);
            if (m_histbest.size() > 20000) m_histbest.pop_back(), m_histmedian.pop_back();
        }
        if (fbest < m_best_run) m_best_run = fbest, m_best_run_evals = m_run_evals;
        m_runs.back().generations = m_g;
        m_gens.push_back(GenerationRecord{ctx.ev.nfev(), static_cast<Index>(m_runs.size()) - 1, m_sigma, fbest, m_cond});

        const std::string why = stop_reason(D, fs);
        if (why.empty()) return;
        m_runs.back().stop = why;
        if (m_p.restarts == Params::Restarts::none) {
            const bool f_crit = why == "tolfun" || why == "tolfunhist" || why == "tolflatfitness" || why == "tolstagnation";
            throw detail::StopRun{f_crit ? Status::ftol_reached : Status::xtol_reached,
                                  "CMA-ES termination criterion " + why};
        }
        start_run(ctx, std::max(lambda, restart_lambda(ctx, lambda)), nullptr);
    }

    /// IPOP's next lambda, ceil(lambda * incpopsize), through the sizing rule. A generation larger
    /// than the evaluations left never completes and only its first `left` samples are evaluated;
    /// the first generation of a run samples column by column with C = I, so left + 1 samples give
    /// the same points: the cap changes no run. The growth also stops at the largest lambda within
    /// the memory limit (deterministic; reached only by runs whose budget could use more).
    Index restart_lambda(const Context& ctx, Index lambda) const {
        const double grown = std::ceil(static_cast<double>(lambda) * m_p.incpopsize - 1e-9);
        const Index left = std::max<Index>(0, ctx.usable_evals - ctx.ev.nfev());
        const double per_sample = doubles_per_sample(ctx.D);
        const auto fits = static_cast<Index>(detail::kMaxSizedBytes / (8.0 * per_sample));
        return detail::sized("CMAES's IPOP restart population", "incpopsize",
                             static_cast<Index>(std::min(grown, 1e12)), std::max<Index>(1, std::min(left + 1, fits)),
                             per_sample);
    }

    std::string stop_reason(Index D, const std::vector<double>& fs) {
        const CMAESParams& p = m_p;
        const double N = static_cast<double>(D);
        const double lambda = static_cast<double>(m_k.lambda);
        if (m_eigen_failed || !std::isfinite(m_sigma) || !(m_sigma > 0.0) || !m_C.allFinite() || !m_mean.allFinite()) {
            m_eigen_failed = false;
            return "numerical";  // not a pycma criterion: C lost positive definiteness or overflowed
        }
        const Vec sd = m_C.diagonal().cwiseMax(0.0).cwiseSqrt();  // sqrt(C_ii)
        const Vec sdx = m_sigma * m_scale.cwiseProduct(sd);       // std of each coordinate, box units
        if ((sd.array() * m_sigma > m_sigma0 * p.tolfacupx).any()) return "tolfacupx";
        if ((sdx.array() < p.tolx).all() && ((m_sigma * m_scale.cwiseProduct(m_pc)).array().abs() < p.tolx).all())
            return "tolx";
        const double cur_range = fs.back() - fs.front();
        const auto [hmin, hmax] = std::minmax_element(m_hist.begin(), m_hist.end());
        const double hist_range = *hmax - *hmin;
        if (cur_range < p.tolfun && hist_range < p.tolfun) return "tolfun";
        if (m_hist.size() > 9 && hist_range < p.tolfunhist) return "tolfunhist";
        const double tolstag = std::floor(100.0 + 100.0 * std::pow(N, 1.5) / lambda);
        double l = std::max(tolstag / 5.0 / 2.0, static_cast<double>(m_histbest.size()) / 10.0);
        if (l <= static_cast<double>(m_g)) {
            const auto li = static_cast<std::size_t>(l);
            if (static_cast<double>(m_g) > N * (5.0 + 100.0 / lambda) &&
                static_cast<double>(m_run_evals - m_best_run_evals) / lambda > tolstag / 2.0 &&
                m_histbest.size() > 100 && 2 * li < m_histbest.size() &&
                median_of(m_histmedian, 0, li) >= median_of(m_histmedian, li, 2 * li) &&
                median_of(m_histbest, 0, li) >= median_of(m_histbest, li, 2 * li))
                return "tolstagnation";
        }
        if (m_sigma / m_sigma0 / m_d.maxCoeff() > p.tolupsigma) return "tolupsigma";
        for (Index i = 0; i < D; ++i)
            if (m_mean[i] == m_mean[i] + 0.2 * sdx[i]) return "noeffectcoord";
        {
            const Index i = m_g % D;
            bool none = true;
            for (Index j = 0; j < D && none; ++j)
                none = m_mean[j] == m_mean[j] + 0.1 * m_sigma * m_d[i] * m_scale[j] * m_B(j, i);
            if (none) return "noeffectaxis";
        }
        if (m_cond > p.tolconditioncov) return "tolconditioncov";
        if (fs.front() < fs[static_cast<std::size_t>(0.75 * lambda)]) {
            m_flat = 0;
        } else if (++m_flat > p.tolflatfitness) {
            return "tolflatfitness";
        }
        return "";
    }

    static double median_of(const std::vector<double>& v, std::size_t a, std::size_t b) {
        std::vector<double> s(v.begin() + static_cast<std::ptrdiff_t>(a), v.begin() + static_cast<std::ptrdiff_t>(b));
        std::sort(s.begin(), s.end());
        const std::size_t n = s.size(), h = n / 2;
        return n % 2 ? s[h] : 0.5 * (s[h - 1] + s[h]);
    }

    std::vector<detail::LinQuadBound> m_bounds;
    Vec m_scale;
    Constants m_k{};
    Vec m_mean, m_ps, m_pc, m_d;
    Mat m_C, m_B;
    double m_sigma = 0.0;
    double m_sigma0 = 0.0;  ///< the initial step size in units of m_scale
    double m_lazy_gap = 0.0;
    double m_cond = 1.0;
    bool m_eigen_failed = false;
    Index m_eigen_eval = 0;
    Index m_run_evals = 0;
    Index m_g = 0;
    std::vector<double> m_hist, m_histbest, m_histmedian;
    double m_best_run = inf;
    Index m_best_run_evals = 0;
    Index m_flat = 0;
    Mat m_Z, m_Y, m_geno, m_pheno;
    std::vector<Fitness> m_gfit;
    bool m_sampled = false;
    Index m_next = 0;
    std::vector<RunRecord> m_runs;
    std::vector<GenerationRecord> m_gens;
};

}  // namespace miso
