"""
MISO against the state of the art at equal budgets
==================================================

L-SHADE, jSO and CMA-ES get the same number of evaluations as MISO (``max_evals`` alone is the
budget). The convergence is drawn against evaluations, and COCO's runtime ECDF counts the
(function, run, target) triples reached, as in :doc:`../state-of-the-art`.
"""

import tempfile
from pathlib import Path

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid

workdir = tempfile.TemporaryDirectory()  # the store of this example, removed at its end
store_path = Path(workdir.name) / "runs.sqlite"
methods = ["MISO", "SO", "LSHADE", "jSO", "CMAES"]
tasks = make_grid(methods, "cec2022:F1-F12:10", runs=2, max_iter=None, max_evals=6000)
run_grid(tasks, store_path, executor="serial", progress=False)

store = ResultStore(store_path)
runs = store.runs()
fig = plots.ecdf_targets(store, runs, title="ECDF on CEC2022, D = 10, 6000 evaluations")

# %%
# The median best error against evaluations, on a few of the functions:
fig = plots.convergence_evaluations(store, runs, ["cec2022:F1:10", "cec2022:F4:10", "cec2022:F6:10",
                                                  "cec2022:F10:10"], title="Convergence at equal budgets")
store.close()
workdir.cleanup()
