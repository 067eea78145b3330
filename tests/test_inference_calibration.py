"""Calibration (slow): over many seeded simulations the 68 % credible intervals of the
fast (Laplace + importance) path contain the truth 68 % +- 5 % of the time, and the fast
path agrees with nested sampling on a few seeds.

    .venv/bin/python -m pytest -m slow tests/test_inference_calibration.py
"""

import numpy as np
import pytest

from iisim.inference import infer
from iisim.scenario.load import load_scenario
from iisim.simulate import simulate

pytestmark = pytest.mark.slow

N_SIM = 800          # binomial std of a 68 % coverage: 1.6 %, so +-5 % is a 3-sigma band
OVERRIDES = ["campaign.nights=4", "campaign.hours_per_night=5.0", "inference.nlive=150"]


def test_coverage_of_68_percent_intervals():
    scenario = load_scenario("polaris-mace", OVERRIDES)
    truth = np.array([87.02, 4.0, 5.0])
    inside = np.zeros((N_SIM, 3), dtype=bool)
    methods = set()
    for k in range(N_SIM):
        table = simulate(scenario, seed=1000 + k)
        result = infer(table, scenario, method="auto", seed=k, compare_static=False,
                       n_draws=2000)
        methods.add(result.method)
        lo, hi = np.percentile(result.samples, [16, 84], axis=0)
        inside[k] = (lo <= truth) & (truth <= hi)
    coverage = inside.mean(axis=0)
    print(f"68 % interval coverage over {N_SIM} simulations: "
          + ", ".join(f"{n} {c:.3f}" for n, c in zip(("R", "R1", "R2"), coverage)))
    assert methods == {"importance"}
    for name, c in zip(("R", "R1", "R2"), coverage):
        assert abs(c - 0.68) < 0.05, f"{name}: 68 % intervals hold the truth {c:.3f}"


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_importance_agrees_with_nested_sampling(seed):
    scenario = load_scenario("polaris-mace", OVERRIDES)
    table = simulate(scenario, seed=2000 + seed)
    fast = infer(table, scenario, method="importance", seed=seed, compare_static=False)
    nested = infer(table, scenario, method="dynesty", seed=seed, compare_static=False)
    for j in range(3):
        sd = fast.samples[:, j].std()
        assert abs(fast.samples[:, j].mean() - nested.samples[:, j].mean()) < 0.2 * sd
        assert nested.samples[:, j].std() == pytest.approx(sd, rel=0.12)
    assert abs(fast.logz - nested.logz) < 3 * np.hypot(fast.logz_err, nested.logz_err) + 0.05
