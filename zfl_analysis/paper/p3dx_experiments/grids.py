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
from .report import (_comparison_figure, _comparison_md, _lookup,
                     _sensitivity_md, _tracking)
from .settings import (CONFIGURATIONS, CSV_HEADER, PREFIX,
                       SENSITIVITY_VARIANTS)
from .runs import pioneer_wheels


def _rows(metrics, scenario, controller, noise, seed):
    return [{"scenario": scenario, "controller": controller, "noise": noise,
             "seed": seed, "metric": m, "value": v}
            for m, v in metrics.items()]


def _save(fig, path):
    return save_figure(fig, Path(path).parent, Path(path).stem, ("png",))[0]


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


def sec_v_files(out, results, seeds):
    """Files of the Sec. V grid; `results` in task order. ``(rows, files)``."""
    from ...figures import metrics_bar_figure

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
            "h = 1 s, start heading 0, omega_max = 6 rpm)"), _speed_limit()),
            out / f"{PREFIX}fig_tracking_{s}.png"))
    spread = f", mean ± sd over {seeds} seeds" if seeds > 1 else ""
    for noise in NOISE_LEVELS:
        files.append(_save(metrics_bar_figure(rows, noise=noise, title=(
            f"MuJoCo Pioneer 3DX, Sec. V settings (h = 1 s, omega_max = 6 "
            f"rpm): tracking metrics, noise {noise}"
            + ("" if noise == "none" else spread))),
            out / f"{PREFIX}fig_summary_{noise}.png"))
    return rows, files


def comparison_files(out, controllers, scenarios, seeds, results,
                     sensitivity_results):
    """Files of the kinematic-vs-physics grid and the sensitivity check."""
    geometry = pioneer_wheels()
    values = defaultdict(list)   # (config, s, c, noise, metric, plant) -> [v]
    clean_50ms = defaultdict(list)
    for r in results:
        t = r.task
        label = CONFIGURATIONS[int(t.real_robot)][0]
        for m, v in r.metrics.items():
            values[label, t.scenario, t.controller, t.noise, m,
                   t.plant].append(v)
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
    md = out / f"{PREFIX}kinematic_vs_physics.md"
    md.write_text(_comparison_md(table, controllers, scenarios, seeds,
                                 geometry), encoding="utf-8")
    files.append(md)
    files.append(_save(_comparison_figure(table, controllers, scenarios),
                       out / f"{PREFIX}fig_kinematic_vs_physics.png"))
    for s, runs in clean_50ms.items():
        files.append(_save(_tracking(runs, (
            f"MuJoCo Pioneer 3DX, paper Sec. IV settings: {s}\n(noise none, "
            "h = 0.05 s, start heading -pi)"), _speed_limit()),
            out / f"{PREFIX}fig_tracking_{s}_50ms.png"))
    index = _lookup(table)
    sensitivity = {"kinematic unicycle": {
        c: sum(index[CONFIGURATIONS[0][0], s, c, "none", "IAE_D"]["kinematic"]
               for s in scenarios) for c in controllers},
        **_sensitivity(controllers, sensitivity_results)}
    files.append(_write_csv(
        out / f"{PREFIX}sensitivity.csv",
        [{"variant": v, "controller": c,
          "sum_IAE_D": format_value(x, table_digits(c))}
         for v, row in sensitivity.items() for c, x in row.items()],
        ("variant", "controller", "sum_IAE_D")))
    md.write_text(md.read_text(encoding="utf-8")
                  + _sensitivity_md(sensitivity, controllers, scenarios),
                  encoding="utf-8")
    return files


def _sensitivity(controllers, results):
    """Noise-free h = 0.05 s IAE_D summed over the scenarios, per variant
    (in the order of :data:`SENSITIVITY_VARIANTS`)."""
    table = {}
    for r in results:
        label = SENSITIVITY_VARIANTS[r.task.variant][0]
        row = table.setdefault(label, dict.fromkeys(controllers, 0.0))
        row[r.task.controller] += r.metrics["IAE_D"]
    return table


def _comparison_table(values):
    keys = sorted({k[:5] for k in values}, key=lambda k: (
        [c[0] for c in CONFIGURATIONS].index(k[0]), k[1:]))
    return [{"configuration": k[0], "scenario": k[1], "controller": k[2],
             "noise": k[3], "metric": k[4],
             "kinematic": float(np.mean(values[(*k, "unicycle")])),
             "physics": float(np.mean(values[(*k, "p3dx")])),
             "seeds": len(values[(*k, "p3dx")])} for k in keys]
