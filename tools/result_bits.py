"""Write the exact results of a fixed set of seeded runs, one line per run, for `cmp`.

Every built-in method runs on a few CEC problems, an engineering problem under every
constraint handler, and a callable; a few methods run under handlers with non-default
parameters (last, so a file written before they were added is a prefix of the new one); each line holds the method, the problem, the seed, the
evaluation count and the result's x and f as hexadecimal floats, so two files are equal
exactly when every result bit is. A refactoring that must not change results is checked with

    python tools/result_bits.py --out before.txt      # on the old tree
    python tools/result_bits.py --out after.txt       # on the new tree
    cmp before.txt after.txt
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import miso_cpp
from miso_cpp import registry


def _hex(values) -> str:
    return " ".join(float(v).hex() for v in np.ravel(values))


def _line(method: str, label: str, seed: int, res) -> str:
    return f"{method} | {label} | seed={seed} | nfev={res.nfev} | f={_hex([res.fun])} | x={_hex(res.x)}"


def runs():
    """Yield (method, label, seed, result) for the fixed set."""
    names = registry.BUILTIN_METHODS
    problems = [("cec2017 F1 D10", lambda: miso_cpp.cec2017(1, 10)),
                ("cec2017 F5 D10", lambda: miso_cpp.cec2017(5, 10)),
                ("cec2022 F6 D10", lambda: miso_cpp.cec2022(6, 10))]
    handlers = miso_cpp.handlers.constraint_handling_names()
    sphere = lambda x: float(np.dot(x - 0.3, x - 0.3))  # noqa: E731
    for name in names:
        budget = 2000 if name.startswith("nlopt:") or name in ("LSHADE", "jSO") else 1500
        for label, make in problems:
            for seed in (1, 7):
                yield name, label, seed, miso_cpp.minimize(make(), method=name, seed=seed, max_evals=budget)
        for handler in handlers:
            res = miso_cpp.minimize(miso_cpp.engineering("speed_reducer"), method=name, seed=3,
                                    max_evals=budget, constraint_handling=handler)
            yield name, f"speed_reducer {handler}", 3, res
        yield name, "callable sphere D4 max_iter=20", 5, miso_cpp.minimize(
            sphere, [(-2, 2)] * 4, method=name, seed=5, max_iter=20, pop_size=12)
        yield name, "speed_reducer polish", 9, miso_cpp.minimize(
            miso_cpp.engineering("speed_reducer"), method=name, seed=9, max_evals=budget, polish=True)
    for name in ("MISO", "SO", "LSHADE"):
        for handler in ("epsilon:theta=0.5,cp=2,tc=0.5", "penalty:penalty=1000,penalty_power=1"):
            res = miso_cpp.minimize(miso_cpp.engineering("speed_reducer"), method=name, seed=3, max_evals=1500,
                                    constraint_handling=handler)
            yield name, f"speed_reducer {handler}", 3, res
    # The options of the L-SHADE family, its max_iter schedule (the nominal budget of T generations).
    f5 = lambda: miso_cpp.cec2017(5, 10)  # noqa: E731
    variants = {"LSHADE": [{"bound_repair": "random"}, {"init_pop": "pop_size"}],
                "jSO": [{"bound_repair": "random"}, {"init_pop": "pop_size"}, {"p_schedule": "code"}]}
    for name, option_sets in variants.items():
        for options in option_sets:
            yield name, f"cec2017 F5 D10 {options}", 2, miso_cpp.minimize(
                f5(), method=name, seed=2, max_evals=2000, pop_size=40, options=options)
        yield name, "cec2017 F5 D10 max_iter=25", 4, miso_cpp.minimize(f5(), method=name, seed=4, max_iter=25)
    # The other ends of a run: stopval, a polish under max_iter alone, a callback's stop.
    for name in ("MISO", "GWO", "LSHADE"):
        yield name, "sphere stopval=1e-2", 6, miso_cpp.minimize(
            sphere, [(-2, 2)] * 4, method=name, seed=6, max_evals=3000, stopval=1e-2)
        yield name, "sphere max_iter=15 polish", 8, miso_cpp.minimize(
            sphere, [(-2, 2)] * 4, method=name, seed=8, max_iter=15, pop_size=10, polish=True)
        yield name, "sphere callback stop at 5", 10, miso_cpp.minimize(
            sphere, [(-2, 2)] * 4, method=name, seed=10, max_iter=50, pop_size=10,
            callback=lambda state: state.nit >= 5)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="file to write (one line per run)")
    args = parser.parse_args(argv)
    with open(args.out, "w", encoding="utf-8") as out:
        out.write(f"miso_cpp {miso_cpp.__version__}\n")
        for n, (method, label, seed, res) in enumerate(runs(), 1):
            out.write(_line(method, label, seed, res) + "\n")
    print(f"{n} runs written to {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
