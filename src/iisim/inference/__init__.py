"""Bayesian inference of the star's parameters from |V|^2 data.

The layer turns a forward model plus data into two plain callables, ``loglike(theta)``
and ``prior_transform(u)`` (and their batched forms); the samplers never see telescopes.

Modules, one concept each:

- :mod:`~iisim.inference.parameters`: parameter names and the vectorised forward model;
- :mod:`~iisim.inference.priors`: uniform, log-uniform and normal priors, defaults;
- :mod:`~iisim.inference.likelihood`: Gaussian and marginalised-normalisation ln L;
- :mod:`~iisim.inference.fisher`: Fisher matrix, Cramer-Rao bounds, :func:`forecast`;
- :mod:`~iisim.inference.importance`: Laplace fit + importance sampling (fast path);
- :mod:`~iisim.inference.nested`: dynesty static nested sampling;
- :mod:`~iisim.inference.posterior`: the "auto" choice between the two;
- :mod:`~iisim.inference.compare`: static-star model and the Bayes factor;
- :mod:`~iisim.inference.results`: :class:`InferenceResult`;
- :mod:`~iisim.inference.api`: :func:`infer`, :func:`forecast`, :func:`infer_run_dir`.
"""

from iisim.inference.api import build, forecast, infer, infer_run_dir
from iisim.inference.likelihood import (
    GaussianLikelihood, MarginalisedNormLikelihood, make_likelihood,
)
from iisim.inference.parameters import ForwardModel
from iisim.inference.priors import JointPrior
from iisim.inference.results import InferenceResult

__all__ = [
    "ForwardModel", "GaussianLikelihood", "InferenceResult", "JointPrior",
    "MarginalisedNormLikelihood", "build", "forecast", "infer", "infer_run_dir",
    "make_likelihood",
]
