"""Fisher matrix and Cramer-Rao bounds of the |V|^2 model.

For independent Gaussian errors the Fisher matrix is F = J^T diag(1/s^2) J with
J_ij = d m_i / d theta_j (e.g. Tegmark, Taylor & Heavens 1997, eq. 15); the Cramer-Rao
bound on parameter j is sqrt((F^-1)_jj). J is taken by central finite differences with a
step of 1e-4 times a typical size of each parameter (all 2k shifted models in one
vectorised evaluation); the tests check it against a numerical Hessian of -ln L.

For the marginalised-normalisation likelihood the overall scale c is a nuisance
parameter: ``norm`` is added to the parameters, F is built over all of them and the
sub-block of F^-1 of the others is kept (for a Gaussian likelihood this is the Fisher
matrix of the likelihood marginalised over c).
"""

from __future__ import annotations

import time

import numpy as np

REL_STEP = 1e-4


def jacobian(model, theta, rel_step: float = REL_STEP) -> np.ndarray:
    """d model / d theta at one parameter vector: shape (m, k), central differences."""
    theta = np.asarray(theta, dtype=float)
    h = rel_step * model.scales()
    shifts = np.concatenate([np.diag(h), -np.diag(h)])
    values = model(theta[None, :] + shifts)
    k = len(theta)
    return ((values[:k] - values[k:]) / (2.0 * h[:, None])).T


def fisher_matrix(model, sigma, theta, rel_step: float = REL_STEP) -> np.ndarray:
    """F = J^T diag(1/sigma^2) J (k, k) at ``theta``."""
    jw = jacobian(model, theta, rel_step) / np.asarray(sigma, dtype=float)[:, None]
    return jw.T @ jw


def covariance(model, sigma, theta, likelihood: str = "gaussian",
               prior_precision=None) -> np.ndarray:
    """Inverse Fisher matrix of the free parameters of ``model`` (k, k).

    With ``likelihood="marginalised-normalisation"`` the normalisation is added as a
    nuisance parameter (at its fixed value) and marginalised. ``prior_precision`` (k,)
    adds 1/std^2 of normal priors to the diagonal.
    """
    names = list(model.names)
    theta = np.asarray(theta, dtype=float)
    if likelihood == "marginalised-normalisation" and "norm" not in names:
        model = model.with_free(names + ["norm"])
        theta = np.append(theta, model.values["norm"])
    f = fisher_matrix(model, sigma, theta)
    if prior_precision is not None:
        f[: len(names), : len(names)] += np.diag(np.asarray(prior_precision, dtype=float))
    # Scale to unit diagonal before inverting: the parameters differ by orders of magnitude.
    d = np.sqrt(np.clip(np.diag(f), 1e-300, None))
    cov = np.linalg.inv(f / np.outer(d, d)) / np.outer(d, d)
    return cov[: len(names), : len(names)]


def cramer_rao(model, sigma, theta, likelihood: str = "gaussian") -> dict:
    """Cramer-Rao standard deviation of each free parameter at ``theta``."""
    cov = covariance(model, sigma, theta, likelihood)
    return {n: float(np.sqrt(cov[j, j])) for j, n in enumerate(model.names)}


def forecast(scenario) -> dict:
    """Cramer-Rao uncertainties of the scenario's free parameters before any data exist.

    Uses the campaign geometry and the per-point sigma of the scenario (noise-free model
    at the scenario's parameter values) and the scenario's likelihood form.

    Returns
    -------
    dict
        ``parameters``: name -> {truth, cr_std, percent (cr_std/|truth| * 100)};
        ``likelihood``, ``n_points``, ``wall_s``.
    """
    from iisim.inference.parameters import ForwardModel
    from iisim.simulate import flat_points, geometry, pair_sigma

    t_start = time.perf_counter()
    points = flat_points(geometry(scenario))
    t_mjd = points["mjd"]
    sigma = pair_sigma(scenario)[points["pair"]]
    model = ForwardModel.from_scenario(scenario, t_mjd, points["uv_m"])
    truth = model.truth_vector()
    cr = cramer_rao(model, sigma, truth, scenario.inference.likelihood)
    params = {}
    for n, value in zip(model.names, truth):
        params[n] = {"truth": float(value), "cr_std": cr[n],
                     "percent": 100.0 * cr[n] / abs(value) if value != 0 else None}
    return {"parameters": params, "likelihood": scenario.inference.likelihood,
            "n_points": int(t_mjd.size), "wall_s": time.perf_counter() - t_start}
