"""The tables of a reproduction: metric CSVs, summary, paired-test tables."""
import csv
import math
from pathlib import Path

from ..._numbers import format_number, format_value
from ...metric_tables import metrics_table
from ...metrics import PAPER_METRICS
from ...noise import NOISE_LEVELS
from ..catalog import marked_name, table_digits
from .grid import CSV_HEADER
from .transient import UNITS

#: The file of wall-clock timings (in ``.gitignore``; every other table is
#: a pure function of the grid).
TIMINGS_FILE = "timings.csv"


# ----------------------------------------------------------------- writing
def write_metrics_csv(path, rows):
    """Long-form table; values with the controller's significant digits
    (:func:`~zfl_analysis.paper.catalog.table_digits`: 6, NMPC 4;
    :func:`~zfl_analysis._numbers.format_value`).

    `rows` (long-form dicts, :func:`~.runner.rows_of`) go through
    :func:`zfl_analysis.metrics_table`; the file is the table's
    :data:`~.grid.CSV_HEADER` columns, values formatted, written by
    :meth:`pandas.DataFrame.to_csv` (the same bytes as the ``csv`` module
    wrote before: ``tests/test_outputs.py``)."""
    import pandas as pd

    table = metrics_table(rows, units=UNITS)
    if table.empty:
        table = pd.DataFrame(columns=CSV_HEADER)
    digits = {c: table_digits(c) for c in dict.fromkeys(table["controller"])}
    out = table.loc[:, list(CSV_HEADER)].copy()
    out["value"] = [format_value(v, digits[c]) for v, c in
                    zip(table["value"], table["controller"])]
    out.to_csv(path, index=False, lineterminator="\n")
    return Path(path)


def read_metrics_table(path):
    """A table written by :func:`write_metrics_csv` as a long-form
    :class:`pandas.DataFrame` (``seed`` int, ``value`` float, read back
    exactly as written; ``noise`` ``"none"`` stays a string)."""
    import pandas as pd

    table = pd.read_csv(
        path, dtype={"scenario": str, "controller": str, "noise": str,
                     "seed": int, "metric": str, "value": str},
        keep_default_na=False, encoding="utf-8")
    # Python's float() of the text: exact whatever pandas' float parser
    table["value"] = [float(v) for v in table["value"]]
    return table


def read_metrics_csv(path):
    """Rows of a table written by :func:`write_metrics_csv` (values float)."""
    return read_metrics_table(path).to_dict("records")


def is_timing(key):
    """Whether a controller statistic is a wall-clock time (e.g. NMPC's
    ``solve_time_median_ms``): those go to the uncommitted timings file."""
    return "time" in key


def write_run_statistics(path, results):
    """What controllers report besides metrics, without wall-clock times
    (e.g. NMPC's ``solver_failures``), one row per run that reports any."""
    keys = list(dict.fromkeys(k for r in results for k in r.statistics
                              if not is_timing(k)))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", "scenario", "controller", "noise", "seed"]
                   + keys)
        for r in results:
            if any(k in r.statistics for k in keys):
                t = r.task
                digits = table_digits(t.controller)
                w.writerow([t.config, t.scenario, t.controller, t.noise,
                            t.seed] + [format_value(r.statistics.get(
                                k, math.nan), digits) for k in keys])
    return Path(path)


def write_timings(path, results):
    """Wall-clock record of every run: its wall and CPU seconds, worker
    (``host:pid``)
    and the controller's own timings (NMPC solve times, ms). It differs
    from run to run, so it is not committed (``.gitignore``)."""
    keys = list(dict.fromkeys(k for r in results for k in r.statistics
                              if is_timing(k)))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", "scenario", "controller", "noise", "seed",
                    "seconds", "cpu_seconds", "worker"] + keys)
        for r in results:
            t = r.task
            w.writerow([t.config, t.scenario, t.controller, t.noise, t.seed,
                        f"{r.seconds:.4g}", f"{r.cpu_seconds:.4g}", r.worker]
                       + [format_value(r.statistics.get(k, math.nan))
                          for k in keys])
    return Path(path)


def _ordered_metrics(rows):
    names = list(dict.fromkeys(r["metric"] for r in rows))
    first = [m for m in PAPER_METRICS if m in names]
    return first + [m for m in names if m not in first]


def write_summary_md(path, rows, controllers, scenarios, title, seeds):
    """Mean ± 95 % CI over seeds per scenario × controller × noise × metric."""
    from ...statistics import mean_ci

    values = {}
    for r in rows:
        values.setdefault((r["scenario"], r["controller"], r["noise"],
                           r["metric"]), []).append(float(r["value"]))
    metrics = _ordered_metrics(rows)
    noises = [n for n in NOISE_LEVELS if any(r["noise"] == n for r in rows)]
    lines = [f"# Metric summary — {title}", "",
             "Mean ± half-width of the 95 % Student-t confidence interval "
             f"of the mean over seeds (noise-free: one deterministic run; "
             f"noisy: {seeds} seeds, 0…{seeds - 1}). Lower is better for "
             "every error metric. Columns: the paper's four controllers, "
             "then the extras (marked †, not in the paper). Metrics and "
             "units: see the end of the file; `overshoot_*`, `sse_*` are "
             "our reading of the paper's undefined \"overshoot\" and "
             "\"steady-state error\" (`zfl_analysis.paper.reproduce."
             "transient_metrics`).", ""]
    heads = [marked_name(c)
             for c in controllers]
    for noise in noises:
        delta = NOISE_LEVELS[noise]
        lines += [f"## Noise {noise} (δ = {delta:g} rad/s)", ""]
        for s in scenarios:
            lines += [f"### {s} — noise {noise}", "",
                      "| metric | unit | " + " | ".join(heads) + " |",
                      "|---|---|" + "---:|" * len(heads)]
            for m in metrics:
                cells = []
                for c in controllers:
                    v = values.get((s, c, noise, m))
                    if not v:
                        cells.append("–")
                        continue
                    mean, half = mean_ci(v)
                    cells.append(format_number(mean) if len(v) == 1 or
                                 math.isnan(half)
                                 else f"{format_number(mean)} ± {format_number(half, 2)}")
                lines.append(f"| {m} | {UNITS.get(m, '')} | "
                             + " | ".join(cells) + " |")
            lines.append("")
    lines += ["## Metrics", "",
              "IAE_xy = ∫(|X_e|+|Y_e|)dt, IAE_D = ∫D dt (eqs. 18–19, "
              "trapezoidal); MAE_xy = max(max|X_e|, max|Y_e|), max_D = "
              "max D (eqs. 20–21); RMSE_D = √(mean D²) (eq. 22); mean_v, "
              "std_v: mean and standard deviation of the commanded speed; "
              "TV_v, TV_omega: total variation Σ|Δv|, Σ|Δω|; std_omega; "
              "overshoot_x/y: largest swing of X_e/Y_e past zero after the "
              "initial error; sse_x/y: mean |X_e|/|Y_e| over the last 20 % "
              "of the run; *_v_ground: the same statistics of the speed over "
              "ground |Δp|/h the robot achieved (the commanded v of FL-PID, "
              "which has no bound, exceeds what the clipped wheels deliver).",
              ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)


STATISTICS_HEADER = ("scenario", "noise", "metric", "a", "b", "group", "n",
                     "mean_a", "mean_b", "mean_diff", "rel_diff", "ci_low",
                     "ci_high", "wilcoxon", "p", "p_holm", "rank_biserial",
                     "cohen_dz", "a_lower")


def write_statistics(csv_path, md_path, comparisons, title, seeds):
    """All paired comparisons (CSV; each with the significant digits of
    its less precise controller) and the paper metrics' ones (Markdown)."""
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(STATISTICS_HEADER)
        for c in comparisons:
            # a comparison is known to the precision of its less precise
            # side (NMPC: 4 digits)
            digits = table_digits(c["a"], c["b"])
            w.writerow([c[k] if isinstance(c[k], (str, int))
                        else format_value(c[k], digits)
                        for k in STATISTICS_HEADER])
    rivals = list(dict.fromkeys(c["b"] for c in comparisons))
    heads = [marked_name(b) for b in rivals]
    lines = [f"# Paired tests: Z-FL against every other controller — {title}",
             "",
             f"Per scenario, noise level and metric: Z-FL and the rival on "
             f"the same {seeds} seeds (same noise realisation). Cell: "
             "relative difference of the means `mean(Z-FL)/mean(rival) − 1` "
             "(negative: Z-FL lower, i.e. better for an error metric), the "
             "Holm-adjusted two-sided Wilcoxon signed-rank p-value, and the "
             "matched-pairs rank-biserial correlation r (−1: Z-FL lower on "
             "every seed). **Bold**: Holm p < 0.05. Holm families: the "
             "paper's baselines (FL, FL-Type 2, FL-PID) of one cell, and "
             "separately the extras (†). Exact 10-seed minimum p is "
             "0.00195. All comparisons and all metrics, with bootstrap "
             "95 % CIs of the mean difference and Cohen's d_z, are in "
             "`statistics.csv`.", ""]
    for noise in ("low", "high"):
        cells = [c for c in comparisons if c["noise"] == noise]
        if not cells:
            continue
        lines += [f"## Noise {noise}", ""]
        for s in dict.fromkeys(c["scenario"] for c in cells):
            lines += [f"### {s} — noise {noise}", "",
                      "| metric | " + " | ".join(heads) + " |",
                      "|---|" + "---:|" * len(heads)]
            metrics = [m for m in PAPER_METRICS + ("overshoot_x",
                       "overshoot_y", "sse_x", "sse_y", "mean_v_ground",
                       "std_v_ground", "TV_v_ground")
                       if any(c["metric"] == m and c["scenario"] == s
                              for c in cells)]
            for m in metrics:
                row = []
                for b in rivals:
                    c = next((c for c in cells if c["scenario"] == s and
                              c["metric"] == m and c["b"] == b), None)
                    if c is None:
                        row.append("–")
                        continue
                    txt = (f"{100 * c['rel_diff']:+.0f} % (p={c['p_holm']:.3g}"
                           f", r={c['rank_biserial']:+.2f})")
                    row.append(f"**{txt}**" if c["p_holm"] < 0.05 else txt)
                lines.append(f"| {m} | " + " | ".join(row) + " |")
            lines.append("")
    Path(md_path).write_text("\n".join(lines), encoding="utf-8")
    return Path(csv_path), Path(md_path)
