"""``zfl-analysis reproduce``: grid, executors, statistics, claims, outputs.

The end-to-end test runs ``reproduce --quick`` into a temporary folder,
checks that every expected file exists and is not empty, and that the
runs it shares with the committed ``paper_figures/metrics.csv`` give the
same numbers (a stale committed table fails here: re-run
``zfl-analysis reproduce``).
"""
import csv
import json
import math
import random
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import zfl_analysis as zfl
from zfl_analysis import cli, statistics as zst
from zfl_analysis.paper import catalog, claims, reproduce as rp

REPO = Path(__file__).resolve().parents[1]
COMMITTED = REPO / "paper_figures" / "metrics.csv"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------ transient
def test_transient_metrics_by_hand():
    t = np.arange(11.0)                    # T = 10 s
    # initial error -1, swings to +0.3 past zero, settles at +-0.1
    x_err = np.array([-1, -0.5, 0.1, 0.3, 0.2, 0.1, 0.1, 0.1, 0.1, -0.1,
                      0.1])
    y_err = np.zeros(11)
    m = rp.transient_metrics(t, x_err, y_err)
    assert m["overshoot_x"] == pytest.approx(0.3)
    # last 20 % of 10 s: t >= 8, three samples
    assert m["sse_x"] == pytest.approx(0.1)
    assert m["overshoot_y"] == 0.0 and m["sse_y"] == 0.0
    # an error that never crosses zero has no overshoot
    m = rp.transient_metrics(t, np.linspace(2, 0.5, 11), -np.ones(11))
    assert m["overshoot_x"] == 0.0 and m["overshoot_y"] == 0.0
    assert m["sse_y"] == pytest.approx(1.0)


# ------------------------------------------------------------ statistics
def test_holm_by_hand():
    assert zst.holm([0.01, 0.04, 0.03]) == [0.03, 0.06, 0.06]
    assert zst.holm([0.5, float("nan")]) == [1.0, 1.0]
    assert zst.holm([0.001]) == [0.001]


def test_paired_comparison_against_scipy_and_by_hand():
    rng = np.random.default_rng(3)
    b = rng.normal(2.0, 0.3, 10)
    a = b - np.linspace(0.05, 0.5, 10)        # a lower on every seed
    res = zst.paired_comparison(a, b)
    assert res.n == 10 and res.a_lower == 10
    assert res.p == pytest.approx(stats.wilcoxon(a, b).pvalue)
    assert res.p == pytest.approx(2 / 2 ** 10)     # exact: all one sign
    assert res.rank_biserial == -1.0
    d = a - b
    assert res.cohen_dz == pytest.approx(d.mean() / d.std(ddof=1))
    assert res.ci_low < res.mean_diff < res.ci_high < 0
    assert res.rel_diff == pytest.approx(a.mean() / b.mean() - 1)
    # reproducible bootstrap
    assert zst.paired_comparison(a, b) == res


def test_paired_comparison_degenerate_cases():
    same = zst.paired_comparison([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    assert same.p == 1.0 and same.ci_low == same.ci_high == 0.0
    assert same.rank_biserial == 0.0 and same.cohen_dz == 0.0
    shift = zst.paired_comparison([1.0, 2.0], [2.0, 3.0])
    assert shift.ci_low == shift.ci_high == -1.0
    assert shift.cohen_dz == -math.inf
    one = zst.paired_comparison([1.0], [2.0])
    assert one.n == 1 and math.isnan(one.p) and math.isnan(one.ci_low)
    with pytest.raises(ValueError, match="equal"):
        zst.paired_comparison([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="finite"):
        zst.paired_comparison([1.0, np.nan], [1.0, 2.0])


def _rows(values):
    """Long-form rows from {(scenario, controller, noise): [per seed]}."""
    return [{"scenario": s, "controller": c, "noise": n, "seed": k,
             "metric": m, "value": v}
            for (s, c, n), per_metric in values.items()
            for m, seq in per_metric.items() for k, v in enumerate(seq)]


def test_compare_holm_families_keep_extras_apart():
    rng = np.random.default_rng(0)
    base = rng.normal(3, 0.2, 10)
    values = {("line", "zfl", "low"): {"IAE_D": base},
              ("line", "fl1", "low"): {"IAE_D": base + 1},
              ("line", "fl2", "low"): {"IAE_D": base + rng.normal(0, .1, 10)},
              ("line", "kanayama", "low"): {"IAE_D": base - 2}}
    rows = _rows(values)
    out = zst.compare(rows, "zfl", ["fl1", "fl2", "kanayama"],
                      {"fl1": "paper", "fl2": "paper", "kanayama": "extra"})
    by = {c["b"]: c for c in out}
    raw = [by["fl1"]["p"], by["fl2"]["p"]]
    assert [by["fl1"]["p_holm"], by["fl2"]["p_holm"]] == zst.holm(raw)
    # an extra is its own family: adjusted = raw
    assert by["kanayama"]["p_holm"] == by["kanayama"]["p"]
    assert by["fl1"]["mean_diff"] == pytest.approx(-1.0)
    assert by["kanayama"]["rel_diff"] > 0


# ------------------------------------------------------------------ claims
def _context(zfl_offset, rivals=("fl1", "fl2", "flpid"), seeds=10):
    """Every scenario and metric; Z-FL = rival + offset (relative)."""
    rng = np.random.default_rng(1)
    values = {}
    metrics = list(zfl.metrics.PAPER_METRICS) + ["mean_v_ground", "std_v_ground", "TV_v_ground",
                                                 "TV_omega"] + list(
        claims.TRANSIENT)
    for s in zfl.SCENARIOS:
        for noise, n in (("none", 1), ("low", seeds), ("high", seeds)):
            common = {m: 1 + rng.random(n) for m in metrics}
            for c in rivals:
                values[s, c, noise] = {m: v * (1 + 0.01 * (rng.random(n) - .5))
                                       for m, v in common.items()}
            values[s, "zfl", noise] = {m: v * (1 + zfl_offset)
                                       for m, v in common.items()}
    rows = _rows(values)
    cmp = zst.compare(rows, "zfl", list(rivals))
    return claims.Context(rows={"sim": rows, "real_robot": rows},
                          comparisons={"sim": cmp, "real_robot": cmp},
                          controllers=["zfl", *rivals],
                          scenarios=list(zfl.SCENARIOS), seeds=seeds)


def _verdicts(ctx):
    return {r.claim.id: r for r in claims.evaluate(ctx)}


def test_claims_follow_the_data():
    better = _verdicts(_context(-0.3))
    for cid in ("IV-C.1", "IV-C.4", "IV-C.6", "IV-D.1", "V.1", "V-A.1",
                "V-A.3", "V-A.4"):
        assert better[cid].verdict == "reproduced", (cid, better[cid].statistic)
    assert better["IV-C.2"].verdict == "not reproduced"     # not equal
    worse = _verdicts(_context(+0.3))
    for cid in ("IV-C.1", "IV-C.6", "IV-D.1", "V-A.3"):
        assert worse[cid].verdict == "not reproduced"
        assert worse[cid].holds == 0
    assert worse["IV-D.2"].verdict == "reproduced"  # Z-FL not lower on MAE
    same = _verdicts(_context(0.0))
    assert same["IV-C.2"].verdict == "reproduced"
    assert same["V.2"].verdict == "reproduced"
    assert same["IV-C.1"].verdict == "not reproduced"


def test_claims_markdown_names_every_claim(tmp_path):
    ctx = _context(-0.3)
    path = claims.write_markdown(tmp_path / "claims.md",
                                 claims.evaluate(ctx), ctx)
    text = path.read_text(encoding="utf-8")
    for claim in claims.CLAIMS:
        assert f"## {claim.id}" in text
        assert claim.text in text
    assert text.count("**Verdict: ") == len(claims.CLAIMS)


# -------------------------------------------------------------------- grid
def test_build_tasks_grid_shape():
    tasks = rp.build_tasks(["zfl", "fl1"], ["line", "circle"], 3)
    assert len(tasks) == 2 * 2 * (1 + 3 + 3)
    assert tasks[0] == rp.Task("sim", "zfl", "line", "none", 0, True)
    assert [(t.noise, t.seed) for t in tasks[:7]] == [
        ("none", 0), ("low", 0), ("low", 1), ("low", 2), ("high", 0),
        ("high", 1), ("high", 2)]
    assert all(t.keep == (t.noise == "none") for t in tasks)
    rpm = rp.build_tasks(["zfl", "fl1", "flpid"], ["line"], 3, "omega_rpm")
    if "flpid" in zfl.available_controllers():
        assert {t.controller for t in rpm} == {"zfl", "fl1"}
    assert {t.noise for t in rpm} == {"none"}
    assert rpm[0].options() == {"omega_max": "rpm"}
    real = rp.build_tasks(["kanayama"], ["line"], 1, "real_robot")[0]
    assert real.options()["real_robot"] is True
    assert real.options()["K_x"] == 0.5


def _grid():
    return rp.build_tasks(["zfl", "fl1", "kanayama"], ["line"], 2)


def test_run_task_equals_run():
    task = rp.Task("sim", "zfl", "line", "high", 1)
    res = rp.run_task(task)
    direct = zfl.run("zfl", "line", noise="high", seed=1)
    for key, value in direct.metrics.items():
        assert res.metrics[key] == value
    assert set(res.metrics) == (set(direct.metrics) | set(rp.TRANSIENT_UNITS)
                                | set(rp.GROUND_UNITS))
    assert res.result is None and res.seconds > 0


def test_results_do_not_depend_on_worker_or_order():
    tasks = _grid()
    local = rp.run_grid(tasks)
    with ProcessPoolExecutor(2) as ex:
        procs = rp.run_grid(tasks, executor=ex)
    with ThreadPoolExecutor(3) as ex:
        threads = rp.run_grid(tasks, executor=ex)
    shuffled = list(range(len(tasks)))
    random.Random(4).shuffle(shuffled)
    back = rp.run_grid([tasks[i] for i in shuffled], jobs=2)
    unshuffled = [None] * len(tasks)
    for i, r in zip(shuffled, back):
        unshuffled[i] = r
    for other in (procs, threads, unshuffled):
        assert [r.task for r in other] == tasks
        assert [r.metrics for r in other] == [r.metrics for r in local]
    assert len({r.worker for r in procs}) >= 1


def test_a_failing_run_names_its_task():
    bad = rp.Task("sim", "zfl", "line", "none", 0, extra=(("bogus", 1),))
    with pytest.raises(RuntimeError, match="sim zfl line none seed 0"):
        rp.run_grid([bad])


@pytest.mark.xdist_group("dask_local_cluster")      # conftest.DASK_CLUSTER
def test_dask_local_cluster_equals_local(dask_client):
    tasks = _grid()
    local = rp.run_grid(tasks)
    remote = rp.run_grid(tasks, executor=dask_client.get_executor())
    assert [r.metrics for r in remote] == [r.metrics for r in local]
    clean = [r for r in remote if r.task.keep]
    assert clean and all(r.result is not None for r in clean)
    assert np.array_equal(clean[0].result.signal("x"),
                          next(r for r in local if r.task.keep)
                          .result.signal("x"))


def test_progress_lines_without_a_terminal():
    import io
    buf = io.StringIO()
    bar = rp.Progress(20, stream=buf)
    for _ in range(20):
        bar.update(1, "x")
    lines = buf.getvalue().splitlines()
    assert 2 <= len(lines) <= 12
    assert lines[-1].startswith("[20/20]")
    assert all("ETA" in line for line in lines)
    # a terminal: tqdm's bar, with the count and the time left
    tty = io.StringIO()
    bar = rp.Progress(3, stream=tty, enabled=True, delay=0)
    for _ in range(3):
        bar.update(1, "last")
    text = tty.getvalue()
    assert "\r" in text and "3/3" in text and "<00:00" in text
    # a grid shorter than the delay draws nothing
    quiet = io.StringIO()
    bar = rp.Progress(3, stream=quiet, enabled=True)
    for _ in range(3):
        bar.update(1)
    assert quiet.getvalue() == ""
    from zfl_analysis.paper.reproduce.runner import make_progress
    assert make_progress(False, 3) is None


# ------------------------------------------------------------- end to end
def _expected_files(scenarios):
    names = ["metrics.csv", "metrics_real_robot.csv", "metrics_omega_rpm.csv",
             "run_statistics.csv", "summary.md", "summary_real_robot.md",
             "statistics.csv", "statistics.md", "statistics_real_robot.csv",
             "statistics_real_robot.md", "omega_max_ablation.md",
             "claims.md", "README.md"]
    stems = ["fig05_membership_functions", "fig07_scenarios",
             "fig13_metrics_noise_free", "fig14_metrics_low_noise",
             "fig15_metrics_high_noise"]
    stems += [f"fig{8 + zfl.SCENARIOS.index(s):02d}_tracking_{s}"
              for s in scenarios]
    # the rivals' companions of Figs. 8-12 and 13-15
    stems += ["fig08-12_rivals_tracking", "fig13-15_rivals_metrics"]
    return names + [f"{s}.{ext}" for s in stems for ext in ("png", "svg")]


#: The tests reading the one ``reproduce --quick`` run of `quick_run`: one
#: worker runs them all under ``pytest -n auto --dist loadgroup``.
QUICK_RUN = pytest.mark.xdist_group("reproduce_quick_run")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "quick"
    # a sensitivity sweep's verdicts beside it: claims.md reads them
    (out / "sensitivity").mkdir(parents=True)
    (out / "sensitivity" / "verdicts.csv").write_text(
        "claim,setting,verdict\nIV-C.1,s1,reproduced\n"
        "IV-C.1,s2,not reproduced\nIV-C.1,s3,untestable\n",
        encoding="utf-8")
    import io
    import contextlib
    err = io.StringIO()
    with contextlib.redirect_stderr(err), \
            contextlib.redirect_stdout(io.StringIO()) as stdout:
        status = cli.main(["reproduce", "--quick", "--out", str(out),
                           "--jobs", "2", "--json"])
    return out, status, stdout.getvalue(), err.getvalue()


@QUICK_RUN
def test_quick_reproduce_writes_every_file(quick_run):
    out, status, stdout, stderr = quick_run
    assert status == 0, stderr
    for name in _expected_files(rp.QUICK["scenarios"]):
        path = out / name
        assert path.is_file(), name
        assert path.stat().st_size > 0, name
        if name.endswith(".png"):
            data = path.read_bytes()
            assert data[:8] == PNG_MAGIC and len(data) > 20_000, name
        if name.endswith(".svg"):
            assert path.read_text(encoding="utf-8").lstrip().startswith(
                "<?xml"), name
    summary = json.loads(stdout)           # --json: one object
    assert summary["runs_total"] == sum(summary["runs"].values())
    assert summary["runs"]["sim"] == len({
        (r["scenario"], r["controller"], r["noise"], r["seed"])
        for r in rp.read_metrics_csv(out / "metrics.csv")})
    # every file it names was written, and every file in the folder named
    listed = {Path(f).relative_to(out).as_posix() for f in summary["files"]}
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*")
               if p.is_file() and p.parent.name != "sensitivity"}
    assert listed == on_disk
    assert [l for l in stderr.splitlines() if l.startswith("[")][-1] \
        .startswith("[")
    text = (out / "claims.md").read_text(encoding="utf-8")
    assert text.count("**Verdict: ") == len(claims.CLAIMS)
    # the robustness column, from sensitivity/verdicts.csv (left in place)
    row = next(l for l in text.splitlines() if l.startswith("| [IV-C.1]"))
    assert row.endswith("| reproduced in 1 of 2 settings |")
    assert (out / "sensitivity" / "verdicts.csv").is_file()
    # the index: generated findings from the same verdicts, the folder
    index = (out / "README.md").read_text(encoding="utf-8")
    assert "## What the reproduction finds" in index
    counts = {}
    for line in text.splitlines():
        if line.startswith("| [") and "**" in line:
            v = line.split("**")[1]
            counts[v] = counts.get(v, 0) + 1
    # the JSON's verdict counts are the ones claims.md shows
    assert summary["verdicts"] == dict(sorted(counts.items()))
    assert sum(summary["verdicts"].values()) == len(claims.CLAIMS)
    assert "Verdicts with the shipped settings: " + "; ".join(
        f"{v} {n}" for v, n in sorted(counts.items())) + "." in index
    assert "`sensitivity/` (`zfl-analysis sensitivity`)" in index


@QUICK_RUN
def test_quick_reproduce_rows(quick_run):
    out = quick_run[0]
    rows = rp.read_metrics_csv(out / "metrics.csv")
    with open(out / "metrics.csv", newline="", encoding="utf-8") as fh:
        assert next(csv.reader(fh)) == list(rp.CSV_HEADER)
    controllers = catalog.default_controllers()
    n_metrics = len({r["metric"] for r in rows})
    runs = {(r["scenario"], r["controller"], r["noise"], r["seed"])
            for r in rows}
    seeds = rp.QUICK["seeds"]
    assert runs == {(s, c, n, k) for s in rp.QUICK["scenarios"]
                    for c in controllers for n in zfl.NOISE_LEVELS
                    for k in ([0] if n == "none" else range(seeds))}
    assert len(rows) == len(runs) * n_metrics
    got = {(r["controller"], r["metric"]): r["value"] for r in rows
           if (r["scenario"], r["noise"], r["seed"]) == ("circle", "high", 1)}
    expected = zfl.run("fl1", "circle", noise="high", seed=1).metrics
    for metric, value in expected.items():
        assert got["fl1", metric] == float(f"{value:.6g}")   # 6 digits


@QUICK_RUN
def test_committed_metrics_are_reproduced(quick_run):
    """A fresh --quick run gives the committed numbers for the runs they share."""
    if not COMMITTED.is_file():
        pytest.skip("no committed paper_figures/metrics.csv")
    fresh = rp.read_metrics_csv(quick_run[0] / "metrics.csv")
    committed = {(r["scenario"], r["controller"], r["noise"], r["seed"],
                  r["metric"]): r["value"]
                 for r in rp.read_metrics_csv(COMMITTED)}
    shared = [r for r in fresh if (r["scenario"], r["controller"], r["noise"],
                                   r["seed"], r["metric"]) in committed]
    assert {r["controller"] for r in shared} >= {"zfl", "fl1"}
    assert len(shared) >= 0.5 * len(fresh)
    stale = []
    for r in shared:
        key = (r["scenario"], r["controller"], r["noise"], r["seed"],
               r["metric"])
        # 1e-4: rounding-level changes of an engine, amplified by a closed
        # loop over hundreds of steps, move metrics by ~1e-6; anything a
        # reader would notice moves them by far more
        if not np.isclose(r["value"], committed[key], rtol=1e-4, atol=1e-9):
            stale.append((key, r["value"], committed[key]))
    assert not stale, (
        f"{len(stale)} values of paper_figures/metrics.csv differ from a "
        f"fresh run (e.g. {stale[:3]}); re-run `zfl-analysis reproduce`")


# ----------------------------------------------------------------- figures
def test_paper_figures_have_units_and_no_empty_panels():
    import matplotlib
    matplotlib.use("Agg")
    from zfl_analysis.paper import figures as fp

    fig5 = fp.membership_figure()
    xlabels = [ax.get_xlabel() for ax in fig5.axes]
    assert any("(m)" in x for x in xlabels) and any("(deg)" in x
                                                     for x in xlabels)
    fig7 = fp.scenarios_figure()
    panels = [ax for ax in fig7.axes if ax.axison]
    assert len(panels) == 5
    assert all(ax.get_xlabel() == "x (m)" and ax.lines for ax in panels)
    runs = [zfl.run(c, "line") for c in ("kanayama", "fl1", "zfl")]
    fig = fp.paper_tracking_figure(runs)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:3] == ["Z-FL", "FL", "Kanayama†"]
    assert all(ax.lines for ax in fig.axes)
    rows = [{"scenario": s, "controller": c, "noise": "low", "seed": k,
             "metric": m, "value": v}
            for s in ("line",) for c in ("zfl", "fl1", "kanayama")
            for k in (0, 1)
            for m, v in zfl.run(c, s, noise="low", seed=k).metrics.items()]
    fig = fp.metric_summary_figure(rows, noise="low")
    axes = [ax for ax in fig.axes if ax.axison]
    assert len(axes) == 2 and all(ax.patches for ax in axes)
    assert "(m·s)" in axes[0].get_ylabel() and "(m)" in axes[1].get_ylabel()
    ticks = [t.get_text() for t in axes[1].get_xticklabels()]   # bottom row
    assert ticks == ["Z-FL", "FL", "Kanayama†"]
    with pytest.raises(ValueError, match="no metric rows"):
        fp.metric_summary_figure(rows, noise="high")
