"""Smoke test of the benchmark suite's pure-Python parts (no timing asserts).

Runs ``zfl-analysis bench --json --quick --no-anchor-venv`` (the command runs
``benchmarks/run.py`` with those flags), once for the whole file: no
pyfuzzylite venv is built or used, every measurement is tiny, and only the
shape of the report is checked.  Parts whose API is not there yet must be
reported as unavailable, never crash the run.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

RUN_PY = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"

# Every test reads the one run of the module fixture: under
# ``pytest -n auto --dist loadgroup`` they go to one worker, which runs the
# suite once.
pytestmark = pytest.mark.xdist_group("bench_smoke")

RESULT_KEYS = {"name", "group", "available", "median_us", "min_us", "times_us",
               "throughput_per_s", "throughput_unit", "baseline", "ratio", "target",
               "target_text", "met"}


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("zfl_bench_run", RUN_PY)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def bench_command():
    """Status, stdout and stderr of the ``bench`` command of the CLI.

    The command runs the suite in a child interpreter, so it is run here as
    a real command (``python -m zfl_analysis bench ...``) and its streams
    are read from the process.
    """
    import subprocess
    import sys

    from zfl_analysis.cli import bench

    if not bench.BENCH_SCRIPT.is_file():
        pytest.skip("not a source checkout")
    proc = subprocess.run([sys.executable, "-m", "zfl_analysis", "bench",
                           "--json", "--quick", "--no-anchor-venv"],
                          capture_output=True, text=True, timeout=1800)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="module")
def report(bench_command):
    status, out, err = bench_command
    assert status == 0, err
    return json.loads(out)


def test_bench_command_runs_the_suite(bench_command):
    status, out, err = bench_command
    assert status == 0, err
    assert json.loads(out)["quick"] is True


def test_report_top_level(report):
    assert {"schema", "quick", "machine", "results", "anchors", "checks", "summary"} <= set(report)
    assert report["quick"] is True
    assert {"python", "numpy", "cpu_count"} <= set(report["machine"])
    assert {"targets", "met", "unmet", "unknown"} <= set(report["summary"])


def test_report_results(report):
    results = report["results"]
    groups = {r["group"] for r in results}
    assert {"single", "batch", "loop"} <= groups
    # every optional part reports something: records or an unavailable one
    assert {"nmpc", "physics", "reproduce", "lockstep", "tuning",
            "robustness"} <= groups
    assert groups <= {"single", "batch", "loop", "type2", "nmpc", "physics",
                      "reproduce", "lockstep", "tuning", "robustness"}
    names = {r["name"] for r in results}
    for expected in ("zfl.evaluate(D, phi_e)", "fl1.evaluate(D, phi_e)", "zfl(X), N=1",
                     "fl1(X), N=1", "pyit2fls T1TSK, 1 point"):
        assert expected in names
    assert any(n.startswith("pyfuzzylite TSK, N=") for n in names)
    assert any(n.startswith("python-control interconnect") for n in names)
    for method in ("interconnect", "fused"):
        assert f"run('zfl', 'circle', method={method!r})" in names
    for r in results:
        assert RESULT_KEYS <= set(r), r["name"]
        if r["available"]:
            assert r["median_us"] > 0 and r["min_us"] > 0 and r["min_us"] <= r["median_us"]
        else:
            assert r["reason"]
        if r["baseline"] is not None:
            assert r["baseline"] in names


def test_anchor_venv_disabled(report):
    fl = report["anchors"]["pyfuzzylite"]
    assert fl["available"] is False and "no-anchor-venv" in fl["reason"]


def test_table_renders(bench, report):
    text = bench.format_table(report)
    assert "median us" in text and "zfl.evaluate(D, phi_e)" in text
