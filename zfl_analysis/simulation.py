"""The closed tracking loop: one ``control.interconnect``, two simulators.

:func:`closed_loop` wires a controller, a plant and a monitoring DH block
into one :class:`control.InterconnectedSystem` (the paper's Fig. 3), the
canonical, inspectable model. :func:`simulate` runs it either through
``control.input_output_response`` (``method="interconnect"``) or through a
fused loop (``method="fused"``, the default) that calls the *same*
subsystem functions once per step, in dependency order, instead of the
interconnect's repeated fixed-point passes (about six output evaluations
per step). Both return the same :class:`control.TimeResponseData`; the
tests hold them equal to 1e-12.
"""
from dataclasses import dataclass

import control as ct
import numpy as np

from ._checks import as_finite_array, check_choice
from .signals import (COMMAND, CONTROLLER_INPUTS, POSE, REFERENCE,
                      TRACKING_ERROR, WHEEL_DISTURBANCE)
from .systems.tracking_error import tracking_error_in_block

#: External inputs of every closed loop, in order.
LOOP_INPUTS = REFERENCE + WHEEL_DISTURBANCE
#: Outputs of every closed loop, in order.
LOOP_OUTPUTS = POSE + COMMAND + TRACKING_ERROR + REFERENCE
SIMULATION_METHODS = ("fused", "interconnect")


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """A tracking loop and the order its blocks are evaluated in.

    Attributes
    ----------
    system : control.InterconnectedSystem
        Inputs ``xr, yr, dwr, dwl``; outputs ``x, y, theta, v, omega, D,
        phi_e, xr, yr``; states: the controller's, then the plant's.
    controller, plant, monitor : control.NonlinearIOSystem
        The blocks (the monitor is a DH block computing ``D, phi_e`` for
        the record, whatever the controller uses internally).
    order : tuple of int
        Indices into ``system.syslist`` in an order where every block's
        inputs are known when it is evaluated: the plant (no feedthrough)
        first.
    """

    system: ct.InterconnectedSystem
    controller: ct.NonlinearIOSystem
    plant: ct.NonlinearIOSystem
    monitor: ct.NonlinearIOSystem
    order: tuple

    def initial_state(self, pose):
        """Loop state vector for an initial pose ``(x, y, theta)``.

        A plant whose state is not the pose (e.g. the MuJoCo plant) provides
        ``state_from_pose(pose)``.
        """
        pose = as_finite_array(pose, "initial pose (x, y, theta)", shape=(3,))
        ctrl = np.asarray(getattr(self.controller, "initial_state",
                                  np.zeros(self.controller.nstates)),
                          dtype=float).reshape(-1)
        from_pose = getattr(self.plant, "state_from_pose", None)
        plant = pose if from_pose is None else from_pose(pose)
        return np.concatenate([ctrl, plant])


def closed_loop(controller, plant, name="tracking_loop"):
    """Interconnect a controller and a plant into the tracking loop.

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        Inputs ``xr, yr, x, y, theta``; outputs ``v, omega``.
    plant : control.NonlinearIOSystem
        Inputs ``v, omega, dwr, dwl``; outputs ``x, y, theta`` computed from
        its state alone (no direct feedthrough).
    name : str, optional

    Returns
    -------
    ClosedLoop
    """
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
    connections = (
        [[f"{c}.{s}", f"{p}.{s}"] for s in POSE]
        + [[f"{m}.{s}", f"{p}.{s}"] for s in POSE]
        + [[f"{p}.{s}", f"{c}.{s}"] for s in COMMAND])
    inplist = ([[f"{c}.{s}", f"{m}.{s}"] for s in REFERENCE]
               + [f"{p}.{s}" for s in WHEEL_DISTURBANCE])
    outlist = ([f"{p}.{s}" for s in POSE] + [f"{c}.{s}" for s in COMMAND]
               + [f"{m}.{s}" for s in TRACKING_ERROR]
               + [f"{m}.{s}_out" for s in REFERENCE])
    system = ct.interconnect(
        [controller, plant, monitor], connections=connections,
        inplist=inplist, outlist=outlist, inputs=LOOP_INPUTS,
        outputs=LOOP_OUTPUTS, name=name, dt=plant.dt)
    return ClosedLoop(system, controller, plant, monitor, order=(1, 2, 0))


def tracking_monitor(name="monitor"):
    """DH block that also passes the reference through, for the record.

    Static system with inputs ``xr, yr, x, y, theta`` and outputs ``D``
    (m), ``phi_e`` (rad), ``xr_out``, ``yr_out`` (m). Same function as
    :func:`~zfl_analysis.systems.tracking_error_system`; the pass-through
    lets the loop report the reference as outputs of a block (python-control
    cannot print an interconnect whose outputs are subsystem inputs).
    """
    def outfcn(t, state, u, params):
        D, phi_e = tracking_error_in_block(u, name, t)
        return D, phi_e, u[0], u[1]

    return ct.nlsys(None, outfcn, inputs=CONTROLLER_INPUTS,
                    outputs=TRACKING_ERROR + tuple(f"{s}_out" for s in REFERENCE),
                    name=name, dt=None)


class _FusedLoop:
    """Per-step evaluation plan of an interconnect in a fixed block order."""

    def __init__(self, loop):
        sys = loop.system
        self.system = sys
        self.blocks = []
        n_out = sys.connect_map.shape[1]
        state_at = input_at = output_at = 0
        slices = []
        for sub in sys.syslist:
            slices.append((slice(state_at, state_at + sub.nstates),
                           slice(input_at, input_at + sub.ninputs),
                           slice(output_at, output_at + sub.noutputs)))
            state_at += sub.nstates
            input_at += sub.ninputs
            output_at += sub.noutputs
        for i in loop.order:
            xs, us, ys = slices[i]
            self.blocks.append((sys.syslist[i], xs, us, ys,
                                sys.connect_map[us], sys.input_map[us]))
        self.n_out, self.n_in = n_out, input_at

    def run(self, timepts, U, X0):
        sys = self.system
        T = len(timepts)
        x = np.array(X0, dtype=float)
        states = np.empty((sys.nstates, T))
        outputs = np.empty((sys.noutputs, T))
        ylist = np.zeros(self.n_out + self.n_in)
        ulist = np.zeros(self.n_in)
        outs = ylist[:self.n_out]
        for k in range(T):
            t = timepts[k]
            u = U[:, k]
            states[:, k] = x
            for sub, xs, us, ys, cmap, imap in self.blocks:
                ub = cmap @ outs + imap @ u
                ulist[us] = ub
                ylist[ys] = sub._out(t, x[xs], ub)
            # same arithmetic as InterconnectedSystem: the plant received
            # provisional inputs above, so recompute everyone's final inputs
            ulist = sys.connect_map @ outs + sys.input_map @ u
            ylist[self.n_out:] = ulist
            outputs[:, k] = sys.output_map @ ylist
            x_next = np.empty_like(x)
            for sub, xs, us, ys, cmap, imap in self.blocks:
                if sub.nstates:
                    x_next[xs] = sub._rhs(t, x[xs], ulist[us])
            x = x_next
        return states, outputs


def simulate(loop, timepts, inputs, initial_state, method="fused"):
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

    Returns
    -------
    control.TimeResponseData
    """
    check_choice(method, "simulation method", SIMULATION_METHODS)
    sys = loop.system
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
        return ct.input_output_response(sys, timepts, U, X0)
    sys._update_params(None)
    states, outputs = _FusedLoop(loop).run(timepts, U, X0)
    return ct.TimeResponseData(
        timepts, outputs, states, U, issiso=sys.issiso(),
        output_labels=sys.output_labels, input_labels=sys.input_labels,
        state_labels=sys.state_labels, sysname=sys.name,
        title="Input/output response for " + sys.name, success=True)
