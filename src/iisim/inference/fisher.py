"""Fisher matrix and Cramer-Rao bounds of the |V|^2 model.

For independent Gaussian errors the Fisher matrix is F = J^T diag(1/s^2) J with
J_ij = d m_i / d theta_j (e.g. Tegmark, Taylor & Heavens 1997, eq. 15); the Cramer-Rao
bound on parameter j is sqrt((F^-1)_jj). J of a forward model is its chain-rule Jacobian
(:meth:`iisim.forward.model.ForwardModel.jacobian`: the parameters act through the angular
diameter at each time, so two visibility evaluations serve any number of parameters; at
2.97 million points 3x faster than the 2k shifted models of a plain central difference);
of another model, central finite differences with a step of 1e-4 times a typical size of
each parameter (all 2k shifted models in one vectorised evaluation). The tests check both
against a numerical Hessian of -ln L.

A likelihood that integrates out nuisance parameters (its ``nuisance``, e.g. ``norm`` for
the marginalised-normalisation form) is treated by adding them to the parameters,
building F over all of them and keeping the sub-block of F^-1 of the others (for a
Gaussian likelihood this is the Fisher matrix of the likelihood marginalised over them).
One scale c_g per group of points (its ``scale_groups``: per night, per telescope pair)
enters as c_g m_i, so its Jacobian column at c_g = 1 is m_i on the rows of group g and 0
elsewhere; those columns join F in the same way.
"""

from __future__ import annotations

import numpy as np

REL_STEP = 1e-4


def jacobian(model, theta, rel_step: float = REL_STEP) -> np.ndarray:
    """d model / d theta at one parameter vector: shape (m, k); the model's own
    ``jacobian`` when it has one, else central differences."""
    if hasattr(model, "jacobian"):
        return model.jacobian(theta, rel_step)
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


def fisher_with_scales(model, sigma, theta, scale_groups) -> np.ndarray:
    """F over (theta, c_1 .. c_G) for the model c_{g(i)} m_i(theta) at c = 1, (k + G)^2.

    The scale columns of the Jacobian are m_i on the rows of group g (0 elsewhere), so
    F_theta,c_g = sum_{i in g} J_i m_i / s_i^2 and F_c,c is diagonal with
    sum_{i in g} m_i^2 / s_i^2; ``scale_groups`` (m,) are 0-based group indices.
    """
    groups = np.asarray(scale_groups, dtype=int)
    n_groups = int(groups.max()) + 1 if groups.size else 0
    inv_sigma = 1.0 / np.asarray(sigma, dtype=float)
    jw = jacobian(model, theta) * inv_sigma[:, None]
    mw = model(np.asarray(theta, dtype=float)[None, :])[0] * inv_sigma
    cross = np.array([np.bincount(groups, jw[:, j] * mw, n_groups)
                      for j in range(jw.shape[1])]).reshape(jw.shape[1], n_groups)
    return np.block([[jw.T @ jw, cross],
                     [cross.T, np.diag(np.bincount(groups, mw * mw, n_groups))]])


def covariance(model, sigma, theta, nuisance=(), prior_precision=None,
               scale_groups=None) -> np.ndarray:
    """Inverse Fisher matrix of the free parameters of ``model`` (k, k).

    ``nuisance``: parameters the likelihood integrates out (its ``nuisance`` attribute);
    they are added at their fixed values and marginalised. ``scale_groups`` (m,): the
    group of each point of the likelihood's integrated-out scales (its ``scale_groups``),
    marginalised too. ``prior_precision`` (k,) adds 1/std^2 of normal priors to the
    diagonal.
    """
    names = list(model.names)
    theta = np.asarray(theta, dtype=float)
    extra = [n for n in nuisance if n not in names]
    if extra:
        model = model.with_free(names + extra)
        theta = np.append(theta, [model.values[n] for n in extra])
    if scale_groups is None:
        f = fisher_matrix(model, sigma, theta)
    else:
        f = fisher_with_scales(model, sigma, theta, scale_groups)
    if prior_precision is not None:
        f[: len(names), : len(names)] += np.diag(np.asarray(prior_precision, dtype=float))
    # Scale to unit diagonal before inverting: the parameters differ by orders of magnitude.
    d = np.sqrt(np.clip(np.diag(f), 1e-300, None))
    cov = np.linalg.inv(f / np.outer(d, d)) / np.outer(d, d)
    return cov[: len(names), : len(names)]


def cramer_rao(model, sigma, theta, nuisance=(), scale_groups=None) -> dict:
    """Cramer-Rao standard deviation of each free parameter at ``theta``."""
    cov = covariance(model, sigma, theta, nuisance, scale_groups=scale_groups)
    return {n: float(np.sqrt(cov[j, j])) for j, n in enumerate(model.names)}
