"""The files of ``paper_figures/robustness``: :func:`write_robustness`.

``runs.csv`` (one row per run, long form), ``curves.csv`` (the
degradation curves), ``paired.csv`` (Z-FL against each rival per cell),
``degradation_<kind>.png`` (IAE_D and the tracking-failure share against
the level, 95 % bands) and ``summary.md`` (the answer, with numbers).
Every number in a CSV is written by
:func:`zfl_analysis._numbers.format_value` (6 significant digits; rows
about NMPC at its declared 4). The files are written into a staging
folder and moved in together (:class:`~..reproduce.staging.StagedOutput`).
"""
import csv
import io
import math
from pathlib import Path

from ..._numbers import format_number, format_value
from ...metrics import LOST_TRACK_D, LOST_TRACK_TAIL
from ..catalog import display_name, marked_name, table_digits
from ..claims.rule import MARGIN
from ..reproduce.staging import StagedOutput
from .grid import METRICS, NOMINAL
from .judging import (REFERENCE, curves, paired, reliability_path,
                      robustness_verdict)
from .kinds import RELIABILITY_BY_AGE, kind

__all__ = ["write_robustness", "figure", "summary"]


def _csv(rows, columns, digits_of):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        d = digits_of(r)
        w.writerow([format_value(r[c], d) if isinstance(r[c], float)
                    else r[c] for c in columns])
    return buf.getvalue()


def figure(curve, k, controllers):
    """The degradation figure of kind `k`: IAE_D (left) and the share of
    runs that lost track (right) against the level, 95 % bands."""
    from matplotlib.figure import Figure
    spec = kind(k)
    fig = Figure(figsize=(9.0, 3.6), constrained_layout=True)
    ax1, ax2 = fig.subplots(1, 2)
    c = curve[curve["kind"] == k]
    for name in controllers:
        g = c[c["controller"] == name].sort_values("level")
        if g.empty:
            continue
        style = dict(lw=2.2 if name in (REFERENCE, "fl1") else 1.2,
                     ls="-" if name in (REFERENCE, "fl1") else "--",
                     marker="o", ms=3)
        line, = ax1.plot(g["level"], g["IAE_D"], label=marked_name(name),
                         **style)
        ax1.fill_between(g["level"], g["IAE_D_low"], g["IAE_D_high"],
                         color=line.get_color(), alpha=0.15, lw=0)
        ax2.plot(g["level"], g["lost_share"], color=line.get_color(),
                 **style)
        ax2.fill_between(g["level"], g["lost_low"], g["lost_high"],
                         color=line.get_color(), alpha=0.15, lw=0)
    ax1.set_xlabel(spec.level_label, fontsize=8)
    ax2.set_xlabel(spec.level_label, fontsize=8)
    ax1.set_ylabel("IAE_D (m·s), mean over scenarios × seeds", fontsize=8)
    ax2.set_ylabel("share of runs that lost track", fontsize=8)
    ax2.set_ylim(-0.02, 1.02)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
    ax1.legend(fontsize=7, ncol=2)
    fig.suptitle(f"{spec.title}: degradation (level 0 = unperturbed; "
                 "bands: 95 % t / Wilson intervals)", fontsize=9)
    return fig


def _cell_counts(stats, k, lv, rival, metric):
    s = stats[(stats["kind"] == k) & (stats["level"] == lv)
              & (stats["rival"] == rival) & (stats["metric"] == metric)]
    return (int((s["direction"] < 0).sum()), int((s["direction"] > 0).sum()),
            len(s))


def summary(table, curve, stats, design):
    """The Markdown summary: the question, answered with numbers."""
    from .grid import _all_controllers
    f = format_number
    rivals = [c for c in design.controllers if c != REFERENCE]
    missing = [c for c in _all_controllers() if c not in design.controllers]
    unreliable = [k for k in design.kinds if kind(k).unreliable_data]
    lines = [
        "# Robustness: unreliable measurements and actuator faults",
        "",
        f"Grid: {len(design.controllers)} controllers × "
        f"{len(design.kinds)} perturbation kinds × levels "
        f"({'; '.join(k + ' ' + '/'.join(f'{v:g}' for v in design.levels_of(k)) for k in design.kinds)})"
        f" × {len(design.scenarios)} scenarios × {design.seeds} seeds, "
        f"plus the unperturbed runs (level 0): {len(table)} runs, wheel "
        f"noise {design.noise!r} in every run"
        + (f", runs cut to T ≤ {f(design.T)} s" if design.T else "")
        + ". Written by `zfl-analysis robustness` (its timings are "
        "printed, not written).",
        "",
        "Controllers: " + ", ".join(marked_name(c) for c in
                                   design.controllers)
        + (("; not in this grid: " + ", ".join(marked_name(c) for c in
                                               missing)
            + " (`--controllers`; NMPC's cost: docs/method.md §21)")
           if missing else "") + ".",
        "",
        f"A run **lost track** when its mean D over the last "
        f"{f(100 * LOST_TRACK_TAIL)} % of the samples exceeds both its "
        f"initial D and {f(LOST_TRACK_D)} m (docs/method.md, \"Tracking "
        "failure\"); it is a result, never an error. *Growth* is a run's "
        "IAE_D minus the same seed's unperturbed IAE_D. Cells are (kind, "
        "level, scenario), paired by seed; a difference counts when it is "
        f"at least {f(100 * MARGIN)} % and Holm-adjusted p < 0.05 "
        "(`paper/claims/rule.py`).",
        "",
    ]
    ans, counts = robustness_verdict(stats, unreliable, "fl1") if (
        "fl1" in rivals and unreliable) else ("not tested", {})
    if counts:
        n = sum(counts.values())
        lines += [
            "## Is Z-FL more robust than FL under unreliable data?",
            "",
            f"**{ans}** (\"Z-FL's IAE_D grows less than FL's\", over the "
            f"{n} cells of {', '.join(unreliable)}): Z-FL's growth is "
            f"established smaller in {counts['lower']}, larger in "
            f"{counts['higher']}, neither in {counts['neither']}"
            + (f", {counts['uninformative']} uninformative (both lost "
               "track)" if counts["uninformative"] else "") + ".",
            "",
            "| kind | level | Z-FL IAE_D | FL IAE_D | Z-FL growth | FL "
            "growth | lost Z-FL / FL | cells: Z-FL grows less / more |",
            "|---|---|---|---|---|---|---|---|",
        ]
        c = curve.set_index(["kind", "level", "controller"])
        for k in unreliable:
            for lv in design.levels_of(k):
                z0 = c.loc[(k, 0.0, REFERENCE), "IAE_D"]
                q0 = c.loc[(k, 0.0, "fl1"), "IAE_D"]
                z, q = (c.loc[(k, float(lv), REFERENCE)],
                        c.loc[(k, float(lv), "fl1")])
                lo, hi, tot = _cell_counts(stats, k, float(lv), "fl1",
                                           "IAE_D_growth")
                lines.append(
                    f"| {k} | {lv:g} | {f(z['IAE_D'])} | {f(q['IAE_D'])} "
                    f"| {f(z['IAE_D'] - z0)} | {f(q['IAE_D'] - q0)} | "
                    f"{f(100 * z['lost_share'])} % / "
                    f"{f(100 * q['lost_share'])} % | {lo} / {hi} of {tot} |")
        lines += ["", "IAE_D: mean over scenarios × seeds, m·s.", ""]
    lines += ["## Z-FL against every rival", "",
              "Verdict of \"Z-FL's IAE_D grows less\" (growth) and \"Z-FL's "
              "IAE_D is lower\" (level), per kind, over its levels × "
              "scenarios; counts: established lower / higher / cells.", "",
              "| kind | " + " | ".join(marked_name(r) for r in rivals) + " |",
              "|---|" + "---|" * len(rivals)]
    for k in design.kinds:
        cells = []
        for r in rivals:
            if not (kind(k).applies_to(r) and kind(k).applies_to(REFERENCE)):
                cells.append("—")
                continue
            vg, cg = robustness_verdict(stats, [k], r, "IAE_D_growth")
            vl, cl = robustness_verdict(stats, [k], r, "IAE_D")
            cells.append(f"growth: {vg} ({cg['lower']}/{cg['higher']}/"
                         f"{sum(cg.values())}); level: {vl} "
                         f"({cl['lower']}/{cl['higher']}/"
                         f"{sum(cl.values())})")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    lines += _reliability_lines(table) + [
        "", "## Files", "",
        "- `runs.csv`: one row per run (" + ", ".join(
            ("controller", "scenario", "kind", "level", "seed") + METRICS)
        + "); the unperturbed runs have kind `none`, level 0;",
        "- `curves.csv`: per kind, level and controller: mean IAE_D and "
        "its 95 % t interval, the share of runs that lost track and its "
        "95 % Wilson interval;",
        "- `paired.csv`: Z-FL against each rival per cell (IAE_D and "
        "growth): means, relative difference, paired-bootstrap interval "
        "of the mean difference, Wilcoxon p, Holm p (within kind and "
        "metric), direction, label;",
        "- `degradation_<kind>.png`: the curves.", ""]
    return "\n".join(lines)


def _reliability_lines(table):
    """The summary's answer to "does the reliability path help?"."""
    lines = ["", "## Does the reliability path help?", ""]
    rows, v = reliability_path(table)
    if rows is None:
        return lines + [
            "Not in this grid: it needs the kinds `dropout` and "
            "`dropout_reliability` (Z-FL under the same dropouts with its "
            "observation reliability following the measurement's age: "
            + ", ".join(f"{t!r}" for t in RELIABILITY_BY_AGE)
            + " for a fresh pose, one missed, older)."]
    f = lambda x: format_value(x, 3)  # noqa: E731
    lines += [
        f"**{v}** (\"Z-FL's IAE_D is lower with its observation reliability "
        "following the measurement's age (A fresh, U one missed, S older) "
        "than with the fixed U\", the same dropouts, paired by seed, the "
        "one rule): established lower in "
        f"{int((rows['direction'] < 0).sum())}, higher in "
        f"{int((rows['direction'] > 0).sum())}, neither in "
        f"{int((rows['direction'] == 0).sum())} of {len(rows)} cells.", "",
        "| share lost | Z-FL, reliability by age | Z-FL, fixed U | "
        "relative difference | cells lower / higher |",
        "|---|---|---|---|---|"]
    for lv, g in rows.groupby("level", sort=True):
        a, b = g["mean_with"].mean(), g["mean_without"].mean()
        lines.append(f"| {lv:g} | {f(a)} | {f(b)} | "
                     f"{f(100 * (a - b) / b)} % | "
                     f"{int((g['direction'] < 0).sum())} / "
                     f"{int((g['direction'] > 0).sum())} of {len(g)} |")
    return lines + ["", "IAE_D: mean over scenarios × seeds, m·s."]


def write_robustness(table, design, out):
    """Write the files into `out` (staged, moved in together).

    Returns
    -------
    list of Path
    """
    rivals = [c for c in design.controllers if c != REFERENCE]
    curve = curves(table, design.kinds)
    stats = (paired(table, design.kinds, rivals) if REFERENCE in
             design.controllers and rivals else None)
    with StagedOutput(out, note=print,
                      command="zfl-analysis robustness") as stage:
        stage.phase = "while writing the robustness files"
        d = stage.dir
        files = []
        cols = ["controller", "scenario", "kind", "level", "seed"] + list(
            METRICS)
        (d / "runs.csv").write_text(_csv(
            table.to_dict("records"), cols,
            lambda r: table_digits(r["controller"])), encoding="utf-8")
        files.append(d / "runs.csv")
        (d / "curves.csv").write_text(_csv(
            curve.to_dict("records"), list(curve.columns),
            lambda r: table_digits(r["controller"])), encoding="utf-8")
        files.append(d / "curves.csv")
        if stats is not None:
            (d / "paired.csv").write_text(_csv(
                stats.to_dict("records"), list(stats.columns),
                lambda r: table_digits(REFERENCE, r["rival"])),
                encoding="utf-8")
            files.append(d / "paired.csv")
            (d / "summary.md").write_text(
                summary(table, curve, stats, design),
                encoding="utf-8")
            files.append(d / "summary.md")
        for k in design.kinds:
            path = d / f"degradation_{k}.png"
            figure(curve, k, design.controllers).savefig(
                path, dpi=130, metadata={"Software": None})
            files.append(path)
        return stage.commit(files)
