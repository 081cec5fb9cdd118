"""The robustness of each verdict: in how many settings a claim holds.

The sensitivity sweep (:mod:`zfl_analysis.paper.sensitivity`) judges
every claim again under settings the paper leaves open and writes one
verdict per (claim, setting) to ``sensitivity/verdicts.csv``. This module
turns such a table into each claim's robustness — in how many of the
settings where it *can* be judged it is reproduced — for the sweep's own
report and for the robustness column of ``claims.md``. Settings where a
claim is untestable or uninformative are counted apart, never as
failures.
"""
from pathlib import Path

from .rule import UNINFORMATIVE, UNTESTABLE

__all__ = ["JUDGED", "robustness_table", "read_robustness"]

#: Verdicts that judge a claim (the others say it cannot be judged).
JUDGED = ("reproduced", "mixed", "not reproduced")


def robustness_table(verdicts):
    """Per claim: settings where it is judged, reproduced, mixed, not
    reproduced, untestable, uninformative, and the text ``"reproduced in
    k of n settings"``.

    Parameters
    ----------
    verdicts : pandas.DataFrame
        Columns ``claim, setting, verdict`` (one row per pair), in the
        claims' order.

    Returns
    -------
    pandas.DataFrame, indexed by claim (in the order of `verdicts`).

    Examples
    --------
    >>> import pandas as pd
    >>> v = pd.DataFrame({"claim": ["A", "A", "A"],
    ...                   "setting": ["s1", "s2", "s3"],
    ...                   "verdict": ["reproduced", "mixed", "untestable"]})
    >>> robustness_table(v).loc["A", "text"]
    'reproduced in 1 of 2 settings'
    """
    import pandas as pd
    rows = []
    for cid, g in verdicts.groupby("claim", sort=False):
        judged = g[g["verdict"].isin(JUDGED)]
        k = int((judged["verdict"] == "reproduced").sum())
        rows.append({
            "claim": cid, "judged": len(judged), "reproduced": k,
            "mixed": int((judged["verdict"] == "mixed").sum()),
            "not reproduced": int((judged["verdict"]
                                   == "not reproduced").sum()),
            UNTESTABLE: int((g["verdict"] == UNTESTABLE).sum()),
            UNINFORMATIVE: int((g["verdict"] == UNINFORMATIVE).sum()),
            "settings": len(g),
            "text": (f"reproduced in {k} of {len(judged)} settings"
                     if len(judged) else "judged in no setting")})
    return pd.DataFrame(rows).set_index("claim")


def read_robustness(path):
    """Each claim's robustness text from a sweep's ``verdicts.csv``.

    Parameters
    ----------
    path : str or Path
        A ``verdicts.csv`` written by ``zfl-analysis sensitivity``.

    Returns
    -------
    dict of str -> str or None
        Claim id -> ``"reproduced in k of n settings"``; None when the
        file does not exist (the sweep was not run).

    Raises
    ------
    ValueError
        When the file lacks the columns ``claim, setting, verdict`` or
        holds a verdict that is not a label of :mod:`.rule`.
    """
    import pandas as pd
    path = Path(path)
    if not path.exists():
        return None
    v = pd.read_csv(path)
    missing = {"claim", "setting", "verdict"} - set(v.columns)
    if missing:
        raise ValueError(f"{path}: missing column(s) "
                         f"{', '.join(sorted(missing))}")
    bad = sorted(set(v["verdict"]) - set(JUDGED) - {UNTESTABLE,
                                                    UNINFORMATIVE})
    if bad:
        row = int(v.index[v["verdict"] == bad[0]][0]) + 2
        raise ValueError(f"{path}, line {row}: unknown verdict {bad[0]!r}")
    return robustness_table(v)["text"].to_dict()
