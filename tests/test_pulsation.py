"""Pulsation model R(t) (paper eq. 1): limits, phases, periodicity, batching."""

import numpy as np
import pytest

from iisim.physics import radius

T = np.linspace(60000.0, 60015.0, 301)
P = 3.9696
T0 = 60001.3


def test_zero_amplitudes_give_constant():
    np.testing.assert_array_equal(radius(T, 87.02), np.full(T.shape, 87.02))
    np.testing.assert_array_equal(
        radius(T, 87.02, [0.0, 0.0], [0.0, 0.0], period_d=P, t0_mjd=T0),
        np.full(T.shape, 87.02))


def test_value_at_reference_epoch():
    r = radius(T0, 87.02, [0.5, 0.2, 0.1], [0.3, -0.1, 0.05], period_d=P, t0_mjd=T0)
    assert r == pytest.approx(87.02 + 0.3 - 0.1 + 0.05, rel=1e-15)


def test_quarter_period_with_one_harmonic():
    r = radius(T0 + P / 4, 87.02, [0.5], [0.3], period_d=P, t0_mjd=T0)
    # t - t0 at MJD ~6e4 is exact only to ~1e-11 d
    assert r == pytest.approx(87.02 + 0.5, abs=1e-9)
    assert radius(T0 - P / 4, 87.02, [0.5], [0.3], period_d=P, t0_mjd=T0) == pytest.approx(
        87.02 - 0.5, abs=1e-9)


def test_periodicity():
    args = dict(mean_radius=87.02, sin_amps=[0.5, 0.2], cos_amps=[0.3, -0.1],
                period_d=P, t0_mjd=T0)
    np.testing.assert_allclose(radius(T + P, **args), radius(T, **args), rtol=1e-12)
    # and not periodic with half the period, so the test above can fail
    assert not np.allclose(radius(T + P / 2, **args), radius(T, **args), rtol=1e-6)


def test_batched_parameters():
    n = 4
    mean = np.linspace(80.0, 90.0, n)[:, None]
    s1 = np.linspace(0.1, 0.4, n)[:, None]
    c1 = np.zeros((n, 1))
    periods = np.linspace(3.9, 4.1, n)[:, None]
    out = radius(T, mean, [s1], [c1], period_d=periods, t0_mjd=T0)
    assert out.shape == (n, T.size)
    for i in range(n):
        np.testing.assert_allclose(
            out[i], radius(T, mean[i, 0], [s1[i, 0]], [0.0], period_d=periods[i, 0],
                           t0_mjd=T0), rtol=1e-15)


def test_static_batched_shape():
    mean = np.array([[80.0], [90.0]])
    assert radius(T, mean).shape == (2, T.size)


def test_mismatched_lengths_raise():
    with pytest.raises(ValueError, match="same length"):
        radius(T, 87.02, [0.5, 0.1], [0.3], period_d=P)


def test_nonpositive_period_raises():
    with pytest.raises(ValueError, match="period_d"):
        radius(T, 87.02, [0.5], [0.3], period_d=0.0)


def test_three_harmonics_against_the_written_out_series():
    # R(t) = R + sum_k [S_k sin(2 pi k (t - t0) / P) + C_k cos(2 pi k (t - t0) / P)]
    sin_amps, cos_amps = [0.5, 0.2, -0.07], [0.3, -0.1, 0.04]
    phase = 2 * np.pi * (T - T0) / P
    want = 87.02 + sum(s * np.sin(k * phase) + c * np.cos(k * phase)
                       for k, (s, c) in enumerate(zip(sin_amps, cos_amps), start=1))
    got = radius(T, 87.02, sin_amps, cos_amps, period_d=P, t0_mjd=T0)
    np.testing.assert_allclose(got, want, rtol=1e-13)
