"""zfl_analysis.figures: panels, labels, legends and input checks."""
import matplotlib
import pytest

import zfl_analysis as zfl
from zfl_analysis import figures

matplotlib.use("Agg")


#: The tests sharing `circle_runs`: one worker runs them all (and the
#: runs once) under ``pytest -n auto --dist loadgroup``.
CIRCLE_RUNS = pytest.mark.xdist_group("figures_circle_runs")


@pytest.fixture(scope="module")
def circle_runs():
    return [zfl.run(c, "circle") for c in zfl.available_controllers()]


@CIRCLE_RUNS
def test_tracking_figure_panels(circle_runs):
    fig = figures.tracking_figure(circle_runs)
    traj, ex, ey, vel = fig.axes
    assert (traj.get_xlabel(), traj.get_ylabel()) == ("x (m)", "y (m)")
    assert traj.get_aspect() == 1.0
    # errors and speed stacked on one time axis, labelled at the bottom
    assert vel.get_xlabel() == "t (s)" and ex.get_xlabel() == ""
    assert ex.get_shared_x_axes().joined(ex, vel)
    assert "(m)" in ex.get_ylabel() and "(m)" in ey.get_ylabel()
    assert vel.get_ylabel() == "v (m/s)"
    # Reference + one line per run (+ start / end markers) in each panel.
    n = len(circle_runs)
    assert len(ex.get_lines()) == len(ey.get_lines()) == n + 1   # + zero line
    assert len(vel.get_lines()) == n + 1                         # + v_ref
    legend = fig.legends[0]
    labels = [t.get_text() for t in legend.get_texts()]
    for run in circle_runs:       # the spec's label, † for a rival
        spec = zfl.controller_spec(run.controller)
        assert spec.label + ("" if spec.is_paper else "†") in labels
    assert "reference" in labels and "reference speed" in labels
    assert "circle" in fig._suptitle.get_text()


@CIRCLE_RUNS
def test_one_colour_per_controller(circle_runs):
    fig = figures.tracking_figure(circle_runs)
    traj = fig.axes[0]
    colours = {line.get_label(): line.get_color() for line in traj.get_lines()}
    label = figures.controller_label
    assert len({colours[label(r.controller)] for r in circle_runs}) == len(
        circle_runs)
    for r in circle_runs:
        assert colours[label(r.controller)] == figures.controller_color(
            r.controller)


def test_several_runs_of_one_controller_are_labelled_apart():
    runs = [zfl.run("zfl", "line", noise="high", seed=s) for s in (0, 1)]
    fig = figures.tracking_figure(runs)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "Z-FL (seed 0)" in labels and "Z-FL (seed 1)" in labels


@CIRCLE_RUNS
def test_tracking_figure_refuses_mixed_scenarios(circle_runs):
    with pytest.raises(ValueError, match="share a scenario"):
        figures.tracking_figure([circle_runs[0], zfl.run("zfl", "line")])
    with pytest.raises(ValueError, match="at least one"):
        figures.tracking_figure([])


def test_metrics_bar_figure():
    # The layout checked here does not depend on the values: one real run
    # gives the metric names and magnitudes, and every (scenario,
    # controller, seed) a different multiple of them (no need to run every
    # controller, NMPC included, four times).
    metrics = zfl.run("fl1", "line", noise="low", seed=0).metrics
    controllers = list(zfl.available_controllers())
    rows = [{"scenario": s, "controller": c, "noise": "low", "seed": seed,
             "metric": m, "value": str(v * (1 + 0.1 * i + 0.05 * seed))}
            for s in ("line", "circle") for i, c in enumerate(controllers)
            for seed in (0, 1) for m, v in metrics.items()]
    fig = figures.metrics_bar_figure(rows, noise="low")
    panels = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_ylabel().split(" (")[0] for ax in panels] == list(
        zfl.metrics.PAPER_METRICS)
    assert panels[0].get_ylabel() == "IAE_xy (m·s)"
    n_bars = 2 * len(zfl.available_controllers())
    assert all(len(ax.patches) == n_bars for ax in panels)
    assert "2 seeds" in fig._suptitle.get_text()
    with pytest.raises(ValueError, match="no metric rows"):
        figures.metrics_bar_figure(rows, noise="high")
