"""Writing a :class:`~.sweep.SensitivityResult`: table, summary, verdict map."""
from pathlib import Path

import numpy as np

from ..claims import CLAIMS
from ..claims.rule import VERDICTS
from ...plotstyle import TWO_COLUMN, new_figure, publication_style
from ..reproduce.figure_files import save_figure

__all__ = ["write_sensitivity", "verdict_map_figure", "verdict_map_from_csv",
           "VERDICT_COLORS"]

#: One colour per verdict (colour-blind-safe, ordered as rule.VERDICTS).
VERDICT_COLORS = {"reproduced": "#1b9e77", "mixed": "#e6ab02",
                  "not reproduced": "#d95f02", "untestable": "#bdbdbd",
                  "uninformative": "#f0f0f0", "not tested": "#ffffff"}


def _pivot(result):
    return _pivot_frame(result.verdicts, [s.name for s in result.settings])


def _pivot_frame(verdicts, names):
    """Claims (in the claims' order) x settings (`names`) of verdicts."""
    order = [c.id for c in CLAIMS]
    table = verdicts.pivot(index="claim", columns="setting",
                           values="verdict")
    rows = [c for c in order if c in table.index] + [
        c for c in dict.fromkeys(verdicts["claim"]) if c not in order]
    return table.reindex(index=rows, columns=names)


def verdict_map_figure(result, *, width=TWO_COLUMN, fig=None):
    """Claims × settings, each cell coloured by its verdict.

    Parameters
    ----------
    result : SensitivityResult
    width : float, default 7.16
        Figure width, in (IEEE double column).
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty).

    Returns
    -------
    matplotlib.figure.Figure
        Pyplot-managed, in the publication style.
    """
    return _verdict_map(_pivot(result), width, fig)


def verdict_map_from_csv(path, *, width=TWO_COLUMN, fig=None):
    """:func:`verdict_map_figure` redrawn from a committed
    ``verdicts.csv`` (no simulation; settings in the file's order).

    Parameters
    ----------
    path : str or Path
        ``paper_figures/sensitivity/verdicts.csv``.
    width : float, default 7.16
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the file lacks a column of ``claim, setting, verdict`` or holds
        a verdict :data:`~..claims.rule.VERDICTS` does not know.
    """
    import pandas as pd

    verdicts = pd.read_csv(path)
    missing = {"claim", "setting", "verdict"} - set(verdicts.columns)
    if missing:
        raise ValueError(f"{path}: no column {sorted(missing)}")
    unknown = sorted(set(verdicts["verdict"]) - set(VERDICTS))
    if unknown:
        raise ValueError(f"{path}: unknown verdict {unknown[0]!r}; known: "
                         f"{', '.join(VERDICTS)}")
    names = list(dict.fromkeys(verdicts["setting"]))
    return _verdict_map(_pivot_frame(verdicts, names), width, fig)


def _verdict_map(table, width, fig):
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    codes = {v: i for i, v in enumerate(VERDICTS)}
    grid = np.vectorize(codes.get)(table.to_numpy(object))
    cmap = ListedColormap([VERDICT_COLORS[v] for v in VERDICTS])
    n_claims, n_settings = grid.shape
    with publication_style():
        fig = new_figure(0.22 * n_claims + 1.9, width, fig)
        ax = fig.add_subplot()
        ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=len(VERDICTS) - 0.5,
                  aspect="auto", interpolation="nearest")
        ax.set_xticks(range(n_settings), table.columns, rotation=35,
                      ha="right")
        ax.set_yticks(range(n_claims), table.index)
        ax.set_xticks(np.arange(n_settings + 1) - 0.5, minor=True)
        ax.set_yticks(np.arange(n_claims + 1) - 0.5, minor=True)
        ax.grid(which="minor", color="white", linewidth=1.0)
        ax.tick_params(which="minor", length=0)
        used = [v for v in VERDICTS if v in set(table.to_numpy().ravel())]
        fig.legend(handles=[Patch(facecolor=VERDICT_COLORS[v],
                                  edgecolor="0.6", label=v) for v in used],
                   loc="outside upper center", ncols=len(used),
                   frameon=False)
    return fig


def write_sensitivity(result, out):
    """Write ``verdicts.csv``, ``sensitivity.md`` and ``verdict_map``
    (PNG, SVG) into the folder `out`; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "verdicts.csv"]
    result.verdicts.to_csv(files[0], index=False, lineterminator="\n")
    table = _pivot(result)
    rob = result.robustness()
    lines = ["# The sensitivity of every verdict", "",
             "Each claim of `claims.md` judged again under settings the "
             "paper leaves open (one change at a time from the shipped "
             "defaults; `zfl_analysis/paper/sensitivity/settings.py`), "
             f"both grids, {result.seeds} seeds per noisy level, the rule "
             "of `claims.md`. *Robustness*: in how many of the settings "
             "where the claim can be judged it is reproduced.", "",
             "| claim | robustness | " + " | ".join(table.columns) + " |",
             "|---|---|" + "---|" * len(table.columns)]
    for cid, row in table.iterrows():
        lines.append(f"| {cid} | {rob.loc[cid, 'text']} | "
                     + " | ".join(row.fillna("–")) + " |")
    lines.append("")
    notes = [f"*{s.name}*: {s.note}" for s in result.settings if s.note]
    if notes:
        lines += notes + [""]
    files.append(out / "sensitivity.md")
    files[-1].write_text("\n".join(lines), encoding="utf-8")
    import matplotlib.pyplot as plt

    fig = verdict_map_figure(result)
    files += save_figure(fig, out, "verdict_map")
    plt.close(fig)
    return files
