"""A COCO bbob experiment: cocoex problems passed straight to miso_cpp.minimize, post-processed by cocopp.

    pip install coco-experiment cocopp six      # cocopp imports six without declaring it
    python examples/coco_bbob.py --out coco_run            # writes coco_run/exdata and coco_run/ppdata

Each problem is observed by COCO's observer (standard COCO data under exdata/); cocopp turns the data
into its figures and tables under ppdata/ (open ppdata/index.html). The budget per problem is
budget_multiplier * dimension evaluations, and minimize never exceeds it (problem.evaluations).
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import miso_cpp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="coco_run", help="directory for exdata/ and ppdata/")
    ap.add_argument("--method", default=miso_cpp.registry.DEFAULT_METHOD)
    ap.add_argument("--functions", default="1,8,15", help="bbob function indices")
    ap.add_argument("--dimensions", default="2,3,5,10")
    ap.add_argument("--instances", default="1")
    ap.add_argument("--budget-multiplier", type=int, default=100)
    ap.add_argument("--no-postprocess", action="store_true")
    ap.add_argument("--fast-postprocess", action="store_true",
                    help="cocopp without SVG files and per-function runtime distributions (about 4x quicker)")
    args = ap.parse_args()

    import cocoex  # noqa: PLC0415 (optional dependency)

    os.makedirs(args.out, exist_ok=True)
    os.chdir(args.out)  # COCO writes exdata/ and cocopp ppdata/ relative to the working directory
    suite = cocoex.Suite("bbob", "", f"function_indices:{args.functions} dimensions:{args.dimensions} "
                                     f"instance_indices:{args.instances}")
    observer = cocoex.Observer("bbob", f"result_folder: {args.method}_on_bbob algorithm_name: {args.method}")
    t0 = time.time()
    count = 0
    for problem in suite:
        problem.observe_with(observer)
        budget = args.budget_multiplier * problem.dimension
        res = miso_cpp.minimize(problem, method=args.method, max_iter=None, max_evals=budget, seed=count + 1)
        assert problem.evaluations == res.nfev <= budget
        print(f"{problem.id}: f = {res.fun:.6g} after {res.nfev} evaluations")
        problem.free()
        count += 1
    folder = observer.result_folder
    print(f"{count} problems in {time.time() - t0:.1f} s; COCO data in {os.path.join(args.out, folder)}")
    if not args.no_postprocess:
        import matplotlib

        matplotlib.use("Agg")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # cocopp warns when it cannot reach its online data archive
            import cocopp  # noqa: PLC0415

            cocopp.genericsettings.interactive_mode = False
            quick = "--no-svg --no-rld-single-fcts " if args.fast_postprocess else ""
            cocopp.main(f"{quick}-o ppdata {folder}")
        print(f"cocopp output in {os.path.join(args.out, 'ppdata')}")


if __name__ == "__main__":
    main()
