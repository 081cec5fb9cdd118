"""The files of the physics-plant experiments, made from the grids' results.

The runs themselves are tasks (:mod:`.tasks`); this module turns their
results, in task order, into the tables and figures: Sec. V, kinematic vs
physics, sensitivity check; and the wall-clock record of the distinct
runs (:func:`timings_file`, not committed).
"""
import csv
from collections import defaultdict
from pathlib import Path

import numpy as np

from ...noise import NOISE_LEVELS
from ..reproduce.figure_files import save_figure
from ..._numbers import format_value
from ..catalog import table_digits
from .poses import pose_offset
from .report import (comparison_figure, comparison_md, sec_v_summary_figure,
                     sensitivity_md, _tracking)
from .settings import (COMPARISON_METRICS, CONFIDENCE, CONFIGURATIONS,
                       CSV_HEADER, POSE_BOX, PREFIX, SENSITIVITY_VARIANTS,
                       sensitivity_seeds)
from .runs import pioneer_wheels
from .summary import SUMMARY_HEADER, seed_sums, summary_rows, zfl_verdicts

#: Columns of ``p3dx_runs.csv`` (the per-run table of the comparison grid).
RUNS_HEADER = ("configuration", "plant", "scenario", "controller", "noise",
               "seed", "metric", "value")


def _rows(metrics, scenario, controller, noise, seed):
    return [{"scenario": scenario, "controller": controller, "noise": noise,
             "seed": seed, "metric": m, "value": v}
            for m, v in metrics.items()]


def _save(fig, path):
    """Save `fig` as the PNG `path` and close it; the path."""
    import matplotlib.pyplot as plt

    try:
        return save_figure(fig, Path(path).parent, Path(path).stem,
                           ("png",))[0]
    finally:
        plt.close(fig)


def _write_csv(path, rows, header):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=header, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return path


# ----------------------------------------------------------------- files
def timings_file(out, outcomes):
    """``p3dx_timings.csv``: each distinct run's wall and CPU seconds,
    worker and the controller's wall-clock statistics (NMPC's solve times,
    ms). It differs from run to run, so it is not committed
    (``.gitignore``); the tables hold no timing.

    `outcomes`: ``(RunSpec, RunOutcome)`` pairs.
    """
    keys = list(dict.fromkeys(k for _, o in outcomes for k in o.timings))
    header = ("configuration", "scenario", "controller", "noise", "seed",
              "plant", "run", "seconds", "cpu_seconds", "worker") + tuple(keys)
    rows = [{"configuration": CONFIGURATIONS[int(s.real_robot)][0],
             "scenario": s.scenario, "controller": s.controller,
             "noise": s.noise, "seed": s.seed, "plant": s.plant,
             "run": s.label, "seconds": f"{o.seconds:.4g}",
             "cpu_seconds": f"{o.cpu_seconds:.4g}", "worker": o.worker,
             **{k: format_value(o.timings.get(k, float("nan")))
                for k in keys}} for s, o in outcomes]
    return _write_csv(out / f"{PREFIX}timings.csv", rows, header)


def _speed_limit():
    from ...systems.p3dx import p3dx_plant

    g = p3dx_plant(dt=1.0).physics.geometry
    return g.wheel_speed_limit * g.wheel_radius


def _written(value, controller):
    """`value` as the tables write it, read back (the summaries are
    computed from the committed digits)."""
    return float(format_value(value, table_digits(controller)))


def sec_v_files(out, results, seeds):
    """Files of the Sec. V grid; `results` in task order. ``(rows, files)``."""
    rows, clean = [], defaultdict(list)
    for r in results:
        t = r.task
        rows += _rows(r.metrics, t.scenario, t.controller, t.noise, t.seed)
        if r.result is not None:
            clean[t.scenario].append(r.result)
    files = [_write_csv(out / f"{PREFIX}metrics.csv",
                        [{**r, "value": format_value(
                            r["value"], table_digits(r["controller"]))}
                         for r in rows], CSV_HEADER)]
    for s, runs in clean.items():
        files.append(_save(_tracking(runs, (
            f"MuJoCo Pioneer 3DX, paper Sec. V settings: {s}\n(noise none, "
            "h = 1 s, start heading 0, omega_max = 6 rpm; seed 0: the "
            "paper's start pose)"), _speed_limit()),
            out / f"{PREFIX}fig_tracking_{s}.png"))
    written = [{**r, "value": _written(r["value"], r["controller"])}
               for r in rows]
    for noise in NOISE_LEVELS:
        files.append(_save(sec_v_summary_figure(written, noise, seeds),
                           out / f"{PREFIX}fig_summary_{noise}.png"))
    return rows, files


def start_poses_file(out, seeds):
    """``p3dx_start_poses.csv``: each seed's offset from the paper's pose."""
    rows = [dict(zip(("seed", "dx", "dy", "dtheta"),
                     (k, *(format_value(v) for v in pose_offset(k)))))
            for k in range(seeds)]
    return _write_csv(out / f"{PREFIX}start_poses.csv", rows,
                      ("seed", "dx", "dy", "dtheta"))


def comparison_files(out, controllers, scenarios, seeds, results,
                     sensitivity_results):
    """Files of the kinematic-vs-physics grid and the sensitivity check:
    the per-run table, the summary (mean, CI, n per cell), the mean table,
    the Markdown report, the figures."""
    geometry = pioneer_wheels()
    values = defaultdict(list)   # (config, s, c, noise, metric, plant) -> [v]
    clean_50ms = defaultdict(list)
    per_run = []
    for r in results:
        t = r.task
        label = CONFIGURATIONS[int(t.real_robot)][0]
        for m, v in r.metrics.items():
            values[label, t.scenario, t.controller, t.noise, m,
                   t.plant].append(v)
            if m in COMPARISON_METRICS:
                per_run.append({
                    "configuration": label, "plant": t.plant,
                    "scenario": t.scenario, "controller": t.controller,
                    "noise": t.noise, "seed": t.seed, "metric": m,
                    "value": _written(v, t.controller)})
        if r.result is not None:
            clean_50ms[t.scenario].append(r.result)
    table = _comparison_table(values)
    header = ("configuration", "scenario", "controller", "noise", "metric",
              "kinematic", "physics", "seeds")
    files = [_write_csv(out / f"{PREFIX}kinematic_vs_physics.csv",
                        [{**r, "kinematic": format_value(
                            r["kinematic"], table_digits(r["controller"])),
                          "physics": format_value(
                              r["physics"], table_digits(r["controller"]))}
                         for r in table], header)]
    files.append(_write_csv(out / f"{PREFIX}runs.csv", [
        {**r, "value": format_value(r["value"], table_digits(
            r["controller"]))} for r in per_run], RUNS_HEADER))
    sums = seed_sums(per_run, scenarios)
    summary = summary_rows(per_run + sums)
    files.append(_write_csv(out / f"{PREFIX}summary.csv", [
        {**r, **{k: format_value(r[k], table_digits(r["controller"]))
                 for k in ("mean", "sd", "ci_low", "ci_high")}}
        for r in summary], SUMMARY_HEADER))
    files.append(start_poses_file(out, seeds))
    verdicts = {config: {plant: zfl_verdicts(
        [r for r in per_run + sums if r["configuration"] == config
         and r["plant"] == plant], controllers)
        for plant in ("unicycle", "p3dx")} for config, _ in CONFIGURATIONS}
    md = out / f"{PREFIX}kinematic_vs_physics.md"
    text = comparison_md(summary, verdicts, controllers, scenarios, seeds,
                         POSE_BOX, CONFIDENCE, geometry)
    files.append(md)
    files.append(_save(comparison_figure(summary, controllers, scenarios,
                                         seeds),
                       out / f"{PREFIX}fig_kinematic_vs_physics.png"))
    for s, runs in clean_50ms.items():
        files.append(_save(_tracking(runs, (
            f"MuJoCo Pioneer 3DX, paper Sec. IV settings: {s}\n(noise none, "
            "h = 0.05 s, start heading -pi; seed 0: the paper's start "
            "pose)"), _speed_limit()),
            out / f"{PREFIX}fig_tracking_{s}_50ms.png"))
    kinematic = [{**r, "configuration": "kinematic unicycle"} for r in sums
                 if r["seed"] < sensitivity_seeds(seeds)
                 and r["configuration"] == CONFIGURATIONS[0][0]
                 and r["plant"] == "unicycle" and r["noise"] == "none"]
    sensitivity = _sensitivity(kinematic, sensitivity_results, scenarios)
    files.append(_write_csv(
        out / f"{PREFIX}sensitivity.csv",
        [{"variant": v, "controller": c, "n": x["n"],
          **{k: format_value(x[k], table_digits(c))
             for k in ("mean", "ci_low", "ci_high")}}
         for v, row in sensitivity.items() for c, x in row.items()],
        ("variant", "controller", "n", "mean", "ci_low", "ci_high")))
    md.write_text(text + sensitivity_md(sensitivity, controllers, scenarios,
                                        sensitivity_seeds(seeds)),
                  encoding="utf-8")
    return files


def _sensitivity(kinematic, results, scenarios):
    """Noise-free h = 0.05 s IAE_D summed over the scenarios per seed,
    summarised per variant (the kinematic row first, then in the order of
    :data:`SENSITIVITY_VARIANTS`) and controller: ``{variant: {controller:
    summary row}}``."""
    rows = list(kinematic)
    for r in results:
        t = r.task
        rows.append({"configuration": SENSITIVITY_VARIANTS[t.variant][0],
                     "plant": "p3dx", "scenario": t.scenario,
                     "controller": t.controller, "noise": "none",
                     "seed": t.seed, "metric": "IAE_D",
                     "value": _written(r.metrics["IAE_D"], t.controller)})
    sums = [r for r in rows if r["scenario"] == "sum"] + seed_sums(
        [r for r in rows if r["scenario"] != "sum"], scenarios)
    table = {}
    for cell in summary_rows(sums):
        table.setdefault(cell["configuration"], {})[cell["controller"]] = cell
    return table


def _comparison_table(values):
    keys = sorted({k[:5] for k in values}, key=lambda k: (
        [c[0] for c in CONFIGURATIONS].index(k[0]), k[1:]))
    return [{"configuration": k[0], "scenario": k[1], "controller": k[2],
             "noise": k[3], "metric": k[4],
             "kinematic": float(np.mean(values[(*k, "unicycle")])),
             "physics": float(np.mean(values[(*k, "p3dx")])),
             "seeds": len(values[(*k, "p3dx")])} for k in keys]
