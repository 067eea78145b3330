"""The forward model: squared visibility of a pulsating star at given times and baselines.

Composes :func:`iisim.physics.pulsation.radius` (paper eq. 1) with
:func:`iisim.physics.visibility.vis2` (paper eq. 5, normalised as in physics-notes
section 2). Every argument broadcasts, so the inference layer evaluates many parameter
vectors at once by passing parameters of shape (n, 1) against data of shape (m,).
"""

from __future__ import annotations

import numpy as np

from iisim.physics.pulsation import radius
from iisim.physics.visibility import vis2


def model_vis2(t_mjd, baseline_m, *, wavelength_m, radius_ls, distance_ls, sin_ls=(),
               cos_ls=(), period_d=1.0, t0_mjd=0.0, u_ld=0.0, norm=1.0,
               form="normalised"):
    """norm * |V(baseline, theta_D(t))|^2 with theta_D(t) = 2 R(t) / D.

    Parameters
    ----------
    t_mjd : array, days (MJD). baseline_m : array, projected baseline |uv| in metres.
    wavelength_m : float. radius_ls, distance_ls : mean radius and distance, same unit.
    sin_ls, cos_ls : sequences of harmonic amplitudes (same unit as radius_ls).
    period_d, t0_mjd : pulsation period (days) and phase-zero epoch (MJD).
    u_ld : linear limb-darkening coefficient; norm : overall |V|^2 scale (1 if calibrated).
    form : "normalised" or "paper-literal".
    """
    r = radius(t_mjd, radius_ls, sin_ls, cos_ls, period_d=period_d, t0_mjd=t0_mjd)
    theta_diam = 2.0 * np.asarray(r) / distance_ls
    return norm * vis2(baseline_m, wavelength_m, theta_diam, u_ld=u_ld, form=form)


def angular_diameter_rad(star, t_mjd):
    """theta_D(t) = 2 R(t) / D of a :class:`~iisim.scenario.model.Star` (rad)."""
    r = radius(t_mjd, star.radius_ls, star.sin_amplitudes_ls, star.cos_amplitudes_ls,
               period_d=star.period_d, t0_mjd=star.t0_mjd)
    return 2.0 * np.asarray(r) / star.distance_ls


def star_vis2(star, t_mjd, baseline_m, wavelength_m, form="normalised"):
    """|V|^2 of a :class:`~iisim.scenario.model.Star` (truth values) at (t, baseline)."""
    return model_vis2(t_mjd, baseline_m, wavelength_m=wavelength_m,
                      radius_ls=star.radius_ls, distance_ls=star.distance_ls,
                      sin_ls=star.sin_amplitudes_ls, cos_ls=star.cos_amplitudes_ls,
                      period_d=star.period_d, t0_mjd=star.t0_mjd,
                      u_ld=star.limb_darkening, form=form)
