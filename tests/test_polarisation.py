"""Polarisation modes (docs/physics.md section 7) against brute-force photon counting."""

import numpy as np
import pytest

from iisim.physics.polarisation import (POLARISATION_MODES, bunching_contrast,
                                        polarisation_factors)


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0])
def test_bunching_contrast_of_partially_polarised_light(p):
    # Brute force: a thermal field is a complex Gaussian per polarisation; in the
    # eigenbasis of its coherency matrix the two carry intensities (1 +- P)/2.
    rng = np.random.default_rng(11)
    n = 400_000
    fields = [np.sqrt(w / 2) * (rng.standard_normal(n) + 1j * rng.standard_normal(n))
              for w in ((1 + p) / 2, (1 - p) / 2)]
    intensity = sum(np.abs(e) ** 2 for e in fields)
    contrast = np.mean(intensity**2) / np.mean(intensity) ** 2 - 1.0
    # Standard error of the fourth moment of exponentials: about 2 % at this n.
    assert contrast == pytest.approx(bunching_contrast(p), rel=0.03)


def test_factor_table():
    snr = {m: polarisation_factors(m).snr_factor for m in POLARISATION_MODES}
    assert snr == pytest.approx({"unpolarised": 1.0, "polariser": 1.0,
                                 "beam-splitter": np.sqrt(2.0)}, rel=1e-15)
    assert polarisation_factors("unpolarised").flux_factor == 2.0
    assert polarisation_factors("unpolarised").contrast == bunching_contrast(0.0)


def _correlation_snr(k1, k2):
    """SNR of the excess-coincidence estimator C = <k1 k2> - <k1><k2> over all bins,
    its standard error from the per-bin scatter (delta method)."""
    m1, m2 = k1.mean(), k2.mean()
    z = (k1 - m1) * (k2 - m2)
    return z.mean(), z.std() / np.sqrt(z.size)


def test_snr_of_the_three_modes_by_photon_counting():
    # Each bin is one coincidence window holding M coherence times of chaotic light, so
    # the window intensity of one polarisation is Gamma(M, 1/M) (contrast 1/M); both
    # telescopes see the same field (zero baseline). Counts are Poisson with m photons
    # per polarisation per window; a detector without polariser counts both.
    rng = np.random.default_rng(2024)
    n, big_m, m = 4_000_000, 20, 0.2
    ix, iy = (rng.gamma(big_m, 1.0 / big_m, n) for _ in range(2))
    kx1, kx2, ky1, ky2 = (rng.poisson(m * i) for i in (ix, ix, iy, iy))
    c_pol, s_pol = _correlation_snr(kx1, kx2)
    c_unp, s_unp = _correlation_snr(kx1 + ky1, kx2 + ky2)
    cx, sx = _correlation_snr(kx1, kx2)
    cy, sy = _correlation_snr(ky1, ky2)
    snr_pol, snr_unp = c_pol / s_pol, c_unp / s_unp
    snr_bs = (cx + cy) / np.hypot(sx, sy)
    # Polariser: signal m^2/M over accidental noise m: SNR = (m/M) sqrt(n), up to the
    # small excess in the noise, sqrt(1 + 1/M).
    expected = m / big_m * np.sqrt(n) / np.sqrt(1 + 1 / big_m)
    assert snr_pol == pytest.approx(expected, rel=0.15)       # ~5 % statistical error
    f = {mode: polarisation_factors(mode).snr_factor for mode in POLARISATION_MODES}
    assert snr_unp / snr_pol == pytest.approx(f["unpolarised"] / f["polariser"], rel=0.12)
    assert snr_bs / snr_pol == pytest.approx(f["beam-splitter"] / f["polariser"], rel=0.12)
    # Not the old polarisations = 2 doubling:
    assert snr_unp / snr_pol < 1.5


def test_bad_mode_and_degree():
    with pytest.raises(ValueError, match="beam-splitter"):
        polarisation_factors("two")
    with pytest.raises(ValueError, match="degree_of_polarisation"):
        bunching_contrast(1.5)


def test_detector_counts_the_polarisations_reaching_each_detector():
    # photons per detector (the flux spectrum's count): both polarisations without a
    # polariser, one behind a polariser or on each arm of a polarising beam splitter
    from iisim.scenario.detector import Detector

    got = {mode: Detector(wavelength_nm=570.0, bandwidth_nm=1.0, time_resolution_ns=1.0,
                          polarisation=mode).polarisations for mode in POLARISATION_MODES}
    assert got == {"unpolarised": 2, "polariser": 1, "beam-splitter": 1}
