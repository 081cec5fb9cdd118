"""The closed tracking loop: one ``control.interconnect``, two simulators.

:func:`closed_loop` wires a controller, a plant and a monitoring DH block
into one :class:`control.InterconnectedSystem` (the paper's Fig. 3), the
canonical, inspectable model. :func:`simulate` runs it either through
``control.input_output_response`` (``method="interconnect"``) or through a
fused loop (``method="fused"``, the default) that calls the *same*
subsystems once per step, in dependency order, through python-control's
public ``output``/``dynamics`` methods, instead of the interconnect's
repeated fixed-point passes (about six output evaluations per step). Both
wire the blocks from one table of signal names (:data:`WIRING`, in the
vocabulary of :mod:`zfl_analysis.signals`), pass the same ``params`` to
every block, and return the same :class:`control.TimeResponseData`; the
tests hold them equal to 1e-12.
"""
from collections.abc import Mapping
from dataclasses import dataclass

import control as ct
import numpy as np

from ._checks import (HEADING_LIMIT, POSITION_LIMIT, as_finite_array,
                      check_choice)
from .perturbations import MEAS_AGE, check_perturbations
from .perturbations.base import ACTUATOR, MEASUREMENT
from .perturbations.wiring import perturbation_blocks, perturbed_wiring
from .signals import (COMMAND, CONTROLLER_INPUTS, LOOP_INPUTS, LOOP_OUTPUTS,
                      POSE, REFERENCE, REFERENCE_OUTPUT, TRACKING_ERROR,
                      WHEEL_DISTURBANCE)
from .simulation_bus import BusLayout, _FusedLoop  # noqa: F401  (re-export)
from .systems.batch import dh_rows
from .systems.tracking_error import tracking_error_in_block

__all__ = ["ClosedLoop", "closed_loop", "simulate", "tracking_monitor",
           "LOOP_INPUTS", "LOOP_OUTPUTS", "WIRING", "DEFAULT_WIRING",
           "SIMULATION_METHODS"]

SIMULATION_METHODS = ("fused", "interconnect")

#: Where every block input of the loop comes from: ``(block, signals,
#: source)`` with blocks ``"controller"``, ``"plant"``, ``"monitor"`` and
#: source a block or ``"loop"`` (the loop's external inputs). Both
#: :func:`closed_loop` and the fused simulator are built from it.
WIRING = (
    ("controller", REFERENCE, "loop"),
    ("controller", POSE, "plant"),
    ("monitor", REFERENCE, "loop"),
    ("monitor", POSE, "plant"),
    ("plant", COMMAND, "controller"),
    ("plant", WHEEL_DISTURBANCE, "loop"),
)
#: Every output of the loop: ``(loop output, block, block output)``, in
#: the order of :data:`~zfl_analysis.signals.LOOP_OUTPUTS`.
OUTPUT_WIRING = (tuple((s, "plant", s) for s in POSE)
                 + tuple((s, "controller", s) for s in COMMAND)
                 + tuple((s, "monitor", s) for s in TRACKING_ERROR)
                 + tuple((s, "monitor", s) for s in REFERENCE_OUTPUT))
assert tuple(o for o, _, _ in OUTPUT_WIRING) == LOOP_OUTPUTS
#: The wiring of a loop without perturbations, one row per signal:
#: ``(block, input, source block, source signal)``.
DEFAULT_WIRING = tuple((b, s, src, s) for b, signals, src in WIRING
                       for s in signals)


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """A tracking loop and its blocks.

    Attributes
    ----------
    system : control.InterconnectedSystem
        Inputs ``xr, yr, dwr, dwl``; outputs ``x, y, theta, v, omega, D,
        phi_e, xr_out, yr_out`` (:data:`~zfl_analysis.signals.LOOP_OUTPUTS`;
        ``xr_out, yr_out`` are the reference as recorded), then, with
        perturbations, what the controller saw (``x_meas, y_meas,
        theta_meas``; ``meas_age, meas_fresh`` with a dropout) and what
        reached the plant (``v_act, omega_act``); states: the
        controller's, then the plant's, then the perturbation blocks'.
        Its ``params`` are the union of the blocks' (one flat namespace,
        no key shared between controller and plant).
    controller, plant, monitor : control.NonlinearIOSystem
        The blocks (the monitor is a DH block computing ``D, phi_e`` for
        the record from the true pose, whatever the controller uses
        internally).
    perturbations : tuple of (stage, control.NonlinearIOSystem)
        The perturbation blocks (:mod:`zfl_analysis.perturbations`), in
        the order given (measurement blocks from the plant to the
        controller, actuator blocks from the controller to the plant).
    wiring : tuple of (block, input, source block, source signal)
        Where every block input comes from (source ``"loop"``: the loop's
        inputs); blocks by their keys in :attr:`blocks`.
    output_wiring : tuple of (loop output, block, block output)

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=0.05))
    >>> loop.system.input_labels
    ['xr', 'yr', 'dwr', 'dwl']
    >>> loop.initial_state((5.25, 4.0, -3.14)).shape   # pose in m, m, rad
    (3,)
    """

    system: ct.InterconnectedSystem
    controller: ct.NonlinearIOSystem
    plant: ct.NonlinearIOSystem
    monitor: ct.NonlinearIOSystem
    perturbations: tuple = ()
    wiring: tuple = DEFAULT_WIRING
    output_wiring: tuple = OUTPUT_WIRING

    @property
    def blocks(self):
        """``{"controller": ..., "plant": ..., "monitor": ..., <perturbation
        block name>: ...}``."""
        blocks = {"controller": self.controller, "plant": self.plant,
                  "monitor": self.monitor}
        blocks.update({sys.name: sys for _, sys in self.perturbations})
        return blocks

    @property
    def block_order(self):
        """Block keys in the order of evaluation: the plant (no
        feedthrough), the monitor, the measurement blocks, the controller,
        the actuator blocks: every block's inputs are known when it is
        evaluated."""
        meas = tuple(sys.name for stage, sys in self.perturbations
                     if stage == MEASUREMENT)
        act = tuple(sys.name for stage, sys in self.perturbations
                    if stage == ACTUATOR)
        return ("plant", "monitor") + meas + ("controller",) + act

    @property
    def state_order(self):
        """Block keys in the order of the loop state (the interconnect's)."""
        return ("controller", "plant", "monitor") + tuple(
            sys.name for _, sys in self.perturbations)

    @property
    def order(self):
        """The blocks in the order the fused simulator evaluates them."""
        blocks = self.blocks
        return tuple(blocks[b] for b in self.block_order)

    def initial_state(self, pose):
        """Loop state vector for an initial pose ``(x, y, theta)``.

        A plant whose state is not the pose (e.g. the MuJoCo plant) provides
        ``state_from_pose(pose)``; a perturbation block with states (a
        dropout's held pose, a delay's register) starts from the pose.

        Raises
        ------
        ValueError
            If the pose is not finite, or ``|x|``, ``|y|`` reach
            ``POSITION_LIMIT`` m or ``|theta|`` reaches ``HEADING_LIMIT``
            rad (:mod:`zfl_analysis._checks`), naming the coordinate.
        """
        pose = as_finite_array(pose, "initial pose (x, y, theta)", shape=(3,))
        for value, name, limit, unit in zip(
                pose.tolist(), POSE, (POSITION_LIMIT, POSITION_LIMIT,
                                      HEADING_LIMIT), ("m", "m", "rad")):
            if not abs(value) < limit:
                raise ValueError(
                    f"initial pose {name} = {value!r} {unit} is out of "
                    f"range: |{name}| must be below {limit:.7g} {unit} "
                    "(zfl_analysis._checks: beyond it a float cannot resolve"
                    " 1e-9 of the unit)")
        ctrl = np.asarray(getattr(self.controller, "initial_state",
                                  np.zeros(self.controller.nstates)),
                          dtype=float).reshape(-1)
        from_pose = getattr(self.plant, "state_from_pose", None)
        plant = pose if from_pose is None else from_pose(pose)
        parts = [ctrl, plant]
        parts += [sys.initial_state_from_pose(pose)
                  for _, sys in self.perturbations]
        return np.concatenate(parts)


def closed_loop(controller, plant, name="tracking_loop", perturbations=None):
    """Interconnect a controller and a plant into the tracking loop.

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        Inputs ``xr, yr, x, y, theta`` (and optionally ``meas_age``, see
        Notes); outputs ``v, omega``.
    plant : control.NonlinearIOSystem
        Inputs ``v, omega, dwr, dwl``; outputs ``x, y, theta`` computed from
        its state alone (no direct feedthrough).
    name : str, optional
    perturbations : list of zfl_analysis.perturbations.Perturbation, optional
        Blocks inserted into the loop: measurement blocks (in the order
        given) between the plant's pose and the controller, actuator
        blocks between the controller's command and the plant. Random
        ones read the run-time param ``perturbation_seed`` (default 0).

    Returns
    -------
    ClosedLoop

    Raises
    ------
    ValueError
        If a block lacks a signal, the names clash, or the controller and
        the plant share a ``params`` key: python-control gives every block
        of an interconnect every key, so a shared key would set both.
    TypeError
        For a `perturbations` entry that is not a declaration.

    Notes
    -----
    A controller with an input named ``meas_age`` is connected to the
    dropout block's ``meas_age`` (samples since the last received pose);
    without a dropout block that input is left open, i.e. a constant 0
    (every measurement fresh).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=0.05))
    >>> loop.system.ninputs, loop.system.noutputs
    (4, 9)
    >>> loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(),
    ...     perturbations=[zfl.perturbations.Delay(k=2)])
    >>> loop.system.output_labels[-3:]
    ['x_meas', 'y_meas', 'theta_meas']
    """
    perts = check_perturbations(perturbations)
    for sys, ins, outs, what in ((controller, CONTROLLER_INPUTS, COMMAND,
                                  "controller"),
                                 (plant, COMMAND + WHEEL_DISTURBANCE, POSE,
                                  "plant")):
        missing = [s for s in ins if s not in sys.input_labels] + \
                  [s for s in outs if s not in sys.output_labels]
        if missing:
            raise ValueError(
                f"{what} {sys.name!r} lacks signal(s) {missing}; it has "
                f"inputs {sys.input_labels} and outputs {sys.output_labels}")
    monitor = tracking_monitor()
    c, p, m = controller.name, plant.name, "monitor"
    if len({c, p, m}) < 3:
        raise ValueError(
            f"controller and plant need distinct names other than 'monitor'"
            f", got {c!r} and {p!r}")
    shared = sorted(set(controller.params) & set(plant.params))
    if shared:
        raise ValueError(
            f"controller {c!r} and plant {p!r} share the params key(s) "
            f"{shared}: params are one flat namespace across an "
            "interconnect (every block sees every key), so one value would "
            "set both; rename the key in one of them")
    blocks = perturbation_blocks(perts, plant.dt, plant, {c, p, m})
    if blocks:
        keys = {k for _, sys in blocks for k in sys.params}
        clash = sorted(keys & (set(controller.params) | set(plant.params)))
        if clash:
            raise ValueError(
                f"controller {c!r} or plant {p!r} has the params key(s) "
                f"{clash} that the perturbation blocks read")
        wiring, output_wiring = perturbed_wiring(
            blocks, controller, WIRING, OUTPUT_WIRING)
    else:
        wiring, output_wiring = DEFAULT_WIRING, OUTPUT_WIRING
    names = {"controller": c, "plant": p, "monitor": m}
    names.update({sys.name: sys.name for _, sys in blocks})
    connections, from_loop = [], {s: [] for s in LOOP_INPUTS}
    for block, signal, source, src_signal in wiring:
        if source == "loop":
            from_loop[signal].append(f"{names[block]}.{signal}")
        else:
            connections.append([f"{names[block]}.{signal}",
                                f"{names[source]}.{src_signal}"])
    inplist = [ends[0] if len(ends) == 1 else ends
               for ends in from_loop.values()]
    outlist = [f"{names[block]}.{s}" for _, block, s in output_wiring]
    ignore = ([f"{c}.{MEAS_AGE}"] if MEAS_AGE in controller.input_labels
              and not any(w[:2] == ("controller", MEAS_AGE) for w in wiring)
              else None)
    # a dropout block's age and flag, when a later one is recorded
    recorded = set(outlist) | {f"{names[src]}.{o}" for _, _, src, o in wiring
                               if src != "loop"}
    spare = [f"{sys.name}.{o}" for _, sys in blocks for o in sys.output_labels
             if f"{sys.name}.{o}" not in recorded] or None
    system = ct.interconnect(
        [controller, plant, monitor] + [sys for _, sys in blocks],
        connections=connections, inplist=inplist, outlist=outlist,
        inputs=LOOP_INPUTS, outputs=[o for o, _, _ in output_wiring],
        name=name, dt=plant.dt, ignore_inputs=ignore, ignore_outputs=spare)
    return ClosedLoop(system, controller, plant, monitor, blocks, wiring,
                      output_wiring)


def tracking_monitor(name="monitor"):
    """DH block that also passes the reference through, for the record.

    Static system with inputs ``xr, yr, x, y, theta`` and outputs ``D``
    (m), ``phi_e`` (rad), ``xr_out``, ``yr_out`` (m,
    :data:`~zfl_analysis.signals.REFERENCE_OUTPUT`). Same function as
    :func:`~zfl_analysis.systems.tracking_error_system`; the pass-through
    lets the loop report the reference as outputs of a block (python-control
    cannot print an interconnect whose outputs are subsystem inputs), under
    names of their own so that no loop output shadows a loop input.

    Parameters
    ----------
    name : str, default "monitor"
        Name of the system.

    Returns
    -------
    control.NonlinearIOSystem
        Static; inputs ``xr, yr`` (m), ``x, y`` (m), ``theta`` (rad);
        outputs ``D`` (m), ``phi_e`` (rad), ``xr_out, yr_out`` (m).

    Examples
    --------
    >>> mon = tracking_monitor()
    >>> mon.output_labels
    ['D', 'phi_e', 'xr_out', 'yr_out']
    >>> mon.output(0, [], [1.0, 0.0, 0.0, 0.0, 0.0])   # reference 1 m ahead
    array([1., 0., 1., 0.])
    """
    return _Monitor(name)


class _Monitor(ct.NonlinearIOSystem):
    """The monitor block of :func:`tracking_monitor`, with a lock-step
    ``batch`` (the vectorised DH block, bit-identical per row)."""

    def __init__(self, name):
        def outfcn(t, state, u, params):
            D, phi_e = tracking_error_in_block(u, name, t)
            return D, phi_e, u[0], u[1]

        super().__init__(None, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=TRACKING_ERROR + REFERENCE_OUTPUT,
                         name=name, dt=None)

    def batch(self, n, params):
        """Lock-step evaluator: ``output(t, X, U) -> (n, 4)``."""
        return _MonitorBatch(self.name)


class _MonitorBatch:
    def __init__(self, name):
        self.name = name

    def output(self, t, X, U):
        D, phi = dh_rows(U, self.name, t)
        return np.column_stack([D, phi, U[:, 0], U[:, 1]])


def _check_params(loop, params):
    """`params` as a dict, refusing keys no block of the loop has."""
    if params is None:
        return None
    if not isinstance(params, Mapping):
        raise TypeError(f"params must be a dict, got {type(params).__name__}")
    known = loop.system.params
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(
            f"unknown params {unknown} for loop {loop.system.name!r}; its "
            f"blocks' params are {sorted(known)}")
    return dict(params)


def simulate(loop, timepts, inputs, initial_state, method="fused",
             params=None):
    """Simulate a closed loop.

    Parameters
    ----------
    loop : ClosedLoop
    timepts : array_like
        Sample times, s, stepping by exactly the loop's ``dt``.
    inputs : array_like, shape (4, len(timepts))
        Rows ``xr, yr`` (m) and ``dwr, dwl`` (rad/s).
    initial_state : array_like
        Loop state (see :meth:`ClosedLoop.initial_state`).
    method : {"fused", "interconnect"}, default "fused"
        ``"interconnect"`` calls ``control.input_output_response`` on the
        interconnect; ``"fused"`` evaluates the same blocks once per step.
    params : dict, optional
        Run-time parameters for the blocks, overriding their ``params``
        (e.g. ``{"omega_max": 1.0}``, rad/s, for the controller's yaw-rate
        bound); keys must be among ``loop.system.params``. Both methods
        pass them the same way.

    Returns
    -------
    control.TimeResponseData
        ``params`` is what was passed (as python-control records it).

    Examples
    --------
    >>> import numpy as np
    >>> import zfl_analysis as zfl
    >>> sc = zfl.scenario("line", T=1.0)
    >>> loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=sc.h))
    >>> U = np.vstack([sc.reference_inputs(), np.zeros((2, sc.H))])  # no noise
    >>> resp = simulate(loop, sc.timepts, U, loop.initial_state(sc.initial_pose))
    >>> resp.outputs.shape
    (9, 21)
    >>> same = simulate(loop, sc.timepts, U, loop.initial_state(sc.initial_pose),
    ...                 method="interconnect")
    >>> bool(np.allclose(resp.outputs, same.outputs))
    True
    """
    check_choice(method, "simulation method", SIMULATION_METHODS)
    sys = loop.system
    params = _check_params(loop, params)
    timepts = as_finite_array(timepts, "timepts", ndim=1)
    U = as_finite_array(inputs, "loop inputs (xr, yr, dwr, dwl)",
                        shape=(len(LOOP_INPUTS), len(timepts)))
    X0 = as_finite_array(initial_state, "initial state",
                         shape=(sys.nstates,))
    if len(timepts) < 2:
        raise ValueError(f"timepts needs at least 2 samples, got {len(timepts)}")
    steps = np.diff(timepts)
    if sys.dt not in (None, True, 0) and not np.allclose(steps, sys.dt,
                                                         rtol=1e-9, atol=0):
        raise ValueError(
            f"timepts must step by the loop's dt = {sys.dt} s, got steps "
            f"from {steps.min()} to {steps.max()} s")
    if method == "interconnect":
        return ct.input_output_response(sys, timepts, U, X0, params=params)
    states, outputs = _FusedLoop(loop, params).run(timepts, U, X0)
    return ct.TimeResponseData(
        timepts, outputs, states, U, issiso=sys.issiso(),
        output_labels=sys.output_labels, input_labels=sys.input_labels,
        state_labels=sys.state_labels, sysname=sys.name, params=params,
        title="Input/output response for " + sys.name, success=True)
