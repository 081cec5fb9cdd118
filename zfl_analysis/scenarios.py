"""The paper's five reference trajectories and their simulation settings.

A :class:`Scenario` bundles a reference path ``(xr, yr)(t)`` with the run
length `T`, the sample time `h` and the robot's initial pose (paper Sec.
IV-B, eqs. 23-30; real-robot settings of Sec. V). Paths give analytic first
and second time derivatives, so controllers that need the reference
heading, speed or turn rate (e.g. Kanayama's) get them exactly.

>>> sc = scenario("circle")
>>> sc.H, sc.h, sc.reference_inputs().shape
(501, 0.05, (2, 501))

``sc.timepts`` and ``sc.reference_inputs()`` are the ``timepts`` and
``inputs`` of :func:`control.input_output_response`.
"""
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ._checks import (POSITION_LIMIT, SPEED_LIMIT, as_finite_array,
                      check_choice)

__all__ = ["SCENARIOS", "MAX_SAMPLES", "Scenario", "ScenarioSpec", "scenario",
           "scenario_spec", "register_scenario", "available_scenarios",
           "ensure_scenario_registered",
           "LineReference", "CircleReference", "LemniscateReference",
           "BSplineReference"]

# Paper data (Sec. IV-B): knots, control points, run length T (s) and
# initial position (m). Initial heading is -pi (0 on the real robot, Sec. V).
_BSPLINE1_KNOTS = (0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 10)
_BSPLINE1_POINTS = (
    (0.61, 1.27, 1.91, 1.62, 1.58, 0.67, 1.07, 0.35, 0.36, 1.17, 1.59, 1.86,
     1.97),
    (3.17, 3.31, 3.17, 2.46, 2.21, 2.38, 1.12, 1.57, 0.60, 0.78, 0.69, 0.69,
     0.67))
_BSPLINE2_KNOTS = (0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 9)
_BSPLINE2_POINTS = (
    (1.61, 1.92, 1.76, 0.60, 0.59, 1.76, 1.87, 0.43, 0.59, 1.54, 1.81, 1.66),
    (3.15, 2.80, 2.53, 2.79, 1.88, 2.19, 1.32, 1.61, 0.77, 0.94, 0.97, 0.92))
_SIM_H = 0.05           # s, paper Sec. IV-B
_REAL_ROBOT_H = 1.0     # s, paper Sec. V

# Below this speed (m/s) a reference counts as at rest: its heading is
# undefined there and its turn rate is reported as zero.
_REST_SPEED = 1e-12
#: Most samples a scenario may have (1 + T/h): a sanity bound that keeps a
#: run's arrays below ~100 MB (10**6 samples = 14 h at h = 0.05 s); a T or
#: h that asks for more is a unit error, and would otherwise exhaust memory.
MAX_SAMPLES = 10 ** 6


@dataclass(frozen=True)
class LineReference:
    """Straight line at constant velocity, ``p(t) = start + rate * t``.

    Parameters
    ----------
    start : (float, float)
        Position at t = 0, m. Paper eq. 23: ``(3.15, 3.15)``.
    rate : (float, float)
        Constant velocity ``(dx/dt, dy/dt)``, m/s. Paper eq. 23:
        ``(0.3, 0.3)``.

    Examples
    --------
    >>> LineReference().position(np.array([0.0, 1.0]))      # m at t = 0, 1 s
    (array([3.15, 3.45]), array([3.15, 3.45]))
    """
    start: tuple = (3.15, 3.15)
    rate: tuple = (0.3, 0.3)

    def position(self, t):
        return (self.start[0] + self.rate[0] * t,
                self.start[1] + self.rate[1] * t)

    #: Elementwise NumPy operations only: element i of a vector `t`
    #: is bit for bit the scalar call at ``t[i]``.
    position_each = position

    def velocity(self, t):
        return np.full_like(t, self.rate[0]), np.full_like(t, self.rate[1])

    def acceleration(self, t):
        return np.zeros_like(t), np.zeros_like(t)


@dataclass(frozen=True)
class CircleReference:
    """Counter-clockwise circle, ``p(t) = center + radius (cos wt, sin wt)``.

    Parameters
    ----------
    center : (float, float)
        Centre, m. Paper eq. 24: ``(4, 3.15)``.
    radius : float
        Radius, m. Paper: 1.
    rate : float
        Angular rate w of the parameter, rad/s. Paper: 0.3.

    Examples
    --------
    >>> ref = CircleReference()
    >>> [float(np.hypot(*ref.velocity(t))) for t in (0.0, 5.0)]   # m/s
    [0.3, 0.3]
    """
    center: tuple = (4.0, 3.15)
    radius: float = 1.0
    rate: float = 0.3

    def position(self, t):
        wt = self.rate * t
        return (self.center[0] + self.radius * np.cos(wt),
                self.center[1] + self.radius * np.sin(wt))

    #: Elementwise NumPy operations only: element i of a vector `t`
    #: is bit for bit the scalar call at ``t[i]``.
    position_each = position

    def velocity(self, t):
        wt, rw = self.rate * t, self.radius * self.rate
        return -rw * np.sin(wt), rw * np.cos(wt)

    def acceleration(self, t):
        wt, rw2 = self.rate * t, self.radius * self.rate ** 2
        return -rw2 * np.cos(wt), -rw2 * np.sin(wt)


@dataclass(frozen=True)
class LemniscateReference:
    """Figure eight, ``p(t) = center + (sin wt, sin wt cos wt)``.

    The y term equals ``sin(2 wt) / 2``, which gives the derivatives.

    Parameters
    ----------
    center : (float, float)
        Centre (the crossing point), m. Paper eq. 25: ``(4, 3.15)``.
    rate : float
        Angular rate w of the parameter, rad/s. Paper: 0.3.

    Examples
    --------
    >>> [float(v) for v in LemniscateReference().position(0.0)]  # crossing, m
    [4.0, 3.15]
    """
    center: tuple = (4.0, 3.15)
    rate: float = 0.3

    def position(self, t):
        wt = self.rate * t
        return (self.center[0] + np.sin(wt),
                self.center[1] + np.sin(wt) * np.cos(wt))

    #: Elementwise NumPy operations only: element i of a vector `t`
    #: is bit for bit the scalar call at ``t[i]``.
    position_each = position

    def velocity(self, t):
        w = self.rate
        return w * np.cos(w * t), w * np.cos(2 * w * t)

    def acceleration(self, t):
        w = self.rate
        return -w ** 2 * np.sin(w * t), -2 * w ** 2 * np.sin(2 * w * t)


def _bspline_basis(knots, order, u):
    """Cox-de Boor basis matrix, shape ``(u.size, knots.size - order)``.

    Eqs. 27-29 with one change to eq. 28: a `u` on or beyond the last knot
    is put in the last non-empty interval, so ``u = u_L`` gives the left
    limit (the last control point) instead of the all-zero basis that the
    half-open intervals would give. `u` must lie in the base interval.
    """
    n_coef = knots.size - order
    # Interval index searched in the base interval [u_{k-1}, u_{NC}] only,
    # which also skips the empty intervals of the clamped ends.
    span = np.clip(np.searchsorted(knots, u, side="right") - 1,
                   order - 1, n_coef - 1)
    basis = np.zeros((u.size, knots.size - 1))
    basis[np.arange(u.size), span] = 1.0
    for k in range(2, order + 1):
        left = knots[:knots.size - k + 1]            # u_c
        right = knots[k - 1:]                        # u_{c+k-1}
        width = right - left
        safe = np.where(width > 0, width, 1.0)
        w = np.where(width > 0, (u[:, None] - left) / safe, 0.0)  # eq. 29
        basis = w[:, :-1] * basis[:, :-1] + (1 - w[:, 1:]) * basis[:, 1:]
    return basis


def _bspline_derivative(knots, coefs, order):
    """Knots, coefficients and order of the derivative (w.r.t. u) spline."""
    width = knots[order:-1] - knots[1:-order]        # u_{c+k} - u_{c+1}
    safe = np.where(width > 0, width, 1.0)
    diff = np.where(width > 0, (order - 1) * np.diff(coefs, axis=-1) / safe,
                    0.0)
    return knots[1:-1], diff, order - 1


@dataclass(frozen=True)
class BSplineReference:
    """B-spline path traversed in `duration` seconds (paper eqs. 26-30).

    Parameters
    ----------
    knots : tuple of float
        Non-decreasing knot sequence ``u_1 ... u_L`` (dimensionless).
    control_points : (tuple of float, tuple of float)
        ``(x_hat, y_hat)``, each of length NC, m. The order is
        ``k = L - NC`` (4, i.e. cubic, for the paper's splines).
    duration : float
        Time T, s, over which ``u`` runs from ``u_1`` to ``u_L`` (eq. 30).

    Notes
    -----
    Evaluated by the Cox-de Boor recursion (eqs. 27-29); ``t = T`` is taken
    as the left limit, which for clamped knots is the last control point.
    Derivatives use the standard formula
    ``d/du sum P_c B_{c,k} = sum (k-1)(P_{c+1}-P_c)/(u_{c+k}-u_{c+1}) B_{c+1,k-1}``
    times ``du/dt = (u_L - u_1)/T``. Outside ``[0, T]`` the path is held
    at its end point: position constant, velocity and acceleration zero.

    The recursion is kept (not :class:`scipy.interpolate.BSpline`, which
    agrees to 9e-16 m) because the committed ``paper_figures/`` depend on
    its last bits: FL-PID's runs on the B-splines amplify a 1e-15 m change
    of the reference into other 6-digit metrics (``docs/method.md`` §8).

    Examples
    --------
    >>> ref = BSplineReference((0, 0, 1, 1), ((0.0, 2.0), (1.0, 1.0)),
    ...                        duration=4.0)     # order 2: a straight segment
    >>> ref.position(np.array([0.0, 2.0, 4.0]))
    (array([0., 1., 2.]), array([1., 1., 1.]))
    >>> ref.velocity(np.array([2.0]))            # 2 m in 4 s
    (array([0.5]), array([0.]))
    """
    knots: tuple
    control_points: tuple
    duration: float
    _pieces: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        knots = as_finite_array(self.knots, "B-spline knots", ndim=1)
        coefs = as_finite_array(self.control_points,
                                "B-spline control points", shape=(2, None))
        order = knots.size - coefs.shape[1]
        if order < 1 or np.any(np.diff(knots) < 0) or knots[-1] <= knots[0]:
            raise ValueError(
                f"B-spline needs non-decreasing knots spanning a non-empty "
                f"range and more knots than control points; got "
                f"{knots.size} knots and {coefs.shape[1]} control points")
        duration = float(as_finite_array(self.duration, "B-spline duration",
                                         ndim=0))
        if duration <= 0:
            raise ValueError(
                f"B-spline duration must be positive, got {duration!r}")
        # Position, first and second derivative splines, built once; order
        # 0 marks the derivative of a piecewise-constant spline (zero).
        pieces = [(knots, coefs, order)]
        for _ in range(2):
            k, c, o = pieces[-1]
            pieces.append(_bspline_derivative(k, c, o) if o > 1 else (k, c, 0))
        object.__setattr__(self, "_pieces", tuple(pieces))
        # Tuples keep the dataclass comparable and hashable.
        object.__setattr__(self, "knots", tuple(knots.tolist()))
        object.__setattr__(self, "control_points",
                           tuple(tuple(row) for row in coefs.tolist()))
        object.__setattr__(self, "duration", duration)

    def _evaluate(self, t, derivative):
        knots, coefs, order = self._pieces[derivative]
        base = self._pieces[0][0]
        du_dt = (base[-1] - base[0]) / self.duration
        flat = np.ravel(t)
        u = base[0] + np.clip(flat / self.duration, 0.0, 1.0) * (
            base[-1] - base[0])                            # eq. 30
        if order == 0:
            value = np.zeros((2, flat.size))
        else:
            value = coefs @ _bspline_basis(knots, order, u).T
        value = value * du_dt ** derivative
        if derivative:
            # The held ends are at rest. The tolerance keeps a last sample
            # k*h that overshoots T by rounding (3 * 0.1 > 0.3) moving.
            slack = 1e-9 * self.duration
            value[:, (flat < -slack) | (flat > self.duration + slack)] = 0.0
        return value[0].reshape(np.shape(t)), value[1].reshape(np.shape(t))

    def position(self, t):
        return self._evaluate(t, 0)

    def position_each(self, t):
        """Position at each time of a 1-D `t` (s), element i bit for bit
        ``position(t[i])``: the basis rows are elementwise, and the
        control-point sum is one ``(2, NC) @ (NC, 1)`` product per time
        (stacked), as the scalar call makes it; ``position(t)`` itself
        sums all times in one matrix product, whose rounding can differ
        in the last bit."""
        knots, coefs, order = self._pieces[0]
        flat = np.ravel(np.asarray(t, dtype=float))
        u = knots[0] + np.clip(flat / self.duration, 0.0, 1.0) * (
            knots[-1] - knots[0])                          # eq. 30
        basis = _bspline_basis(knots, order, u)
        value = (coefs[None] @ basis[:, :, None])[:, :, 0]
        return value[:, 0], value[:, 1]

    def velocity(self, t):
        return self._evaluate(t, 1)

    def acceleration(self, t):
        return self._evaluate(t, 2)


@dataclass(frozen=True)
class Scenario:
    """A reference path with its run length, sample time and start pose.

    Parameters
    ----------
    name : str
        Scenario name, e.g. ``"circle"``.
    T : float
        Run length, s. Must be a whole number of sample times.
    h : float
        Sample time, s.
    initial_pose : (float, float, float)
        Robot start ``(x, y, theta)`` in m, m, rad.
    path : object
        Reference path with methods ``position(t)``, ``velocity(t)``
        and ``acceleration(t)``, each returning an ``(x, y)`` pair of
        arrays shaped like the float array `t`, in m, m/s and m/s^2
        (e.g. :class:`CircleReference`).
    real_robot : bool, optional
        True for the paper's real-robot configuration (Sec. V).

    Examples
    --------
    >>> sc = Scenario("short", T=1.0, h=0.05, initial_pose=(0.0, 0.0, 0.0),
    ...               path=CircleReference())
    >>> sc.H, float(sc.timepts[-1])              # samples, s
    (21, 1.0)
    >>> [round(float(v), 3) for v in sc.reference(0.0)]   # m
    [5.0, 3.15]
    """
    name: str
    T: float
    h: float
    initial_pose: tuple
    path: object = field(repr=False)
    real_robot: bool = False

    def __post_init__(self):
        where = f"scenario {self.name!r}"
        T = float(as_finite_array(self.T, f"{where} T", ndim=0))
        h = float(as_finite_array(self.h, f"{where} h", ndim=0))
        if T <= 0 or h <= 0:
            raise ValueError(f"{where} needs T > 0 and h > 0, "
                             f"got T={T!r}, h={h!r}")
        steps = T / h
        if not steps < MAX_SAMPLES:
            raise ValueError(f"{where}: T / h = {T} s / {h} s = {steps:.4g} "
                             f"steps is more than MAX_SAMPLES = "
                             f"{MAX_SAMPLES:.0e} samples")
        # python-control's discrete simulation needs timepts = k*h exactly,
        # so a T that is not a whole number of steps cannot be honoured.
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise ValueError(f"{where}: T = {T} s is not a "
                             f"whole number of sample times h = {h} s")
        pose = as_finite_array(self.initial_pose, f"{where} initial_pose",
                               shape=(3,))
        # Plain floats keep the frozen dataclass hashable and its repr short.
        object.__setattr__(self, "T", T)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "initial_pose", tuple(pose.tolist()))
        object.__setattr__(self, "real_robot", bool(self.real_robot))

    @property
    def H(self):
        """Number of samples H = 1 + T/h (paper Sec. IV-B)."""
        return 1 + round(self.T / self.h)

    @property
    def timepts(self):
        """Sample times ``arange(H) * h``, s."""
        return np.arange(self.H) * self.h

    def _call(self, method, t):
        t = as_finite_array(t, "t")
        x, y = getattr(self.path, method)(t)
        # Indexing with () turns 0-d results into NumPy scalars.
        return np.asarray(x, dtype=float)[()], np.asarray(y, dtype=float)[()]

    def reference(self, t):
        """Reference position ``(xr, yr)`` at time(s) `t` (s), in m."""
        return self._call("position", t)

    def reference_each(self, t):
        """Reference positions at the times of a 1-D array `t` (s), m:
        element i bit for bit ``reference(float(t[i]))`` (``reference(t)``
        of a B-spline can differ from it in the last bit).

        Parameters
        ----------
        t : array_like, shape (n,)

        Returns
        -------
        xr, yr : ndarray, shape (n,)

        Examples
        --------
        >>> sc = scenario("bspline1")
        >>> x, y = sc.reference_each([1.0, 2.5])
        >>> float(x[1]) == float(sc.reference(2.5)[0])
        True
        """
        t = as_finite_array(t, "t", ndim=1)
        each = getattr(self.path, "position_each", None)
        if each is None:            # a user's path: one scalar call a time
            xy = [self.reference(v) for v in t.tolist()]
            return (np.array([float(x) for x, _ in xy]),
                    np.array([float(y) for _, y in xy]))
        x, y = each(t)
        return (np.broadcast_to(np.asarray(x, dtype=float), t.shape).copy(),
                np.broadcast_to(np.asarray(y, dtype=float), t.shape).copy())

    def reference_velocity(self, t):
        """Reference velocity ``(dxr, dyr)`` at time(s) `t` (s), in m/s."""
        return self._call("velocity", t)

    def reference_acceleration(self, t):
        """Reference acceleration ``(ddxr, ddyr)`` at `t` (s), in m/s^2."""
        return self._call("acceleration", t)

    def reference_speed(self, t):
        """Reference speed ``|dp/dt|`` at time(s) `t` (s), in m/s."""
        return np.hypot(*self.reference_velocity(t))

    def reference_heading(self, t):
        """Direction of travel of the reference at `t` (s), rad in (-pi, pi].

        Where the reference is at rest (a B-spline held beyond ``[0, T]``)
        the heading is the one at the nearest end of ``[0, T]``, so the
        held reference keeps facing the way it arrived.
        """
        t = as_finite_array(t, "t")
        dx, dy = self.reference_velocity(t)
        resting = np.hypot(dx, dy) < _REST_SPEED
        if np.any(resting):
            ex, ey = self.reference_velocity(np.clip(t, 0.0, self.T))
            dx, dy = np.where(resting, ex, dx), np.where(resting, ey, dy)
        heading = np.arctan2(dy, dx)
        return np.where(heading == -np.pi, np.pi, heading)[()]

    def reference_turn_rate(self, t):
        """Yaw rate of the reference, ``(dx ddy - dy ddx)/|v|^2``, rad/s.

        Zero where the reference is at rest.
        """
        dx, dy = self.reference_velocity(t)
        ddx, ddy = self.reference_acceleration(t)
        speed2 = dx * dx + dy * dy
        moving = speed2 >= _REST_SPEED ** 2
        rate = (dx * ddy - dy * ddx) / np.where(moving, speed2, 1.0)
        return np.where(moving, rate, 0.0)[()]

    def check_reference(self, derivatives=True):
        """Refuse a reference that is not finite or not physical on the
        time grid, before a run starts.

        Parameters
        ----------
        derivatives : bool, default True
            Also check the velocity (finite, speed at most ``SPEED_LIMIT``
            m/s) and the acceleration (finite), which the classic
            controllers and the NMPC read (through the heading, the speed
            and the turn rate).

        Raises
        ------
        ValueError
            Naming the scenario, the signal, its value and the first time
            (s) where it is bad: a position that is not finite or not within
            ``POSITION_LIMIT`` m (:mod:`zfl_analysis._checks`), a
            non-finite velocity or acceleration, or a speed above
            ``SPEED_LIMIT``.
        """
        t = self.timepts
        where = f"scenario {self.name!r}"
        checks = [("position", ("xr", "yr"), "m", POSITION_LIMIT)]
        if derivatives:
            checks += [("velocity", ("dxr", "dyr"), "m/s", None),
                       ("acceleration", ("ddxr", "ddyr"), "m/s^2", None)]
        for method, names, unit, limit in checks:
            values = getattr(self.path, method)(t)
            for name, v in zip(names, values):
                v = np.broadcast_to(np.asarray(v, dtype=float), t.shape)
                bad = ~np.isfinite(v)
                if limit is not None:
                    bad |= ~(np.abs(v) < limit)
                if np.any(bad):
                    k = int(np.argmax(bad))
                    what = ("not finite" if not np.isfinite(v[k]) else
                            f"out of range (|{name}| must be below "
                            f"{limit:.7g} {unit})")
                    at = round(float(t[k]), 9)
                    raise ValueError(
                        f"{where}: reference {method} {name} = "
                        f"{float(v[k])!r} {unit} at t = {at!r} s is {what}")
            if method == "velocity":
                speed = np.hypot(*values)
                if np.any(speed > SPEED_LIMIT):
                    k = int(np.argmax(speed > SPEED_LIMIT))
                    at = round(float(t[k]), 9)
                    raise ValueError(
                        f"{where}: reference speed {float(speed[k])!r} m/s "
                        f"at t = {at!r} s is above SPEED_LIMIT = "
                        f"{SPEED_LIMIT:g} m/s (zfl_analysis._checks), no "
                        "wheeled robot's")

    def reference_inputs(self):
        """Reference signals ``(xr, yr)`` at :attr:`timepts`, shape (2, H).

        Rows follow :data:`zfl_analysis.signals.REFERENCE`, ready for the
        ``inputs`` argument of :func:`control.input_output_response`.
        """
        return np.vstack(self.reference(self.timepts))


@dataclass(frozen=True)
class ScenarioSpec:
    """A scenario as the package knows it, declared once.

    Parameters
    ----------
    name : str
        Canonical name (lower case, no spaces: ``"bspline1"``).
    title : str
        Name in figures and tables (``"B-Spline 1"``).
    path : callable
        ``path(T)`` returns the reference path for a run of length `T`
        (an object with ``reference``, ``velocity`` and ``acceleration``
        methods, like :class:`LineReference`).
    T : float
        Default run length, s.
    start : (float, float)
        Start position ``(x0, y0)``, m; the heading is -pi (Sec. IV) or 0
        (the real robot, Sec. V).
    figure : int, optional
        Number of the paper's tracking figure of this scenario (Figs.
        8-12); None for a scenario the paper does not have.

    Examples
    --------
    >>> spec = scenario_spec("circle")
    >>> spec.title, spec.T, spec.is_paper
    ('Circle', 25.0, True)
    """

    name: str
    title: str
    path: object
    T: float
    start: tuple
    figure: int = None

    def __post_init__(self):
        if _key(self.name) != self.name:
            raise ValueError(f"scenario name must be lower case without "
                             f"spaces, hyphens or underscores, got "
                             f"{self.name!r}")
        if not callable(self.path):
            raise TypeError(f"scenario {self.name!r}: path must be callable")
        if not (np.isfinite(self.T) and self.T > 0):
            raise ValueError(f"scenario {self.name!r}: T must be a positive "
                             f"number of seconds, got {self.T!r}")
        as_finite_array(self.start, f"scenario {self.name!r} start",
                        shape=(2,))

    @property
    def is_paper(self):
        """True for one of the paper's five scenarios."""
        return self.figure is not None


_SPECS = {}


def register_scenario(spec):
    """Make `spec` (a :class:`ScenarioSpec`) available as ``scenario(spec.name)``.

    Every grid, figure and command that lists scenarios then includes it.
    Returns `spec`.

    Parameters
    ----------
    spec : ScenarioSpec
        The scenario; a registered one of the same name is replaced.

    Returns
    -------
    ScenarioSpec
        `spec`.

    Raises
    ------
    TypeError
        If `spec` is not a :class:`ScenarioSpec`.

    Examples
    --------
    >>> def slow_line(T):                        # a module-level path factory
    ...     return LineReference(start=(1.0, 1.0), rate=(0.1, 0.05))
    >>> spec = register_scenario(ScenarioSpec("slowline", "Slow line",
    ...                                       slow_line, 12.0, (0.5, 1.5)))
    >>> scenario("slowline").H                   # 1 + 12 s / 0.05 s
    241
    >>> _ = _SPECS.pop("slowline")               # (leave the registry as found)
    """
    if not isinstance(spec, ScenarioSpec):
        raise TypeError(f"register_scenario takes a ScenarioSpec, got "
                        f"{spec!r}")
    _SPECS[spec.name] = spec
    return spec


def ensure_scenario_registered(spec):
    """Register `spec` unless a scenario of that name is registered (for
    workers that receive a spec with a grid task); returns the registered
    spec of that name.

    Parameters
    ----------
    spec : ScenarioSpec
        The spec a task carries.

    Returns
    -------
    ScenarioSpec
        The registered spec of ``spec.name`` (`spec` itself if it was not
        registered).

    Examples
    --------
    >>> ensure_scenario_registered(scenario_spec("line")) is scenario_spec("line")
    True
    """
    return _SPECS.setdefault(spec.name, spec)


def available_scenarios():
    """Names of the registered scenarios: the paper's five, then others.

    Returns
    -------
    tuple of str
        Canonical names, in registration order.

    Examples
    --------
    >>> available_scenarios()[:5]
    ('line', 'circle', 'lemniscate', 'bspline1', 'bspline2')
    """
    return tuple(_SPECS)


def _key(name):
    # "B-Spline 1", "bspline_1" and "BSPLINE1" all mean "bspline1".
    return "".join(ch for ch in name.lower() if ch not in " -_")


def _canonical_name(name):
    if not isinstance(name, str):
        raise TypeError(f"scenario name must be a string, got {name!r}")
    return check_choice(_key(name), "scenario", tuple(_SPECS))


def scenario_spec(name):
    """The :class:`ScenarioSpec` of `name` (case, spaces, hyphens ignored).

    Parameters
    ----------
    name : str
        A registered scenario's name, in any of its spellings
        (``"B-Spline 1"``, ``"bspline_1"``).

    Returns
    -------
    ScenarioSpec

    Raises
    ------
    ValueError
        If no scenario of that name is registered (listing the names).

    Examples
    --------
    >>> spec = scenario_spec("B-Spline 1")
    >>> spec.name, spec.T, spec.start, spec.figure      # T in s, start in m
    ('bspline1', 28.0, (1.0, 3.0), 11)
    """
    return _SPECS[_canonical_name(name)]


# Paths are module-level functions (or partials of one), so that a
# ScenarioSpec pickles by reference and travels to worker processes.
def _line_path(T):
    return LineReference()              # the class defaults are eq. 23


def _circle_path(T):
    return CircleReference()            # eq. 24


def _lemniscate_path(T):
    return LemniscateReference()        # eq. 25


def _bspline_path(knots, points, T):
    return BSplineReference(knots, points, duration=T)   # eqs. 26-30


# Paper data (Sec. IV-B, eqs. 23-30; Figs. 8-12).
for _spec in (
        ScenarioSpec("line", "Line", _line_path, 7.0, (5.25, 4.0), figure=8),
        ScenarioSpec("circle", "Circle", _circle_path, 25.0, (5.25, 4.0),
                     figure=9),
        ScenarioSpec("lemniscate", "Lemniscate", _lemniscate_path, 25.0,
                     (5.25, 4.0), figure=10),
        ScenarioSpec("bspline1", "B-Spline 1",
                     partial(_bspline_path, _BSPLINE1_KNOTS, _BSPLINE1_POINTS),
                     28.0, (1.0, 3.0), figure=11),
        ScenarioSpec("bspline2", "B-Spline 2",
                     partial(_bspline_path, _BSPLINE2_KNOTS, _BSPLINE2_POINTS),
                     25.0, (1.5, 3.0), figure=12)):
    register_scenario(_spec)
del _spec

#: Canonical names of the paper's scenarios, in the paper's order.
SCENARIOS = available_scenarios()


def scenario(name, real_robot=False, h=None, T=None):
    """Return a registered scenario (the paper's five, or one of yours).

    Parameters
    ----------
    name : str
        A registered scenario (:func:`available_scenarios`; the paper's
        :data:`SCENARIOS` are ``"line"``, ``"circle"``,
        ``"lemniscate"``, ``"bspline1"``, ``"bspline2"``). Case, spaces,
        hyphens and underscores are ignored, so ``"B-Spline 1"`` works.
    real_robot : bool, optional
        If True, use the real-robot configuration of Sec. V: h = 1 s and
        initial heading 0 rad (positions unchanged). Default False:
        h = 0.05 s and initial heading -pi rad (Sec. IV-B).
    h : float, optional
        Sample time, s, overriding the configuration's.
    T : float, optional
        Run length, s, overriding the paper's (7, 25, 25, 28, 25 s). For
        the B-splines `T` also sets the traversal time of eq. 30, so a
        shorter `T` gives the same path at a higher speed.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        If `name` is unknown (the message lists the valid names), or if
        `T` is not a whole number of sample times `h`.

    Examples
    --------
    >>> sc = scenario("circle")
    >>> sc.T, sc.h, sc.H, sc.initial_pose[:2]      # s, s, samples, m
    (25.0, 0.05, 501, (5.25, 4.0))
    >>> scenario("circle", real_robot=True).h      # Sec. V: h = 1 s
    1.0
    """
    spec = scenario_spec(name)
    x0, y0 = spec.start
    T = spec.T if T is None else T
    if h is None:
        h = _REAL_ROBOT_H if real_robot else _SIM_H
    heading = 0.0 if real_robot else -np.pi
    return Scenario(spec.name, T, h, (x0, y0, heading), spec.path(T),
                    real_robot=real_robot)
