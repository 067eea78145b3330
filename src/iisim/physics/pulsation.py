"""Radial pulsation of the star (paper eq. 1, generalised to K harmonics).

A static star is the same model with empty (or zero) amplitude sequences.
"""

import numpy as np

__all__ = ["radius"]


def radius(t_mjd, mean_radius, sin_amps=(), cos_amps=(), period_d=1.0, t0_mjd=0.0):
    """Stellar radius as a truncated Fourier series in time.

    .. math:: R(t) = R + \\sum_{k=1}^{K} \\left[ S_k \\sin\\frac{2\\pi k (t - t_0)}{P}
              + C_k \\cos\\frac{2\\pi k (t - t_0)}{P} \\right]

    Paper eq. 1 is the case K = 1 with R_1 = S_1, R_2 = C_1 and t_0 = 0.

    Parameters
    ----------
    t_mjd : array_like
        Time, days (MJD or any day count consistent with ``t0_mjd``).
    mean_radius : array_like
        Mean radius R, any length unit (the output has the same unit).
    sin_amps, cos_amps : sequence of array_like
        S_k and C_k for k = 1..K, in the unit of ``mean_radius``; both of length K. Each
        element broadcasts with ``t_mjd``, so e.g. ``mean_radius`` of shape (n, 1),
        ``sin_amps=[a1]`` with ``a1`` of shape (n, 1) and ``t_mjd`` of shape (m,) give (n, m).
    period_d : array_like
        Pulsation period P, days (> 0); may be an array (a free parameter).
    t0_mjd : array_like
        Reference epoch t_0, days.

    Returns
    -------
    ndarray
        R(t), broadcast shape of all inputs, unit of ``mean_radius``.
    """
    if len(sin_amps) != len(cos_amps):
        raise ValueError(
            f"sin_amps and cos_amps must have the same length K, got {len(sin_amps)} "
            f"and {len(cos_amps)}")
    period = np.asarray(period_d, dtype=float)
    if np.any(period <= 0):
        raise ValueError(f"period_d must be > 0 days, got {period_d!r}")
    phase = 2.0 * np.pi * (np.asarray(t_mjd, dtype=float) - t0_mjd) / period
    r = np.asarray(mean_radius, dtype=float) + np.zeros_like(phase)
    for k, (s_k, c_k) in enumerate(zip(sin_amps, cos_amps), start=1):
        r = r + np.asarray(s_k, dtype=float) * np.sin(k * phase) \
              + np.asarray(c_k, dtype=float) * np.cos(k * phase)
    return r
