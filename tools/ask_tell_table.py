"""Measures, for every registered method, how many points one ask() returns; writes the table into docs/ask-tell.md.

    python tools/ask_tell_table.py            # print the table
    python tools/ask_tell_table.py --write    # replace the table between the markers in docs/ask-tell.md

The table is measured, not written by hand: each method runs N = 30, T = 20, D = 10 by ask/tell
(no polish: the polish always asks one point at a time) and the sizes of its asks are recorded.
tests/python/test_ask_tell.py checks that the committed table is current.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

import miso_cpp

DOC = Path(__file__).resolve().parents[1] / "docs" / "ask-tell.md"
BEGIN, END = "<!-- ask-sizes:begin -->", "<!-- ask-sizes:end -->"
N, T, D = 30, 20, 10


def _sizes(method: str) -> list[int]:
    opt = miso_cpp.Optimizer(method, [(-5.0, 5.0)] * D, pop_size=N, max_iter=T, seed=1)
    sizes = []
    while not opt.done:
        X = opt.ask()
        sizes.append(len(X))
        opt.tell(X, np.sum((X - 0.5) ** 2, axis=1) + 1.0)
    return sizes


def _counts(sizes: list[int]) -> str:
    return ", ".join(f"{k} × {v}" if v > 1 else f"{k}" for k, v in sorted(Counter(sizes).items(), reverse=True))


def table() -> str:
    lines = [
        f"| method | asks (sizes × count) of a run with N = {N}, T = {T} | evaluations | largest ask | kind |",
        "|---|---|---:|---:|---|",
    ]
    for m in miso_cpp.registry.BUILTIN_METHODS:  # (a plugin's asks are its own)
        s = _sizes(m)
        biggest = max(s)
        kind = ("population-wide" if min(s) == N else
                "whole (sub-)populations" if min(s) > 1 else
                "point by point" if biggest == 1 else "populations, and single points in greedy steps")
        lines.append(f"| {m} | {_counts(s)} | {sum(s)} | {biggest} | {kind} |")
    return "\n".join(lines)


def current_doc_table() -> str:
    text = DOC.read_text()
    return text.split(BEGIN, 1)[1].split(END, 1)[0].strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args()
    t = table()
    if args.write:
        text = DOC.read_text()
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        DOC.write_text(f"{head}{BEGIN}\n{t}\n{END}{tail}")
    print(t)


if __name__ == "__main__":
    main()
