"""The sensitivity sweep (issue 13 item 3): settings, tasks, verdicts.

Oracle for the verdicts: the claims evaluated directly on the same grid
run by ``run_grid`` (the path ``reproduce`` takes); settings checked
against the controllers' specs; robustness counted by hand.
"""
import pandas as pd
import pytest

import zfl_analysis as zfl

from zfl_analysis.paper import claims
from zfl_analysis.paper.reproduce import build_tasks, rows_of, run_grid
from zfl_analysis.paper.sensitivity import (SETTINGS, SensitivityResult,
                                            Setting, run_sensitivity,
                                            setting, verdict_map_figure,
                                            write_sensitivity)
from zfl_analysis.paper.sensitivity.sweep import sensitivity_tasks
from zfl_analysis.statistics import compare

pytestmark = pytest.mark.xdist_group("sensitivity")
FOUR = ["zfl", "fl1", "fl2", "flpid"]


def test_settings_reach_only_the_controllers_that_take_them():
    p8 = setting("p = 8")
    assert p8.options_for("zfl", "sim") == {"p": 8.0}
    assert p8.options_for("fl1", "sim") == {}
    warp = setting("phi_e warp 0.8")
    assert warp.options_for("fl2", "real_robot") == {
        "core_warp": {"phi_e": 0.8}}
    assert warp.options_for("flpid", "sim") == {}     # its own rule base
    h = setting("h = 0.1 s")
    assert h.options_for("flpid", "sim") == {"h": 0.1}
    assert h.options_for("flpid", "real_robot") == {}  # the 1 s link stays
    plant = setting("p3dx plant")                     # both grids
    assert plant.options_for("fl1", "sim") == {"plant": "p3dx"}
    assert plant.options_for("flpid", "real_robot") == {"plant": "p3dx"}
    with pytest.raises(ValueError, match="unknown setting 'p = 3'"):
        setting("p = 3")
    assert len({s.name for s in SETTINGS}) == len(SETTINGS)


def test_tasks_carry_the_setting():
    tasks, spans = sensitivity_tasks([SETTINGS[0], setting("p = 8")], FOUR,
                                     ["line"], 2)
    (_, _, a, b) = spans[2]                      # p = 8, Sec. IV grid
    zfl_tasks = [t for t in tasks[a:b] if t.controller == "zfl"]
    assert zfl_tasks and all(t.options()["p"] == 8.0 for t in zfl_tasks)
    assert all("p" not in t.options() for t in tasks[a:b]
               if t.controller == "fl1")
    assert all("p" not in t.options() for t in tasks[:spans[0][3]])


def test_the_plant_setting_runs_on_the_physics_plant():
    tasks, spans = sensitivity_tasks([setting("p3dx plant")], ["fl1"],
                                     ["line"], 1)
    (_, cfg, a, b) = spans[0]
    task = next(t for t in tasks[a:b] if t.noise == "none")
    (got,) = run_grid([task])
    want = zfl.run("fl1", "line", plant="p3dx", **{
        k: v for k, v in task.options().items() if k != "plant"})
    assert got.metrics["IAE_D"] == want.metrics["IAE_D"]


def test_verdicts_are_those_of_the_claims_on_the_same_grid():
    res = run_sensitivity([SETTINGS[0]], seeds=2, scenarios=["line"],
                          controllers=FOUR)
    rows, cmps = {}, {}
    for cfg in ("sim", "real_robot"):
        rows[cfg] = rows_of(run_grid(build_tasks(FOUR, ["line"], 2, cfg)))
        cmps[cfg] = compare(rows[cfg], "zfl", FOUR[1:],
                            {c: "paper" for c in FOUR[1:]})
    ctx = claims.Context(rows=rows, comparisons=cmps, controllers=FOUR,
                         scenarios=["line"], seeds=2)
    want = {r.claim.id: (r.verdict, r.holds, r.total)
            for r in claims.evaluate(ctx)}
    got = {r.claim: (r.verdict, r.holds, r.total)
           for r in res.verdicts.itertuples()}
    assert got == want


def _hand_made():
    v = pd.DataFrame([
        ("A", "s1", "g", "reproduced"), ("A", "s2", "g", "mixed"),
        ("A", "s3", "g", "untestable"), ("B", "s1", "g", "uninformative"),
        ("B", "s2", "g", "uninformative"), ("B", "s3", "g", "reproduced")],
        columns=["claim", "setting", "group", "verdict"])
    for k in ("holds", "total", "untestable", "uninformative"):
        v[k] = 0
    return SensitivityResult(v, (Setting("s1", "g"), Setting("s2", "g"),
                                 Setting("s3", "g")), 10)


def test_robustness_counts_only_judged_settings():
    rob = _hand_made().robustness()
    assert rob.loc["A", "text"] == "reproduced in 1 of 2 settings"
    assert (rob.loc["A", "untestable"], rob.loc["B", "uninformative"]) == (
        1, 2)
    assert rob.loc["B", "text"] == "reproduced in 1 of 1 settings"


def test_written_outputs(tmp_path):
    res = _hand_made()
    fig = verdict_map_figure(res)
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["s1", "s2", "s3"]
    files = write_sensitivity(res, tmp_path)
    assert {f.name for f in files} == {"verdicts.csv", "sensitivity.md",
                                       "verdict_map.png", "verdict_map.svg"}
    back = pd.read_csv(tmp_path / "verdicts.csv")
    assert list(back["verdict"]) == list(res.verdicts["verdict"])


def test_the_tuned_setting_reads_the_tuned_study(tmp_path):
    import shutil
    from zfl_analysis.paper.sensitivity import default_settings, tuned_setting
    from zfl_analysis.paper.tuned import tuned_options
    from zfl_analysis.paper.tuned.options import DEFAULT_FOLDER as src
    assert tuned_setting(folder=tmp_path) is None           # no study yet
    assert default_settings(folder=tmp_path) == SETTINGS
    if not (src / "parameters.csv").is_file():
        pytest.skip("no committed tuned study")
    shutil.copy(src / "parameters.csv", tmp_path / "parameters.csv")
    tuned = tuned_setting(folder=tmp_path)
    assert tuned.name == "tuned" and default_settings(tmp_path)[-1] == tuned
    # the tuned options reach exactly their controller, on both grids
    want = tuned_options("fl1", folder=tmp_path)
    assert want                                       # something is tuned
    for cfg in ("sim", "real_robot"):
        got = tuned.options_for("fl1", cfg)
        assert got == want
    assert tuned.options_for("zfl", "sim") == tuned_options(
        "zfl", folder=tmp_path)
    assert tuned.options_for("kanayama", "sim") == {}   # not a paper four
