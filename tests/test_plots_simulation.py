"""Figures of a simulated campaign: they draw the table's data, label their axes, and
simulation_figures writes every file without leaving figures open."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from iisim.plots import simulation as ps  # noqa: E402
from iisim.scenario.load import load_scenario  # noqa: E402
from iisim.simulate import simulate  # noqa: E402

PRESETS = ["polaris-mace", "polaris-tactic"]


@pytest.fixture(scope="module", params=PRESETS)
def run(request):
    scenario = load_scenario(request.param, ["campaign.nights=3"])
    return scenario, simulate(scenario)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _labelled(ax):
    assert ax.get_xlabel().strip() and ax.get_ylabel().strip()
    assert ax.get_title().strip()


def _figure_calls(scenario, table):
    return {
        "flux_spectrum": lambda ax=None: ps.flux_spectrum(scenario, ax=ax),
        "aperture_layout": lambda ax=None: ps.aperture_layout(scenario, ax=ax),
        "uv_coverage": lambda ax=None: ps.uv_coverage(table, night=0, ax=ax),
        "vis2_map": lambda ax=None: ps.vis2_map(scenario, table, night=1, ax=ax),
        "vis2_vs_time": lambda ax=None: ps.vis2_vs_time(table, night=0, ax=ax),
        "vis2_vs_time_all": lambda ax=None: ps.vis2_vs_time(table, ax=ax),
    }


@pytest.mark.parametrize("which", ["flux_spectrum", "aperture_layout", "uv_coverage",
                                   "vis2_map", "vis2_vs_time", "vis2_vs_time_all"])
def test_returns_figure_with_labelled_axes(run, which):
    fig = _figure_calls(*run)[which]()
    assert isinstance(fig, Figure)
    _labelled(fig.axes[0])


@pytest.mark.parametrize("which", ["flux_spectrum", "aperture_layout", "uv_coverage",
                                   "vis2_map", "vis2_vs_time", "vis2_vs_time_all"])
def test_ax_form_draws_into_given_axes(run, which):
    fig = Figure()
    ax = fig.add_subplot()
    out = _figure_calls(*run)[which](ax=ax)
    assert out is ax and isinstance(out, Axes)
    assert ax.lines or ax.images or ax.patches or ax.collections
    _labelled(ax)


def test_uv_tracks_are_the_tables_uv(run):
    _, table = run
    ax = ps.uv_coverage(table, night=1, ax=Figure().add_subplot())
    name = str(table["baseline"][0])
    rows = (table["night"] == 1) & (table["baseline"] == name)
    order = np.argsort(table["mjd"][rows])
    u = np.asarray(table["u"][rows])[order]
    v = np.asarray(table["v"][rows])[order]
    by_gid = {line.get_gid(): line for line in ax.lines}
    np.testing.assert_allclose(by_gid[name].get_xdata(), u)
    np.testing.assert_allclose(by_gid[name].get_ydata(), v)
    np.testing.assert_allclose(by_gid[f"{name} conjugate"].get_xdata(), -u)
    np.testing.assert_allclose(by_gid[f"{name} conjugate"].get_ydata(), -v)
    # every baseline of the night has a track, and no other
    n_baselines = len(np.unique(np.asarray(table["baseline"])))
    assert len([g for g in by_gid if g and not g.endswith("conjugate")]) == n_baselines


def test_vis2_map_values_and_theta(run):
    scenario, table = run
    ax = ps.vis2_map(scenario, table, night=0, ax=Figure().add_subplot())
    image = np.asarray(ax.images[0].get_array())
    assert image.min() >= 0.0 and image.max() <= 1.0
    # the centre of the (u, v) plane is zero baseline: |V|^2 = 1 for the normalised form
    assert image[image.shape[0] // 2, image.shape[1] // 2] == pytest.approx(1.0)
    assert "night 1" in ax.get_title() and "mas" in ax.get_title()
    # the map reaches just beyond the longest baseline
    assert ax.get_xlim()[1] > float(np.max(table["uv_dist"]))


def test_vis2_vs_time_plots_measured_points(run):
    _, table = run
    baselines = ps.default_baselines(table)
    ax = ps.vis2_vs_time(table, night=0, ax=Figure().add_subplot())
    n_points = sum(((table["night"] == 0) & (table["baseline"] == b)).sum() for b in baselines)
    assert len(ax.containers) == len(baselines)      # one errorbar set per baseline
    assert sum(len(c.lines[0].get_xdata()) for c in ax.containers) == n_points
    assert ax.get_legend() is not None
    texts = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "static" in texts and "pulsating" in texts


def test_default_baselines_have_different_lengths():
    # the square panel layout: sides 6.7 m (P1-P2, P1-P3, ...), diagonals 9.5 m (P1-P4)
    table = simulate(load_scenario("polaris-mace", ["campaign.nights=1"]))
    assert ps.default_baselines(table) == ["P1-P2", "P1-P4"]
    # T1-T2 and T1-T3 are both foreshortened to ~12.4 m; T2-T3 (east-west) stays ~20 m
    table = simulate(load_scenario("polaris-tactic", ["campaign.nights=1"]))
    assert ps.default_baselines(table) == ["T1-T2", "T2-T3"]
    # asking for more baselines than there are distinct lengths fills in table order
    centred = simulate(load_scenario("polaris-mace", [
        "campaign.nights=1", "apertures.panel[3].x_m=0.0", "apertures.panel[3].y_m=0.0"]))
    assert len(ps.default_baselines(centred, n=6)) == 6


def test_unknown_night_and_baseline_are_rejected(run):
    scenario, table = run
    with pytest.raises(ValueError, match="night"):
        ps.uv_coverage(table, night=7)
    with pytest.raises(ValueError, match="not in the table"):
        ps.vis2_vs_time(table, baselines=["X1-X2"])


def test_simulation_figures_writes_png_and_pdf(run, tmp_path):
    scenario, table = run
    before = plt.get_fignums()
    paths = ps.simulation_figures(scenario, table, tmp_path / "figs")
    stems = ["flux_spectrum", "layout_uv", "signal_night1", "signal_night3", "signal_campaign"]
    expected = {tmp_path / "figs" / f"{s}.{f}" for s in stems for f in ("png", "pdf")}
    assert set(paths) == expected
    for path in expected:
        data = path.read_bytes()
        assert len(data) > 1000
        if path.suffix == ".png":
            assert data[:8] == b"\x89PNG\r\n\x1a\n"
        else:
            assert data[:5] == b"%PDF-"
    assert plt.get_fignums() == before  # nothing left open in pyplot
