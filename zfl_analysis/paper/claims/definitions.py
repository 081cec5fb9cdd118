"""The paper's claims as data: each a quote, a reading and its comparisons."""
from dataclasses import dataclass

from ...metrics import PAPER_METRICS
from .context import (PAPER_SCENARIOS, BOTH, EVERY_NOISE, NOISE_FREE, NOISY,
                      PAPER_FOUR, TRANSIENT)
from .outcomes import (_equal_pairs, _rank_min, _rank_two_smoothest,
                       _robustness, _versus)


# ----------------------------------------------------------------- claims
@dataclass(frozen=True)
class Claim:
    """A claim of the paper and how it is read."""

    id: str
    section: str
    text: str
    reading: str
    quantifier: str        # "all" or "most"
    parts: tuple           # (name, grids, fn(ctx, grid) -> [Outcome])
    extras_metric: tuple = ()   # metrics to report the extras on

    def outcomes(self, ctx):
        """[(part name, [Outcome, ...]), ...] over the grids present."""
        return [(name, [o for cfg in cfgs if ctx.has(cfg)
                        for o in fn(ctx, cfg)])
                for name, cfgs, fn in self.parts]


def _lower(scenarios, noises, metrics, rivals=None):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "lower", rivals)


def _higher(scenarios, noises, metrics, rivals=None):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "higher", rivals)


def _not_lower(scenarios, noises, metrics):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "not_lower")


def _equal(scenarios, noises, metrics, among):
    return lambda ctx, cfg: _equal_pairs(ctx, cfg, scenarios, noises,
                                         metrics, among)


def _speed_parts(grids, noises):
    """The parts of a speed claim (IV-C.5, V-A.7) over all scenarios.

    Z-FL's mean speed over ground lower than each rival's, and its
    fluctuation smaller: standard deviation and total variation.
    """
    return [("mean speed lower", grids, _lower(PAPER_SCENARIOS, noises,
                                               ("mean_v_ground",))),
            ("fluctuation std smaller", grids,
             _lower(PAPER_SCENARIOS, noises, ("std_v_ground",))),
            ("fluctuation TV smaller", grids,
             _lower(PAPER_SCENARIOS, noises, ("TV_v_ground",)))]


SIM, REAL = ("sim",), ("real_robot",)
LCL = ("line", "circle", "lemniscate")

CLAIMS = [
    # ---------------------------------------------------------- IV-C
    Claim("IV-C.1", "IV-C",
          "In line and circle trajectories, Z-FL is significantly better in "
          "terms of IAE_xy and IAE_D.",
          "Z-FL lower than each of FL, FL-Type 2, FL-PID on IAE_xy and "
          "IAE_D, line and circle; noise-free and low noise.", "all",
          [("Z-FL lower", SIM, _lower(("line", "circle"), NOISE_FREE,
                                      ("IAE_xy", "IAE_D")))],
          ("IAE_xy", "IAE_D")),
    Claim("IV-C.2", "IV-C",
          "There is no significant difference among Z-FL, FL, FL-type2 in "
          "terms of MAE_xy and max_D at line, circle and lemniscate "
          "trajectories.",
          "Every pair of Z-FL, FL, FL-Type 2 within ±5 % on MAE_xy and "
          "max_D, line, circle, lemniscate; noise-free and low noise.", "all",
          [("pairs equal", SIM, _equal(LCL, NOISE_FREE, ("MAE_xy", "max_D"),
                                       ("zfl", "fl1", "fl2")))]),
    Claim("IV-C.3", "IV-C",
          "In lemniscate trajectory, FL-PID is better than Z-FL in terms of "
          "MAE_xy and max_D, however Z-FL is significantly better in terms "
          "of IAE_xy, IAE_D and RMSE_D.",
          "Lemniscate: FL-PID lower than Z-FL on MAE_xy and max_D; Z-FL lower "
          "than each rival on IAE_xy, IAE_D, RMSE_D; noise-free and low "
          "noise.", "all",
          [("FL-PID lower on MAE_xy, max_D", SIM,
            _higher(("lemniscate",), NOISE_FREE, ("MAE_xy", "max_D"),
                    ["flpid"])),
           ("Z-FL lower on IAE_xy, IAE_D, RMSE_D", SIM,
            _lower(("lemniscate",), NOISE_FREE,
                   ("IAE_xy", "IAE_D", "RMSE_D")))],
          ("IAE_xy", "IAE_D", "RMSE_D")),
    Claim("IV-C.4", "IV-C",
          "In circle, lemniscate and B-spline 2 trajectories, Z-FL is "
          "significantly better than other controllers regarding minimum "
          "overshoot and steady state error of X(t) and Y(t) displacement "
          "errors.",
          "Z-FL lower than each rival on overshoot_x, overshoot_y, sse_x, "
          "sse_y (our reading: swing past zero after the initial error; "
          "mean |error| over the last 20 % of the run), circle, lemniscate, "
          "B-spline 2; noise-free and low noise.", "all",
          [("Z-FL lower", SIM, _lower(("circle", "lemniscate", "bspline2"),
                                      NOISE_FREE, TRANSIENT))],
          TRANSIENT),
    Claim("IV-C.5", "IV-C",
          "In all trajectories, although the average speed of Z-FL is lower "
          "than other controllers, the fluctuation amplitude is "
          "comparatively smaller than other controllers, implying the "
          "improved comfortability.",
          "Speed over ground |Δp|/h (what the robot did): Z-FL's mean "
          "lower than each rival's, and its fluctuation smaller — standard "
          "deviation std_v_ground and total variation TV_v_ground = Σ|Δv|; "
          "all five scenarios; noise-free and low noise.", "all",
          _speed_parts(SIM, NOISE_FREE),
          ("std_v_ground", "TV_v_ground")),
    Claim("IV-C.6", "IV-C",
          "Overall, Z-FL achieves significantly better trajectory tracking "
          "performance compared to the related approaches.",
          "Z-FL lower than each rival on each of the five metrics in each "
          "scenario, noise-free and low noise; 'overall' read as most "
          "comparisons.", "most",
          [("Z-FL lower", SIM, _lower(PAPER_SCENARIOS, NOISE_FREE,
                                      PAPER_METRICS))],
          PAPER_METRICS),
    # ---------------------------------------------------------- IV-D
    Claim("IV-D.1", "IV-D",
          "Z-FL shows the comparatively better performance on all "
          "trajectories with high and low noise level, except w.r.t MAE_xy "
          "under high-noise level.",
          "Low noise: Z-FL lower than each rival on all five metrics; high "
          "noise: on IAE_xy, IAE_D, max_D, RMSE_D; all scenarios, paired "
          "Wilcoxon over seeds, Holm.", "all",
          [("low noise, five metrics", SIM,
            _lower(PAPER_SCENARIOS, ("low",), PAPER_METRICS)),
           ("high noise, all but MAE_xy", SIM,
            _lower(PAPER_SCENARIOS, ("high",),
                   ("IAE_xy", "IAE_D", "max_D", "RMSE_D")))],
          PAPER_METRICS),
    Claim("IV-D.2", "IV-D",
          "(the exception of IV-D.1) Z-FL is not better w.r.t. MAE_xy under "
          "the high-noise level.",
          "High noise, MAE_xy: Z-FL not significantly lower than a rival.",
          "all",
          [("Z-FL not lower", SIM, _not_lower(PAPER_SCENARIOS, ("high",),
                                              ("MAE_xy",)))],
          ("MAE_xy",)),
    # ---------------------------------------------------------- V
    Claim("V.1", "V",
          "Overall trajectories, Z-FL is significantly better than all "
          "related algorithms.",
          "Sec. V stand-in: Z-FL lower than each rival on each of the five "
          "metrics in each scenario, noise-free and low noise; most "
          "comparisons.", "most",
          [("Z-FL lower", REAL, _lower(PAPER_SCENARIOS, NOISE_FREE,
                                       PAPER_METRICS))],
          PAPER_METRICS),
    Claim("V.2", "V",
          "There is no significant difference among controllers in terms of "
          "max_D and MAE_xy at line, circle and lemniscate trajectories.",
          "Sec. V stand-in: every pair of the paper's four within ±5 % on "
          "max_D and MAE_xy, line, circle, lemniscate; noise-free and low "
          "noise.", "all",
          [("pairs equal", REAL, _equal(LCL, NOISE_FREE, ("MAE_xy", "max_D"),
                                        PAPER_FOUR))]),
    Claim("V.3", "V",
          "In all trajectories, Z-FL is significantly better than other "
          "controllers regarding minimum overshoot and steady state error of "
          "X(t) and Y(t) displacement errors.",
          "Sec. V stand-in: Z-FL lower than each rival on overshoot_x/y, "
          "sse_x/y, all scenarios; noise-free and low noise.", "all",
          [("Z-FL lower", REAL, _lower(PAPER_SCENARIOS, NOISE_FREE,
                                       TRANSIENT))],
          TRANSIENT),
    Claim("V.4", "V",
          "The smooth paths are obtained by both FL-PID and Z-FL.",
          "Sec. V stand-in: Z-FL and FL-PID have the two smallest total "
          "variations of the turn-rate command TV_omega among the paper's "
          "four, per scenario; noise-free and low noise.", "all",
          [("Z-FL and FL-PID smoothest", REAL,
            lambda ctx, cfg: _rank_two_smoothest(
                ctx, cfg, PAPER_SCENARIOS, NOISE_FREE, "TV_omega",
                ("zfl", "flpid")))]),
    Claim("V-A.1", "V-A",
          "In all trajectories with high and low level of noise, Z-FL is "
          "significantly better than other controllers.",
          "Sec. V stand-in, low and high noise: Z-FL lower than each rival "
          "on all five metrics, all scenarios (paired Wilcoxon, Holm).",
          "all",
          [("Z-FL lower", REAL, _lower(PAPER_SCENARIOS, NOISY,
                                       PAPER_METRICS))],
          PAPER_METRICS),
    Claim("V-A.2", "V-A",
          "There is no significant difference among controllers in terms of "
          "max_D and MAE_xy at line, circle and lemniscate trajectories "
          "(with noise).",
          "Sec. V stand-in, low and high noise: every pair of the paper's "
          "four within ±5 % on max_D and MAE_xy, line, circle, lemniscate.",
          "all",
          [("pairs equal", REAL, _equal(LCL, NOISY, ("MAE_xy", "max_D"),
                                        PAPER_FOUR))]),
    Claim("V-A.3", "V-A",
          "In all scenarios, Z-FL outperforms other controllers on IAE_xy "
          "and IAE_D, implying Z-FL demonstrates the unique advantage of "
          "minimizing the error over a sustained period of time.",
          "Both grids (Sec. IV and the Sec. V stand-in), every noise level: "
          "Z-FL lower than each rival on IAE_xy and IAE_D.", "all",
          [("Z-FL lower", BOTH, _lower(PAPER_SCENARIOS, EVERY_NOISE,
                                       ("IAE_xy", "IAE_D")))],
          ("IAE_xy", "IAE_D")),
    Claim("V-A.4", "V-A",
          "In all scenarios, Z-FL outperforms other controllers on RMSE_D "
          "which implies Z-FL is able to eliminate small and large errors.",
          "Both grids, every noise level: Z-FL lower than each rival on "
          "RMSE_D.", "all",
          [("Z-FL lower", BOTH, _lower(PAPER_SCENARIOS, EVERY_NOISE,
                                       ("RMSE_D",)))],
          ("RMSE_D",)),
    Claim("V-A.5", "V-A",
          "Z-FL has the minimum MAE_xy and max_D in most of scenarios which "
          "implies that Z-FL is suitable for narrow environments.",
          "Both grids, every noise level: Z-FL's mean MAE_xy and max_D the "
          "lowest of the paper's four (ties count); most cells.", "most",
          [("Z-FL lowest", BOTH, lambda ctx, cfg: _rank_min(
              ctx, cfg, PAPER_SCENARIOS, EVERY_NOISE, ("MAE_xy", "max_D")))],
          ("MAE_xy", "max_D")),
    Claim("V-A.6", "V-A",
          "Z-FL shows the utmost attractive performance from the viewpoint "
          "of accuracy under diverse levels of noise, implying the improved "
          "level of robustness.",
          "Both grids: Z-FL's IAE_D grows least, of the paper's four, from "
          "noise-free to high noise (ratio of means), per scenario.", "all",
          [("Z-FL degrades least", BOTH,
            lambda ctx, cfg: _robustness(ctx, cfg, PAPER_SCENARIOS))]),
    Claim("V-A.7", "V-A",
          "In all trajectories, although the average speed of the robot "
          "using Z-FL is slower than other controllers, the fluctuation "
          "amplitude is smaller compared to other controllers, which implies "
          "the improved driving comfortability.",
          "Both grids, every noise level, speed over ground: Z-FL's mean "
          "lower than each rival's; its std_v_ground and TV_v_ground "
          "smaller.", "all",
          _speed_parts(BOTH, EVERY_NOISE),
          ("std_v_ground", "TV_v_ground")),
]
