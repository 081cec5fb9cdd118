"""What the physics-plant experiments run: names, options, variants."""
from ..catalog import run_options

PREFIX = "p3dx_"
#: Header of ``p3dx_metrics.csv`` (the long form of ``metrics.csv``).
CSV_HEADER = ("scenario", "controller", "noise", "seed", "metric", "value")
#: ``--quick``: scenarios and seeds.
QUICK_SCENARIOS, QUICK_SEEDS = ("line", "circle"), 1
#: Seeds of each noisy level unless ``--seeds`` says otherwise.
DEFAULT_SEEDS = 3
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
