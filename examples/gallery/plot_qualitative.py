"""
Qualitative analysis on 2-D functions (Fig. 4)
==============================================

One recorded run per function: the landscape, where the population searched, its mean fitness,
the trajectory of the first individual and the convergence curve.
"""

from miso_cpp.experiments.reproduce import qualitative_figure

fig = qualitative_figure("MISO", max_iter=60, seed=0)
