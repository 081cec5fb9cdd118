"""Classic trackers a user would pick instead of a fuzzy map.

Two static python-control systems with the controller signals of
:mod:`zfl_analysis.signals` (inputs ``xr, yr, x, y, theta``, outputs
``v, omega``); docs/method.md, "Classic trackers", gives the laws, the
defaults and why.

``kanayama``
    Kanayama, Kimura, Miyazaki, Noguchi (1990), "A stable tracking control
    method for an autonomous mobile robot", Proc. IEEE ICRA, 384-389. With
    the error in the robot frame ``e = R(theta)^T (p_r - p)`` and
    ``e_theta = wrap(theta_r - theta)``::

        v     = v_r cos e_theta + K_x e_x
        omega = omega_r + v_r (K_y e_y + K_theta sin e_theta)

    ``theta_r, v_r, omega_r`` (reference heading, speed, turn rate) come
    analytically from the scenario at the controller's time ``t``; the
    position ``p_r = (xr, yr)`` comes from the inputs.

``purepursuit``
    Pure pursuit of a look-ahead point ``g = (xr, yr) + p_r(t + tau) -
    p_r(t)`` (the reference ``tau`` seconds ahead): curvature
    ``kappa = 2 sin(alpha) / L_d`` (``alpha`` the bearing of ``g`` from the
    heading, ``L_d = |g - p|``), speed "travel the pursuit arc to ``g`` in
    ``tau``", ``v = s / tau`` with the arc length ``s = L_d alpha / sin
    alpha``, and ``omega = kappa v``. Position only: it uses the
    reference's positions, not its heading or derivatives.

Both clip their commands to ``v in [v_min, v_max]`` (default ``[0, 0.5]``
m/s, the fuzzy controllers' range) and ``|omega| <= omega_max`` (presets as
the fuzzy maps: ``"rad_s"`` = 6 rad/s default, ``"rpm"``), never return a
non-finite command, and refuse a non-finite input with an error naming the
signal.

Run-time parameters: the gains, the bounds and the look-ahead are the
systems' ``params`` (``K_x, K_y, K_theta, v_min, v_max, omega_max`` for
Kanayama; ``lookahead_time, v_max, omega_max`` for pure pursuit), and a
value given at run time (``control.input_output_response(...,
params={"omega_max": 1.0})``) is used instead, checked once per distinct
value.
"""
import math
import sys
from collections import namedtuple
from functools import lru_cache
from math import atan2, copysign, cos, hypot, isfinite, sin

import control as ct

from ..._checks import SPEED_LIMIT, as_real, check_positive, check_timebase
from ..._params import ParamCheck, RuntimeParams
from ...maps import OMEGA_MAX_LIMIT, OMEGA_MAX_PRESETS, resolve_omega_max
from ...signals import COMMAND, CONTROLLER_INPUTS
from ..tracking_error import D_MIN, check_controller_inputs
from ._reference import finite_reference as _finite_reference
from ..unicycle import wrap_angle_scalar
from .spec import ControllerSpec, Option, Tunable

__all__ = ["KANAYAMA_GAINS", "V_MAX", "LOOKAHEAD_TIME", "ClassicController",
           "KanayamaController", "PurePursuitController", "KanayamaSettings",
           "PurePursuitSettings", "kanayama", "purepursuit"]

#: Default speed bound, m/s (the paper's [0, 0.5] m/s, Sec. IV-C).
V_MAX = 0.5
#: Default Kanayama gains: K_x in 1/s, K_y in 1/m^2, K_theta in 1/m
#: (docs/method.md, "Classic trackers", for why these values).
KANAYAMA_GAINS = {"K_x": 2.0, "K_y": 25.0, "K_theta": 10.0}
#: Default pure-pursuit look-ahead time tau, s.
LOOKAHEAD_TIME = 0.5
#: Largest gain accepted (in the gain's unit): a sanity bound. With errors
#: below 2 POSITION_LIMIT and speeds below SPEED_LIMIT every product of the
#: laws stays many decades inside float range; a larger gain is a unit
#: error (the tunable ranges end at 100).
GAIN_LIMIT = 1e6
#: Largest look-ahead time accepted, s (a sanity bound: 200 times the
#: default, beyond any run of the paper).
LOOKAHEAD_LIMIT = 100.0

# Position errors beyond this (m) are capped, direction kept: no effect on
# any physical pose (the commands are saturated long before), but it keeps
# every intermediate finite for any finite input (xr - x can overflow).
_ERROR_CAP = 1e150
_HALF_PI = 0.5 * math.pi
_FLOAT_MAX = sys.float_info.max


def _capped(dx, dy):
    """Position error (dx, dy), m, scaled down to at most _ERROR_CAP."""
    if not isfinite(dx):                    # xr - x overflowed
        dx = copysign(_FLOAT_MAX, dx)
    if not isfinite(dy):
        dy = copysign(_FLOAT_MAX, dy)
    big = max(abs(dx), abs(dy))
    if big > _ERROR_CAP:
        scale = _ERROR_CAP / big
        dx, dy = dx * scale, dy * scale
    return dx, dy


def _resolve_scenario(scenario, who):
    """A Scenario (or duck-typed equivalent) from an object or a name."""
    if scenario is None:
        raise TypeError(
            f"{who} needs the reference trajectory: pass scenario= (a "
            "zfl_analysis.Scenario or a scenario name such as 'circle'); "
            "zfl.run passes it automatically")
    if isinstance(scenario, str):
        from ...scenarios import scenario as make_scenario
        return make_scenario(scenario)
    needed = ("reference", "reference_speed", "reference_heading",
              "reference_turn_rate")
    missing = [m for m in needed if not callable(getattr(scenario, m, None))]
    if missing:
        raise TypeError(
            f"{who}: scenario must be a zfl_analysis.Scenario; "
            f"{scenario!r} lacks {missing}")
    return scenario


#: Sample times whose reference values a classic controller keeps
#: (Kanayama's heading, speed and turn rate): more than any paper
#: scenario's 561, so every generation of a tuning after the first finds
#: them (a pure function of t: the cache cannot change a value).
REFERENCE_CACHE = 4096


def _gain(value, name, unit):
    return check_positive(value, name, high=GAIN_LIMIT, unit=unit)


def _v_max(value):
    return check_positive(value, "v_max", high=SPEED_LIMIT, unit="m/s")


def _v_min(value):
    # the range [-v_max, 0] is checked with v_max (_kanayama_settings)
    return as_real(value, "v_min")


def _lookahead(value):
    return check_positive(value, "lookahead_time", high=LOOKAHEAD_LIMIT,
                          unit="s")


_OMEGA_MAX_CHECK = ParamCheck(
    resolve_omega_max, "a positive, finite yaw-rate bound in rad/s, at most "
    f"{OMEGA_MAX_LIMIT:g}, or a preset " + ", ".join(
        f"{k!r} ({v:.4g} rad/s)" for k, v in OMEGA_MAX_PRESETS.items()))
_V_MAX_CHECK = ParamCheck(_v_max, "a positive, finite speed bound in m/s, at"
                          f" most {SPEED_LIMIT:g}")


class ClassicController(ct.NonlinearIOSystem):
    """A static tracking controller defined by a scalar law.

    Subclasses implement :meth:`law`; this class turns it into a
    :class:`control.NonlinearIOSystem` with inputs ``xr, yr, x, y, theta``
    (m, m, m, m, rad) and outputs ``v`` (m/s), ``omega`` (rad/s), checks
    the inputs (a non-finite one raises ``ValueError`` naming the
    controller, the time and the signal), and guarantees a finite command
    inside ``[v_min, v_max] x [-omega_max, omega_max]``.

    Parameters
    ----------
    scenario : Scenario
    name : str
    dt : None or float
    params : dict
        The run-time parameters and their values (the factory's options,
        checked).
    checks : dict of str -> ParamCheck
        How to check each parameter given at run time.
    settings : callable
        ``settings(**params)`` -> the named tuple :meth:`law` reads.

    Attributes
    ----------
    scenario : Scenario
        Where the reference's future and derivatives come from.
    params : dict
        The controller's current settings; a call's ``params`` override
        them (python-control's ``params``).
    v_min, v_max, omega_max : float
        Command bounds, m/s and rad/s, of the current settings.
    """

    def __init__(self, scenario, *, name, dt, params, checks, settings):
        self.scenario = scenario
        resolve = RuntimeParams(name, params, checks, settings)
        self._resolve = resolve
        law = self.law

        def outfcn(t, state, u, params):
            xr, yr, x, y, theta = u.tolist()
            check_controller_inputs(xr, yr, x, y, theta, name, t)
            return law(resolve(params), t, xr, yr, x, y, theta)

        super().__init__(None, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, name=name, dt=dt, params=params)

    def settings(self, params=None):
        """The checked settings for `params` (default: :attr:`params`).

        Parameters
        ----------
        params : dict, optional
            Overrides of the controller's params, as in a simulation call.

        Returns
        -------
        namedtuple
            The values :meth:`law` uses (bounds resolved to m/s, rad/s).
        """
        return self._resolve(dict(self.params, **(params or {})))

    v_min = property(lambda self: self.settings().v_min,
                     doc="Lower speed bound of the current settings, m/s.")
    v_max = property(lambda self: self.settings().v_max,
                     doc="Speed bound of the current settings, m/s.")
    omega_max = property(lambda self: self.settings().omega_max,
                         doc="Yaw-rate bound of the current settings, rad/s.")

    def _check_time(self, t):
        t = float(t)
        if not isfinite(t):
            raise ValueError(f"{self.name}: time t must be finite, got {t!r}")
        return t

    def _bounded(self, s, v, omega, t):
        if v != v or omega != omega:    # NaN; infinities saturate below
            raise FloatingPointError(
                f"{self.name}: non-finite command (v={v!r}, omega={omega!r})"
                f" at t = {t} s")
        w = s.omega_max
        return (min(max(v, s.v_min), s.v_max), min(max(omega, -w), w))

    def law(self, s, t, xr, yr, x, y, theta):
        """Command ``(v, omega)`` for settings `s` and one observation."""
        raise NotImplementedError

    def command(self, t, xr, yr, x, y, theta, params=None):
        """Command ``(v, omega)`` for one observation at time `t` (s).

        Parameters
        ----------
        t : float
            Time, s.
        xr, yr, x, y : float
            Reference and robot positions, m.
        theta : float
            Robot heading, rad.
        params : dict, optional
            Overrides of the controller's params (as in a simulation).

        Returns
        -------
        (float, float)
            ``v`` (m/s) in ``[v_min, v_max]``, ``omega`` (rad/s) in
            ``[-omega_max, omega_max]``.
        """
        return self.law(self.settings(params), t, xr, yr, x, y, theta)

    def __str__(self):
        opts = ", ".join(f"{k}={v}" for k, v in self.params.items())
        return super().__str__() + f"\nLaw: {type(self).__name__}({opts})"


#: Settings of a Kanayama controller: gains (1/s, 1/m^2, 1/m) and bounds
#: (m/s, m/s, rad/s).
KanayamaSettings = namedtuple(
    "KanayamaSettings", "K_x K_y K_theta v_min v_max omega_max")


def _kanayama_settings(K_x, K_y, K_theta, v_min, v_max, omega_max):
    if not -v_max <= v_min <= 0.0:
        raise ValueError(
            f"v_min must be in [-v_max, 0] = [{-v_max}, 0], got {v_min!r}")
    return KanayamaSettings(K_x, K_y, K_theta, v_min, v_max, omega_max)


_KANAYAMA_CHECKS = {
    "K_x": ParamCheck(lambda v: _gain(v, "K_x", "1/s"),
                      f"a positive, finite gain in 1/s, at most "
                      f"{GAIN_LIMIT:g}"),
    "K_y": ParamCheck(lambda v: _gain(v, "K_y", "1/m^2"),
                      f"a positive, finite gain in 1/m^2, at most "
                      f"{GAIN_LIMIT:g}"),
    "K_theta": ParamCheck(lambda v: _gain(v, "K_theta", "1/m"),
                          f"a positive, finite gain in 1/m, at most "
                          f"{GAIN_LIMIT:g}"),
    "v_min": ParamCheck(_v_min,
                        "a finite speed in m/s with -v_max <= v_min <= 0"),
    "v_max": _V_MAX_CHECK,
    "omega_max": _OMEGA_MAX_CHECK,
}


class KanayamaController(ClassicController):
    """Kanayama et al. (1990) tracking law as a static system.

    See :func:`kanayama` for the parameters; ``K_x, K_y, K_theta``,
    ``v_min``, ``v_max``, ``omega_max`` are its run-time ``params``.
    """

    def __init__(self, scenario, *, K_x, K_y, K_theta, v_min, v_max,
                 omega_max, name, dt):
        sc = scenario

        # Memoised pure function of t (not of call order): inside an
        # interconnect the output function runs ~6x per step at the same t,
        # and a tuning's generations reuse the controller over the same
        # sample times (REFERENCE_CACHE holds a scenario's).
        @lru_cache(maxsize=REFERENCE_CACHE)
        def reference_state(t):
            return _finite_reference(
                (float(sc.reference_heading(t)), float(sc.reference_speed(t)),
                 float(sc.reference_turn_rate(t))),
                "reference (heading, speed, turn rate)", name, t)

        self.reference_state = reference_state
        super().__init__(
            scenario, name=name, dt=dt,
            params={"K_x": K_x, "K_y": K_y, "K_theta": K_theta,
                    "v_min": v_min, "v_max": v_max, "omega_max": omega_max},
            checks=_KANAYAMA_CHECKS, settings=_kanayama_settings)

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops
        (:class:`~.classic_batch.KanayamaBatch`)."""
        from .classic_batch import KanayamaBatch
        return KanayamaBatch(self, params)

    K_x = property(lambda self: self.settings().K_x,
                   doc="Along-track gain of the current settings, 1/s.")
    K_y = property(lambda self: self.settings().K_y,
                   doc="Cross-track gain of the current settings, 1/m^2.")
    K_theta = property(lambda self: self.settings().K_theta,
                       doc="Heading gain of the current settings, 1/m.")

    def errors(self, t, xr, yr, x, y, theta):
        """Robot-frame errors ``(e_x, e_y, e_theta)`` (m, m, rad) at `t`.

        ``e_x`` is along the heading, ``e_y`` to its left, ``e_theta =
        wrap(theta_r(t) - theta)`` in ``(-pi, pi]``.
        """
        t = self._check_time(t)
        dx, dy = _capped(xr - x, yr - y)
        c, s = cos(theta), sin(theta)
        theta_r = self.reference_state(t)[0]
        return (c * dx + s * dy, c * dy - s * dx,
                wrap_angle_scalar(theta_r - theta))

    def law(self, s, t, xr, yr, x, y, theta):
        """Kanayama's ``(v, omega)`` for settings `s` at time `t` (s).

        ``v = v_r cos e_theta + K_x e_x``, ``omega = omega_r + v_r (K_y e_y
        + K_theta sin e_theta)``, clipped to the bounds of `s` (a
        :class:`KanayamaSettings`); see :meth:`command`.
        """
        t = self._check_time(t)
        e_x, e_y, e_theta = self.errors(t, xr, yr, x, y, theta)
        _, v_r, omega_r = self.reference_state(t)
        v = v_r * cos(e_theta) + s.K_x * e_x
        omega = omega_r + v_r * (s.K_y * e_y + s.K_theta * sin(e_theta))
        return self._bounded(s, v, omega, t)

    def lyapunov(self, t, xr, yr, x, y, theta, params=None):
        """Kanayama's ``V = (e_x^2 + e_y^2)/2 + (1 - cos e_theta)/K_y``.

        Without saturation ``dV/dt = -K_x e_x^2 - v_r K_theta sin^2
        e_theta / K_y <= 0`` (continuous time). `params` as in
        :meth:`command`.
        """
        e_x, e_y, e_theta = self.errors(t, xr, yr, x, y, theta)
        K_y = self.settings(params).K_y
        return 0.5 * (e_x * e_x + e_y * e_y) + (1.0 - cos(e_theta)) / K_y


#: Settings of a pure-pursuit controller: look-ahead time (s) and bounds
#: (m/s, m/s, rad/s; ``v_min`` is always 0).
PurePursuitSettings = namedtuple(
    "PurePursuitSettings", "lookahead_time v_min v_max omega_max")


def _purepursuit_settings(lookahead_time, v_max, omega_max):
    return PurePursuitSettings(lookahead_time, 0.0, v_max, omega_max)


_PUREPURSUIT_CHECKS = {
    "lookahead_time": ParamCheck(
        _lookahead, f"a positive, finite look-ahead time in s, at most "
        f"{LOOKAHEAD_LIMIT:g}"),
    "v_max": _V_MAX_CHECK,
    "omega_max": _OMEGA_MAX_CHECK,
}


class PurePursuitController(ClassicController):
    """Pure pursuit of the reference `lookahead_time` ahead, static system.

    See :func:`purepursuit` for the law and the parameters;
    ``lookahead_time``, ``v_max`` and ``omega_max`` are its run-time
    ``params``.
    """

    def __init__(self, scenario, *, lookahead_time, v_max, omega_max, name,
                 dt):
        sc = scenario

        @lru_cache(maxsize=16)
        def preview(t, tau):
            # displacement of the reference over the look-ahead, m
            x0, y0 = _finite_reference(tuple(map(float, sc.reference(t))),
                                       "reference position", name, t)
            x1, y1 = _finite_reference(
                tuple(map(float, sc.reference(t + tau))),
                f"reference position {tau} s ahead", name, t)
            return x1 - x0, y1 - y0

        self._preview = preview
        super().__init__(
            scenario, name=name, dt=dt,
            params={"lookahead_time": lookahead_time, "v_max": v_max,
                    "omega_max": omega_max},
            checks=_PUREPURSUIT_CHECKS, settings=_purepursuit_settings)

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops
        (:class:`~.classic_batch.PurePursuitBatch`)."""
        from .classic_batch import PurePursuitBatch
        return PurePursuitBatch(self, params)

    lookahead_time = property(
        lambda self: self.settings().lookahead_time,
        doc="Look-ahead time tau of the current settings, s.")

    def preview(self, t, params=None):
        """Displacement ``p_r(t + tau) - p_r(t)`` of the reference, m."""
        return self._preview(t, self.settings(params).lookahead_time)

    def goal(self, t, xr, yr, params=None):
        """Look-ahead point ``(xr, yr) + p_r(t + tau) - p_r(t)``, m."""
        return self._goal(self.settings(params), t, xr, yr)

    def _goal(self, s, t, xr, yr):
        t = self._check_time(t)
        ddx, ddy = self._preview(t, s.lookahead_time)
        return xr + ddx, yr + ddy

    def geometry(self, t, xr, yr, x, y, theta, params=None):
        """``(L_d, alpha, kappa, s)`` of the pursuit arc at `t`.

        ``L_d`` (m) distance and ``alpha`` (rad, ``(-pi, pi]``) bearing of
        the goal from the heading; ``kappa`` (1/m) the curvature of the
        arc tangent to the heading through the goal, ``2 sin(alpha) /
        L_d`` for ``|alpha| <= pi/2`` and ``2 sgn(alpha) / L_d`` when the
        goal is behind; ``s`` (m) the arc length ``L_d a / sin a`` with
        ``a = min(|alpha|, pi/2)``. ``L_d < D_MIN`` gives all zeros.
        `params` as in :meth:`command`.
        """
        return self._geometry(self.settings(params), t, xr, yr, x, y, theta)

    def _geometry(self, settings, t, xr, yr, x, y, theta):
        gx, gy = self._goal(settings, t, xr, yr)
        dx, dy = _capped(gx - x, gy - y)
        L = hypot(dx, dy)
        if not L >= D_MIN:
            return L, 0.0, 0.0, 0.0
        alpha = wrap_angle_scalar(atan2(dy, dx) - wrap_angle_scalar(theta))
        a = abs(alpha)
        if a <= _HALF_PI:
            kappa = 2.0 * sin(alpha) / L
            s = L if a == 0.0 else L * (a / sin(a))
        else:                               # goal behind: tightest turn
            kappa = copysign(2.0 / L, alpha)
            s = L * _HALF_PI
        return L, alpha, kappa, s

    def law(self, s, t, xr, yr, x, y, theta):
        """Pure-pursuit ``(v, omega)`` for settings `s` at time `t` (s).

        ``v = min(s / tau, v_max, omega_max / |kappa|)``, ``omega = kappa
        v``: the speed is lowered, not the curvature, when ``omega`` would
        exceed its bound, so the commanded arc is the pursuit arc.
        """
        L, alpha, kappa, arc = self._geometry(s, t, xr, yr, x, y, theta)
        v = min(arc / s.lookahead_time, s.v_max)
        if abs(kappa) * v > s.omega_max:
            v = s.omega_max / abs(kappa)
        return self._bounded(s, v, kappa * v, t)


def kanayama(*, scenario=None, dt=None, K_x=KANAYAMA_GAINS["K_x"],
             K_y=KANAYAMA_GAINS["K_y"], K_theta=KANAYAMA_GAINS["K_theta"],
             v_max=V_MAX, v_min=0.0, omega_max="rad_s", name="kanayama"):
    """Kanayama et al. (1990) trajectory tracker.

    ``v = v_r cos e_theta + K_x e_x``, ``omega = omega_r + v_r (K_y e_y +
    K_theta sin e_theta)``, with ``(e_x, e_y) = R(theta)^T (p_r - p)`` and
    ``e_theta = wrap(theta_r - theta)``; ``theta_r, v_r, omega_r`` from
    ``scenario.reference_heading/speed/turn_rate(t)`` at the controller's
    time, ``p_r`` from the inputs ``xr, yr``.

    Parameters
    ----------
    scenario : Scenario or str
        The reference (``zfl.run`` passes it).
    dt : None or float, optional
        Time base (``None`` adopts the loop's).
    K_x : float, default 2
        Along-track gain, 1/s.
    K_y : float, default 25
        Cross-track gain, 1/m^2.
    K_theta : float, default 10
        Heading gain, 1/m (``2 sqrt(K_y)``: critically damped linearisation).
    v_max : float, default 0.5
        Speed bound, m/s.
    v_min : float, default 0
        Lower speed bound, m/s. Kanayama's law may command reverse; the
        default ``0`` is the fuzzy controllers' range (a departure from the
        original, which has no bound); ``v_min=-v_max`` allows reversing.
    omega_max : {"rad_s", "rpm"} or float, default "rad_s"
        Yaw-rate bound: 6 rad/s, 6 rpm, or a value in rad/s.
    name : str, default "kanayama"

    Returns
    -------
    KanayamaController
    """
    sc = _resolve_scenario(scenario, "kanayama")
    K_x, K_y, K_theta = (_gain(K_x, "K_x", "1/s"), _gain(K_y, "K_y", "1/m^2"),
                         _gain(K_theta, "K_theta", "1/m"))
    v_max = _v_max(v_max)
    v_min = as_real(v_min, "v_min")
    if not -v_max <= v_min <= 0.0:
        raise ValueError(
            f"v_min must be in [-v_max, 0] = [{-v_max}, 0], got {v_min!r}")
    return KanayamaController(sc, K_x=K_x, K_y=K_y, K_theta=K_theta,
                              v_min=v_min, v_max=v_max,
                              omega_max=resolve_omega_max(omega_max),
                              name=name, dt=check_timebase(dt))


def purepursuit(*, scenario=None, dt=None, lookahead_time=LOOKAHEAD_TIME,
                v_max=V_MAX, omega_max="rad_s", name="purepursuit"):
    """Pure-pursuit trajectory tracker with a time look-ahead.

    Goal ``g = (xr, yr) + p_r(t + tau) - p_r(t)``; with ``L_d = |g - p|``
    and ``alpha`` the bearing of ``g`` from the heading: ``kappa = 2
    sin(alpha) / L_d`` (``2 sgn(alpha) / L_d`` when ``|alpha| > pi/2``),
    ``v = min(s / tau, v_max, omega_max / |kappa|)`` with the arc length
    ``s = L_d alpha / sin(alpha)``, ``omega = kappa v``. On the reference
    ``s / tau`` is the reference's mean speed over the look-ahead; a lag
    ``delta`` behind it adds ``delta / tau`` (catch-up gain ``1/tau``).

    Parameters
    ----------
    scenario : Scenario or str
        The reference (``zfl.run`` passes it); only its positions are used.
    dt : None or float, optional
        Time base (``None`` adopts the loop's).
    lookahead_time : float, default 0.5
        tau, s: look-ahead time and speed-law time constant.
    v_max : float, default 0.5
        Speed bound, m/s (``v >= 0`` always).
    omega_max : {"rad_s", "rpm"} or float, default "rad_s"
    name : str, default "purepursuit"

    Returns
    -------
    PurePursuitController
    """
    sc = _resolve_scenario(scenario, "purepursuit")
    return PurePursuitController(
        sc, lookahead_time=_lookahead(lookahead_time), v_max=_v_max(v_max),
        omega_max=resolve_omega_max(omega_max), name=name,
        dt=check_timebase(dt))


# ------------------------------------------------------------------- specs
_OMEGA = Option("omega_max", "yaw-rate bound, rad/s, or a preset",
                kind="float", low=0.0, high=OMEGA_MAX_LIMIT, open_low=True,
                presets=("rad_s", "rpm"))
_CONTEXT = (Option("scenario", "the reference (zfl.run passes it)"),
            Option("dt", "time base, s (None: the loop's)", kind="float",
                   low=0.0, allow_none=True),
            Option("name", "system name", kind="str"))
_V_MAX = Option("v_max", "speed bound, m/s", kind="float", low=0.0,
                high=SPEED_LIMIT, open_low=True)


def _gain_option(name, doc):
    return Option(name, doc, kind="float", low=0.0, high=GAIN_LIMIT,
                  open_low=True)


SPECS = (
    ControllerSpec(
        "kanayama", kanayama, "Kanayama",
        "Kanayama et al. (1990) tracking law (reference heading, speed, "
        "turn rate)",
        group="rival", order=10, needs_scenario=True,
        options=_CONTEXT + (
            _gain_option("K_x", "along-track gain, 1/s"),
            _gain_option("K_y", "cross-track gain, 1/m^2"),
            _gain_option("K_theta", "heading gain, 1/m"),
            _V_MAX,
            Option("v_min", "lower speed bound, m/s (>= -v_max)",
                   kind="float", low=-SPEED_LIMIT, high=0.0),
            _OMEGA),
        # docs/method.md §11: gains for the 1 s sample time of Sec. V
        presets={"real_robot": {"omega_max": "rpm", "K_x": 0.5, "K_y": 4.0,
                                "K_theta": 4.0}},
        tunable=(Tunable("K_x", 0.1, 10.0, "log", "along-track gain, 1/s"),
                 Tunable("K_y", 0.5, 100.0, "log", "cross-track gain, 1/m^2"),
                 Tunable("K_theta", 0.5, 50.0, "log", "heading gain, 1/m"))),
    ControllerSpec(
        "purepursuit", purepursuit, "pure pursuit",
        "pure pursuit of the reference 0.5 s ahead, arc-time speed law",
        group="rival", order=11, needs_scenario=True,
        options=_CONTEXT + (
            Option("lookahead_time", "look-ahead time tau, s", kind="float",
                   low=0.0, high=LOOKAHEAD_LIMIT, open_low=True),
            _V_MAX, _OMEGA),
        presets={"real_robot": {"omega_max": "rpm"}},
        tunable=(Tunable("lookahead_time", 0.1, 5.0, "log",
                         "look-ahead time, s"),)),
)
