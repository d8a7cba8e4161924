"""
The ablation: one strategy at a time (Fig. 13)
==============================================

SO, its three one-strategy variants (DSO, LSO, BSO) and MISO, which combines them, on the same
functions and seeds.
"""

import tempfile
from pathlib import Path

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid
from miso_cpp.registry import ABLATION

workdir = tempfile.TemporaryDirectory()  # the store of this example, removed at its end
store_path = Path(workdir.name) / "runs.sqlite"
problems = ["cec2022:F2:10", "cec2022:F7:10", "cec2022:F10:10"]
run_grid(make_grid(ABLATION, problems, runs=3, max_iter=100), store_path, executor="serial", progress=False)

store = ResultStore(store_path)
fig = plots.convergence(store, store.runs(), problems, list(ABLATION), title="Ablation on CEC2022, D = 10")
store.close()
workdir.cleanup()
