"""Sample one posterior: the choice between importance sampling and nested sampling.

``method``:
  "importance" - Laplace fit + importance sampling (:mod:`iisim.inference.importance`);
  "dynesty"    - static nested sampling (:mod:`iisim.inference.nested`);
  "auto"       - importance sampling, falling back to dynesty when its diagnostics
                 (fit converged and off the prior boundary, ESS/N >= 0.5, Pareto k <= 0.7)
                 fail. The result records which method ran and why.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from iisim.errors import ConfigError
from iisim.inference import importance, nested
from iisim.inference.fisher import cramer_rao
from iisim.inference.results import InferenceResult
from iisim.scenario.model import METHODS



def default_draws(ndim: int) -> int:
    """Importance draws: 1000 (k + 1), within [2000, 8000]; 4000 for R, R1, R2 gives
    ESS ~ 3700, so posterior std to ~1 %."""
    return int(np.clip(1000 * (ndim + 1), 2000, 8000))


def say(progress: bool, message: str) -> None:
    """A short progress line on stderr."""
    if progress:
        print(f"iisim infer: {message}", file=sys.stderr, flush=True)


def sample(likelihood, prior, options, *, method="auto", rng=None, progress=False,
           checkpoint=None, n_draws=None, label="model") -> InferenceResult:
    """Posterior samples and evidence of ``likelihood`` x ``prior``.

    ``options`` is the scenario's :class:`~iisim.scenario.model.InferenceOptions` (nlive,
    bound, sample, dlogz for dynesty). ``rng`` drives every random draw.
    """
    if method not in METHODS:
        raise ConfigError("inference.method", method, f"allowed: {', '.join(METHODS)}")
    rng = np.random.default_rng() if rng is None else rng
    model = likelihood.model
    t_start = time.perf_counter()
    calls0 = likelihood.ncall
    if model.ndim == 0:
        logl = likelihood.loglike(np.zeros(0))
        return _result(likelihood, np.zeros((1, 0)), logl, 0.0, "fixed",
                       "no parameter is free, so ln Z is ln L of the fixed model",
                       likelihood.ncall - calls0, t_start, {}, {})

    diagnostics = {}
    n_draws = default_draws(model.ndim) if n_draws is None else int(n_draws)
    if method in ("auto", "importance"):
        say(progress, f"{label}: least-squares fit and importance sampling "
                      f"({n_draws} draws)")
        fit = importance.laplace_fit(likelihood, prior, seed=int(rng.integers(2**31)))
        run = None
        if fit.success:
            run = importance.importance_sample(likelihood.loglike_batch, prior.logpdf,
                                               fit.theta, fit.cov, n=n_draws, rng=rng)
        ok, why = importance.diagnose(fit, run)
        diagnostics = {"fit_nfev": fit.nfev, "fit_theta": fit.theta.tolist()}
        if run is not None:
            diagnostics.update(ess=run.ess, ess_fraction=run.ess / run.n,
                               pareto_k=run.pareto_k, n_draws=run.n)
        if ok or (method == "importance" and run is not None and np.isfinite(run.logz)):
            if not ok:
                warnings.warn(f"importance sampling was forced but {why}", RuntimeWarning,
                              stacklevel=2)
                why = f"importance sampling was requested, although {why}"
            else:
                why = ("auto: " if method == "auto" else "requested: ") + why
            settings = {"n_draws": n_draws, "proposal": f"Student-t, {importance.DOF} dof, "
                        "scale = Laplace covariance", "fit_starts": 3}
            return _result(likelihood, run.equal_weight(rng), run.logz, run.logz_err,
                           "importance", why, likelihood.ncall - calls0 + fit.nfev,
                           t_start, settings, diagnostics)
        if method == "importance":
            raise RuntimeError(f"importance sampling failed: {why}")
        reason = f"auto: fell back to nested sampling because {why}"
        say(progress, f"{label}: {reason}")
    else:
        reason = "nested sampling was requested (inference.method = 'dynesty')"

    tty = progress and sys.stderr.isatty()
    say(progress and not tty, f"{label}: nested sampling with dynesty "
                              f"(nlive {options.nlive}, dlogz {options.dlogz})")
    run = nested.run_dynesty(likelihood.loglike, prior.prior_transform, model.ndim,
                             nlive=options.nlive, bound=options.bound, sample=options.sample,
                             dlogz=options.dlogz, rng=rng, progress=tty,
                             checkpoint=checkpoint)
    settings = {"nlive": options.nlive, "bound": options.bound, "sample": options.sample,
                "dlogz": options.dlogz, "niter": run.niter, "resumed": run.resumed,
                "checkpoint": None if checkpoint is None else str(checkpoint)}
    return _result(likelihood, run.samples, run.logz, run.logz_err, "dynesty", reason,
                   run.ncall, t_start, settings, diagnostics)


def _result(likelihood, samples, logz, logz_err, method, reason, ncall, t_start, settings,
            diagnostics) -> InferenceResult:
    model = likelihood.model
    cr = {}
    if model.ndim:
        try:
            cr = cramer_rao(model, likelihood.sigma, samples.mean(axis=0), likelihood.name)
        except np.linalg.LinAlgError:
            cr = {n: float("nan") for n in model.names}
    return InferenceResult(
        names=tuple(model.names), labels=model.labels, truths=model.truths(),
        samples=np.asarray(samples), logz=float(logz), logz_err=float(logz_err),
        method=method, method_reason=reason, ncall=int(ncall),
        wall_s=time.perf_counter() - t_start, settings=settings, cr_std=cr,
        likelihood=likelihood.name, model=model, diagnostics=diagnostics)
