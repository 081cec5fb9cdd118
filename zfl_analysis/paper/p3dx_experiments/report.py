"""Tables and figures of the physics-plant experiments (Markdown, figures)."""
import numpy as np

from ..._numbers import format_number
from ...noise import NOISE_LEVELS
from .settings import COMPARISON_METRICS, CONFIGURATIONS


def _tracking(results, title, speed_limit):
    """The tracking figure, the velocity panel cut at what the wheels reach.

    An unbounded controller's commands (FL-PID's reach tens of m/s at
    h = 1 s) would flatten everyone else's; the wheel clip caps the real
    speed at ``speed_limit`` (m/s) anyway.
    """
    from ...figures import tracking_figure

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


# ------------------------------------------------------------- reporting
def _lookup(table):
    return {(r["configuration"], r["scenario"], r["controller"], r["noise"],
             r["metric"]): r for r in table}


def _ranking(index, config, scenario, controllers, noise, plant,
             metric="IAE_D"):
    return sorted(controllers, key=lambda c: (
        index[config, scenario, c, noise, metric][plant], c))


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
            f"{format_number(row[c])} ({order.index(c) + 1})" for c in controllers)
            + " |")
    lines.append("")
    return "\n".join(lines)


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
                    f"| {c} | {noise} | {format_number(kin)} | {format_number(phy)} | "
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
                    cells += [format_number(r["kinematic"]), format_number(r["physics"])]
                lines.append(f"| {s} | {c} | " + " | ".join(cells)
                             + f" | {rk.index(c) + 1} | {rp.index(c) + 1} |")
        lines.append("")
    return "\n".join(lines)


def _comparison_figure(table, controllers, scenarios):
    from matplotlib.figure import Figure

    from ...figures import controller_color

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
