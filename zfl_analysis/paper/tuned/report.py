"""Writing a :class:`~.study.TunedStudy`: tables, rule bases, summary, figure.

Into one folder (``paper_figures/tuned``):

- ``parameters.csv`` — tuned parameters per controller and fold
  (:mod:`.options`), ``folds.csv`` — each fold's training set, budget,
  runs spent, training objective default vs tuned;
- ``rule_bases/<controller>_<fold>.toml`` — the tuned rule base of every
  fuzzy controller with tuned cores (``TuneResult.write_rule_base``);
- ``test_runs.csv`` — every test run (draw, start pose, seed, path,
  metrics), ``cells.csv`` — mean and 95 % t-interval per cell,
  ``default_vs_tuned.csv``, ``zfl_vs_rivals.csv``, ``verdicts.csv``;
- ``tuned.md`` — what was found, ``tuned_comparison.png/.svg`` — the
  figure; ``timings.txt`` — CPU time (machine-dependent, kept apart so
  the other files are byte-reproducible).

Every metric is written by :func:`zfl_analysis._numbers.format_value`
with the controller's declared digits (:func:`~..catalog.table_digits`).
"""
import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..._numbers import format_number, format_value
from ...metrics import METRIC_UNITS
from ..catalog import display_name, marked_name, scenario_title, table_digits
from ...plotstyle import TWO_COLUMN, new_figure, publication_style
from ..reproduce.figure_files import save_figure
from .design import folds
from .judging import cells, default_vs_tuned, verdicts, zfl_vs_rivals
from .options import PARAMETERS_FILE, write_parameters

__all__ = ["write_tuned", "tuned_figure", "tuned_figure_from_csv"]

#: Marker of a controller that is not tuned (every table and figure).
UNTUNED_MARK = " (untuned)"


def _fmt(v, digits):
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        return format_value(float(v), digits)
    if v is None:
        return ""
    return str(v)


def _write_table(path, frame, digit_cols=("controller",)):
    """`frame` as CSV; floats with the digits of the row's controllers."""
    cols = list(frame.columns)
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for row in frame.itertuples(index=False):
            rec = dict(zip(cols, row))
            names = [rec[c] for c in digit_cols if c in rec]
            digits = table_digits(*names)
            w.writerow([_fmt(rec[c], digits) for c in cols])
    return Path(path)


def _folds_table(study):
    import pandas as pd
    rows = []
    for (c, fold), r in study.tunes.items():
        training = dict(folds(study.design))[fold]
        rows.append({"controller": c, "fold": fold,
                     "training": ";".join(training),
                     "budget": r.budget, "runs": r.runs,
                     "population": r.settings["population"],
                     "generations": r.settings["generations"],
                     "objective_default": r.default_objective,
                     "objective_tuned": r.objective})
    return pd.DataFrame(rows)


def tuned_figure(cell_table, design, *, width=TWO_COLUMN, fig=None):
    """Default vs tuned mean IAE_D (95 % CI) per controller, one panel per
    (plant, held-out scenario).

    Parameters
    ----------
    cell_table : pandas.DataFrame
        :func:`~.judging.cells` (or ``cells.csv`` read back).
    design : TunedDesign or FigureDesign
        Its ``plants``, ``scenarios``, ``controllers`` (tuned),
        ``references`` (untuned) and ``test_draws``.
    width : float, default 7.16
        Figure width, in (IEEE double column).
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty).

    Returns
    -------
    matplotlib.figure.Figure
        Pyplot-managed, in the publication style.
    """
    with publication_style():
        fig = new_figure(2.0 * len(design.plants) + 1.0, width, fig)
        _tuned_panels(fig, cell_table, design)
    return fig


def _tuned_panels(fig, cell_table, design):
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    plants, scen = list(design.plants), list(design.scenarios)
    ctrls = list(design.controllers) + list(design.references)
    axes = fig.subplots(len(plants), len(scen), squeeze=False, sharex=True)
    x = np.arange(len(ctrls))
    style = {"default": dict(color="0.55", marker="o", mfc="white"),
             "tuned": dict(color="#1b6fb3", marker="o", mfc="#1b6fb3")}
    for i, p in enumerate(plants):
        for j, s in enumerate(scen):
            ax = axes[i][j]
            for k, setting in enumerate(("default", "tuned")):
                g = cell_table[(cell_table["plant"] == p)
                               & (cell_table["scenario"] == s)
                               & (cell_table["setting"] == setting)]
                g = g.set_index("controller").reindex(ctrls)
                mean = g["mean"].to_numpy(float)
                err = np.vstack([mean - g["ci_low"].to_numpy(float),
                                 g["ci_high"].to_numpy(float) - mean])
                off = -0.17 if setting == "default" else 0.17
                ax.errorbar(x + off, mean, yerr=np.clip(err, 0, None),
                            ls="none", ms=3.0, lw=0.8, capsize=1.2,
                            **style[setting])
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(
                lambda v, _: format_number(v, 2)))
            ax.yaxis.set_minor_formatter(NullFormatter())
            ax.grid(axis="y", which="major", lw=0.4, color="0.85")
            if i == 0:
                ax.set_title(f"held out: {scenario_title(s)}")
            if j == 0:
                ax.set_ylabel(f"{'kinematic' if p == 'unicycle' else p}\n"
                              f"IAE_D ({METRIC_UNITS['IAE_D']})")
            ax.set_xticks(x, [marked_name(c) + ("*" if c in design.references
                                                 else "") for c in ctrls],
                          rotation=90)
    handles = [Line2D([], [], ls="none", ms=4, **style[s],
                      label=f"{s} (mean, 95 % t-CI over {design.test_draws} "
                      "test draws)") for s in ("default", "tuned")]
    fig.legend(handles=handles, loc="outside upper center", ncols=2,
               frameon=False)
    if design.references:
        fig.supxlabel("* untuned reference (default options only); "
                      "† not in the paper", fontsize=7)


@dataclass(frozen=True)
class FigureDesign:
    """What :func:`tuned_figure` reads of a design, read back from
    ``cells.csv`` (:func:`tuned_figure_from_csv`)."""

    plants: tuple
    scenarios: tuple
    controllers: tuple
    references: tuple
    test_draws: int


def tuned_figure_from_csv(path):
    """:func:`tuned_figure` redrawn from a committed ``cells.csv`` (no
    simulation): plants, scenarios and controllers in the file's order,
    tuned ones (``tuned`` yes) first, the test draws its ``n``.

    Parameters
    ----------
    path : str or Path
        ``paper_figures/tuned/cells.csv``.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the file has no IAE_D cells or its cells disagree on ``n``.
    """
    import pandas as pd

    table = pd.read_csv(path)
    table = table[table["metric"] == "IAE_D"]
    if table.empty:
        raise ValueError(f"{path}: no IAE_D cells")
    draws = sorted(set(table["n"]))
    if len(draws) != 1:
        raise ValueError(f"{path}: cells of {draws} test draws; expected one "
                         "number")
    tuned = table[table["tuned"] == "yes"]["controller"]
    untuned = table[table["tuned"] != "yes"]["controller"]
    design = FigureDesign(
        tuple(dict.fromkeys(table["plant"])),
        tuple(dict.fromkeys(table["scenario"])),
        tuple(dict.fromkeys(tuned)),
        tuple(c for c in dict.fromkeys(untuned) if c not in set(tuned)),
        int(draws[0]))
    return tuned_figure(table, design)


def _summary(study, cell_table, dvt, zvr, verd):
    d = study.design
    f3 = format_number
    lines = [
        "# Cross-validated, equal-budget tuned comparison",
        "",
        "Leave one scenario out: each controller tuned by `zfl.tune` on "
        "four of the paper's five scenarios (kinematic plant, "
        f"h = {d.h} s, {d.noise} wheel noise, objective "
        f"{d.objective}, **budget {d.budget} closed-loop runs** for every "
        f"controller and fold; {d.train_draws} start pose(s) per "
        f"training scenario, {d.train_seeds} noise seed(s) each) and "
        f"tested on the fifth, default vs tuned, over {d.test_draws} test "
        "draws (start pose uniform in the box "
        f"±{d.box_xy} m in x and y, ±{d.box_theta_deg}° in θ around the "
        "paper's pose, and an independent noise seed), on the kinematic "
        "plant and the MuJoCo Pioneer 3DX (`p3dx`). Method: "
        "`docs/method.md` §18; regenerate: `zfl-analysis reproduce "
        f"--tuned --budget {d.budget} --train-draws {d.train_draws} "
        f"--seeds {d.test_draws}`.", ""]
    if d.references:
        lines += ["**Not tuned**: " + ", ".join(
            display_name(c) for c in d.references) + " runs at its default "
            "options (one run costs 10–90× another controller's; tuning it "
            "at the final budget does not fit the study's time): it is marked "
            "*untuned* in every table.", ""]
    lines += ["## Tuning: default vs tuned on the held-out scenario", "",
              f"Σ over the held-out scenarios of the mean {d.objective} "
              f"({METRIC_UNITS.get(d.objective, '')}); *lower / higher*: "
              "held-out scenarios where tuning made it established lower / "
              "higher (≥ 5 % and Holm p < 0.05, paired Wilcoxon over the "
              "draws).", "",
              "| plant | controller | Σ default | Σ tuned | lower | higher |",
              "|---|---|---|---|---|---|"]
    for p in d.plants:
        for c in d.controllers:
            g = dvt[(dvt["plant"] == p) & (dvt["controller"] == c)] \
                if not dvt.empty else dvt
            if g.empty:
                continue
            lines.append(
                f"| {p} | {marked_name(c)} | {f3(g['mean_default'].sum())} |"
                f" {f3(g['mean_tuned'].sum())} | "
                f"{int((g['tuned_vs_default'] < 0).sum())} of {len(g)} | "
                f"{int((g['tuned_vs_default'] > 0).sum())} of {len(g)} |")
    lines += ["", "## Z-FL against each rival, both tuned", "",
              "The claim *tuned Z-FL has a lower "
              f"{d.objective} than the rival on every held-out scenario*, "
              "judged by the rule of `claims.md` "
              "(`zfl_analysis/paper/claims/rule.py`).", "",
              "| plant | rival | verdict | Z-FL lower | rival lower | "
              "counted |", "|---|---|---|---|---|---|"]
    for r in verd.itertuples():
        name = marked_name(r.b) + ("" if r.b_tuned else UNTUNED_MARK)
        lines.append(f"| {r.plant} | {name} | {r.verdict} | {r.zfl_lower} | "
                     f"{r.rival_lower} | {r.counted} of "
                     f"{r.counted + r.not_counted} |")
    lines += ["", "## What was found", ""] + _findings(study, dvt, zvr, verd)
    return "\n".join(lines) + "\n"


def _findings(study, dvt, zvr, verd):
    d = study.design
    f3 = format_number
    out = []
    for p in d.plants if not dvt.empty else ():
        g = dvt[dvt["plant"] == p]
        if g.empty:
            continue
        better = int((g["tuned_vs_default"] < 0).sum())
        worse = int((g["tuned_vs_default"] > 0).sum())
        out.append(f"- **{p}**: tuning lowered {d.objective} on the held-out "
                   f"scenario in {better} and raised it in {worse} of "
                   f"{len(g)} (controller, scenario) cells; the rest show no "
                   "established difference.")
        sums = {c: (g[g["controller"] == c]["mean_tuned"].sum())
                for c in d.controllers if c in set(g["controller"])}
        if sums:
            ranked = sorted(sums, key=sums.get)
            out.append("  Tuned, Σ mean " + d.objective + " over the held-out"
                       " scenarios: " + ", ".join(
                           f"{display_name(c)} {f3(sums[c])}" for c in ranked)
                       + ".")
        v = verd[verd["plant"] == p] if not verd.empty else verd
        if not v.empty:
            parts = [f"{display_name(r.b)}"
                     f"{'' if r.b_tuned else UNTUNED_MARK}: Z-FL lower in "
                     f"{r.zfl_lower}, the rival lower in {r.rival_lower}, "
                     f"neither in {r.counted - r.zfl_lower - r.rival_lower}"
                     f" of {r.counted} ({r.verdict})"
                     for r in v.itertuples()]
            out.append("  Tuned Z-FL against each rival on the held-out "
                       "scenarios (established by the rule): "
                       + "; ".join(parts) + ".")
    if d.budget < 2000:
        out.append(f"- The budget ({d.budget} runs) is small: "
                   "differential evolution ran few generations, so *tuned* "
                   "means *the best of a small search*, and a larger budget "
                   "may change these findings.")
    return out


def write_tuned(study, out):
    """Write every output of `study` into the folder `out`; the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    d = study.design
    files = [write_parameters(study.tunes, out / PARAMETERS_FILE)]
    files.append(_write_table(out / "folds.csv", _folds_table(study)))
    rb = out / "rule_bases"
    for old in rb.glob("*.toml") if rb.is_dir() else ():
        old.unlink()
    for (c, fold), r in study.tunes.items():
        if r.options.get("core_warp"):
            rb.mkdir(exist_ok=True)
            files.append(r.write_rule_base(rb / f"{c}_{fold}.toml"))
    runs = study.runs.copy()
    runs.insert(4, "tuned", runs["controller"].isin(d.controllers))
    files.append(_write_table(out / "test_runs.csv", runs))
    cell_table = cells(study)
    files.append(_write_table(out / "cells.csv", cell_table))
    dvt = default_vs_tuned(study)
    files.append(_write_table(out / "default_vs_tuned.csv", dvt))
    zvr = zfl_vs_rivals(study)
    files.append(_write_table(out / "zfl_vs_rivals.csv", zvr,
                              digit_cols=("a", "b")))
    verd = verdicts(zvr)
    files.append(_write_table(out / "verdicts.csv", verd,
                              digit_cols=("b",)))
    md = out / "tuned.md"
    md.write_text(_summary(study, cell_table, dvt, zvr, verd),
                  encoding="utf-8")
    files.append(md)
    fig = tuned_figure(cell_table, d)
    files += save_figure(fig, out, "tuned_comparison")
    import matplotlib.pyplot as plt
    plt.close(fig)
    cpu = study.cpu_seconds
    t = out / "timings.txt"
    t.write_text(
        f"CPU seconds (summed over tasks; machine-dependent): tuning "
        f"{cpu['tuning']:.1f}, testing {cpu['testing']:.1f}, total "
        f"{cpu['tuning'] + cpu['testing']:.1f}\ntuning by controller: "
        + ", ".join(f"{c} {s:.1f}" for c, s in cpu["by_controller"].items())
        + "\n", encoding="utf-8")
    files.append(t)
    return files

