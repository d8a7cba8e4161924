"""
Convergence curves and final results (the paper's Figs. 7 and 9)
================================================================

A small grid in the paper's protocol (N = 30, fewer iterations and runs): four methods on four
CEC2022 functions at D = 10, stored in a SQLite results store, then the median best error per
iteration with its inter-quartile band and the box plots of the final errors.
"""

import tempfile
from pathlib import Path

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid

workdir = tempfile.TemporaryDirectory()  # the store of this example, removed at its end
store_path = Path(workdir.name) / "runs.sqlite"
problems = ["cec2022:F1:10", "cec2022:F4:10", "cec2022:F6:10", "cec2022:F9:10"]
tasks = make_grid(["MISO", "SO", "GWO", "AVOA"], problems, runs=5, max_iter=100)
summary = run_grid(tasks, store_path, executor="serial", progress=False)
print(f"{summary['ran']} runs stored in a results store")

store = ResultStore(store_path)
runs = store.runs()
fig = plots.convergence(store, runs, title="Convergence on CEC2022, D = 10")

# %%
# The final error of every run, per function:
fig = plots.boxplots(runs, title="Final errors on CEC2022, D = 10")
store.close()
workdir.cleanup()
