"""IOHexperimenter problems passed straight to miso_cpp.minimize, logged for IOHanalyzer.

    pip install ioh
    python examples/ioh_logger.py --out ioh_run     # then upload ioh_run/<folder>.zip to IOHanalyzer

The Analyzer logger writes IOHanalyzer's format (a .json per problem and .dat files of every
improvement); minimize calls the problem once per population (ioh problems accept an (N, D) array)
and never exceeds the budget (problem.state.evaluations).
"""

from __future__ import annotations

import argparse
import os
import shutil

import miso_cpp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="ioh_run")
    ap.add_argument("--method", default=miso_cpp.registry.DEFAULT_METHOD)
    ap.add_argument("--functions", default="1,8,21")
    ap.add_argument("--dimension", type=int, default=5)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--budget", type=int, default=2000)
    args = ap.parse_args()

    import ioh  # noqa: PLC0415 (optional dependency)

    os.makedirs(args.out, exist_ok=True)
    logger = ioh.logger.Analyzer(root=args.out, folder_name=f"{args.method}_bbob", algorithm_name=args.method,
                                 algorithm_info="miso_cpp.minimize")
    for fid in (int(f) for f in args.functions.split(",")):
        problem = ioh.get_problem(fid, instance=1, dimension=args.dimension)
        problem.attach_logger(logger)
        for run in range(args.runs):
            res = miso_cpp.minimize(problem, method=args.method, max_iter=None, max_evals=args.budget, seed=run)
            assert problem.state.evaluations == res.nfev == args.budget
            print(f"f{fid} run {run}: f = {res.fun:.6g}")
            problem.reset()  # a new run for the logger
        problem.detach_logger()
    logger.close()
    folder = os.path.join(args.out, f"{args.method}_bbob")
    print("IOHanalyzer data:", shutil.make_archive(folder, "zip", folder))


if __name__ == "__main__":
    main()
