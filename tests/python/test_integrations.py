"""COCO (cocoex + cocopp) and IOHexperimenter (ioh) problems passed straight to minimize."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import miso_cpp

ROOT = Path(__file__).resolve().parents[2]


def test_cocoex_problem_budget_is_strict():
    import cocoex
    suite = cocoex.Suite("bbob", "", "dimensions:2,5 function_indices:3,8 instance_indices:1")
    for problem in suite:
        budget = 40 * problem.dimension + 3
        res = miso_cpp.minimize(problem, method="MISO", max_iter=None, max_evals=budget, pop_size=12, polish=True,
                                seed=1)
        assert problem.evaluations == res.nfev == budget, problem.id
        assert np.all(res.x >= problem.lower_bounds) and np.all(res.x <= problem.upper_bounds)
        problem.free()


def test_ioh_problem_budget_is_strict_and_logger_sees_every_evaluation(tmp_path):
    import ioh
    problem = ioh.get_problem(21, instance=1, dimension=5)
    logger = ioh.logger.Analyzer(root=str(tmp_path), folder_name="run", algorithm_name="MISO")
    problem.attach_logger(logger)
    res = miso_cpp.minimize(problem, method="MISO", max_iter=None, max_evals=777, pop_size=20, seed=3)
    assert problem.state.evaluations == res.nfev == 777
    assert problem.state.current_best.y <= res.fun + 1e-12
    problem.reset()
    logger.close()
    assert any(p.suffix == ".dat" for p in tmp_path.rglob("*"))


def test_coco_bbob_experiment_with_observer_and_cocopp(tmp_path):
    import cocoex  # noqa: F401
    import cocopp  # noqa: F401
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "coco_bbob.py"), "--out", str(tmp_path), "--budget-multiplier",
         "30", "--functions", "1,8,15", "--dimensions", "2,3,5,10", "--fast-postprocess"],
        capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "12 problems" in out.stdout
    data = tmp_path / "exdata"
    assert any(p.suffix == ".info" for p in data.rglob("*"))
    assert any(p.name == "index.html" for p in (tmp_path / "ppdata").rglob("*")), out.stdout[-2000:]


def test_ioh_example_runs(tmp_path):
    import ioh  # noqa: F401
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "ioh_logger.py"), "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert any(p.suffix == ".json" for p in tmp_path.rglob("*"))
