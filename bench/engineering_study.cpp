// Beyond the paper: how close to f* does MISO's median get on the six engineering problems
// under each constraint handler (core/constraint_handler.hpp), without and with the NLopt polish?
//
// Protocol: N = 30, T = 500 (15 030 evaluations; the polish takes 10% of the same budget).
// Table 1: every registered handler, no polish, 11 seeded runs (seeds 0..10): the protocol of
// tests/cpp/test_engineering_miso.cpp. Table 2: the same over 31 runs (seeds 0..30). Table 3:
// each handler with the polish, 31 runs: LN_BOBYQA on the handler's penalised objective, or
// LN_COBYLA given the constraints themselves (what polish_method "auto" picks on a constrained
// problem). Table 4: the ε-constraint method with other lengths T_c of its ε > 0 phase (its
// parameter tc), no polish, 11 runs. Each cell is the
// median relative gap (f - f*)/|f*|, the worst run's gap and the
// number of feasible best points. Prints Markdown and writes it to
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
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Config {
    std::string label;
    miso::ConstraintHandling handling;
    bool polish;
    std::string polish_method;
    int runs;
};

struct Summary {
    double median_gap, worst_gap;
    int feasible;
};

Summary study(const miso::EngineeringProblem& p, const Config& c) {
    std::vector<double> gaps;
    int feasible = 0;
    const double fstar = *p.optimum();
    for (std::uint64_t seed = 0; seed < static_cast<std::uint64_t>(c.runs); ++seed) {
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
    return {gaps[gaps.size() / 2], gaps.back(), feasible};
}

std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2e", v);
    return buf;
}

void table(std::ostringstream& md, const std::vector<Config>& configs) {
    // The paper's MISO medians (Tables 18-22; Table 23's median column is corrupt, so its Best).
    const double paper_median[] = {1.671058, 0.012684, 1.339966738, 16958.203213, 2994.424466, 263.895843};
    md << "| problem | paper MISO median |";
    for (const auto& c : configs) md << " " << c.label << " |";
    md << "\n|---|---|";
    for (std::size_t k = 0; k < configs.size(); ++k) md << "---|";
    md << "\n";
    int i = 0;
    for (const auto& name : miso::engineering_problem_names()) {
        const auto p = miso::make_engineering(name);
        const double paper_gap = (paper_median[i] - *p->optimum()) / std::abs(*p->optimum());
        md << "| " << name << " | " << sci(paper_gap) << (name == "three_bar_truss" ? " (Best)" : "") << " |";
        for (const auto& c : configs) {
            const Summary s = study(*p, c);
            md << " " << sci(s.median_gap) << " [" << sci(s.worst_gap) << "] (" << s.feasible << "/" << c.runs << ") |";
        }
        md << "\n";
        ++i;
    }
    md << "\n";
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out_path = argc > 1 ? argv[1] : "bench/results/engineering_study.md";
    const auto handlers = miso::constraint_handler_names();
    std::vector<Config> no_polish_11, no_polish_31, polished;
    for (const auto& h : handlers) {
        no_polish_11.push_back({h, h, false, "auto", 11});
        no_polish_31.push_back({h, h, false, "auto", 31});
    }
    for (const auto& h : handlers) polished.push_back({h + " + BOBYQA", h, true, "LN_BOBYQA", 31});
    for (const auto& h : handlers) polished.push_back({h + " + COBYLA", h, true, "LN_COBYLA", 31});

    std::vector<Config> epsilon_tc;
    for (double tc : {0.002, 0.05, 0.2, 0.5}) {
        char label[64];
        std::snprintf(label, sizeof label, "epsilon, T_c = %gT", tc);
        epsilon_tc.push_back({label, miso::ConstraintHandling("epsilon", {{"tc", tc}}), false, "auto", 11});
    }

    std::ostringstream md;
    md << "Median relative gap (f - f*)/|f*| of MISO, N = 30, T = 500, per constraint handler (penalty: "
          "1e15·Σmax(0,g)²; deb: Deb's rules; epsilon: Takahama & Sakai's ε-constraint method, θ = 0.2N, "
          "cp = 5, T_c = 0.2T; adaptive: Lemonge & Barbosa's APM). Each cell: median [worst] (k/runs feasible "
          "best points).\n\n";
    md << "Table 1: no polish, 11 runs (seeds 0..10).\n\n";
    table(md, no_polish_11);
    md << "Table 2: no polish, 31 runs (seeds 0..30).\n\n";
    table(md, no_polish_31);
    md << "Table 3: with the polish (10% of the same budget), 31 runs: LN_BOBYQA on the handler's penalised "
          "objective, or LN_COBYLA given g(x) <= 0 (polish_method \"auto\").\n\n";
    table(md, polished);
    md << "Table 4: the ε-constraint method with the ε > 0 phase ending at T_c (0.002T = 1 iteration; 0.2T is the "
          "default), no polish, 11 runs (seeds 0..10).\n\n";
    table(md, epsilon_tc);
    std::cout << md.str();
    std::ofstream(out_path) << md.str();
    return 0;
}
