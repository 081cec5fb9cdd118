"""What the physics-plant experiments run: names, options, variants, seeds."""
import math

from ..catalog import run_options

PREFIX = "p3dx_"
#: Header of ``p3dx_metrics.csv`` (the long form of ``metrics.csv``).
CSV_HEADER = ("scenario", "controller", "noise", "seed", "metric", "value")
#: ``--quick``: scenarios and seeds.
QUICK_SCENARIOS, QUICK_SEEDS = ("line", "circle"), 1
#: Seeds of every cell (every noise level, "none" included) unless
#: ``--seeds`` says otherwise: seed k draws the start pose (:mod:`.poses`)
#: and, at a noisy level, the wheel noise (docs/method.md, "Physics plant
#: (MuJoCo)", "Every physics cell is a distribution").
DEFAULT_SEEDS = 8


def sensitivity_seeds(seeds):
    """Seeds of each sensitivity variant: the first half of `seeds`
    (rounded up; the variants are 7 more h = 0.05 s physics grids, so they
    would cost more than the rest together at the full count)."""
    return max(1, (int(seeds) + 1) // 2)
#: Half-widths of the box of start poses around the paper's pose:
#: x (m), y (m), theta (rad) -- ±0.25 m, ±0.25 m, ±15°.
POSE_BOX = (0.25, 0.25, math.radians(15.0))
#: First key of the generator of the start poses (``np.random.
#: default_rng([POSE_STREAM, seed])``), so they never share a stream with
#: the wheel noise.
POSE_STREAM = 20261218
#: Confidence of the committed intervals (Student t on the seeds' mean).
CONFIDENCE = 0.95
#: Metrics of the comparison table (all metrics go to the CSV).
COMPARISON_METRICS = ("IAE_D", "RMSE_D", "max_D")
#: The two configurations compared: (label, real_robot).
CONFIGURATIONS = (("h = 0.05 s (Sec. IV)", False),
                  ("h = 1 s (Sec. V settings)", True))


def sec_iv_options(controller):
    """``zfl.run`` options of `controller` in the h = 0.05 s grids: its
    spec's ``"sim"`` preset (the grids of ``reproduce``'s Sec. IV)."""
    return run_options(controller, "sim")


def sec_v_options(controller):
    """``zfl.run`` options of `controller` in the Sec. V grid: its spec's
    ``"real_robot"`` preset (docs/method.md §3 and §11)."""
    return run_options(controller, "real_robot")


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
