"""
3-D UAV path planning (Fig. 15)
===============================

The paper's UAV scenario: a spline path over terrain between threats. Each method starts from
feasible paths (the problem's own ``initial_population``) and runs a short budget.
"""

import miso_cpp
from miso_cpp.uav import paper_problem
from miso_cpp.uav.plotting import plot_paths_3d, plot_top_view

problem = paper_problem()
paths, costs = {}, {}
for method in ("MISO", "SO", "GWO"):
    res = miso_cpp.minimize(problem, method=method, max_iter=40, init="problem", seed=3)
    paths[method] = problem.path(res.x)
    costs[method] = float(res.fun)
    print(f"{method:5s} cost {res.fun:.4g}")

fig = plot_paths_3d(problem.scenario, paths, costs, title="Best paths, 40 iterations")

# %%
# Seen from above:
fig = plot_top_view(problem.scenario, paths, costs, title="Ground tracks")
