"""iisim: simulate and analyse stellar intensity-interferometry observations.

Quick use::

    import iisim
    scenario = iisim.load_scenario("polaris-mace")      # a preset name or a TOML file
    table = iisim.simulate(scenario)                      # astropy Table, one row per point
    result = iisim.infer(table, scenario)                 # posteriors, ln Z, Cramer-Rao
"""

from iisim.interrupts import signals_kept_for_this_thread

with signals_kept_for_this_thread():   # the BLAS threads started here leave Ctrl-C to us
    from iisim._version import __version__
    from iisim.errors import ConfigError, DataError, IisimError
    from iisim.scenario.load import list_presets, load_scenario
    from iisim.simulate import simulate


def infer(observations, scenario=None, **kwargs):
    """Posterior of the free parameters of a star model given an observation table
    (simulated, or measured: without a scenario, a uniform or limb-darkened disk).

    See :func:`iisim.inference.infer` (imported lazily: it needs the inference extras).
    """
    from iisim.inference import infer as _infer

    return _infer(observations, scenario, **kwargs)


def forecast(scenario):
    """Cramer-Rao forecast of the free parameters; see :func:`iisim.inference.forecast`."""
    from iisim.inference import forecast as _forecast

    return _forecast(scenario)


__all__ = ["ConfigError", "DataError", "IisimError", "__version__", "forecast", "infer",
           "list_presets", "load_scenario", "simulate"]
