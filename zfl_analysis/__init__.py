"""zfl_analysis: Z-number fuzzy trajectory-tracking controllers as python-control systems.

The public surface::

    import zfl_analysis as zfl
    sc = zfl.scenario("circle")                  # reference, T, h, start pose
    ctrl = zfl.controller("zfl")                 # nlsys: xr, yr, x, y, theta -> v, omega
    fmap = zfl.fuzzy_map("zfl")                  # (N, 2) (D, phi_e) -> (N, 2) (v, omega)
    plant = zfl.unicycle(dt=0.05)                # nlsys: v, omega, dwr, dwl -> x, y, theta
    res = zfl.run("zfl", "circle", noise="high", seed=3)
    res.response, res.metrics
"""
from importlib.metadata import PackageNotFoundError, version as _version

from . import fuzzy, metrics, noise, perturbations, scenarios, signals, systems
from .experiment import RunResult, run
from .batch import BatchResult, run_batch
from .maps import FuzzyMap, OMEGA_MAX_PRESETS, P_PRESETS, fuzzy_map
from .metrics import tracking_metrics
from .noise import NOISE_LEVELS, wheel_noise
from .scenarios import (SCENARIOS, Scenario, ScenarioSpec, available_scenarios,
                        register_scenario, scenario)
from .simulation import ClosedLoop, closed_loop, simulate
from .systems import (tracking_error, tracking_error_system, unicycle,
                      unicycle_continuous, WheelGeometry)
from .systems.p3dx import p3dx_plant
from .systems.controllers import (ControllerSpec, available_controllers,
                                  controller, controller_spec,
                                  register_controller)
from .systems.fuzzy_map import fuzzy_controller, fuzzy_map_system
from .systems.adapters import (fis_controller, from_fuzzylite, from_simpful,
                               from_skfuzzy)
from .fuzzy import load_rule_base, default_rule_base_path, RuleBaseError

from . import analysis  # noqa: E402  (control surfaces, describing functions)
from . import tuning  # noqa: E402  (equal-budget tuning)
from .tuning import TuneResult, tune  # noqa: E402
from .metric_tables import metrics_table  # noqa: E402

try:
    __version__ = _version("zfl_analysis")
except PackageNotFoundError:              # pragma: no cover - not installed
    __version__ = "unknown"

__all__ = [
    "scenario", "SCENARIOS", "Scenario", "ScenarioSpec", "available_scenarios",
    "register_scenario", "controller", "available_controllers",
    "register_controller", "controller_spec", "ControllerSpec", "fuzzy_map", "FuzzyMap", "OMEGA_MAX_PRESETS",
    "P_PRESETS", "unicycle", "unicycle_continuous", "WheelGeometry",
    "p3dx_plant", "tracking_error", "tracking_error_system", "fuzzy_controller",
    "fuzzy_map_system", "closed_loop", "ClosedLoop", "simulate", "run",
    "RunResult", "run_batch", "BatchResult", "tracking_metrics", "wheel_noise", "NOISE_LEVELS",
    "load_rule_base", "default_rule_base_path", "RuleBaseError",
    "fuzzy", "metrics", "noise", "perturbations", "scenarios", "signals",
    "systems",
    "analysis", "tuning", "tune", "TuneResult", "metrics_table",
    "fis_controller", "from_skfuzzy", "from_simpful", "from_fuzzylite",
]
