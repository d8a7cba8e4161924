"""
Exploration, exploitation and diversity (Figs. 5 and 6)
=======================================================

With ``record_diagnostics=True`` every run stores the population's diversity Div(t) (Eq. 29) and
the exploration and exploitation percentages (Eqs. 27-28) per iteration.
"""

import tempfile
from pathlib import Path

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid

workdir = tempfile.TemporaryDirectory()  # the store of this example, removed at its end
store_path = Path(workdir.name) / "runs.sqlite"
problems = ["cec2022:F1:10", "cec2022:F4:10", "cec2022:F11:10"]
tasks = make_grid(["MISO", "SO"], problems, runs=3, max_iter=100, record_diagnostics=True)
run_grid(tasks, store_path, executor="serial", progress=False)

store = ResultStore(store_path)
runs = store.runs()
fig = plots.exploration(store, runs, "MISO", problems)

# %%
# Diversity of SO against MISO:
fig = plots.diversity(store, runs, ("SO", "MISO"), problems)
store.close()
workdir.cleanup()
