"""Our CMAES (IPOP) against pycma's IPOP-CMA-ES on COCO's bbob, same problems, same exact budget.

    python bench/cmaes_vs_pycma.py --functions 7,11 --dims 20 --runs 10          # the f7/f11 study
    python bench/cmaes_vs_pycma.py --functions 1-24 --dims 2,5,10,20 --runs 5     # the whole suite

One run per bbob instance 1..runs (seed = instance), budget budget_multiplier * D evaluations on both
sides. pycma is driven as tests/python/test_crossval_cmaes.py drives it: uniform x0 in [-5, 5]^D,
sigma0 = 0.3 * 10, its default BoundTransform, IPOP restarts with the population doubled, its default
termination criteria, the last generation cut at the budget. Both sides evaluate the cocoex problem
itself, so the precision f - f* is COCO's (f* from ioh's identical BBOB instance, checked at x*).

Per function and dimension it prints: the fraction of COCO's 51 targets 10^[2..-8] reached at the
budget (the ECDF value cocopp shows at the end of the budget), the runs that reached 1e-8, the median
evaluations to 1e-8 among those, and the median final precision; with --trace, each run's restarts
(pycma: its stop reasons; ours: the evaluations at which a restart's first sample is drawn).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import loadavg  # noqa: E402

TARGETS = 10.0 ** np.linspace(2.0, -8.0, 51)
SOLVED = 1e-8


class Recorder:
    """The objective both sides call: counts evaluations, keeps the best precision and when 1e-8 was hit."""

    def __init__(self, problem, fstar: float) -> None:
        self.problem, self.fstar = problem, fstar
        self.nfev, self.best, self.hit = 0, math.inf, None

    def __call__(self, x) -> float:
        f = float(self.problem(np.asarray(x, dtype=float)))
        self.nfev += 1
        d = f - self.fstar
        if d < self.best:
            self.best = d
            if self.hit is None and d < SOLVED:
                self.hit = self.nfev
        return f


def bbob_fstar(problem, f: int, dim: int, inst: int) -> float:
    """f* of a cocoex bbob problem (cocoex does not expose it): ioh's BBOB instance, checked to be COCO's."""
    import ioh

    opt = ioh.get_problem(f, instance=inst, dimension=dim).optimum
    assert abs(float(problem(np.asarray(opt.x))) - opt.y) <= 1e-9 * max(1.0, abs(opt.y)), (f, dim, inst)
    return float(opt.y)


def run_ours(rec: Recorder, dim: int, budget: int, seed: int, method: str) -> list[str]:
    import miso_cpp

    r = miso_cpp.minimize(rec, [(-5.0, 5.0)] * dim, method=method, max_iter=None, max_evals=budget, seed=seed)
    assert r.nfev == budget == rec.nfev, (r.nfev, rec.nfev)
    return []


def run_pycma(rec: Recorder, dim: int, budget: int, seed: int, extra: dict) -> list[str]:
    import cma

    rng = np.random.default_rng(10_000 + seed)
    lb, ub = np.full(dim, -5.0), np.full(dim, 5.0)
    lam = 4 + int(3 * math.log(dim))
    k, stops = 0, []
    while rec.nfev < budget:
        opts = {"bounds": [list(lb), list(ub)], "popsize": lam * 2**k, "seed": 1 + 1000 * seed + k,
                "verbose": -9, "verb_log": 0, "verb_disp": 0, **extra}
        es = cma.CMAEvolutionStrategy(rng.uniform(lb, ub), 0.3 * 10.0, opts)
        start = rec.nfev
        while not es.stop() and rec.nfev < budget:
            X = es.ask()
            n = min(len(X), budget - rec.nfev)
            F = [rec(x) for x in X[:n]]
            if n < len(X):
                break
            es.tell(X, F)
        stops.append(f"lam={lam * 2**k}@{start}:{','.join(es.stop()) or 'budget'}")
        k += 1
    return stops


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--functions", default="7,11", help="bbob function indices, e.g. 7,11 or 1-24")
    ap.add_argument("--dims", default="20")
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--budget-multiplier", type=int, default=1000)
    ap.add_argument("--sides", default="ours,pycma")
    ap.add_argument("--method", default="CMAES", help="our method name (a registered CMAES variant)")
    ap.add_argument("--pycma-options", default="{}",
                    help='extra pycma options as JSON, e.g. \'{"CMA_rankmu": 0.8888}\' (a factor on its c_mu)')
    ap.add_argument("--trace", action="store_true", help="print each pycma run's restarts and stop reasons")
    a = ap.parse_args()

    import cocoex

    funcs: list[int] = []
    for part in a.functions.split(","):
        lo, _, hi = part.partition("-")
        funcs += list(range(int(lo), int(hi or lo) + 1))
    dims = [int(d) for d in a.dims.split(",")]
    sides = a.sides.split(",")
    extra = json.loads(a.pycma_options)
    suite = cocoex.Suite("bbob", f"instances: 1-{a.runs}", f"dimensions:{','.join(map(str, dims))} instance_indices:1-{a.runs}")
    print(f"# bbob, budget {a.budget_multiplier}*D, instances 1..{a.runs} (seed = instance), pycma options {extra}; "
          f"load before: {loadavg()}")
    print("| f | D | side | targets reached | solved (1e-8) | median evals to 1e-8 | median final f - f* | time s |")
    print("|---|---|---|---|---|---|---|---|")
    totals = {s: [] for s in sides}
    for f in funcs:
        for dim in dims:
            budget = a.budget_multiplier * dim
            for side in sides:
                t0 = time.time()
                finals, hits, frac = [], [], []
                for inst in range(1, a.runs + 1):
                    problem = suite.get_problem_by_function_dimension_instance(f, dim, inst)
                    rec = Recorder(problem, bbob_fstar(problem, f, dim, inst))
                    trace = (run_ours(rec, dim, budget, inst, a.method) if side == "ours"
                             else run_pycma(rec, dim, budget, inst, extra))
                    problem.free()
                    finals.append(rec.best)
                    frac.append(float(np.mean(rec.best < TARGETS)))
                    if rec.hit is not None:
                        hits.append(rec.hit)
                    if a.trace and trace:
                        print(f"#   f{f} D{dim} inst {inst}: best {rec.best:.3g} hit {rec.hit}; " + " ".join(trace))
                totals[side] += frac
                med_hit = f"{np.median(hits):.0f}" if hits else "-"
                print(f"| f{f} | {dim} | {side} | {np.mean(frac):.3f} | {len(hits)}/{a.runs} | {med_hit} | "
                      f"{np.median(finals):.3g} | {time.time() - t0:.0f} |", flush=True)
    for side, v in totals.items():
        print(f"# {side}: {np.mean(v):.3f} of the (run, target) pairs reached")
    print(f"# load after: {loadavg()}")


if __name__ == "__main__":
    main()
