// Beyond the paper: how close to f* does MISO's median get on the six engineering problems
// with Deb's feasibility rules and/or the NLopt polish, against the paper's static penalty?
//
// Protocol: N = 30, T = 500 (15 030 evaluations; the polish takes 10% of the same budget),
// 31 seeded runs (seeds 0..30) per configuration. The polish is LN_BOBYQA on the algorithm's
// own (penalised or lexicographic) fitness, or LN_COBYLA given the constraints themselves (what
// polish_method "auto" picks on a constrained problem). Prints a Markdown table of the median
// relative gap (f - f*)/|f*|, the worst run's gap and the number of feasible best points, and writes it to
// bench/results/engineering_study.md (or the path given as the first argument).
//
// Build and run from the repository root (header-only library):
//   g++ -O2 -std=c++17 -Icpp/include -I/usr/include/eigen3 bench/engineering_study.cpp -lnlopt -o build/engineering_study
//   ./build/engineering_study
#include <miso/miso.hpp>
#include <miso/problems/engineering.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kRuns = 31;

struct Config {
    const char* label;
    miso::ConstraintHandling handling;
    bool polish;
    const char* polish_method;
};

struct Summary {
    double median_gap, best_gap, worst_gap;
    int feasible;
};

Summary study(const miso::EngineeringProblem& p, const Config& c) {
    std::vector<double> gaps;
    int feasible = 0;
    const double fstar = *p.optimum();
    for (std::uint64_t seed = 0; seed < static_cast<std::uint64_t>(kRuns); ++seed) {
        miso::RunOptions o;
        o.pop_size = 30;
        o.max_iter = 500;
        o.seed = seed;
        o.constraint_handling = c.handling;
        o.penalty = 1e15;
        o.penalty_power = 2.0;
        o.feasibility_tol = p.feasibility_tolerance();
        o.polish = c.polish;
        o.polish_method = c.polish_method;
        const auto r = miso::make_optimizer("MISO")->run(p, o);
        gaps.push_back((r.f - fstar) / std::abs(fstar));
        feasible += r.feasible;
    }
    std::sort(gaps.begin(), gaps.end());
    return {gaps[kRuns / 2], gaps.front(), gaps.back(), feasible};
}

std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2e", v);
    return buf;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out_path = argc > 1 ? argv[1] : "bench/results/engineering_study.md";
    const Config configs[] = {{"penalty", miso::ConstraintHandling::penalty, false, "auto"},
                              {"deb", miso::ConstraintHandling::deb, false, "auto"},
                              {"penalty + BOBYQA", miso::ConstraintHandling::penalty, true, "LN_BOBYQA"},
                              {"deb + BOBYQA", miso::ConstraintHandling::deb, true, "LN_BOBYQA"},
                              {"penalty + COBYLA", miso::ConstraintHandling::penalty, true, "LN_COBYLA"},
                              {"deb + COBYLA", miso::ConstraintHandling::deb, true, "LN_COBYLA"}};
    // The paper's MISO medians (Tables 18-22; Table 23's median column is corrupt, so its Best).
    const double paper_median[] = {1.671058, 0.012684, 1.339966738, 16958.203213, 2994.424466, 263.895843};
    std::ostringstream md;
    md << "Median relative gap (f - f*)/|f*| of MISO over " << kRuns << " runs (seeds 0.." << kRuns - 1
       << "), N = 30, T = 500, penalty 1e15·Σmax(0,g)²; the polish takes 10% of the same budget: LN_BOBYQA on "
          "the algorithm's fitness, or LN_COBYLA given g(x) <= 0 (polish_method \"auto\"). Each cell: median "
          "[worst] (k/" << kRuns << " feasible best points).\n\n";
    md << "| problem | paper MISO median |";
    for (const auto& c : configs) md << " " << c.label << " |";
    md << "\n|---|---|";
    for (std::size_t k = 0; k < std::size(configs); ++k) md << "---|";
    md << "\n";
    int i = 0;
    for (const auto& name : miso::engineering_problem_names()) {
        const auto p = miso::make_engineering(name);
        const double paper_gap = (paper_median[i] - *p->optimum()) / std::abs(*p->optimum());
        md << "| " << name << " | " << sci(paper_gap) << (name == "three_bar_truss" ? " (Best)" : "") << " |";
        for (const auto& c : configs) {
            const Summary s = study(*p, c);
            md << " " << sci(s.median_gap) << " [" << sci(s.worst_gap) << "] (" << s.feasible << "/" << kRuns << ") |";
        }
        md << "\n";
        ++i;
    }
    std::cout << md.str();
    std::ofstream(out_path) << md.str();
    return 0;
}
