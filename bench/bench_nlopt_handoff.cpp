// NLopt's global methods under the run loop: the cost per evaluation when every point is handed to the
// run's thread (a problem that is not thread-safe, e.g. a Python objective) against the worker
// evaluating an iteration's points itself (thread-safe problems), side by side in one process, with
// MISO as the yardstick. The two modes must give the same run; the program checks that.
//
//   bench_nlopt_handoff [evaluations] [dimension]      (defaults 100000, 10; rastrigin)
#include <miso/miso.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

using namespace miso;

namespace {

/// The same problem, declared thread-safe or not.
class Declared final : public Problem {
public:
    Declared(const Problem& p, bool thread_safe) : m_p(p), m_thread_safe(thread_safe) {}
    Index dim() const override { return m_p.dim(); }
    const Vec& lower() const override { return m_p.lower(); }
    const Vec& upper() const override { return m_p.upper(); }
    double evaluate(const Eigen::Ref<const Vec>& x) const override { return m_p.evaluate(x); }
    bool thread_safe() const override { return m_thread_safe; }

private:
    const Problem& m_p;
    bool m_thread_safe;
};

std::string loadavg() {
    std::ifstream f("/proc/loadavg");
    std::string s;
    std::getline(f, s);
    return s.empty() ? "unknown" : s;
}

}  // namespace

int main(int argc, char** argv) {
    const long evals = argc > 1 ? std::atol(argv[1]) : 100000;
    const long dim = argc > 2 ? std::atol(argv[2]) : 10;
    if (evals < 30 || dim < 1) {
        std::fprintf(stderr, "usage: bench_nlopt_handoff [evaluations >= 30] [dimension >= 1]\n");
        return 2;
    }
    const ClassicProblem base("rastrigin", dim);
    std::printf("# NLopt hand-off cost per evaluation\n\nrastrigin D = %ld, %ld evaluations per run, pop_size 30, "
                "seed 1; wall time of one run each. /proc/loadavg before: `%s`\n\n",
                dim, evals, loadavg().c_str());
    std::printf("| method | hand-off per point (us / evaluation) | worker evaluates (us / evaluation) | ratio | same run |\n");
    std::printf("|---|---:|---:|---:|---|\n");
    int failures = 0;
    for (const char* name : {"nlopt:GN_ESCH", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES", "nlopt:GN_DIRECT_L",
                             "nlopt:G_MLSL_LDS", "MISO"}) {
        double us[2];
        Result res[2];
        for (int mode = 0; mode < 2; ++mode) {
            const Declared p(base, mode == 1);
            RunOptions o;
            o.pop_size = 30;
            o.max_iter = 0;
            o.max_evals = evals;
            o.seed = 1;
            const auto t0 = std::chrono::steady_clock::now();
            res[mode] = make_optimizer(name)->run(p, o);
            us[mode] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                       static_cast<double>(res[mode].nfev) * 1e6;
        }
        const bool same = res[0].f == res[1].f && res[0].x == res[1].x && res[0].nfev == res[1].nfev;
        failures += same ? 0 : 1;
        std::printf("| %s | %.2f | %.2f | %.1f | %s |\n", name, us[0], us[1], us[0] / us[1], same ? "yes" : "NO");
    }
    std::printf("\n/proc/loadavg after: `%s`\n", loadavg().c_str());
    return failures == 0 ? 0 : 1;
}
