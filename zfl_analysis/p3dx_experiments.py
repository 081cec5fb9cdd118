"""The paper's experiments on the MuJoCo Pioneer 3DX (``reproduce --plant p3dx``).

:func:`reproduce_p3dx` writes, into one directory, files prefixed ``p3dx_``:

- **Sec. V on the physics plant** (the paper's Figs. 17-24): every
  controller x the five references x noise none/low/high, with the
  real-robot settings (h = 1 s, start heading 0,
  ``zfl.scenario(name, real_robot=True)``) and the options
  ``docs/method.md`` prescribes for h = 1 s (:data:`SEC_V_OPTIONS`:
  ``omega_max="rpm"`` wherever a controller takes it, §3; Kanayama's
  h = 1 s gains, §11).  ``p3dx_metrics.csv`` (long form, as
  ``metrics.csv``), ``p3dx_fig_tracking_<scenario>.png`` (noise-free,
  Figs. 17-21) and ``p3dx_fig_summary_<noise>.png`` (Figs. 22-24).
- **Kinematic vs physics**: the same grid on both plants, for the
  simulation configuration (h = 0.05 s, heading -pi, Sec. IV; each
  controller's defaults) and, for reference, the real-robot one (the
  Sec. V options above).  The
  kinematic unicycle gets the physics plant's wheel geometry, so only the
  physics differs.  ``p3dx_kinematic_vs_physics.csv`` (mean over seeds of
  every metric) and ``.md`` (IAE_D, RMSE_D, max_D and the rankings),
  ``p3dx_fig_kinematic_vs_physics.png`` and the noise-free 50 ms runs on
  the physics plant, ``p3dx_fig_tracking_<scenario>_50ms.png``.
  The table ends with a sensitivity check (``p3dx_sensitivity.csv``): the
  noise-free 50 ms grid again with one plant parameter changed at a time.

Everything is a pure function of names and seeds; nothing is cached.
"""
import csv
import inspect
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

from .experiment import run
from .noise import NOISE_LEVELS
from .scenarios import SCENARIOS, scenario as make_scenario

__all__ = ["reproduce_p3dx", "cmd_reproduce_p3dx", "SEC_V_OPTIONS",
           "sec_v_options", "COMPARISON_METRICS", "kendall_tau"]

PREFIX = "p3dx_"
#: Header of ``p3dx_metrics.csv`` (the long form of ``metrics.csv``).
CSV_HEADER = ("scenario", "controller", "noise", "seed", "metric", "value")
#: ``--quick``: scenarios and seeds.
QUICK_SCENARIOS, QUICK_SEEDS = ("line", "circle"), 1
#: Seeds of each noisy level unless ``--seeds`` says otherwise.
DEFAULT_SEEDS = 3
#: Options of the Sec. V grid (docs/method.md §3 and §11): ``omega_max``
#: for every controller whose factory takes it, extra ones by name.
SEC_V_OPTIONS = {"omega_max": "rpm",
                 "kanayama": {"K_x": 0.5, "K_y": 4.0, "K_theta": 4.0}}
#: Metrics of the comparison table (all metrics go to the CSV).
COMPARISON_METRICS = ("IAE_D", "RMSE_D", "max_D")
#: The two configurations compared: (label, real_robot).
CONFIGURATIONS = (("h = 0.05 s (Sec. IV)", False),
                  ("h = 1 s (Sec. V settings)", True))


def _takes(controller, option):
    from .systems import controllers as registry

    factory = registry._FACTORIES.get(controller)
    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False
    return option in params or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())


def sec_v_options(controller):
    """``zfl.run`` options of `controller` in the Sec. V grid."""
    options = {}
    if _takes(controller, "omega_max"):
        options["omega_max"] = SEC_V_OPTIONS["omega_max"]
    options.update(SEC_V_OPTIONS.get(controller, {}))
    return options


_SIM_SECONDS = [0.0]


def _run(*args, **kwargs):
    """:func:`zfl_analysis.run`, its wall time added to the tally."""
    start = time.perf_counter()
    try:
        return run(*args, **kwargs)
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


def _tracking(results, title, speed_limit):
    """The tracking figure, the velocity panel cut at what the wheels reach.

    An unbounded controller's commands (FL-PID's reach tens of m/s at
    h = 1 s) would flatten everyone else's; the wheel clip caps the real
    speed at ``speed_limit`` (m/s) anyway.
    """
    from .figures import tracking_figure

    fig = tracking_figure(results, title=title)
    ax_v = fig.axes[3]
    v = np.concatenate([r.signal("v") for r in results])
    cap = 1.08 * speed_limit
    off = np.abs(v) > cap
    if off.any():
        ax_v.set_ylim(max(v.min(), -cap) - 0.05, min(v.max(), cap) + 0.05)
        names = sorted({r.controller for r in results
                        if np.any(np.abs(r.signal("v")) > cap)})
        ax_v.set_title(f"Linear velocity command (axis cut at ±{cap:.2f} "
                       f"m/s; larger commands from {', '.join(names)}; the "
                       f"wheels reach at most {speed_limit:.2f} m/s)",
                       fontsize="medium")
    else:
        ax_v.set_title("Linear velocity command", fontsize="medium")
    return fig


def _write_csv(path, rows, header):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=header, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return path


def kendall_tau(a, b):
    """Kendall's tau between two orderings of the same names (-1 .. 1)."""
    pos_a = {n: i for i, n in enumerate(a)}
    pos_b = {n: i for i, n in enumerate(b)}
    names = list(a)
    pairs = [(p, q) for i, p in enumerate(names) for q in names[i + 1:]]
    if not pairs:
        return 1.0
    agree = sum(np.sign(pos_a[p] - pos_a[q]) == np.sign(pos_b[p] - pos_b[q])
                for p, q in pairs)
    return float(2 * agree / len(pairs) - 1)


# ----------------------------------------------------------------- grids
def _speed_limit():
    from .systems.p3dx import p3dx_plant

    g = p3dx_plant(dt=1.0).physics.geometry
    return g.wheel_speed_limit * g.wheel_radius


def _sec_v(out, controllers, scenarios, seeds, log):
    from .figures import metrics_bar_figure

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
    from .systems.p3dx import p3dx_plant
    from .systems.unicycle import WheelGeometry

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


#: Variants of the sensitivity check: (label, p3dx_plant options, shift of
#: the start position along x in m).
SENSITIVITY_VARIANTS = (
    ("defaults", {}, 0.0),
    ("torque limit 1 N m", {"torque_limit": 1.0}, 0.0),
    ("torque limit 3 N m", {"torque_limit": 3.0}, 0.0),
    ("friction 0.6", {"friction": 0.6}, 0.0),
    ("servo gain kv = 5", {"velocity_gain": 5.0}, 0.0),
    ("chassis 12 kg", {"mass": 12.0}, 0.0),
    ("physics step 5 ms", {"timestep": 0.005}, 0.0),
    ("defaults, start 1 µm further along x", {}, 1e-6),
)


def _sensitivity(controllers, scenarios, log):
    """Noise-free h = 0.05 s IAE_D summed over `scenarios`, per variant."""
    from .systems.p3dx import p3dx_plant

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


def _sensitivity_md(table, controllers, scenarios):
    lines = ["", "## Sensitivity to the physical parameters", "",
             "Noise-free, h = 0.05 s, each controller with its defaults: "
             f"IAE_D (m·s) summed over {', '.join(scenarios)}, for one "
             "plant parameter changed at a time (the others at their "
             "defaults); the kinematic row is the exact unicycle with the "
             "same wheels. In brackets: the rank among the controllers. The "
             "last row moves the start by 1 µm: where it changes a number "
             "as much as a physical parameter does, that number is set by "
             "the closed loop's sensitivity to its initial state (hunting "
             "about the heading), not by the parameter.", "",
             "| plant | " + " | ".join(controllers) + " |",
             "|---|" + "---|" * len(controllers)]
    for label, row in table.items():
        order = sorted(controllers, key=lambda c: (row[c], c))
        lines.append(f"| {label} | " + " | ".join(
            f"{_fmt(row[c])} ({order.index(c) + 1})" for c in controllers)
            + " |")
    lines.append("")
    return "\n".join(lines)


def _comparison_table(values):
    keys = sorted({k[:5] for k in values}, key=lambda k: (
        [c[0] for c in CONFIGURATIONS].index(k[0]), k[1:]))
    return [{"configuration": k[0], "scenario": k[1], "controller": k[2],
             "noise": k[3], "metric": k[4],
             "kinematic": float(np.mean(values[(*k, "unicycle")])),
             "physics": float(np.mean(values[(*k, "p3dx")])),
             "seeds": len(values[(*k, "p3dx")])} for k in keys]


# ------------------------------------------------------------- reporting
def _fmt(x):
    return f"{x:.3g}" if abs(x) < 1e4 else f"{x:.3e}"


def _lookup(table):
    return {(r["configuration"], r["scenario"], r["controller"], r["noise"],
             r["metric"]): r for r in table}


def _ranking(index, config, scenario, controllers, noise, plant,
             metric="IAE_D"):
    return sorted(controllers, key=lambda c: (
        index[config, scenario, c, noise, metric][plant], c))


def _comparison_md(table, controllers, scenarios, seeds, geometry):
    index = _lookup(table)
    lines = [
        "# Kinematic vs physics plant (MuJoCo Pioneer 3DX)", "",
        "Written by `zfl-analysis reproduce --plant p3dx`. Every controller "
        "(at h = 0.05 s with its default options), the paper's five "
        "references, noise "
        f"none (seed 0) and low/high (mean over seeds 0..{seeds - 1}). "
        "*kinematic*: the exact unicycle; *physics*: `zfl.p3dx_plant` "
        "(MuJoCo: 10 kg robot, velocity servos kv = 2.5 N m s/rad, torque "
        "limit 2 N m per wheel, tyre friction 1, RK4 at 10 ms). Both use "
        f"the Pioneer's wheels (track {geometry.track} m, radius "
        f"{geometry.wheel_radius} m, wheel-speed clip "
        f"±{geometry.wheel_speed_limit:g} rad/s), so the difference is the "
        "physics alone. At h = 1 s both plants run the Sec. V options "
        "(`omega_max=\"rpm\"` wherever a controller takes it, Kanayama's "
        "h = 1 s gains; docs/method.md §3, §11), as `p3dx_metrics.csv`. "
        "Rank 1 = smallest IAE_D among the controllers of that scenario. "
        "Full data: `p3dx_kinematic_vs_physics.csv`.", ""]
    for config, _ in CONFIGURATIONS:
        lines += [f"## {config}", "", "### Summary over the five "
                  "references", "",
                  "| controller | noise | ΣIAE_D kinematic (m·s) | "
                  "ΣIAE_D physics (m·s) | physics / kinematic | mean rank "
                  "kinematic | mean rank physics |",
                  "|---|---|---|---|---|---|---|"]
        ranks = {}
        for noise in NOISE_LEVELS:
            for plant in ("kinematic", "physics"):
                for s in scenarios:
                    for k, c in enumerate(_ranking(index, config, s,
                                                   controllers, noise,
                                                   plant), 1):
                        ranks.setdefault((c, noise, plant), []).append(k)
        for c in controllers:
            for noise in NOISE_LEVELS:
                kin = sum(index[config, s, c, noise, "IAE_D"]["kinematic"]
                          for s in scenarios)
                phy = sum(index[config, s, c, noise, "IAE_D"]["physics"]
                          for s in scenarios)
                lines.append(
                    f"| {c} | {noise} | {_fmt(kin)} | {_fmt(phy)} | "
                    f"{phy / kin:.2f} | "
                    f"{np.mean(ranks[c, noise, 'kinematic']):.1f} | "
                    f"{np.mean(ranks[c, noise, 'physics']):.1f} |")
        lines += ["", "### Rankings by IAE_D (best first)", "",
                  "| scenario | noise | kinematic | physics | Kendall τ |",
                  "|---|---|---|---|---|"]
        for s in scenarios:
            for noise in NOISE_LEVELS:
                a = _ranking(index, config, s, controllers, noise,
                             "kinematic")
                b = _ranking(index, config, s, controllers, noise, "physics")
                lines.append(f"| {s} | {noise} | {', '.join(a)} | "
                             f"{', '.join(b)} | {kendall_tau(a, b):.2f} |")
        lines += ["", "### Noise-free metrics per reference", "",
                  "| scenario | controller | "
                  + " | ".join(f"{m} kin | {m} phys" for m in
                               COMPARISON_METRICS)
                  + " | rank kin | rank phys |",
                  "|---|---|" + "---|---|" * len(COMPARISON_METRICS)
                  + "---|---|"]
        for s in scenarios:
            rk = _ranking(index, config, s, controllers, "none", "kinematic")
            rp = _ranking(index, config, s, controllers, "none", "physics")
            for c in controllers:
                cells = []
                for m in COMPARISON_METRICS:
                    r = index[config, s, c, "none", m]
                    cells += [_fmt(r["kinematic"]), _fmt(r["physics"])]
                lines.append(f"| {s} | {c} | " + " | ".join(cells)
                             + f" | {rk.index(c) + 1} | {rp.index(c) + 1} |")
        lines.append("")
    return "\n".join(lines)


def _comparison_figure(table, controllers, scenarios):
    from matplotlib.figure import Figure

    from .figures import controller_color

    index = _lookup(table)
    config = CONFIGURATIONS[0][0]
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    axes = fig.subplots(1, len(scenarios), sharey=True, squeeze=False)[0]
    pos = np.arange(len(controllers))
    for ax, s in zip(axes, scenarios):
        for k, c in enumerate(controllers):
            r = index[config, s, c, "none", "IAE_D"]
            color = controller_color(c, controllers)
            ax.bar(k - 0.2, r["kinematic"], 0.4, color=color, alpha=0.35,
                   hatch="//", edgecolor=color)
            ax.bar(k + 0.2, r["physics"], 0.4, color=color)
        ax.set_xticks(pos, controllers, rotation=60, fontsize="small")
        ax.set_title(s, fontsize="medium")
        ax.set_yscale("log")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    axes[0].set_ylabel("IAE_D (m·s), log scale")
    from matplotlib.patches import Patch
    fig.legend(handles=[Patch(facecolor="0.6", alpha=0.35, hatch="//",
                              edgecolor="0.4", label="kinematic unicycle"),
                        Patch(facecolor="0.4", label="MuJoCo Pioneer 3DX")],
               loc="outside lower center", ncol=2, frameon=False)
    fig.suptitle("Kinematic vs physics plant, h = 0.05 s, noise none: "
                 "IAE_D per controller")
    return fig


# ------------------------------------------------------------------ entry
def reproduce_p3dx(out, controllers, scenarios, seeds, log=None):
    """Run the physics-plant experiments and write their files into `out`.

    Parameters
    ----------
    out : str or Path
        Output directory (created if needed).
    controllers, scenarios : sequence of str
        Names (validated by the caller).
    seeds : int
        Number of seeds of each noisy level.
    log : callable, optional
        Called with one progress line per run.

    Returns
    -------
    dict
        ``runs``, ``rows`` (metric rows of the Sec. V grid), ``files``
        (paths written) and ``seconds`` (simulation and total time), like
        :func:`zfl_analysis.cli.reproduce`.
    """
    log = log or (lambda msg: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for s in scenarios:
        make_scenario(s)                         # refuse unknown names early
    start = time.perf_counter()
    _SIM_SECONDS[0] = 0.0
    runs_v, rows, files_v = _sec_v(out, list(controllers), list(scenarios),
                                   seeds, log)
    runs_c, files_c = _comparison(out, list(controllers), list(scenarios),
                                  seeds, log)
    total = time.perf_counter() - start
    return {"runs": runs_v + runs_c, "rows": len(rows),
            "files": files_v + files_c,
            "seconds": {"simulation": _SIM_SECONDS[0], "total": total}}



def cmd_reproduce_p3dx(args):
    """``zfl-analysis reproduce --plant p3dx``: validate, run, report.

    `args` is the ``reproduce`` namespace (``out``, ``controllers``,
    ``scenarios``, ``seeds``, ``quick``); other options of ``reproduce``
    are ignored.  Returns the exit status.
    """
    import sys

    from .cli import UserError, _check_controller, _check_scenario
    from .systems.controllers import available_controllers

    controllers = args.controllers or list(available_controllers())
    for c in controllers:
        _check_controller(c)
    scenarios = args.scenarios or (
        list(QUICK_SCENARIOS) if args.quick else list(SCENARIOS))
    scenarios = list(dict.fromkeys(_check_scenario(s).name
                                   for s in scenarios))
    seeds = args.seeds or (QUICK_SEEDS if args.quick else DEFAULT_SEEDS)
    try:
        from .systems.p3dx import _mujoco
        _mujoco()
    except ImportError as exc:
        raise UserError(str(exc)) from None

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    try:
        summary = reproduce_p3dx(args.out, controllers, scenarios, seeds,
                                 log=log)
    except OSError as exc:
        raise UserError(f"cannot write to {args.out!r}: {exc}") from None
    t = summary["seconds"]
    print(f"{summary['runs']} runs on the MuJoCo Pioneer 3DX and the "
          f"unicycle ({len(controllers)} controllers x {len(scenarios)} "
          f"scenarios x noise none/low/high, {seeds} seed(s)); simulation "
          f"{t['simulation']:.1f} s, total {t['total']:.1f} s")
    for path in summary["files"]:
        print(path)
    return 0
