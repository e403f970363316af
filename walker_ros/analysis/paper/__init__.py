"""The paper's result figures (``make paper``), one module per group of figures: ``convergence``
(Fig. 5, 6), ``step_maps`` (Fig. 7, 8, eq. 17/19), ``scenario1`` (Fig. 9-11), ``scenarios``
(Fig. 12-15), ``robust`` (basins, Floquet multipliers, first passage, robustness section),
``energy`` (cost of transport), ``gaits`` (the bifurcation diagram). Each figure is one function
``f(ctx)`` that computes, draws (``walker_ros.analysis.style``, checked by ``figcheck`` when saved)
and appends its rows to ``ctx.rows``; ``registry.FIGURES`` lists them in order. ``context`` holds
what they share, ``results`` the results file and its markdown. ``scripts/paper.py`` is the
command."""
