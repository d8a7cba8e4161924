"""
Friedman ranks: bars, the Sankey across dimensions and the radar (Figs. 8, 11 and 22)
=====================================================================================

The Friedman test ranks the methods on every function; the bars count how often each method took
each rank, the Sankey follows the ranks from one dimension to the next, and the radar shows the
rank per engineering problem.
"""

import tempfile
from pathlib import Path

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid

workdir = tempfile.TemporaryDirectory()  # the store of this example, removed at its end
store_path = Path(workdir.name) / "runs.sqlite"
methods = ["MISO", "SO", "GWO", "CSA", "AVOA"]
suites = ["cec2022:F1-F5:10", "cec2022:F1-F5:20"]
tasks = make_grid(methods, suites, runs=3, max_iter=60)
tasks += make_grid(methods, ["engineering:welded_beam,spring,speed_reducer,three_bar_truss"], runs=3, max_iter=60)
run_grid(tasks, store_path, executor="serial", progress=False)

store = ResultStore(store_path)
runs = store.runs()
cec = runs[runs["problem"].str.startswith("cec")]
fig = plots.friedman_bars(cec, title="Ranks per function on CEC2022 (D = 10 and 20)")

# %%
# The ranks across the two dimensions of the suite:
fig = plots.ranking_sankey(cec, title="Friedman ranking on CEC2022 across dimensions")

# %%
# The engineering problems, one axis each:
fig = plots.radar(runs[~runs["problem"].str.startswith("cec")], title="Friedman rank per engineering problem")
store.close()
workdir.cleanup()
