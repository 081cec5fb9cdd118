"""The omega_max ablation: 6 rad/s (default) against the paper's 6 rpm."""
from pathlib import Path

import numpy as np

from ..catalog import marked_name
from ..._numbers import format_number

# -------------------------------------------------------------- ablation
def steady_speed_bound(kappa, omega_max, P=1.0, F=0.5):
    """``v_ss <= P F omega_max / (omega_max + kappa F)`` (method.md §3)."""
    kappa = np.abs(np.asarray(kappa, dtype=float))
    return P * F * omega_max / (omega_max + kappa * F)


def write_ablation_md(path, sim_rows, rpm_rows, scenarios):
    """The omega_max ablation: 6 rad/s (default) against 6 rpm (the letter)."""
    from ...maps import OMEGA_MAX_PRESETS
    from ...scenarios import scenario

    P_U = 0.85
    presets = OMEGA_MAX_PRESETS
    lines = [
        "# Ablation: the angular-velocity bound, 6 rad/s (default) vs 6 rpm "
        "(the paper's letter)", "",
        "The paper bounds ω to [−6 rpm, 6 rpm] = ±0.628 rad/s. With Table 1, "
        "forward speed comes only from the φ_e = OFF row, where ω = 0. For "
        "maps whose outputs share one set of rule weights (type-1 FL, Z-FL) "
        "a weight a on the other rows gives v ≤ P·F·(1 − a) and |ω| ≤ "
        "P·ω_max·a, so on a path of curvature κ the steady speed is bounded "
        "(docs/method.md §3):", "",
        "    v_ss ≤ P · F · ω_max / (ω_max + κ F),   F = 0.5 m/s, P = P(U) = "
        "0.85 for Z-FL, 1 for FL", "",
        "FL-Type 2's Karnik–Mendel type reduction picks switch points per "
        "output, so the shared-weight argument holds only approximately for "
        "it; FL-PID has no bound at all (the paper says so) and is not in "
        "the ablation. Kanayama, pure pursuit and NMPC clip ω at the same "
        "preset.", "",
        "## Where the bound bites", "",
        "Reference speed v_r(t) against the bound at the reference's own "
        "curvature κ(t) = |turn rate|/speed, over the run: the share of "
        "time with v_r > v_ss, i.e. where a shared-weight fuzzy map cannot "
        "keep up even in steady state.", "",
        "| scenario | mean v_r (m/s) | median κ (1/m) | max κ (1/m) | "
        "Z-FL 6 rad/s | Z-FL 6 rpm | FL 6 rad/s | FL 6 rpm |",
        "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in scenarios:
        sc = scenario(s)
        t = np.linspace(0.0, sc.T, 2001)
        speed = sc.reference_speed(t)
        kappa = np.abs(sc.reference_turn_rate(t)) / np.maximum(speed, 1e-12)
        cells = []
        for P in (P_U, 1.0):
            for key in ("rad_s", "rpm"):
                bound = steady_speed_bound(kappa, presets[key], P=P)
                cells.append(f"{100 * np.mean(speed > bound):.0f} %")
        lines.append(f"| {s} | {np.mean(speed):.3f} | "
                     f"{np.median(kappa):.2f} | {np.max(kappa):.2f} | "
                     + " | ".join(cells) + " |")
    circle = [steady_speed_bound(1.0, presets[k], P=P)
              for P in (1.0, P_U) for k in ("rpm", "rad_s")]
    lines += ["", f"On the circle (κ = 1 1/m, v_r = 0.3 m/s): FL ≤ "
              f"{circle[0]:.3f} m/s and Z-FL ≤ {circle[2]:.3f} m/s under "
              f"6 rpm — below the reference speed, so no choice of "
              f"membership functions lets them track — against "
              f"{circle[1]:.3f} and {circle[3]:.3f} m/s under 6 rad/s.", ""]

    def index(rows):
        return {(r["scenario"], r["controller"], r["metric"]): float(r["value"])
                for r in rows if r["noise"] == "none"}

    a, b = index(sim_rows), index(rpm_rows)
    controllers = list(dict.fromkeys(r["controller"] for r in rpm_rows))
    lines += ["## Measured, noise-free", "",
              "Same runs as Fig. 13 (6 rad/s, `metrics.csv`) against the same "
              "controllers with `omega_max=\"rpm\"` "
              "(`metrics_omega_rpm.csv`). † = not in the paper.", "",
              "| scenario | controller | IAE_D 6 rad/s (m·s) | IAE_D 6 rpm "
              "(m·s) | ratio | RMSE_D 6 rad/s (m) | RMSE_D 6 rpm (m) | "
              "mean v 6 rad/s (m/s) | mean v 6 rpm (m/s) |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in scenarios:
        for c in controllers:
            if (s, c, "IAE_D") not in b or (s, c, "IAE_D") not in a:
                continue
            name = marked_name(c)
            lines.append(
                f"| {s} | {name} | {format_number(a[s, c, 'IAE_D'])} | "
                f"{format_number(b[s, c, 'IAE_D'])} | "
                f"{b[s, c, 'IAE_D'] / a[s, c, 'IAE_D']:.2f}× | "
                f"{format_number(a[s, c, 'RMSE_D'])} | {format_number(b[s, c, 'RMSE_D'])} | "
                f"{format_number(a[s, c, 'mean_v'])} | {format_number(b[s, c, 'mean_v'])} |")
    lines += ["", "At the real robot's h = 1 s the verdict flips: one held "
              "command of 6 rad/s turns the robot by up to 5.1 rad per step "
              "and the fuzzy controllers never reach the OFF row, so the "
              "Sec. V stand-in (`metrics_real_robot.csv`) uses 6 rpm "
              "(docs/method.md §3).", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)
