"""``zfl.metrics_table``: runs, batches and grid results as DataFrames.

Oracles: each run's own ``RunResult.metrics`` mapping (the table must
hold exactly its numbers), ``BatchResult.metrics`` (the batch's own
table) and the committed ``paper_figures/metrics.csv`` read back and
rewritten through the DataFrame writer byte for byte.
"""
import filecmp
import math
from pathlib import Path

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.metrics import METRIC_UNITS, PAPER_METRICS
from zfl_analysis.paper.reproduce import (read_metrics_csv,
                                          read_metrics_table,
                                          write_metrics_csv)

COMMITTED = Path(__file__).resolve().parents[1] / "paper_figures"


@pytest.fixture(scope="module")
def runs():
    return [zfl.run(c, "line", noise="low", seed=s)
            for c, s in (("zfl", 1), ("fl1", 1), ("fl1", 2))]


def test_long_form_holds_every_metric_of_every_run(runs):
    table = zfl.metrics_table(runs)
    assert list(table.columns) == ["scenario", "controller", "noise", "seed",
                                   "metric", "value", "unit"]
    assert len(table) == sum(len(r.metrics) for r in runs)
    for r in runs:
        part = table[(table.controller == r.controller)
                     & (table.seed == r.seed)]
        assert dict(zip(part.metric, part.value)) == r.metrics
        assert dict(zip(part.metric, part.unit)) == {
            m: METRIC_UNITS[m] for m in r.metrics}


def test_wide_form_one_row_per_run(runs):
    wide = zfl.metrics_table(runs, form="wide")
    assert wide.index.names == ["scenario", "controller", "noise", "seed"]
    assert list(wide.index) == [("line", r.controller, "low", r.seed)
                                for r in runs]
    assert list(wide.columns[:5]) == list(PAPER_METRICS)
    for r in runs:
        row = wide.loc[("line", r.controller, "low", r.seed)]
        assert row.to_dict() == r.metrics
    assert wide.attrs["units"]["IAE_D"] == "m·s"


def test_batch_and_mixed_inputs(runs):
    batch = zfl.run_batch("fl1", "line", seeds=[1, 2], noise="low")
    wide = zfl.metrics_table(batch, form="wide")
    assert wide.index.names[-1] == "run"
    np.testing.assert_array_equal(wide["IAE_D"].to_numpy(),
                                  batch.metrics["IAE_D"].to_numpy())
    # a batch run is the run (to 1e-12, docs/method.md)
    np.testing.assert_allclose(wide["IAE_D"].to_numpy(),
                               [runs[1].metrics["IAE_D"],
                                runs[2].metrics["IAE_D"]], rtol=1e-12)
    both = zfl.metrics_table([batch, runs[0]], form="wide")
    assert len(both) == 3 and math.isnan(both.index[-1][-1])
    rows = [{"scenario": "line", "controller": "zfl", "noise": "none",
             "seed": 0, "metric": "IAE_D", "value": 1.5}]
    assert zfl.metrics_table(rows, form="wide").iloc[0, 0] == 1.5
    with pytest.raises(ValueError, match="table form"):
        zfl.metrics_table(runs, form="tall")
    with pytest.raises(TypeError, match="metrics_table takes"):
        zfl.metrics_table([object()])
    with pytest.raises(ValueError, match="'metric' and 'value'"):
        zfl.metrics_table([{"metric": "IAE_D"}])


def test_reproduce_tables_round_trip_byte_for_byte(tmp_path):
    committed = COMMITTED / "metrics_omega_rpm.csv"
    table = read_metrics_table(committed)
    assert table["seed"].dtype.kind == "i" and table["value"].dtype == float
    assert set(table["noise"]) <= {"none", "low", "high"}
    out = write_metrics_csv(tmp_path / "m.csv", read_metrics_csv(committed))
    assert filecmp.cmp(committed, out, shallow=False)


def test_cli_json_reports_carry_units(capsys):
    import json

    from zfl_analysis.cli import main

    assert main(["run", "--controller", "fl1", "--scenario", "line",
                 "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert {m: report["units"][m] for m in report["metrics"]} == {
        m: METRIC_UNITS[m] for m in report["metrics"]}
    assert report["units"]["h"] == "s"
    # describe's cycles name their numbers; each has a unit (the
    # analysis itself is exercised by tests/test_analysis_cli.py)
    from zfl_analysis.cli.common import FIELD_UNITS
    assert {"amplitude", "frequency", "period", "peak", "mean",
            "sampled_amplitude", "samples", "multiplier"} <= set(FIELD_UNITS)


def test_grid_task_results_and_metrics_only_batches():
    from zfl_analysis.paper.reproduce.grid import Task, TaskResult

    results = [TaskResult(Task("sim", "zfl", "line", "low", s),
                          {"IAE_D": 1.0 + s, "MAE_xy": 2.0}, {})
               for s in (0, 1)]
    wide = zfl.metrics_table(results, form="wide")
    assert wide.index.names == ["config", "scenario", "controller", "noise",
                                "seed"]
    assert wide["IAE_D"].tolist() == [1.0, 2.0]
    assert list(wide.columns) == ["IAE_D", "MAE_xy"]      # paper order
    batch = zfl.run_batch("fl1", "line", seeds=[0, 1], keep="metrics")
    long = zfl.metrics_table(batch)
    assert set(long["run"]) == {0, 1}
    assert long[long.metric == "IAE_D"]["value"].tolist() == \
        batch.metrics["IAE_D"].tolist()
