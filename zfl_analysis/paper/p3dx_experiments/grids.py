"""The physics-plant grids: Sec. V, kinematic vs physics, sensitivity check."""
import csv
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

from ...experiment import run
from ...noise import NOISE_LEVELS
from ...scenarios import scenario as make_scenario
from ..reproduce.runner import RunFailed
from .report import (_comparison_figure, _comparison_md, _lookup,
                     _sensitivity_md, _tracking)
from .settings import (CONFIGURATIONS, CSV_HEADER, PREFIX,
                       SENSITIVITY_VARIANTS, sec_v_options)


_SIM_SECONDS = [0.0]


def _run(controller, scenario, **kwargs):
    """:func:`zfl_analysis.run`, its wall time added to the tally.

    Raises
    ------
    RunFailed
        Naming the run, if it raises an :class:`Exception`.
    """
    start = time.perf_counter()
    try:
        return run(controller, scenario, **kwargs)
    except Exception as exc:
        plant = kwargs.get("plant", "unicycle")
        raise RunFailed(
            f"{controller} {getattr(scenario, 'name', scenario)} noise "
            f"{kwargs.get('noise', 'none')} seed {kwargs.get('seed', 0)} on "
            f"{plant if isinstance(plant, str) else 'a p3dx variant'}"
            f"{' (real-robot settings)' if kwargs.get('real_robot') else ''}",
            exc) from exc
    finally:
        _SIM_SECONDS[0] += time.perf_counter() - start


def _seeds_of(noise, seeds):
    return [0] if NOISE_LEVELS[noise] == 0 else list(range(seeds))


def _rows(res, scenario, controller, noise, seed):
    return [{"scenario": scenario, "controller": controller, "noise": noise,
             "seed": seed, "metric": m, "value": v}
            for m, v in res.metrics.items()]


def _save(fig, path):
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path


def _write_csv(path, rows, header):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=header, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return path


# ----------------------------------------------------------------- grids
def _speed_limit():
    from ...systems.p3dx import p3dx_plant

    g = p3dx_plant(dt=1.0).physics.geometry
    return g.wheel_speed_limit * g.wheel_radius


def _sec_v(out, controllers, scenarios, seeds, log):
    from ...figures import metrics_bar_figure

    rows, clean, runs = [], defaultdict(list), 0
    for s in scenarios:
        for c in controllers:
            for noise in NOISE_LEVELS:
                for seed in _seeds_of(noise, seeds):
                    log(f"[Sec. V, p3dx] {c} {s} {noise} seed {seed}")
                    res = _run(c, s, noise=noise, seed=seed, real_robot=True,
                              plant="p3dx", **sec_v_options(c))
                    runs += 1
                    rows += _rows(res, s, c, noise, seed)
                    if NOISE_LEVELS[noise] == 0:
                        clean[s].append(res)
    files = [_write_csv(out / f"{PREFIX}metrics.csv",
                        [{**r, "value": repr(float(r["value"]))}
                         for r in rows], CSV_HEADER)]
    for s, results in clean.items():
        files.append(_save(_tracking(results, (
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
    return runs, rows, files


def _comparison(out, controllers, scenarios, seeds, log):
    from ...systems.p3dx import p3dx_plant
    from ...systems.unicycle import WheelGeometry

    g = p3dx_plant(dt=0.05).physics.geometry      # the physics plant's
    geometry = WheelGeometry(g.track, g.wheel_radius, g.wheel_speed_limit)
    values = defaultdict(list)   # (config, s, c, noise, metric, plant) -> [v]
    clean_50ms = defaultdict(list)
    runs = 0
    for label, real_robot in CONFIGURATIONS:
        for s in scenarios:
            for c in controllers:
                for noise in NOISE_LEVELS:
                    for seed in _seeds_of(noise, seeds):
                        log(f"[{label}] {c} {s} {noise} seed {seed}: "
                            "unicycle, p3dx")
                        options = sec_v_options(c) if real_robot else {}
                        for plant in ("unicycle", "p3dx"):
                            res = _run(c, s, noise=noise, seed=seed,
                                       real_robot=real_robot, plant=plant,
                                       geometry=geometry, **options)
                            runs += 1
                            for m, v in res.metrics.items():
                                values[label, s, c, noise, m, plant].append(v)
                            if (plant == "p3dx" and not real_robot
                                    and NOISE_LEVELS[noise] == 0):
                                clean_50ms[s].append(res)
    table = _comparison_table(values)
    header = ("configuration", "scenario", "controller", "noise", "metric",
              "kinematic", "physics", "seeds")
    files = [_write_csv(out / f"{PREFIX}kinematic_vs_physics.csv",
                        [{**r, "kinematic": repr(r["kinematic"]),
                          "physics": repr(r["physics"])} for r in table],
                        header)]
    md = out / f"{PREFIX}kinematic_vs_physics.md"
    md.write_text(_comparison_md(table, controllers, scenarios, seeds,
                                 geometry), encoding="utf-8")
    files.append(md)
    files.append(_save(_comparison_figure(table, controllers, scenarios),
                       out / f"{PREFIX}fig_kinematic_vs_physics.png"))
    for s, results in clean_50ms.items():
        files.append(_save(_tracking(results, (
            f"MuJoCo Pioneer 3DX, paper Sec. IV settings: {s}\n(noise none, "
            "h = 0.05 s, start heading -pi)"), _speed_limit()),
            out / f"{PREFIX}fig_tracking_{s}_50ms.png"))
    sens_runs, sensitivity = _sensitivity(controllers, scenarios, log)
    index = _lookup(table)
    sensitivity = {"kinematic unicycle": {
        c: sum(index[CONFIGURATIONS[0][0], s, c, "none", "IAE_D"]["kinematic"]
               for s in scenarios) for c in controllers}, **sensitivity}
    files.append(_write_csv(
        out / f"{PREFIX}sensitivity.csv",
        [{"variant": v, "controller": c, "sum_IAE_D": repr(x)}
         for v, row in sensitivity.items() for c, x in row.items()],
        ("variant", "controller", "sum_IAE_D")))
    md.write_text(md.read_text(encoding="utf-8")
                  + _sensitivity_md(sensitivity, controllers, scenarios),
                  encoding="utf-8")
    return runs + sens_runs, files


def _sensitivity(controllers, scenarios, log):
    """Noise-free h = 0.05 s IAE_D summed over `scenarios`, per variant."""
    from ...systems.p3dx import p3dx_plant

    table, runs = {}, 0
    for label, options, dx in SENSITIVITY_VARIANTS:
        row = dict.fromkeys(controllers, 0.0)
        for s in scenarios:
            sc = make_scenario(s)
            x0, y0, th0 = sc.initial_pose
            sc = replace(sc, initial_pose=(x0 + dx, y0, th0))
            for c in controllers:
                log(f"[sensitivity: {label}] {c} {s}")
                res = _run(c, sc, plant=p3dx_plant(dt=sc.h, **options))
                row[c] += res.metrics["IAE_D"]
                runs += 1
        table[label] = row
    return runs, table


def _comparison_table(values):
    keys = sorted({k[:5] for k in values}, key=lambda k: (
        [c[0] for c in CONFIGURATIONS].index(k[0]), k[1:]))
    return [{"configuration": k[0], "scenario": k[1], "controller": k[2],
             "noise": k[3], "metric": k[4],
             "kinematic": float(np.mean(values[(*k, "unicycle")])),
             "physics": float(np.mean(values[(*k, "p3dx")])),
             "seeds": len(values[(*k, "p3dx")])} for k in keys]
