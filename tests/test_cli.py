"""The ``zfl-analysis`` command: run, reproduce, bench and its errors.

Everything but one test calls :func:`zfl_analysis.cli.main` in-process; the
subprocess test runs the installed console script (or ``python -m
zfl_analysis`` when the script is not installed next to the interpreter).
Metrics printed by the command are checked against an independent
:func:`zfl_analysis.run` call with the same arguments.
"""
import csv
import functools
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import zfl_analysis as zfl
from zfl_analysis import cli
from zfl_analysis.metrics import METRIC_UNITS, PAPER_METRICS

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def call(capsys, *argv):
    """Run ``main(argv)``; return (status, stdout, stderr)."""
    status = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def assert_png(path):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path} is not a PNG"
    assert len(data) > 10_000, f"{path} is suspiciously small ({len(data)} B)"


# ----------------------------------------------------------------- run
def test_run_prints_table_of_every_paper_metric(capsys):
    status, out, err = call(capsys, "run", "--controller", "zfl",
                            "--scenario", "line", "--noise", "low",
                            "--seed", "1")
    assert status == 0, err
    lines = out.splitlines()
    assert "zfl" in lines[0] and "line" in lines[0] and "low" in lines[0]
    expected = zfl.run("zfl", "line", noise="low", seed=1).metrics
    for metric in PAPER_METRICS:
        row = next(l for l in lines if l.split()[:1] == [metric])
        name, value, unit = row.split()
        assert unit == METRIC_UNITS[metric]
        assert float(value) == pytest.approx(expected[metric], rel=1e-5)
    # Aligned: every value column ends at the same character.
    rows = [l for l in lines if l.split()[:1] and l.split()[0] in expected]
    assert len({len(l) - len(l.split()[-1]) for l in rows}) == 1


@pytest.mark.parametrize("argv, api", [
    (["--controller", "zfl", "--scenario", "circle", "--noise", "high",
      "--seed", "3"],
     dict(controller="zfl", scenario="circle", noise="high", seed=3)),
    (["--controller", "zfl", "--scenario", "lemniscate", "--noise", "low",
      "--seed", "2", "--omega-max", "rpm", "--p", "2"],
     dict(controller="zfl", scenario="lemniscate", noise="low", seed=2,
          omega_max="rpm", p=2)),
    (["--controller", "fl1", "--scenario", "B-Spline 1", "--noise", "high",
      "--seed", "5", "--omega-max", "1.5", "--method", "interconnect",
      "--real-robot"],
     dict(controller="fl1", scenario="bspline1", noise="high", seed=5,
          omega_max=1.5, method="interconnect", real_robot=True)),
])
def test_run_json_matches_api(capsys, argv, api):
    status, out, err = call(capsys, "run", *argv, "--json")
    assert status == 0, err
    report = json.loads(out)
    assert {"controller", "scenario", "noise", "seed", "options",
            "metrics"} <= set(report)
    assert report["controller"] == api["controller"]
    assert report["scenario"] == api["scenario"]
    assert report["noise"] == api["noise"] and report["seed"] == api["seed"]
    assert report["options"]["method"] == api.get("method", "fused")
    assert report["options"]["real_robot"] == api.get("real_robot", False)
    expected = zfl.run(**api).metrics
    assert report["metrics"] == expected
    assert set(PAPER_METRICS) <= set(report["metrics"])


def test_run_rule_base_file(capsys, tmp_path):
    rules = tmp_path / "my_rules.toml"
    shutil.copy(zfl.default_rule_base_path(), rules)
    status, out, err = call(capsys, "run", "--scenario", "bspline2",
                            "--rule-base", rules, "--json")
    assert status == 0, err
    report = json.loads(out)
    assert report["options"]["rule_base"] == str(rules)
    assert report["metrics"] == zfl.run("zfl", "bspline2",
                                        rule_base=rules).metrics


def test_run_plot_writes_png(capsys, tmp_path):
    path = tmp_path / "sub" / "circle.png"
    status, out, err = call(capsys, "run", "--controller", "zfl",
                            "--scenario", "circle", "--noise", "high",
                            "--seed", "3", "--plot", path)
    assert status == 0, err
    assert_png(path)
    assert str(path) in out


# ----------------------------------------------------------- reproduce
def read_metrics_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        return header, [dict(zip(header, row)) for row in reader]


@pytest.mark.heavy
def test_reproduce_small_grid(capsys, tmp_path):
    # The full --quick output is checked in tests/test_reproduce.py.
    out_dir = tmp_path / "figs"
    status, out, err = call(capsys, "reproduce", "--quick", "--out", out_dir,
                            "--controllers", "zfl,fl1", "--scenarios",
                            "line", "--seeds", "2", "--jobs", "1")
    assert status == 0, err
    header, rows = read_metrics_csv(out_dir / "metrics.csv")
    assert header == ["scenario", "controller", "noise", "seed", "metric",
                      "value"]
    runs = {("line", c, n, sd) for c in ("zfl", "fl1")
            for n, sd in (("none", 0), ("low", 0), ("low", 1), ("high", 0),
                          ("high", 1))}
    got_runs = {(r["scenario"], r["controller"], r["noise"], int(r["seed"]))
                for r in rows}
    assert got_runs == runs
    # Progress on stderr (a few lines without a terminal), ending at N/N.
    progress = [l for l in err.splitlines() if l.startswith("[")]
    assert progress and progress[-1].startswith("[")
    total = progress[-1][1:].split("]")[0]
    assert total.split("/")[0] == total.split("/")[1]
    # Values are those of the API.
    expected = zfl.run("fl1", "line", noise="high", seed=1).metrics
    for r in rows:
        if (r["controller"], r["noise"], r["seed"]) == ("fl1", "high", "1"):
            if r["metric"] in expected:
                # written with 6 significant digits
                assert float(r["value"]) == pytest.approx(
                    expected[r["metric"]], rel=5e-6, abs=1e-300)
                assert r["value"] == f"{expected[r['metric']]:.6g}"
    assert_png(out_dir / "fig08_tracking_line.png")
    for noise in ("noise_free", "low_noise", "high_noise"):
        assert_png(next(out_dir.glob(f"fig1?_metrics_{noise}.png")))
    assert (out_dir / "claims.md").stat().st_size > 0
    assert "claims:" in out and str(out_dir / "metrics.csv") in out


def test_reproduce_custom_grid_is_deterministic(capsys, tmp_path,
                                                monkeypatch):
    # Tables only: drawing the figures is most of a reproduce call, and
    # they are checked by test_reproduce_small_grid and test_reproduce.py.
    monkeypatch.setattr(cli.reproduce, "reproduce",
                        functools.partial(cli.reproduce.reproduce,
                                          figures=False))
    argv = ["reproduce", "--quick", "--controllers", "fl1", "--scenarios",
            "B-Spline 2", "--seeds", "2"]
    assert call(capsys, *argv, "--out", tmp_path / "a", "--jobs", "1")[0] == 0
    assert call(capsys, *argv, "--out", tmp_path / "b", "--jobs", "2")[0] == 0
    header, rows = read_metrics_csv(tmp_path / "a" / "metrics.csv")
    n_metrics = len({r["metric"] for r in rows})
    assert n_metrics >= len(zfl.run("fl1", "bspline2").metrics)
    assert len(rows) == (1 + 2 * 2) * n_metrics          # none + 2 x 2 seeds
    assert {r["scenario"] for r in rows} == {"bspline2"}
    assert {(r["noise"], r["seed"]) for r in rows} == {
        ("none", "0"), ("low", "0"), ("low", "1"), ("high", "0"),
        ("high", "1")}
    for name in ("metrics.csv", "metrics_real_robot.csv", "summary.md"):
        assert ((tmp_path / "a" / name).read_bytes()
                == (tmp_path / "b" / name).read_bytes()), name


# --------------------------------------------------------------- bench
# The command running the suite (bench --json --quick --no-anchor-venv) is
# tests/test_bench_smoke.py::test_bench_command_runs_the_suite: that file
# checks the report of the same run, so the suite runs once, not twice.
def test_bench_outside_a_checkout(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(cli.bench, "BENCH_SCRIPT", tmp_path / "nope" / "run.py")
    status, out, err = call(capsys, "bench", "--quick")
    assert status == 2
    assert "source checkout" in err and out == ""


# -------------------------------------------------------------- errors
@pytest.fixture
def bad_rules(tmp_path):
    """A rule file with one broken triangle, one that is not TOML, two
    with a number where a table belongs, and a file where an output
    folder would go."""
    text = Path(zfl.default_rule_base_path()).read_text(encoding="utf-8")
    broken = text.replace("VVN  = [0.05, 0.10, 0.20]",
                          "VVN  = [0.05, 0.30, 0.20]")
    assert broken != text
    (tmp_path / "broken.toml").write_text(broken, encoding="utf-8")
    (tmp_path / "garbage.toml").write_text("rules = [\n", encoding="utf-8")
    (tmp_path / "inputs_only.toml").write_text("[inputs]\nD = 5\n",
                                               encoding="utf-8")
    (tmp_path / "shapeless.toml").write_text(
        "[inputs]\nD = 5\n[reliability]\n[outputs]\n[rules]\n",
        encoding="utf-8")
    (tmp_path / "afile").write_text("not a folder", encoding="utf-8")
    return tmp_path


SMALL = ["--quick", "--controllers", "fl1", "--scenarios", "line",
         "--seeds", "1"]


@pytest.mark.parametrize("argv, named", [
    (["run", "--controller", "nope"], "nope"),
    (["run", "--scenario", "square"], "square"),
    (["run", "--noise", "medium"], "medium"),
    (["run", "--seed", "x1"], "x1"),
    (["run", "--p", "-1"], "-1"),
    (["run", "--omega-max", "fast"], "fast"),
    (["run", "--omega-max", "inf"], "inf"),
    (["run", "--method", "rk4"], "rk4"),
    (["run", "--rule-base", "{tmp}/missing.toml"], "missing.toml"),
    (["run", "--rule-base", "{tmp}/broken.toml"], "VVN"),
    (["run", "--rule-base", "{tmp}/garbage.toml"], "garbage.toml"),
    (["run", "--plot", "{tmp}/fig.nosuchformat"], "nosuchformat"),
    # p is range-checked when the map is built: (0, 25], named with the value
    (["run", "--p", "300"], "option p must be a number in (0, 25]"),
    (["surface", "--p", "300"], "(0, 25]"),
    (["describe", "--p", "300"], "(0, 25]"),
    (["run", "--rule-base", "{tmp}/inputs_only.toml"], "inputs_only.toml"),
    (["run", "--rule-base", "{tmp}/shapeless.toml"], "shapeless.toml"),
    (["run", "--controller", "fl2", "--rule-base", "{tmp}/shapeless.toml"],
     "shapeless.toml"),
    (["reproduce", "--out", "{tmp}/afile/figs", *SMALL], "afile"),
    (["reproduce", "--out", "{tmp}/afile", *SMALL], "afile"),
    (["reproduce", "--scheduler", "foo://bar", "--out", "{tmp}/s", *SMALL],
     "foo://bar"),
    (["reproduce", "--controllers", ""], "--controllers"),
    (["reproduce", "--scenarios", ","], "--scenarios"),
    (["reproduce", "--plant", "p3dx", "--out", "{tmp}/afile/figs", *SMALL],
     "afile"),
    (["reproduce", "--controllers", "zfl,bogus"], "bogus"),
    (["reproduce", "--scenarios", "line,oval"], "oval"),
    (["reproduce", "--seeds", "0"], "0"),
    (["reproduce", "--jobs", "0"], "0"),
    (["reproduce", "--batch-size", "0"], "0"),
    (["reproduce", "--plant", "p3dx", "--batch-size", "2"], "--batch-size"),
    (["frobnicate"], "frobnicate"),
    ([], "COMMAND"),
])
def test_user_errors_exit_2_with_one_line(capsys, bad_rules, argv, named):
    argv = [a.replace("{tmp}", str(bad_rules)) for a in argv]
    status, out, err = call(capsys, *argv)
    assert status == 2
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("zfl-analysis: error: ")
    assert named in lines[0]
    assert out == ""


def test_a_scheduler_that_does_not_answer(capsys, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from zfl_analysis.paper.reproduce import runner
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", 1)
    # port 1 (tcpmux) is not listened on: connection refused until timeout
    status, out, err = call(capsys, "reproduce", "--scheduler",
                            "tcp://127.0.0.1:1", "--out", tmp_path / "s",
                            *SMALL)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("zfl-analysis: error: cannot use the Dask "
                          "scheduler 'tcp://127.0.0.1:1'")
    assert not (tmp_path / "s").exists()


def _reproduce_raising(exc):
    def fake(*args, **kwargs):
        raise exc
    return fake


@pytest.mark.parametrize("cause", [FloatingPointError("non-finite command"),
                                   ValueError("bad option")])
def test_a_failed_run_is_one_line_naming_it(capsys, monkeypatch, cause):
    from zfl_analysis.paper.reproduce import RunFailed
    failed = RunFailed("sim zfl line none seed 0", cause)
    monkeypatch.setattr(cli.reproduce, "reproduce", _reproduce_raising(failed))
    status, out, err = call(capsys, "reproduce", "--quick")
    assert status == 2 and out == ""
    assert err == (f"zfl-analysis: error: run sim zfl line none seed 0 "
                   f"failed: {type(cause).__name__}: {cause}\n")


def test_a_run_failing_from_a_bug_keeps_its_traceback(monkeypatch):
    from zfl_analysis.paper.reproduce import RunFailed
    bug = RunFailed("sim zfl line none seed 0", AttributeError("no .foo"))
    monkeypatch.setattr(cli.reproduce, "reproduce", _reproduce_raising(bug))
    with pytest.raises(RunFailed, match="AttributeError"):
        cli.main(["reproduce", "--quick"])


@pytest.mark.parametrize("raised, line", [
    (KeyboardInterrupt(), "zfl-analysis: interrupted"),
    ("interrupted", "zfl-analysis: interrupted during the grid (3/22 runs "
     "done); previous results in DIR left untouched"),
])
def test_ctrl_c_is_one_line_and_status_130(capsys, monkeypatch, raised, line):
    from zfl_analysis.paper.reproduce import Interrupted
    if raised == "interrupted":
        raised = Interrupted("during the grid (3/22 runs done)",
                             "previous results in DIR left untouched")
    monkeypatch.setattr(cli.reproduce, "reproduce", _reproduce_raising(raised))
    status, out, err = call(capsys, "reproduce", "--quick")
    assert status == 130
    assert err == line + "\n" and out == ""


def test_help_exits_0(capsys):
    status, out, _ = call(capsys, "run", "--help")
    assert status == 0
    assert "--controller" in out and "--rule-base" in out


# ---------------------------------------------------------- subprocess
def command():
    script = Path(sys.executable).with_name("zfl-analysis")
    return [str(script)] if script.is_file() else [sys.executable, "-m",
                                                    "zfl_analysis"]


def test_installed_command(capsys):
    proc = subprocess.run(command() + ["run", "--controller", "fl1",
                                       "--scenario", "line", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["metrics"] == zfl.run("fl1", "line").metrics
    bad = subprocess.run(command() + ["run", "--scenario", "hexagon"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stderr.startswith("zfl-analysis: error: ")
    assert "hexagon" in bad.stderr and "Traceback" not in bad.stderr


# ----------------------------------------------------------------- metadata
def test_version_is_the_one_pyproject_declares(capsys):
    """``--version`` prints the installed package's version, which is the
    one ``pyproject.toml`` declares (read here with a TOML parser)."""
    try:
        import tomllib
    except ModuleNotFoundError:            # Python 3.10
        import tomli as tomllib
    root = Path(__file__).resolve().parents[1]
    declared = tomllib.loads((root / "pyproject.toml").read_text(
        encoding="utf-8"))["project"]["version"]
    status, out, err = call(capsys, "--version")
    assert status == 0, err
    assert out.strip() == f"zfl-analysis {declared}"
    # CHANGELOG.md and CITATION.cff name the same release
    assert f"## [{declared}]" in (root / "CHANGELOG.md").read_text(
        encoding="utf-8")
    assert f'version: "{declared}"' in (root / "CITATION.cff").read_text(
        encoding="utf-8")


def test_reproduce_json_refused_where_it_does_not_apply(capsys):
    status, out, err = call(capsys, "reproduce", "--plant", "p3dx", "--json")
    assert status == 2 and "--json applies to the kinematic grid" in err


@pytest.mark.parametrize("command", ["run", "surface", "describe"])
def test_help_lists_every_preset_with_its_value(capsys, command):
    # typed here: 6 rad/s, 6 rpm = 6 * 2 pi / 60 rad/s; p = 4, 1 (eq. 14
    # as printed), 2 (KH-stabilised)
    status, out, err = call(capsys, command, "--help")
    assert status == 0, err
    text = " ".join(out.split())            # argparse wraps lines
    for preset in ("rad_s = 6 rad/s", "rpm = 0.6283 rad/s", "default = 4",
                   "paper-literal = 1", "kh-stabilised = 2"):
        assert preset in text, (command, preset)
