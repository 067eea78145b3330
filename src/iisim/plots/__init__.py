"""Figures of iisim results; matplotlib is imported only inside this subpackage.

``import iisim.plots`` stays light; import the module you need:

- :mod:`iisim.plots.simulation`: flux spectrum, aperture layout, (u, v) coverage,
  |V|^2 map and |V|^2 against time of a simulated campaign (the paper's Figs. 1-3, 5-6),
  and :func:`~iisim.plots.simulation.simulation_figures` to write them all.
- :mod:`iisim.plots.style`: shared sizes and the per-baseline colours.
"""
