"""The robustness of a verdict over the sensitivity sweep (issue 13 item 3):
counted by hand on small tables, read from a file with clear errors."""
import pandas as pd
import pytest

from zfl_analysis.paper.claims import read_robustness, robustness_table
from zfl_analysis.paper.claims.report import robustness_note


def _table():
    return pd.DataFrame(
        [("A", "s1", "reproduced"), ("A", "s2", "mixed"),
         ("A", "s3", "untestable"), ("A", "s4", "reproduced"),
         ("B", "s1", "uninformative"), ("B", "s2", "uninformative"),
         ("B", "s3", "untestable"), ("B", "s4", "untestable")],
        columns=["claim", "setting", "verdict"])


def test_counts_only_the_settings_where_a_claim_is_judged():
    rob = robustness_table(_table())
    # A: judged in s1, s2, s4 (s3 untestable); reproduced in s1 and s4.
    assert rob.loc["A", "text"] == "reproduced in 2 of 3 settings"
    assert (rob.loc["A", "mixed"], rob.loc["A", "untestable"]) == (1, 1)
    # B: never judged -- not "reproduced in 0 of 0".
    assert rob.loc["B", "text"] == "judged in no setting"
    assert (rob.loc["B", "uninformative"], rob.loc["B", "untestable"]) == (
        2, 2)
    assert list(rob.index) == ["A", "B"]          # the claims' order


def test_read_from_a_sweep_file(tmp_path):
    f = tmp_path / "verdicts.csv"
    _table().to_csv(f, index=False)
    assert read_robustness(f) == {"A": "reproduced in 2 of 3 settings",
                                  "B": "judged in no setting"}
    assert read_robustness(tmp_path / "absent.csv") is None
    assert "not available" in robustness_note(None)


def test_a_bad_file_is_named_with_its_line(tmp_path):
    f = tmp_path / "verdicts.csv"
    t = _table()
    t.loc[5, "verdict"] = "holds"
    t.to_csv(f, index=False)
    with pytest.raises(ValueError, match=r"verdicts.csv, line 7: unknown "
                                         r"verdict 'holds'"):
        read_robustness(f)
    t.drop(columns="setting").to_csv(f, index=False)
    with pytest.raises(ValueError, match="missing column.*setting"):
        read_robustness(f)
