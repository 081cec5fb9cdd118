"""Outputs a user can compare with ours: precision, timings apart, figures.

The committed ``paper_figures/`` is the full grid. A small grid with the
same seeds gives some of its runs again; the test regenerates those runs
and comparisons and checks that their lines are byte for byte the
committed lines (every CSV value has 6 significant digits, so a run on
another machine prints the same text wherever the closed loop is well
conditioned). A stale committed table fails here: re-run
``zfl-analysis reproduce``.
"""
import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from zfl_analysis import statistics as zst
from zfl_analysis._numbers import TABLE_DIGITS, format_number, format_value
from zfl_analysis.paper.reproduce import (build_tasks, rows_of, run_grid,
                                          write_metrics_csv, write_statistics)
from zfl_analysis.paper.reproduce.figure_files import (FigureJob,
                                                       draw_figure_job,
                                                       save_figure)
from zfl_analysis.paper.reproduce.grid import Task, TaskResult
from zfl_analysis.paper.reproduce.tables import (TIMINGS_FILE,
                                                 write_run_statistics,
                                                 write_timings)

REPO = Path(__file__).resolve().parents[1]
COMMITTED = REPO / "paper_figures"
PAPER_RIVALS = ["fl1", "fl2", "flpid"]


# -------------------------------------------------------------- numbers
def test_one_formatter_six_significant_digits():
    assert TABLE_DIGITS == 6
    rng = np.random.default_rng(0)
    for x in np.concatenate([rng.normal(0, 1, 50) * 10.0 ** rng.integers(
            -8, 8, 50), [0.0, 1.0, -2.5, 123456.7]]):
        text = format_value(x)
        mantissa = text.split("e")[0].lstrip("-").replace(".", "").lstrip("0")
        assert len(mantissa) <= 6, text
        assert float(text) == pytest.approx(x, rel=5e-6, abs=0)
    assert [format_value(v) for v in (np.nan, np.inf, -np.inf, 2)] == [
        "nan", "inf", "-inf", "2"]
    assert format_number(12.345) == "12.3" and format_number(None) == "–"


def test_declared_precision_reaches_every_table(tmp_path):
    # NMPC declares 4 significant digits (FATROP's tolerance), the others
    # the default 6; a comparison has its less precise side's digits.
    # Oracle: Python's own %.<n>g of the value.
    x = 0.7138020390215
    rows = [{"scenario": "line", "controller": c, "noise": "none",
             "seed": 0, "metric": "IAE_D", "value": x}
            for c in ("zfl", "nmpc")]
    lines = _fresh_lines(write_metrics_csv, tmp_path / "m.csv", rows)
    assert lines == ["line,zfl,none,0,IAE_D,0.713802",
                     "line,nmpc,none,0,IAE_D,0.7138"]
    assert format_value(x, digits=4) == "%.4g" % x
    for bad in (0, 18, 2.0):
        with pytest.raises(ValueError, match="digits must be an integer"):
            format_value(x, digits=bad)
    results = [_result("sim", "nmpc", {"solver_failure_share": 1 / 3}),
               _result("sim", "fl1", {"solver_failure_share": 1 / 3})]
    write_run_statistics(tmp_path / "r.csv", results)
    assert (tmp_path / "r.csv").read_text("utf-8").splitlines()[1:] == [
        "sim,line,nmpc,none,0,0.3333", "sim,line,fl1,none,0,0.333333"]
    rng = np.random.default_rng(1)
    a = [{"scenario": "line", "controller": c, "noise": "low", "seed": k,
          "metric": "IAE_D", "value": float(v)}
         for c in ("zfl", "fl1", "nmpc")
         for k, v in enumerate(rng.uniform(1, 2, 10))]
    comparisons = zst.compare(a, "zfl", ["fl1", "nmpc"])
    write_statistics(tmp_path / "s.csv", tmp_path / "s.md", comparisons,
                     "t", 10)
    with open(tmp_path / "s.csv", encoding="utf-8") as fh:
        table = list(csv.DictReader(fh))
    for row, c in zip(table, comparisons):
        digits = 4 if row["b"] == "nmpc" else 6
        assert row["mean_diff"] == "%.*g" % (digits, c["mean_diff"])
        assert row["ci_low"] == "%.*g" % (digits, c["ci_low"])


def _lines_by_key(path, width):
    """{first `width` fields: the line's text} of a committed CSV."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    return {tuple(next(csv.reader([line]))[:width]): line
            for line in lines[1:]}


def _fresh_lines(write, *args):
    buf = Path(args[0])
    write(*args)
    return buf.read_text(encoding="utf-8").splitlines()[1:]


@pytest.mark.skipif(not (COMMITTED / "metrics.csv").is_file(),
                    reason="no committed paper_figures/")
def test_committed_tables_are_reproduced_byte_for_byte(tmp_path):
    # Z-FL and the paper's baselines on the line, low noise, all 10 seeds:
    # their metric lines and their paired comparisons (a complete Holm
    # family: the paper's three baselines) are lines of the full grid.
    controllers = ["zfl"] + PAPER_RIVALS
    tasks = [t for t in build_tasks(controllers, ["line"], 10, "sim")
             if t.noise == "low"]
    tasks += [t for t in build_tasks(["fl1"], ["line"], 2, "real_robot")]
    tasks += build_tasks(["fl1"], ["line"], 1, "omega_rpm")
    results = run_grid(tasks, jobs=2)
    by_cfg = {}
    for r in results:
        by_cfg.setdefault(r.task.config, []).append(r)
    for cfg, name in (("sim", "metrics.csv"),
                      ("real_robot", "metrics_real_robot.csv"),
                      ("omega_rpm", "metrics_omega_rpm.csv")):
        committed = _lines_by_key(COMMITTED / name, 5)
        fresh = _fresh_lines(write_metrics_csv, tmp_path / name,
                             rows_of(by_cfg[cfg]))
        assert fresh
        differ = [line for line in fresh
                  if committed.get(tuple(line.split(",")[:5])) != line]
        assert not differ, (f"{len(differ)} of {len(fresh)} lines of {name} "
                            f"differ from the committed file, e.g. "
                            f"{differ[:2]}; re-run `zfl-analysis reproduce`")
    comparisons = zst.compare(rows_of(by_cfg["sim"]), "zfl", PAPER_RIVALS)
    write_statistics(tmp_path / "statistics.csv", tmp_path / "statistics.md",
                     comparisons, "t", 10)
    fresh = (tmp_path / "statistics.csv").read_text("utf-8").splitlines()[1:]
    committed = _lines_by_key(COMMITTED / "statistics.csv", 5)
    assert len(fresh) == len(comparisons) > 20
    differ = [line for line in fresh
              if committed.get(tuple(line.split(",")[:5])) != line]
    assert not differ, (f"{len(differ)} of {len(fresh)} lines of "
                        f"statistics.csv differ, e.g. {differ[:2]}")


@pytest.mark.skipif(not (COMMITTED / "metrics.csv").is_file(),
                    reason="no committed paper_figures/")
def test_committed_bspline_rows_of_the_sensitive_controllers(tmp_path):
    # FL-PID's noise-free B-spline runs amplify a last-bit change of the
    # reference (1e-15 m moves its IAE_D by 1 %, docs/method.md §8), and
    # Z-FL's bspline1 TV_v sits on a rounding edge: their committed lines
    # reproduced byte for byte guard the bits of the B-spline evaluation.
    tasks = [t for t in build_tasks(["zfl", "flpid"],
                                    ["bspline1", "bspline2"], 1, "sim")
             if t.noise == "none"]
    committed = _lines_by_key(COMMITTED / "metrics.csv", 5)
    fresh = _fresh_lines(write_metrics_csv, tmp_path / "m.csv",
                         rows_of(run_grid(tasks, jobs=1)))
    assert len(fresh) == 4 * 17
    differ = [line for line in fresh
              if committed.get(tuple(line.split(",")[:5])) != line]
    assert not differ, (f"{len(differ)} of {len(fresh)} B-spline lines of "
                        f"metrics.csv differ, e.g. {differ[:2]}")


# -------------------------------------------------------------- timings
def _result(config, controller, stats, seconds=1.25):
    return TaskResult(Task(config, controller, "line", "none", 0), {"m": 1.0},
                      stats, None, seconds, "host:1")


def test_timings_go_to_their_own_file(tmp_path):
    results = [_result("sim", "nmpc", {"solver_failures": 0.0,
                                       "solve_time_median_ms": 3.1415926}),
               _result("sim", "fl1", {})]
    write_run_statistics(tmp_path / "run_statistics.csv", results)
    text = (tmp_path / "run_statistics.csv").read_text("utf-8")
    assert text == ("config,scenario,controller,noise,seed,solver_failures\n"
                    "sim,line,nmpc,none,0,0\n")
    write_timings(tmp_path / TIMINGS_FILE, results)
    rows = list(csv.DictReader(open(tmp_path / TIMINGS_FILE,
                                    encoding="utf-8")))
    assert [r["controller"] for r in rows] == ["nmpc", "fl1"]
    assert rows[0]["solve_time_median_ms"] == "3.14159"
    assert rows[0]["seconds"] == "1.25" and rows[0]["worker"] == "host:1"
    assert f"paper_figures/{TIMINGS_FILE}" in (
        REPO / ".gitignore").read_text("utf-8").splitlines()
    tracked = subprocess.run(["git", "ls-files", "paper_figures"], cwd=REPO,
                             capture_output=True, text=True).stdout.split()
    if tracked:                     # a git checkout: never committed
        assert f"paper_figures/{TIMINGS_FILE}" not in tracked


# -------------------------------------------------------------- figures
def _png_chunks(data):
    chunks, k = [], 8
    while k < len(data):
        n = int.from_bytes(data[k:k + 4], "big")
        chunks.append((data[k + 4:k + 8].decode(), data[k + 8:k + 8 + n]))
        k += 12 + n
    return chunks


def test_figure_files_carry_no_run_dependent_metadata(tmp_path):
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a")
    ax.legend()
    (tmp_path / "a").mkdir()
    first = save_figure(fig, tmp_path / "a", "f")
    second = save_figure(fig, tmp_path, "f")
    for p, q in zip(first, second):
        assert p.read_bytes() == q.read_bytes(), p.name
    svg = second[1].read_text("utf-8")
    assert "<dc:date>" not in svg
    kinds = {kind for kind, _ in _png_chunks(second[0].read_bytes())}
    assert "tIME" not in kinds
    texts = [body for kind, body in _png_chunks(second[0].read_bytes())
             if kind in ("tEXt", "iTXt", "zTXt")]
    assert all(t.startswith(b"Software") for t in texts), texts


def test_figures_drawn_by_workers_equal_those_drawn_here(tmp_path):
    (tmp_path / "here").mkdir()
    (tmp_path / "there").mkdir()

    def jobs(out):
        return [FigureJob("membership", "fig05", out, ("png", "svg"),
                          "Fig. 5"),
                FigureJob("scenarios", "fig07", out, ("png",), "Fig. 7")]
    here = [p for job in jobs(tmp_path / "here")
            for p in draw_figure_job(job)]
    there = [p for paths in run_grid(jobs(tmp_path / "there"), jobs=2,
                                     runner=draw_figure_job,
                                     cost=lambda job: 1.0)
             for p in paths]
    assert [p.name for p in here] == [p.name for p in there]
    for p, q in zip(here, there):
        assert p.read_bytes() == q.read_bytes(), p.name


def test_summary_figure_marks_exactly_the_extras():
    from zfl_analysis.paper import figures as fp

    rng = np.random.default_rng(1)
    metrics = ("IAE_xy", "IAE_D", "MAE_xy", "max_D", "RMSE_D")
    rows = [{"scenario": "line", "controller": c, "noise": "low", "seed": k,
             "metric": m, "value": float(1 + rng.random())}
            for c in ("zfl", "fl1", "kanayama") for k in range(3)
            for m in metrics]
    fig = fp.metric_summary_figure(rows, noise="low")
    panels = [ax for ax in fig.axes if ax.axison]
    for ax, n_metrics in zip(panels, (2, 3)):
        bars = [p for p in ax.patches if p.get_width() < 0.5]
        assert len(bars) == 3 * n_metrics
        hatched = [p for p in bars if p.get_hatch()]
        assert len(hatched) == n_metrics             # kanayama's bars
        # one dot per seed and bar, whiskers from min to max
        dots = [ln for ln in ax.lines if ln.get_marker() == "."]
        assert sum(len(ln.get_xdata()) for ln in dots) == 3 * 3 * n_metrics
        if n_metrics == 2:                           # IAE_xy, IAE_D (m·s)
            means = [np.mean([r["value"] for r in rows if r["controller"] == c
                              and r["metric"] == m])
                     for c in ("zfl", "fl1", "kanayama")
                     for m in ("IAE_xy", "IAE_D")]
            np.testing.assert_allclose(sorted(p.get_height() for p in bars),
                                       sorted(means), rtol=1e-12)
