"""``zfl-analysis robustness --quick`` and its files, against oracles.

Oracles: ``zfl.run`` (the per-run path) for a row of ``runs.csv``;
NumPy means and Wilson's formula by hand for ``curves.csv``; the claims'
rule applied by hand to a row of ``paired.csv``.
"""
import csv
import dataclasses
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis import perturbations as zp
from zfl_analysis.cli import main
from zfl_analysis.paper.claims.rule import established
from zfl_analysis.paper.robustness import Kind, kind, register_kind
from zfl_analysis.paper.robustness.judging import wilson

pytestmark = pytest.mark.xdist_group("robustness")


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rob") / "robustness"
    code = main(["robustness", "--quick", "--jobs", "1", "--kinds",
                 "delay,dropout", "--out", str(folder)])
    assert code == 0
    return folder


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_files_and_six_significant_digits(out):
    names = sorted(p.name for p in out.iterdir())
    assert names == ["curves.csv", "degradation_delay.png",
                     "degradation_dropout.png", "paired.csv", "runs.csv",
                     "summary.md"]
    runs = _rows(out / "runs.csv")
    # 2 controllers x 1 scenario x 3 seeds x (1 + 2 kinds x 2 levels)
    assert len(runs) == 2 * 3 * 5
    for r in runs:
        for k in ("IAE_D", "D_end"):
            digits = r[k].lstrip("-").replace(".", "").split("e")[0]
            assert len(digits.lstrip("0")) <= 6
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "## Is Z-FL more robust than FL under unreliable data?" in text
    assert "| delay | 1 |" in text and "| dropout | 0.2 |" in text


def test_a_row_of_runs_csv_is_zfl_run(out):
    row = next(r for r in _rows(out / "runs.csv")
               if r["controller"] == "zfl" and r["kind"] == "delay"
               and float(r["level"]) == 2.0 and r["seed"] == "1")
    sc = dataclasses.replace(zfl.scenario("circle"), T=4.0)
    ref = zfl.run("zfl", sc, noise="low", seed=1,
                  perturbations=[zp.Delay(k=2)])
    assert float(row["IAE_D"]) == pytest.approx(ref.metrics["IAE_D"],
                                                rel=1e-5)
    assert float(row["track_lost"]) == ref.metrics["track_lost"]


def test_curves_by_hand(out):
    runs = _rows(out / "runs.csv")
    curve = {(r["kind"], float(r["level"]), r["controller"]): r
             for r in _rows(out / "curves.csv")}
    for c in ("zfl", "fl1"):
        for k, lv in (("dropout", 0.4), ("dropout", 0.0)):
            src = "none" if lv == 0 else k
            v = np.array([float(r["IAE_D"]) for r in runs
                          if r["controller"] == c and r["kind"] == src
                          and float(r["level"]) == lv])
            got = curve[(k, lv, c)]
            assert float(got["IAE_D"]) == pytest.approx(v.mean(), rel=1e-5)
            half = 4.302652729911275 * v.std(ddof=1) / math.sqrt(3)
            assert float(got["IAE_D_high"]) == pytest.approx(
                v.mean() + half, rel=1e-5)
    # Wilson's interval: 0 of 3 -> (0, z^2 / (n + z^2))
    z = 1.959963984540054
    assert wilson(0, 3) == pytest.approx((0.0, z * z / (3 + z * z)))


def test_paired_rows_follow_the_rule(out):
    for r in _rows(out / "paired.csv"):
        d = established(float(r["mean_zfl"]), float(r["mean_rival"]),
                        float(r["p_holm"]), varied=True)
        assert int(r["direction"]) == d
        assert r["label"] == ("holds" if d < 0 else "fails") or \
            r["label"] == "uninformative"


def test_unknown_kind_is_a_user_error(capsys, tmp_path):
    assert main(["robustness", "--quick", "--kinds", "gremlins", "--out",
                 str(tmp_path / "x")]) == 2
    assert "unknown perturbation kind 'gremlins'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_a_kind_may_be_a_controller_option():
    """The hook for option kinds (sparse rule bases, reliability paths)."""
    from zfl_analysis.paper.robustness import kinds as registry
    k = register_kind(Kind("p_test", "Z-FL's p", "p", (1.0, 2.0),
                           lambda lv: ((), {"p": lv})))
    try:
        assert kind("p_test")(2.0) == ((), {"p": 2.0})
    finally:
        registry._KINDS.pop("p_test")
    with pytest.raises(ValueError, match="increasing"):
        register_kind(Kind("bad", "bad", "x", (2.0, 1.0),
                           lambda lv: ((), {})))
    assert k.unreliable_data


# ------------------------------------------- option kinds: issue 14 items 2-3
@pytest.fixture(scope="module")
def option_out(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rob_options") / "robustness"
    code = main(["robustness", "--quick", "--jobs", "1", "--kinds",
                 "dropout,dropout_reliability,sparse_rules", "--out",
                 str(folder)])
    assert code == 0
    return folder


def test_option_kinds_run_only_their_controllers_and_are_zfl_run(option_out):
    from zfl_analysis.paper.robustness.kinds import (RELIABILITY_BY_AGE,
                                                     sparse_table1)
    runs = _rows(option_out / "runs.csv")
    # the reliability path is Z-FL's alone; the quick grid's zfl and fl1
    # both have rule bases to thin
    assert {r["controller"] for r in runs
            if r["kind"] == "dropout_reliability"} == {"zfl"}
    assert {r["controller"] for r in runs
            if r["kind"] == "sparse_rules"} == {"zfl", "fl1"}
    sc = dataclasses.replace(zfl.scenario("circle"), T=4.0)
    row = next(r for r in runs if r["kind"] == "dropout_reliability"
               and float(r["level"]) == 0.4 and r["seed"] == "2")
    ref = zfl.run("zfl", sc, noise="low", seed=2,
                  reliability_by_age=RELIABILITY_BY_AGE,
                  perturbations=[zp.Dropout(p=0.4, mean_burst=3.0)])
    assert float(row["IAE_D"]) == pytest.approx(ref.metrics["IAE_D"],
                                                rel=1e-5)
    row = next(r for r in runs if r["kind"] == "sparse_rules"
               and r["controller"] == "fl1" and float(r["level"]) == 0.5
               and r["seed"] == "0")
    ref = zfl.run("fl1", sc, noise="low", seed=0,
                  rule_base=sparse_table1(0.5), perturbations=[])
    assert float(row["IAE_D"]) == pytest.approx(ref.metrics["IAE_D"],
                                                rel=1e-5)
    # half of Table 1's 153 cells, as the kind says
    assert sparse_table1(0.5).n_rules == round(0.5 * 153)
    text = (option_out / "summary.md").read_text(encoding="utf-8")
    assert "## Does the reliability path help?" in text
    assert "| 0.4 |" in text.split("## Does the reliability path help?")[1]


def test_reliability_path_by_hand():
    import pandas as pd
    from zfl_analysis.paper.robustness.judging import reliability_path
    rows = []
    for seed in range(6):
        for k, v in (("dropout", 10.0 + seed), ("dropout_reliability",
                                                 8.0 + seed * 1.01)):
            rows.append({"controller": "zfl", "scenario": "line", "kind": k,
                         "level": 0.2, "seed": seed, "IAE_D": v})
    table, v = reliability_path(pd.DataFrame(rows))
    (r,) = table.to_dict("records")
    # every seed lower with the path: the exact two-sided Wilcoxon p of 6
    # equal-signed pairs is 2 / 2**6; one cell, so Holm leaves it
    assert r["mean_with"] == pytest.approx(np.mean([8 + s * 1.01
                                                    for s in range(6)]))
    assert r["p_holm"] == pytest.approx(2 / 64)
    assert r["direction"] == -1 and v == "reproduced"
    assert reliability_path(pd.DataFrame(rows[::2]))[0] is None
