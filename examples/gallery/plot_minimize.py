"""
minimize, a callback and the convergence history
=================================================

:func:`miso_cpp.minimize` runs any registered method on a callable and returns a
:class:`scipy.optimize.OptimizeResult`; ``result.history`` holds the evaluations and the best value
after every iteration.
"""

import matplotlib.pyplot as plt
import numpy as np

import miso_cpp


def rastrigin(x):
    return float(10 * x.size + np.sum(x**2 - 10 * np.cos(2 * np.pi * x)))


fig, ax = plt.subplots(figsize=(6.4, 4.0))
for method in ("MISO", "SO", "GWO"):
    res = miso_cpp.minimize(rastrigin, [(-5.12, 5.12)] * 10, method=method, max_iter=200, seed=1)
    print(f"{method:5s} f = {res.fun:.3g} after {res.nfev} evaluations")
    ax.semilogy(res.history["nfev"], res.history["best"], label=method)
ax.set_xlabel("evaluations")
ax.set_ylabel("best f so far")
ax.set_title("10-D Rastrigin, one run each")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
