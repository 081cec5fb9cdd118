"""One tracking run: controller x scenario x noise x seed -> response + metrics."""
import numbers
from dataclasses import dataclass, field

import control as ct
import numpy as np

from .metrics import tracking_failure_rows, tracking_metrics
from .noise import NOISE_LEVELS, wheel_noise
from .perturbations import SEED_PARAM, check_perturbations, plant_options
from .scenarios import Scenario, scenario as make_scenario
from .signals import REFERENCE_OUTPUT
from .simulation import closed_loop, simulate
from .systems.controllers import controller as make_controller, needs_scenario
from .systems.protocols import check_records_firing
from .systems.plants import named_plant
from .systems.unicycle import WheelGeometry, unicycle

#: Seed used when a noisy run is asked for without one, so every result is
#: reproducible.
DEFAULT_SEED = 0


@dataclass(frozen=True, eq=False)
class RunResult:
    """The outcome of :func:`run`.

    Attributes
    ----------
    controller : str
        Controller name.
    scenario : Scenario
    noise : str or float
        Noise level (name or delta in rad/s).
    seed : int
        Seed of the wheel noise.
    response : control.TimeResponseData
        Closed-loop response; outputs ``x, y, theta, v, omega, D, phi_e,
        xr_out, yr_out`` (the last two: the reference, as recorded); inputs
        ``xr, yr, dwr, dwl``.
    metrics : dict of str -> float
        :func:`~zfl_analysis.metrics.tracking_metrics` of the run.
    info : dict
        The options the run was built with (with the run-time ``params``
        it was given, where they override the controller's).
    statistics : dict
        Everything the controller's ``run_statistics(response)`` reported
        (e.g. an NMPC's per-step solver statuses); its numbers are also in
        :attr:`metrics`. Empty for a controller without the hook.
    firing : RuleFiring, dict of str -> RuleFiring, or None
        With ``record_firing=True``: the rule activations at every step
        (:class:`~zfl_analysis.fuzzy.firing.RuleFiring`, ``values`` of
        shape ``(T, n_rules)``, ``time`` in s; FL-PID: one per loop,
        ``{"v": ..., "omega": ...}``; a table:
        :func:`zfl_analysis.analysis.firing_table`); else None.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.run("fl1", zfl.scenario("line", T=1.0))
    >>> res.controller, res.scenario.name, res.signal("v").shape
    ('fl1', 'line', (21,))
    """

    controller: str
    scenario: Scenario
    noise: object
    seed: int
    response: object
    metrics: dict
    info: dict = field(default_factory=dict)
    statistics: dict = field(default_factory=dict)
    firing: object = None

    def signal(self, name):
        """One output signal of the response as a 1-D array."""
        return self.response.outputs[self.response.output_labels.index(name)]


def run(controller="zfl", scenario="circle", noise="none", seed=None, *,
        real_robot=False, h=None, plant=None, geometry=None,
        method="fused", params=None, record_firing=False, perturbations=None,
        **controller_options):
    """Simulate one closed-loop tracking run.

    Parameters
    ----------
    controller : str or control.NonlinearIOSystem, default "zfl"
        Controller name (see :func:`zfl_analysis.controller`) or a system
        with inputs ``xr, yr, x, y, theta`` and outputs ``v, omega``.
    scenario : str or Scenario, default "circle"
        Reference scenario.
    noise : {"none", "low", "high"} or float, default "none"
        Wheel-speed noise level (delta in rad/s for a number).
    seed : int, optional
        Noise seed (default 0, so every run is reproducible).
    real_robot : bool, default False
        Use the paper's real-robot configuration (h = 1 s, heading 0)
        when `scenario` is a name.
    h : float, optional
        Override the sample time, s, when `scenario` is a name.
    plant : control.NonlinearIOSystem or {"unicycle", "p3dx"}, optional
        Plant with inputs ``v, omega, dwr, dwl`` and outputs ``x, y,
        theta``, or a name built at the scenario's h (``"p3dx"``: the
        MuJoCo Pioneer 3DX, :func:`zfl_analysis.p3dx_plant`); default the
        exact discrete unicycle at the scenario's h.
    geometry : WheelGeometry, optional
        Wheel geometry of a default or named plant.
    method : {"fused", "interconnect"}, default "fused"
        Simulator (see :func:`zfl_analysis.simulation.simulate`).
    params : dict, optional
        Run-time parameters of the loop's blocks, e.g. ``{"omega_max":
        1.0}`` (rad/s) or ``{"p": 2}``: the controller's and the plant's
        ``params`` (:func:`zfl_analysis.simulation.simulate`). The same
        numbers as a controller built with those options.
    record_firing : bool, default False
        Keep the fuzzy map's rule activations at every step in
        :attr:`RunResult.firing` (controllers with rules: ``zfl``,
        ``fl1``, ``fl2``, ``flpid``; the hook
        :class:`~zfl_analysis.systems.protocols.HasRecordedFiring`). They
        are recomputed after the run from the response (a map's recorded
        ``D, phi_e``; FL-PID's states and inputs), so the simulation is
        the same with or without them (docs/method.md §19).
    perturbations : list of zfl_analysis.perturbations.Perturbation, optional
        Blocks inserted into the loop (:func:`zfl_analysis.closed_loop`):
        measurement noise, dropouts, delay, actuator faults. Their draws
        come from `seed` (the run-time param ``perturbation_seed``). When
        it is given (even as ``[]``) the metrics also hold ``D_end`` and
        ``track_lost``
        (:func:`~zfl_analysis.metrics.tracking_failure_rows`).
    **controller_options
        Passed to the controller factory when `controller` is a name
        (e.g. ``omega_max="rpm"``, ``p=1``, ``rule_base="my_rules.toml"``).

    Returns
    -------
    RunResult

    Raises
    ------
    TypeError
        For a controller that is neither a name nor a python-control
        system (None included), a scenario that is neither a name nor a
        :class:`~zfl_analysis.Scenario`, or a plant that is not a system.
    ValueError
        Before simulating, for a reference that is not finite or not
        physical on the time grid (positions; for a controller that reads
        the scenario, its velocity and acceleration too), naming the
        signal, the value and the time (:meth:`Scenario.check_reference`);
        during the run, for a pose out of range (naming the block, the
        signal and the time).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.run("fl1", zfl.scenario("line", T=1.0))    # 1 s of the line
    >>> res.response.outputs.shape                          # 9 signals, 21 samples
    (9, 21)
    >>> round(res.metrics["IAE_D"], 3)                      # m·s
    1.915
    """
    if not isinstance(scenario, (str, Scenario)):
        raise TypeError(f"scenario must be a scenario name or a "
                        f"zfl_analysis.Scenario, got {scenario!r}")
    perts = check_perturbations(perturbations)
    sc = (scenario if isinstance(scenario, Scenario)
          else make_scenario(scenario, real_robot=real_robot, h=h))
    seed = DEFAULT_SEED if seed is None else seed
    if isinstance(controller, str):
        reads_scenario = needs_scenario(controller)
    elif isinstance(controller, ct.InputOutputSystem):
        if controller_options:
            raise TypeError(
                "controller options "
                f"{sorted(controller_options)} need a controller name, not a "
                "system")
        reads_scenario = getattr(controller, "scenario", None) is not None
    else:
        raise TypeError(
            "controller must be a controller name (see "
            "zfl_analysis.available_controllers()) or a python-control "
            "system with inputs xr, yr, x, y, theta and outputs v, omega, "
            f"got {controller!r}")
    # the reference and, for a controller that reads them, its
    # derivatives, on the whole time grid: before anything is built
    sc.check_reference(derivatives=reads_scenario)
    if isinstance(controller, str):
        name = controller
        extra = {"scenario": sc, "dt": sc.h} if reads_scenario else {}
        ctrl = make_controller(controller, **extra, **controller_options)
    else:
        ctrl, name = controller, controller.name
    if not isinstance(record_firing, bool):
        raise TypeError(f"record_firing must be True or False, got "
                        f"{record_firing!r}")
    if record_firing:
        check_records_firing(ctrl)  # refuse a controller without rules now
    perts, plant_opts = plant_options(perts, plant)
    if isinstance(plant, str):
        plant = named_plant(plant, dt=sc.h, geometry=geometry, **plant_opts)
    if plant is None:
        plant = unicycle(dt=sc.h, geometry=geometry or WheelGeometry())
    elif not isinstance(plant, ct.InputOutputSystem):
        raise TypeError(f"plant must be 'unicycle', 'p3dx' or a "
                        f"python-control system, got {plant!r}")
    elif plant.dt != sc.h:
        raise ValueError(
            f"plant {plant.name!r} has dt = {plant.dt} s but scenario "
            f"{sc.name!r} samples at h = {sc.h} s")
    loop = closed_loop(ctrl, plant, perturbations=perts)
    t = sc.timepts
    U = np.vstack([sc.reference_inputs(), wheel_noise(t, noise, seed=seed)])
    given = params
    if perts and SEED_PARAM in loop.system.params:
        params = {SEED_PARAM: seed, **(params or {})}
    resp = simulate(loop, t, U, loop.initial_state(sc.initial_pose),
                    method=method, params=params)
    out = dict(zip(resp.output_labels, resp.outputs))
    xr, yr = (out[s] for s in REFERENCE_OUTPUT)
    metrics = tracking_metrics(t, out["x"], out["y"], xr, yr,
                               v=out["v"], omega=out["omega"])
    if perturbations is not None:
        metrics.update({k: float(v[0]) for k, v in
                        tracking_failure_rows(out["D"][None]).items()})
    # controllers with internal records (e.g. solver statistics of an MPC)
    # report them from the response through this hook; metrics hold
    # numbers only (tables, grids and the CLI print them as floats)
    hook = getattr(ctrl, "run_statistics", None)
    statistics = dict(hook(resp)) if callable(hook) else {}
    metrics.update({k: v for k, v in statistics.items()
                    if isinstance(v, numbers.Real)
                    and not isinstance(v, bool)})
    info = {"method": method, "h": sc.h, "T": sc.T,
            "real_robot": sc.real_robot, "plant": plant.name,
            **({"perturbations": "; ".join(p.describe() for p in perts)}
               if perts else {}),
            **getattr(getattr(ctrl, "fuzzy_map", None), "params", {}),
            **{k: v for k, v in controller_options.items()
               if isinstance(v, (str, int, float))},
            **{k: v for k, v in (given or {}).items()
               if isinstance(v, (str, int, float))}}
    firing = ctrl.recorded_firing(resp, params) if record_firing else None
    return RunResult(name, sc, noise, seed, resp, metrics, info, statistics,
                     firing)


__all__ = ["RunResult", "run", "DEFAULT_SEED", "NOISE_LEVELS"]
