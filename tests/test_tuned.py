"""The cross-validated tuned comparison (zfl_analysis.paper.tuned).

Oracles: the fold structure is checked against the scenarios each
``zfl.tune`` actually received; the reported test metrics against
``zfl.run`` of the tuned options read back from the written files; the
confidence interval against a hand-worked Student-t interval; the
verdicts against the claims' rule (changing ``rule.MARGIN`` changes
them). Tiny budgets: these test the structure, not the tuning.
"""
import csv
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import zfl_analysis as zfl
from zfl_analysis import statistics as zst
from zfl_analysis._numbers import format_value
from zfl_analysis.cli import main
from zfl_analysis.paper.claims import rule
from zfl_analysis.paper.tuned import (ALL, TunedDesign, TunedStudy, cells,
                                      default_vs_tuned, folds,
                                      run_tuned_study, tuned_options,
                                      verdicts, write_tuned, zfl_vs_rivals)
from zfl_analysis.paper.tuned.design import (TEST_NOISE_BASE, start_poses,
                                             eval_noise_seeds,
                                             train_noise_seeds,
                                             training_scenarios, tune_seed)
from zfl_analysis.paper.tuned.study import TuneTask

TINY = dict(budget=20, train_draws=1, train_seeds=1, test_draws=3,
            controllers=("zfl", "purepursuit"), references=(),
            scenarios=("line", "circle"), plants=("unicycle",))


@pytest.fixture(scope="module")
def tiny_study():
    return run_tuned_study(TunedDesign(**TINY))


# ------------------------------------------------------------- design
def test_folds_leave_each_scenario_out_once():
    d = TunedDesign()
    fs = folds(d)
    assert [f for f, _ in fs] == list(d.scenarios) + [ALL]
    for held, training in fs[:-1]:
        assert held not in training
        assert sorted(training + (held,)) == sorted(d.scenarios)
    assert fs[-1][1] == d.scenarios


def test_tuning_never_sees_the_held_out_scenario(tiny_study):
    # oracle: the scenarios zfl.tune itself recorded
    for (c, fold), res in tiny_study.tunes.items():
        names = [s.name for s in res.settings["scenarios"]]
        if fold == ALL:
            assert sorted(set(names)) == sorted(TINY["scenarios"])
        else:
            assert fold not in names and names
        assert res.runs <= TINY["budget"]


def test_start_poses_lie_in_the_box_and_streams_differ():
    d = TunedDesign(box_xy=0.25, box_theta_deg=15.0)
    base = np.array(zfl.scenario("circle", h=d.h).initial_pose)
    test = start_poses(d, "circle", 200, "test", "circle")
    dev = test - base
    assert np.all(np.abs(dev[:, :2]) <= 0.25)
    assert np.all(np.abs(dev[:, 2]) <= math.radians(15.0))
    assert np.abs(dev[:, :2]).max() > 0.2          # the box is used
    train = start_poses(d, "circle", 200, "train", "line")
    assert not np.isclose(train[:, None], test[None]).all(axis=2).any()
    # the training poses are what the fold's scenarios start from
    sc = training_scenarios(d, "line", ("circle",))
    assert np.allclose([s.initial_pose for s in sc],
                       start_poses(d, "circle", d.train_draws, "train",
                                   "line"))
    # noise seeds of training and test are disjoint
    assert max(train_noise_seeds(d, ALL)) < TEST_NOISE_BASE \
        <= min(eval_noise_seeds(d))


def test_deterministic_from_the_seed():
    d = TunedDesign(**TINY)
    assert np.array_equal(start_poses(d, "line", 5, "test", "line"),
                          start_poses(d, "line", 5, "test", "line"))
    other = replace(d, seed=1)
    assert not np.array_equal(start_poses(d, "line", 5, "test", "line"),
                              start_poses(other, "line", 5, "test", "line"))
    assert tune_seed(d, "zfl", "line") == tune_seed(d, "zfl", "line")
    assert tune_seed(d, "zfl", "line") != tune_seed(other, "zfl", "line")
    task = TuneTask(d, "purepursuit", "line", ("circle",))
    a, _ = task()
    b, _ = task()
    assert a.options == b.options and a.objective == b.objective
    pd.testing.assert_frame_equal(a.history, b.history)


def test_design_rejects_bad_values_naming_them():
    with pytest.raises(ValueError, match="budget"):
        TunedDesign(budget=0)
    with pytest.raises(ValueError, match="box_xy"):
        TunedDesign(box_xy=float("nan"))
    with pytest.raises(ValueError, match="two scenarios"):
        TunedDesign(scenarios=("line",))


# ------------------------------------------------------- the oracle
def test_reported_metrics_are_zfl_run_of_the_tuned_options(tiny_study,
                                                           tmp_path):
    d = tiny_study.design
    write_tuned(tiny_study, tmp_path)
    with (tmp_path / "test_runs.csv").open(encoding="utf-8") as f:
        written = list(csv.DictReader(f))
    checked = 0
    for c in d.controllers:
        for s in d.scenarios:
            # the options read back from the written files
            opts = tuned_options(c, s, folder=tmp_path)
            assert opts == tiny_study.tunes[c, s].options
            poses = start_poses(d, s, d.test_draws, "test", s)
            for j in (0, d.test_draws - 1):
                sc = replace(zfl.scenario(s, h=d.h),
                             initial_pose=tuple(map(float, poses[j])))
                for setting, o in (("tuned", opts), ("default", {})):
                    ref = zfl.run(c, sc, noise=d.noise,
                                  seed=eval_noise_seeds(d)[j], **o)
                    row = [r for r in written if r["controller"] == c
                           and r["scenario"] == s and r["setting"] == setting
                           and int(r["draw"]) == j]
                    assert len(row) == 1
                    assert row[0]["IAE_D"] == format_value(
                        ref.metrics["IAE_D"])
                    runs = tiny_study.runs
                    raw = runs[(runs["controller"] == c)
                               & (runs["scenario"] == s)
                               & (runs["setting"] == setting)
                               & (runs["draw"] == j)]
                    for m in ("IAE_D", "IAE_xy", "RMSE_D", "TV_omega"):
                        assert raw[m].iloc[0] == pytest.approx(
                            ref.metrics[m], rel=1e-9, abs=1e-12), m
                    checked += 1
    assert checked == 16
    # and the "all" fold loads too
    assert tuned_options("zfl", folder=tmp_path) == \
        tiny_study.tunes["zfl", ALL].options
    with pytest.raises(ValueError, match="kanayama"):
        tuned_options("kanayama", folder=tmp_path)
    with pytest.raises(FileNotFoundError, match="reproduce --tuned"):
        tuned_options("zfl", folder=tmp_path / "nowhere")


def test_written_outputs_are_byte_reproducible(tiny_study, tmp_path):
    write_tuned(tiny_study, tmp_path / "a")
    write_tuned(tiny_study, tmp_path / "b")
    for name in ("parameters.csv", "test_runs.csv", "cells.csv",
                 "default_vs_tuned.csv", "zfl_vs_rivals.csv", "tuned.md",
                 "tuned_comparison.png"):
        assert (tmp_path / "a" / name).read_bytes() == \
            (tmp_path / "b" / name).read_bytes(), name
    assert (tmp_path / "a" / "rule_bases" / "zfl_all.toml").is_file()


# --------------------------------------------------- statistics, rule
def _hand_study(values, controllers=("zfl", "fl1")):
    """A study whose runs are hand-made: ``values[(controller, setting)]``
    is the list of IAE_D over the draws of scenario "line"."""
    d = TunedDesign(controllers=controllers, references=(),
                    scenarios=("line", "circle"), plants=("unicycle",),
                    test_draws=len(next(iter(values.values()))))
    rows = [{"plant": "unicycle", "scenario": "line", "controller": c,
             "setting": st, "draw": j, "seed": TEST_NOISE_BASE + j,
             "path": 100.0, "IAE_D": v}
            for (c, st), vs in values.items() for j, v in enumerate(vs)]
    return TunedStudy(d, {}, pd.DataFrame(rows), {})


def test_confidence_interval_is_the_hand_worked_t_interval():
    # 1, 2, 3, 4: mean 2.5, s = sqrt(5/3), t(0.975, 3) = 3.182446305284263
    study = _hand_study({("zfl", "tuned"): [1.0, 2.0, 3.0, 4.0],
                         ("zfl", "default"): [2.0, 2.0, 2.0, 2.0]},
                        controllers=("zfl",))
    cell = cells(study).set_index("setting").loc["tuned"]
    half = 3.182446305284263 * math.sqrt(5.0 / 3.0) / 2.0
    assert cell["mean"] == pytest.approx(2.5, abs=1e-12)
    assert cell["ci_low"] == pytest.approx(2.5 - half, rel=1e-12)
    assert cell["ci_high"] == pytest.approx(2.5 + half, rel=1e-12)
    const = cells(study).set_index("setting").loc["default"]
    assert const["ci_low"] == const["ci_high"] == 2.0


def test_verdicts_go_through_the_claims_rule(monkeypatch):
    rng = np.random.default_rng(3)
    fl = list(1.0 + 0.1 * rng.random(10))

    def study(factor):
        return _hand_study({("zfl", "tuned"): [factor * v for v in fl],
                            ("zfl", "default"): fl,
                            ("fl1", "tuned"): fl, ("fl1", "default"): fl})

    big = zfl_vs_rivals(study(0.9))            # 10 % lower on every draw
    assert big["label"].tolist() == [rule.HOLDS]
    small = zfl_vs_rivals(study(0.97))         # 3 %: under the margin
    assert small["label"].tolist() == [rule.FAILS]
    assert small["p_holm"].iloc[0] < 0.05      # significant, not enough
    tie = zfl_vs_rivals(study(1.0))
    assert tie["label"].tolist() == [rule.UNTESTABLE]
    v = verdicts(big)
    assert v["verdict"].tolist() == ["reproduced"] and v["zfl_lower"][0] == 1
    dvt = default_vs_tuned(study(0.9))
    assert dvt.set_index("controller").loc["zfl", "tuned_vs_default"] == -1
    # the thresholds are rule.py's: a smaller margin accepts the 3 %
    monkeypatch.setattr(rule, "MARGIN", 0.01)
    assert zfl_vs_rivals(study(0.97))["label"].tolist() == [rule.HOLDS]
    assert verdicts(zfl_vs_rivals(study(0.97)))["verdict"].tolist() == [
        "reproduced"]


def test_neither_tracking_is_uninformative():
    study = _hand_study({("zfl", "tuned"): [0.9] * 3 + [0.8],
                         ("fl1", "tuned"): [1.0] * 4})
    study.runs["path"] = 0.01                  # nobody moves
    assert zfl_vs_rivals(study)["label"].tolist() == [rule.UNINFORMATIVE]


# ----------------------------------------------------------------- CLI
def test_cli_smoke(tmp_path, capsys):
    rc = main(["reproduce", "--tuned", "--quick", "--controllers",
               "purepursuit", "--budget", "20", "--seeds", "2", "--jobs", "1",
               "--out", str(tmp_path)])
    assert rc == 0
    out = tmp_path / "tuned"
    for name in ("parameters.csv", "folds.csv", "test_runs.csv",
                 "cells.csv", "default_vs_tuned.csv", "tuned.md",
                 "tuned_comparison.png", "timings.txt"):
        assert (out / name).is_file(), name
    assert "budget 20 closed-loop runs" in (out / "tuned.md").read_text(
        encoding="utf-8")
    assert set(pd.read_csv(out / "parameters.csv")["fold"]) == {
        "line", "circle", ALL}


@pytest.mark.parametrize("argv, message", [
    (["--budget", "0"], "--budget"),
    (["--train-draws", "x"], "--train-draws"),
    (["--plant", "p3dx"], "both plants"),
    (["--controllers", "nosuch"], "nosuch"),
])
def test_cli_errors_name_the_value(argv, message, tmp_path, capsys):
    rc = main(["reproduce", "--tuned", "--quick", "--out", str(tmp_path)]
              + argv)
    assert rc == 2
    assert message in capsys.readouterr().err


# ------------------------------------------------ the committed outputs
COMMITTED = Path(__file__).resolve().parents[1] / "paper_figures" / "tuned"


def _committed_design():
    text = (COMMITTED / "tuned.md").read_text(encoding="utf-8")
    m = re.search(r"--budget (\d+) --train-draws (\d+) --seeds (\d+)", text)
    assert m, "tuned.md names its regenerate command"
    budget, draws, seeds = map(int, m.groups())
    return TunedDesign(budget=budget, train_draws=draws, test_draws=seeds)


def _fresh_rows(design, controller, scenario, plant, setting):
    from zfl_analysis.paper.catalog import run_options
    from zfl_analysis.paper.tuned.study import HeldOutTask
    opts = (run_options(controller, "sim") if setting == "default" else
            tuned_options(controller, scenario, folder=COMMITTED))
    rows, _ = HeldOutTask(design, controller, scenario, plant,
                          ((setting, opts),))()
    return rows


def test_committed_kinematic_runs_are_reproduced_byte_for_byte():
    # a kinematic loop is well conditioned: the same 6-digit text
    d = _committed_design()
    committed = list(csv.reader((COMMITTED / "test_runs.csv").open(
        encoding="utf-8")))
    header, body = committed[0], committed[1:]
    for setting in ("default", "tuned"):
        fresh = _fresh_rows(d, "fl1", "line", "unicycle", setting)
        want = [r for r in body if r[:4] == ["unicycle", "line", "fl1",
                                             setting]]
        assert len(want) == d.test_draws
        for row, line in zip(fresh, want):
            for col in ("IAE_D", "IAE_xy", "path", "x0", "theta0"):
                assert format_value(row[col]) == line[header.index(col)], col


def test_committed_physics_summary_is_within_its_interval():
    # p3dx loops are not byte-reproducible across machines (issue 13,
    # item 10); the committed cell mean must lie in the interval of a
    # fresh run of the same draws
    d = _committed_design()
    cells_csv = pd.read_csv(COMMITTED / "cells.csv")
    for c, s in (("zfl", "line"), ("fl1", "line")):
        fresh = pd.DataFrame(_fresh_rows(d, c, s, "p3dx", "default"))
        mean, half = zst.mean_ci(fresh["IAE_D"].to_numpy(float))
        cell = cells_csv[(cells_csv["plant"] == "p3dx")
                         & (cells_csv["scenario"] == s)
                         & (cells_csv["controller"] == c)
                         & (cells_csv["setting"] == "default")]
        assert len(cell) == 1
        assert abs(cell["mean"].iloc[0] - mean) <= half, (c, s)


def test_tasks_are_counted_as_they_end_and_returned_in_order():
    import functools
    from concurrent.futures import ProcessPoolExecutor
    from zfl_analysis.paper.tuned.study import _map

    class Count:
        def __init__(self):
            self.n = 0

        def update(self, n=1, what=""):
            self.n += n

    tasks = [functools.partial(pow, 2, k) for k in range(6)]
    for executor in (None, ProcessPoolExecutor(2)):
        bar = Count()
        try:
            assert _map(tasks, executor, bar) == [2 ** k for k in range(6)]
        finally:
            if executor is not None:
                executor.shutdown()
        assert bar.n == 6
