"""Actuator faults: what the wheels make of the controller's command.

Each block has inputs ``v, omega`` (the controller's command, or the
previous actuator block's outputs) and outputs ``v_a, omega_a`` (m/s,
rad/s), and sits between the controller and the plant. Inside its time
window it maps the command to wheel speeds (eq. 2 inverted, the plant's
geometry), applies the fault, and maps back (eq. 2); outside it passes
the command through unchanged (the same bits). The plant then applies
its own wheel clip and the wheel-speed disturbance ``dwr, dwl`` as
always: the disturbance models the ground, not the motor, so it also
reaches a stuck wheel.

- :class:`WheelGain` -- one wheel's speed multiplied by ``gain`` (< 1: a
  weak motor);
- :class:`WheelStuck` -- one wheel at zero speed;
- :class:`WheelSpeedLimit` -- both wheel speeds clipped to a lower limit.
"""
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from ..signals import COMMAND
from .base import ACTUATOR, Perturbation, check_number, check_window

__all__ = ["WheelGain", "WheelStuck", "WheelSpeedLimit", "ACTUATED_COMMAND",
           "WHEELS"]

#: Outputs of every actuator block.
ACTUATED_COMMAND = ("v_a", "omega_a")
#: Wheel names.
WHEELS = ("right", "left")


class ActuatorBlock(ct.NonlinearIOSystem):
    """Static block: gains and a clip on the wheel speeds in a window."""

    def __init__(self, perturbation, gains, limit, start, stop, geometry,
                 name, dt):
        half = 0.5 * geometry.track
        r, L = geometry.wheel_radius, geometry.track
        half_r = 0.5 * r
        gr, gl = gains
        low = -limit

        def outfcn(t, x, u, params):
            v, omega = float(u[0]), float(u[1])
            if not start <= t < stop:
                return np.array([v, omega])
            wr = gr * ((v + omega * half) / r)
            wl = gl * ((v - omega * half) / r)
            wr = min(max(wr, low), limit)
            wl = min(max(wl, low), limit)
            return np.array([(wr + wl) * half_r, (wr - wl) * r / L])

        class _Eval:
            def output(self, t, X, U):
                if not start <= t < stop:
                    return U[:, :2].copy()
                v, omega = U[:, 0], U[:, 1]
                wr = gr * ((v + omega * half) / r)
                wl = gl * ((v - omega * half) / r)
                wr = np.minimum(np.maximum(wr, low), limit)
                wl = np.minimum(np.maximum(wl, low), limit)
                return np.column_stack([(wr + wl) * half_r,
                                        (wr - wl) * r / L])

        super().__init__(None, outfcn, inputs=COMMAND,
                         outputs=ACTUATED_COMMAND, name=name, dt=dt)
        self.perturbation = perturbation
        self._eval = _Eval()

    def batch(self, n, params):
        """Lock-step evaluator (row i = the per-run block, same bits)."""
        return self._eval

    def initial_state_from_pose(self, pose):
        return np.zeros(0)


def _wheel(value, owner):
    if value not in WHEELS:
        raise ValueError(f"{owner}.wheel must be one of {WHEELS}, got "
                         f"{value!r}")
    return value


def _geometry(geometry, owner):
    if geometry is None:
        raise ValueError(f"{owner} needs the plant's wheel geometry (track "
                         "and wheel radius); the plant offers none")
    return geometry


@dataclass(frozen=True)
class WheelGain(Perturbation):
    """One wheel's speed multiplied by `gain` in a time window.

    Parameters
    ----------
    wheel : {"right", "left"}
    gain : float
        In [0, 1]: 0.5 = the wheel turns at half the commanded speed.
    start, stop : float, default 0 and inf
        The window, s.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> weak = zfl.perturbations.WheelGain(wheel="left", gain=0.7)
    >>> res = zfl.run("fl1", "circle", perturbations=[weak])
    """

    wheel: str = "right"
    gain: float = 1.0
    start: float = 0.0
    stop: float = math.inf
    kind = "wheel_gain"
    stage = ACTUATOR

    def __post_init__(self):
        _wheel(self.wheel, "WheelGain")
        object.__setattr__(self, "gain", check_number(
            self.gain, "WheelGain.gain", low=0.0, high=1.0))
        start, stop = check_window("WheelGain", self.start, self.stop)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)

    def block(self, dt, name, position, geometry=None):
        gains = (self.gain, 1.0) if self.wheel == "right" else (1.0,
                                                                 self.gain)
        return ActuatorBlock(self, gains, math.inf, self.start, self.stop,
                           _geometry(geometry, "WheelGain"), name, dt)


@dataclass(frozen=True)
class WheelStuck(Perturbation):
    """One wheel stuck (commanded speed 0) in a time window.

    Parameters
    ----------
    wheel : {"right", "left"}
    start, stop : float
        The window, s (default: the whole run).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> stuck = zfl.perturbations.WheelStuck(wheel="right", start=5, stop=7)
    >>> res = zfl.run("kanayama", "circle", perturbations=[stuck])
    """

    wheel: str = "right"
    start: float = 0.0
    stop: float = math.inf
    kind = "wheel_stuck"
    stage = ACTUATOR

    def __post_init__(self):
        _wheel(self.wheel, "WheelStuck")
        start, stop = check_window("WheelStuck", self.start, self.stop)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)

    def block(self, dt, name, position, geometry=None):
        gains = (0.0, 1.0) if self.wheel == "right" else (1.0, 0.0)
        return ActuatorBlock(self, gains, math.inf, self.start, self.stop,
                           _geometry(geometry, "WheelStuck"), name, dt)


@dataclass(frozen=True)
class WheelSpeedLimit(Perturbation):
    """Both wheel speeds clipped to ``+-limit`` (rad/s) in a time window.

    Below the plant's own ``wheel_speed_limit`` (12 rad/s by default)
    this is a weaker drive; the plant's clip still applies after it.

    Parameters
    ----------
    limit : float
        rad/s, > 0.
    start, stop : float
        The window, s (default: the whole run).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> slow = zfl.perturbations.WheelSpeedLimit(limit=4.0)
    >>> res = zfl.run("zfl", "line", perturbations=[slow])
    """

    limit: float = 12.0
    start: float = 0.0
    stop: float = math.inf
    kind = "wheel_speed_limit"
    stage = ACTUATOR

    def __post_init__(self):
        object.__setattr__(self, "limit", check_number(
            self.limit, "WheelSpeedLimit.limit", low=0.0, open_low=True))
        start, stop = check_window("WheelSpeedLimit", self.start, self.stop)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)

    def block(self, dt, name, position, geometry=None):
        return ActuatorBlock(self, (1.0, 1.0), self.limit, self.start,
                           self.stop, _geometry(geometry, "WheelSpeedLimit"),
                           name, dt)
