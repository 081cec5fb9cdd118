"""Publication figures: pyplot-managed, drawn where asked, legible at print size.

Oracles independent of the figure code: matplotlib's own registry of
pyplot figures; the bytes of the saved files (the PDF's font
dictionaries, the SVG's elements and font sizes, the PNG's pHYs chunk as
the PNG specification defines it); the controller specs for the names;
hand-made metric rows whose equal cells are known.
"""
import re
import warnings
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

import zfl_analysis as zfl  # noqa: E402
from zfl_analysis import figures, plotstyle  # noqa: E402
from zfl_analysis.analysis import plots  # noqa: E402
from zfl_analysis.paper import figures as fp  # noqa: E402
from zfl_analysis.paper.p3dx_experiments.report import \
    comparison_figure  # noqa: E402
from zfl_analysis.paper.reproduce.figure_files import (  # noqa: E402
    RIVAL_STEMS, figure_jobs)
from zfl_analysis.paper.sensitivity.report import \
    verdict_map_from_csv  # noqa: E402
from zfl_analysis.paper.tuned.report import tuned_figure_from_csv  # noqa: E402

COMMITTED = Path(__file__).resolve().parents[1] / "paper_figures"
PAPER = ("zfl", "fl1", "fl2", "flpid")
METRICS = ("IAE_xy", "IAE_D", "MAE_xy", "max_D", "RMSE_D")


def spec_name(c):
    """The display name, from the spec itself (not the figure code)."""
    spec = zfl.controller_spec(c)
    return spec.label + ("" if spec.group == "paper" else "†")


@pytest.fixture(scope="module")
def line_runs():
    # the line is the shortest scenario (7 s): three cheap runs
    return [zfl.run(c, "line") for c in ("zfl", "fl1", "kanayama")]


def _rows(controllers=("zfl", "fl1", "kanayama"), seeds=(0, 1),
          same=("MAE_xy",)):
    """Metric rows: `same` metrics equal for every controller (2.1 m, the
    start error), the others different per controller and seed."""
    return [{"scenario": s, "controller": c, "noise": n, "seed": k,
             "metric": m,
             "value": 2.1 if m in same else 1.0 + i + 0.1 * k + 0.01 * j}
            for s in ("line", "circle") for n in ("none", "low")
            for i, c in enumerate(controllers) for k in seeds
            for j, m in enumerate(METRICS)]


def _summary_rows():
    return [{"configuration": "h = 0.05 s (Sec. IV)", "plant": p,
             "scenario": s, "controller": c, "noise": "none",
             "metric": "IAE_D", "mean": 2.0, "ci_low": 1.5, "ci_high": 2.5}
            for p in ("unicycle", "p3dx") for s in ("line",)
            for c in ("zfl", "nmpc")]


BUILDERS = {
    "membership": lambda runs: fp.membership_figure(),
    "scenarios": lambda runs: fp.scenarios_figure(["line", "circle"]),
    "tracking": lambda runs: figures.tracking_figure(runs),
    "paper_tracking": lambda runs: fp.paper_tracking_figure(runs),
    "rivals_tracking": lambda runs: fp.rivals_tracking_figure(runs),
    "metrics_bar (4 metrics)": lambda runs: figures.metrics_bar_figure(
        _rows(), metrics=METRICS[:4]),
    "metrics_bar (5 metrics)": lambda runs: figures.metrics_bar_figure(
        _rows(), noise="low"),
    "metric_summary": lambda runs: fp.metric_summary_figure(
        _rows(), noise="low"),
    "rivals_summary": lambda runs: fp.rivals_summary_figure(_rows()),
    "p3dx comparison": lambda runs: comparison_figure(
        _summary_rows(), ["zfl", "nmpc"], ["line"], 8),
    "tuned (cells.csv)": lambda runs: tuned_figure_from_csv(
        COMMITTED / "tuned" / "cells.csv"),
    "verdict map (verdicts.csv)": lambda runs: verdict_map_from_csv(
        COMMITTED / "sensitivity" / "verdicts.csv"),
    "surface heat map": lambda runs: plots.plot_surface_heatmap(
        zfl.analysis.control_surface("fl1", D=np.linspace(0.0, 2.5, 12),
                                     phi_e=np.linspace(-3.1, 3.1, 25))),
    "slices": lambda runs: plots.plot_slices(["fl1"], n=101),
}


def _tuned_means_are_the_tables(fig):
    """The redrawn tuned figure plots cells.csv's means (pandas as the
    reader): first panel, kinematic plant, held-out line."""
    import pandas as pd

    t = pd.read_csv(COMMITTED / "tuned" / "cells.csv")
    t = t[(t["plant"] == "unicycle") & (t["scenario"] == "line")
          & (t["metric"] == "IAE_D")]
    plotted = sorted(y for line in fig.axes[0].lines    # markers, not caps
                     if line.get_marker() == "o"
                     for y in line.get_ydata() if np.isfinite(y))
    np.testing.assert_allclose(plotted, sorted(t["mean"]), rtol=1e-12)


CHECKS = {"tuned (cells.csv)": _tuned_means_are_the_tables}


def _empty(ax):
    """Visible axes that show nothing: no data artist, no legend."""
    return ax.get_visible() and not (
        ax.lines or ax.patches or ax.collections or ax.images
        or ax.get_legend() is not None
        or any(t.get_text() for t in ax.texts))


@pytest.mark.parametrize("name", list(BUILDERS))
def test_figures_are_pyplot_managed_print_sized_and_legible(name, line_runs):
    before = set(plt.get_fignums())
    fig = BUILDERS[name](line_runs)
    try:
        # pyplot knows it (so plt.show() shows it) and it has a manager
        assert fig.number in set(plt.get_fignums()) - before
        assert fig.canvas.manager is not None
        with warnings.catch_warnings():      # Agg: "non-interactive"
            warnings.simplefilter("ignore", UserWarning)
            fig.show()
        width = fig.get_size_inches()[0]
        assert width in (pytest.approx(plotstyle.ONE_COLUMN),
                         pytest.approx(plotstyle.TWO_COLUMN)), width
        assert plotstyle.small_texts(fig) == [], name
        assert not [ax for ax in fig.axes if _empty(ax)], name
        assert not fig.get_suptitle().startswith("Fig.")
        CHECKS.get(name, lambda fig: None)(fig)
    finally:
        plt.close(fig)


def test_axes_and_figure_arguments_are_drawn_into(line_runs):
    fig, (a, b, c, d) = plt.subplots(1, 4)
    try:
        n = len(plt.get_fignums())
        assert figures.plot_trajectories(line_runs, ax=a) is a
        assert figures.plot_velocity(line_runs, ax=b) is b
        assert plots.plot_slices(["fl1"], ax=c, n=51) is fig
        ex, ey = figures.plot_tracking_errors(line_runs, ax_x=d)
        assert ex is ey is d
        assert len(plt.get_fignums()) == n        # no figure of its own
        # each run's path, the reference, markers; a line per run
        assert len(a.lines) >= len(line_runs) + 1
        assert len(b.lines) == len(line_runs) + 1
        assert len(d.lines) == 2 * len(line_runs) + 2   # X_e, Y_e; zeros
        mine = plt.figure()
        assert fp.paper_tracking_figure(line_runs, fig=mine) is mine
        assert len(mine.axes) == 4 and len(plt.get_fignums()) == n + 1
        plt.close(mine)
    finally:
        plt.close(fig)


def test_style_is_a_context_not_a_global():
    before = dict(matplotlib.rcParams)
    with plotstyle.publication_style():
        assert matplotlib.rcParams["pdf.fonttype"] == 42
        assert matplotlib.rcParams["svg.fonttype"] == "none"
        assert matplotlib.rcParams["font.size"] >= plotstyle.MIN_FONT_PT
    fig = figures.metrics_bar_figure(_rows(), metrics=("IAE_D",))
    plt.close(fig)
    assert dict(matplotlib.rcParams) == before


def _png_dpi(data):
    k = data.index(b"pHYs")          # PNG spec: px per unit x, y; unit 1 = m
    x, y = (int.from_bytes(data[k + 4 + 4 * i:k + 8 + 4 * i], "big")
            for i in (0, 1))
    assert data[k + 12] == 1
    return x * 0.0254, y * 0.0254


def test_saved_files_embed_truetype_keep_text_and_no_time_stamp(tmp_path):
    with plotstyle.publication_style():
        fig = plotstyle.new_figure(1.5, plotstyle.ONE_COLUMN)
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1], label="Z-FL")
        ax.set_xlabel("t (s)")
        ax.legend()
    (tmp_path / "a").mkdir()
    first = plotstyle.save_figure(fig, tmp_path / "a", "f",
                                  ("png", "pdf", "svg"))
    second = plotstyle.save_figure(fig, tmp_path, "f", ("png", "pdf", "svg"))
    plt.close(fig)
    for p, q in zip(first, second):
        assert p.read_bytes() == q.read_bytes(), p.name
    png, pdf, svg = (p.read_bytes() for p in second)
    assert _png_dpi(png) == (pytest.approx(300, abs=0.01),) * 2
    assert b"/FontFile2" in pdf                 # TrueType program embedded
    assert b"/Type3" not in pdf and b"/CreationDate" not in pdf
    text = svg.decode("utf-8")
    assert "<text" in text and ">Z-FL<" in text    # editable text
    assert 'id="DejaVuSans-' not in text           # no glyphs as paths
    sizes = [float(s) for s in re.findall(r"font-size:\s*([\d.]+)px", text)
             + re.findall(r"font:[^;\"]*?([\d.]+)px", text)]
    assert sizes and min(sizes) >= plotstyle.MIN_FONT_PT   # 1 px = 1 pt
    with pytest.raises(ValueError, match="'jpg'"):
        plotstyle.check_formats("png,jpg", "--format")


def test_names_come_from_the_specs(line_runs):
    order = ["zfl", "fl1", "kanayama"]
    fig = fp.paper_tracking_figure(line_runs)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:3] == [spec_name(c) for c in order]
    plt.close(fig)
    fig = figures.tracking_figure(line_runs)      # the library's default
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:3] == [spec_name(c) for c in order]
    plt.close(fig)
    fig = figures.metrics_bar_figure(_rows(), metrics=("IAE_D", "RMSE_D"))
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        spec_name(c) for c in order]
    plt.close(fig)
    fig = comparison_figure(_summary_rows(), ["zfl", "nmpc"], ["line"], 8)
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == [
        "Z-FL", "NMPC†"]
    plt.close(fig)


def test_a_metric_equal_for_every_controller_is_marked_not_drawn():
    # MAE_xy is 2.1 for every controller and seed; IAE_* differ
    fig = fp.metric_summary_figure(_rows(), noise="low")
    bottom = fig.axes[len(fig.axes) // 2]              # m panel, "line"
    colours = {tuple(p.get_facecolor()[:3]) for p in bottom.patches
               if p.get_height() > 0}
    mae = matplotlib.colors.to_rgb(fp.METRIC_COLORS["MAE_xy"])
    assert mae not in {tuple(round(x, 6) for x in c) for c in colours}
    assert any(t.get_text().startswith("= MAE") for t in bottom.texts)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert fp.SAME_NOTE in legend
    plt.close(fig)
    fig = fp.metric_summary_figure(_rows(same=()), noise="low")
    assert fp.SAME_NOTE not in [t.get_text()
                                for t in fig.legends[0].get_texts()]
    plt.close(fig)
    same = figures.same_for_every_controller
    # NMPC's 4 digits: 1.512 and 1.51163 are the same start error
    assert same({("zfl", 0): 1.51163, ("nmpc", 0): 1.512})
    assert not same({("zfl", 0): 0.39, ("flpid", 0): 0.40})
    assert not same({("zfl", 0): 2.1, ("fl1", 0): 2.1, ("zfl", 1): 2.1,
                     ("fl1", 1): 1.0})
    assert not same({("zfl", 0): 2.1})


def test_reproduce_draws_the_paper_four_and_the_rivals_apart(tmp_path):
    controllers = list(zfl.available_controllers())
    rows = _rows(controllers=controllers, seeds=(0,), same=())
    jobs = figure_jobs(tmp_path, [], rows, controllers, ["line", "circle"],
                       ("png",))
    summaries = {j.stem: j for j in jobs if j.kind == "summary"}
    assert set(summaries) == {"fig13_metrics_noise_free",
                              "fig14_metrics_low_noise"}
    for job in summaries.values():
        assert job.data[2] == PAPER
        assert {r["controller"] for r in job.data[0]} == set(PAPER)
    rival = [j for j in jobs if j.stem == RIVAL_STEMS["summary"]]
    assert len(rival) == 1
    rivals = tuple(c for c in controllers if c not in PAPER)
    assert rival[0].data[1] == ("zfl",) + rivals
    with pytest.raises(ValueError, match="'gif'"):
        figure_jobs(tmp_path, [], rows, controllers, ["line"], ("gif",))


def test_format_option_names_a_bad_value(capsys, tmp_path):
    from zfl_analysis import cli

    assert cli.main(["reproduce", "--format", "png,bogus", "--out",
                     str(tmp_path / "x")]) == 2
    assert "'bogus'" in capsys.readouterr().err
    assert cli.main(["reproduce", "--format", "pdf", "--plant", "p3dx",
                     "--out", str(tmp_path / "x")]) == 2
    assert "--format applies to the kinematic grid" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
