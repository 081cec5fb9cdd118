"""FL-PID: two fuzzy gain-scheduled PID loops (the paper's fuzzy-PID baseline).

The paper (Sec. IV-A) says only that FL-PID's rules are "based on [16]"
(Tiep et al.: a PID whose gains a fuzzy system tunes online from the error
and its rate), with Mamdani inference, min-max composition and centroid
defuzzification, and no explicit bound on v or omega.  Following the design
note (``zfl-method.md`` section 4.3, a proposal, not the paper's letter),
each loop is a Zhao-Tomizuka-Isaka fuzzy gain-scheduled PID:

- linear loop, error ``e_v = D cos(phi_e)`` (m): the along-heading
  component of the position error, signed so that its integral can unwind
  (``D >= 0`` itself would wind the integral up for ever);
- angular loop, error ``e_omega = phi_e`` (rad), its change wrapped to
  ``(-pi, pi]``.

Per loop, at step k (sample time h)::

    de_k   = e_k - e_{k-1}           (de_0 = 0; angular: wrapped)
    e_hat  = clip(e_k / E, -1, 1),   de_hat = clip(de_k / (Edot h), -1, 1)
    K'p, K'd, alpha = Mamdani(e_hat, de_hat)        (7 x 7 Zhao tables)
    Kp = Kp_min + K'p (Kp_max - Kp_min),  Kd = Kd_min + K'd (Kd_max - Kd_min)
    Ki = Kp^2 / (alpha Kd)                           (Ti = alpha Td)
    I_k = I_{k-1} + h e_k            (I_{-1} = 0)
    u_k = Kp e_k + Ki I_k + Kd de_k / h

The tables and membership functions are data
(``zfl_analysis/data/zhao_fgs_pid.toml``, read by
:func:`zfl_analysis.fuzzy.mamdani.load_mamdani`); the inference is
:class:`~zfl_analysis.fuzzy.mamdani.MamdaniInference` (min firing, min
implication, max aggregation, exact centroid by default).

State, not closures: the integral and the previous error of each loop, and
a "started" flag, are the state of the discrete-time ``nlsys``; the output
function is a pure function of (state, input) and the update function
returns the next state.  Why a flag rather than "previous error = first
error": the first error is only known once the first measurement arrives,
so initialising it would tie the initial state to a scenario's start pose
and reference; with the flag, the all-zero state *is* the reset state
(``de_0 = 0`` whatever the first measurement), python-control's default
initial state is correct, and a warm start is just a state with
``started = 1``.

Run-time parameters: the gain ranges and normalisation constants
(``kp_v, kd_v, e_scale_v, de_scale_v, kp_omega, kd_omega, e_scale_omega,
de_scale_omega``) are the system's ``params``; a value given at run time
(``control.input_output_response(..., params={"kp_omega": (1.0, 3.0)})``)
is used instead, checked once per distinct value. The sample time and the
rule tables are fixed when the controller is built.

No bound is applied to (v, omega) (the paper: "no explicit mechanism");
the plant's wheel-speed clip (``WheelGeometry.wheel_speed_limit``, 12 rad/s)
keeps the robot physical.  A non-finite command is an error, never an
output.
"""
import math
from importlib import resources
from math import cos, isfinite
from pathlib import Path

import control as ct
import numpy as np

from ..._checks import as_real, check_positive, check_range
from ..._params import ParamCheck, RuntimeParams
from ...fuzzy.mamdani import DEFUZZIFICATIONS, MamdaniInference
from ...fuzzy.mamdani_file import load_mamdani
from ...fuzzy.rules import RuleBaseError
from ...fuzzy.rulefile_schema import uncovered_point
from ...signals import COMMAND, CONTROLLER_INPUTS
from ..tracking_error import tracking_error_in_block
from ..unicycle import wrap_angle_scalar
from .spec import ControllerSpec, Option, Tunable

__all__ = ["FuzzyPIDController", "fuzzy_pid_controller",
           "default_fuzzy_pid_tables_path", "FUZZY_PID_STATES"]

#: State of the FL-PID controller, in order: the two integrals (m s, rad s),
#: the two previous errors (m, rad), and the "started" flag (0 before the
#: first update, 1 after).
FUZZY_PID_STATES = ("I_v", "I_omega", "e_v_prev", "e_omega_prev", "started")

# The engine's outputs, in the order the tables file must define them.
_GAIN_OUTPUTS = ("Kp_prime", "Kd_prime", "alpha")
# Sanity ranges of the gains and scales. Ki = Kp^2 / (alpha Kd) and the
# command Kp e + Ki I + Kd de / h stay finite for any error the loop
# accepts with Kp <= 1e6 and Kd >= 1e-6 (Ki <= 1e18 / alpha); a scale
# below 1e-6 makes de_hat = de / (scale h) a division by (nearly) zero.
_GAIN_MAX = 1e6
_KD_MIN = 1e-6
_SCALE_MIN, _SCALE_MAX = 1e-6, 1e6


def default_fuzzy_pid_tables_path():
    """Path of the shipped Zhao rule tables (``data/zhao_fgs_pid.toml``)."""
    return Path(str(resources.files("zfl_analysis") / "data"
                    / "zhao_fgs_pid.toml"))


def _gain_range(value, name, *, positive_min):
    """Check a ``(min, max)`` gain range and return it as two floats."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") \
            or len(value) != 2:
        raise TypeError(f"{name} must be a pair (min, max) of numbers, got "
                        f"{value!r}")
    try:
        lo, hi = (as_real(v, f"{name}[{i}]") for i, v in enumerate(value))
    except ValueError:
        raise ValueError(f"{name} must be finite, got {value!r}") from None
    short = name.split("_")[0]
    if positive_min and not lo >= _KD_MIN:
        raise ValueError(
            f"{name}: {short}_min must be >= {_KD_MIN:g} (Ki = Kp^2 / "
            f"(alpha Kd) divides by it), got {lo!r}")
    if lo < 0.0:
        raise ValueError(f"{name}: {short}_min must be >= 0, got {lo!r}")
    if hi > _GAIN_MAX:
        raise ValueError(f"{name}: {short}_max must be <= {_GAIN_MAX:g}, "
                         f"got {hi!r}")
    if lo > hi:
        raise ValueError(f"{name}: {short}_min ({lo!r}) must be <= "
                         f"{short}_max ({hi!r})")
    return lo, hi


def _scale(value, name):
    return check_range(value, name, _SCALE_MIN, _SCALE_MAX)


class _Loop:
    """Constants of one gain-scheduled PID loop (checked, as floats)."""

    def __init__(self, name, kp, kd, e_scale, de_scale, h, wrap):
        self.name = name
        self.kp_min, self.kp_max = _gain_range(kp, f"kp_{name}",
                                               positive_min=False)
        self.kd_min, self.kd_max = _gain_range(kd, f"kd_{name}",
                                               positive_min=True)
        self.e_scale = _scale(e_scale, f"e_scale_{name}")
        self.de_scale = _scale(de_scale, f"de_scale_{name}")
        self.de_full = self.de_scale * h    # de at which de_hat saturates
        self.wrap = wrap

    def as_dict(self):
        return {"kp": (self.kp_min, self.kp_max),
                "kd": (self.kd_min, self.kd_max),
                "e_scale": self.e_scale, "de_scale": self.de_scale,
                "wrap_de": self.wrap}

    def as_params(self):
        """The loop's run-time parameters, keys suffixed by the loop name."""
        n = self.name
        return {f"kp_{n}": (self.kp_min, self.kp_max),
                f"kd_{n}": (self.kd_min, self.kd_max),
                f"e_scale_{n}": self.e_scale, f"de_scale_{n}": self.de_scale}


def _param_checks():
    """Run-time checks of the FL-PID parameters, by key."""
    checks = {}
    for n, e_unit, de_unit, kp_unit in (("v", "m", "m/s", "1/s"),
                                        ("omega", "rad", "rad/s", "1/s")):
        checks[f"kp_{n}"] = ParamCheck(
            lambda v, k=f"kp_{n}": _gain_range(v, k, positive_min=False),
            f"a pair (kp_min, kp_max) with 0 <= kp_min <= kp_max <= "
            f"{_GAIN_MAX:g}, {kp_unit}")
        checks[f"kd_{n}"] = ParamCheck(
            lambda v, k=f"kd_{n}": _gain_range(v, k, positive_min=True),
            f"a pair (kd_min, kd_max) with {_KD_MIN:g} <= kd_min <= kd_max "
            f"<= {_GAIN_MAX:g}")
        checks[f"e_scale_{n}"] = ParamCheck(
            lambda v, k=f"e_scale_{n}": _scale(v, k),
            f"an error scale in [{_SCALE_MIN:g}, {_SCALE_MAX:g}] {e_unit}")
        checks[f"de_scale_{n}"] = ParamCheck(
            lambda v, k=f"de_scale_{n}": _scale(v, k),
            f"an error-rate scale in [{_SCALE_MIN:g}, {_SCALE_MAX:g}] "
            f"{de_unit}")
    return checks


_PARAM_CHECKS = _param_checks()


class FuzzyPIDController(ct.NonlinearIOSystem):
    """FL-PID tracking controller (see the module docstring).

    A discrete-time :class:`control.NonlinearIOSystem` with inputs ``xr, yr,
    x, y, theta`` (m, m, m, m, rad), outputs ``v`` (m/s) and ``omega``
    (rad/s), and the five states :data:`FUZZY_PID_STATES`. Build it with
    :func:`fuzzy_pid_controller`.

    Attributes
    ----------
    initial_state : ndarray, shape (5,)
        The reset state (all zeros; read-only). Read by
        :meth:`zfl_analysis.simulation.ClosedLoop.initial_state`.
    engine : MamdaniInference
        The gain scheduler, ``(e_hat, de_hat) -> (K'p, K'd, alpha)``.
    loops : dict
        Gain ranges and normalisation constants of the ``"v"`` and
        ``"omega"`` loops.
    h : float
        Sample time, s.
    """

    def __init__(self, engine, loops, h, name):
        self.engine = engine
        self.h = h
        evaluate = engine.evaluate_one
        prefix = f"{name}: "
        wraps = {lp.name: lp.wrap for lp in loops}

        def settings(kp_v, kd_v, e_scale_v, de_scale_v, kp_omega, kd_omega,
                     e_scale_omega, de_scale_omega):
            return (_Loop("v", kp_v, kd_v, e_scale_v, de_scale_v, h,
                          wraps["v"]),
                    _Loop("omega", kp_omega, kd_omega, e_scale_omega,
                          de_scale_omega, h, wraps["omega"]))

        defaults = {**loops[0].as_params(), **loops[1].as_params()}
        resolve = RuntimeParams(name, defaults, _PARAM_CHECKS, settings,
                                default_settings=tuple(loops))
        self._resolve = resolve

        def errors(t, u):
            D, phi_e = tracking_error_in_block(u, name, t)
            return D * cos(phi_e), phi_e

        def state_of(t, state):
            values = state.tolist()
            if not all(isfinite(s) for s in values):
                bad = next(i for i, s in enumerate(values) if not isfinite(s))
                raise ValueError(
                    f"{prefix}state {FUZZY_PID_STATES[bad]} must be finite at"
                    f" t = {t} s, got {values[bad]!r}")
            return values

        def loop_command(loop, e, de, integral):
            e_hat = min(max(e / loop.e_scale, -1.0), 1.0)
            de_hat = min(max(de / loop.de_full, -1.0), 1.0)
            kp_s, kd_s, alpha = evaluate((e_hat, de_hat))
            kp = loop.kp_min + kp_s * (loop.kp_max - loop.kp_min)
            kd = loop.kd_min + kd_s * (loop.kd_max - loop.kd_min)
            ki = kp * kp / (alpha * kd)
            return kp * e + ki * integral + kd * de / h, (
                e, de, e_hat, de_hat, kp_s, kd_s, alpha, kp, ki, kd, integral)

        def step_terms(t, state, u, loops):
            lin, ang = loops
            I_v, I_w, prev_v, prev_w, started = state_of(t, state)
            e_v, e_w = errors(t, u)
            if started > 0.5:
                de_v = e_v - prev_v
                de_w = e_w - prev_w
                if lin.wrap:
                    de_v = wrap_angle_scalar(de_v)
                if ang.wrap:
                    de_w = wrap_angle_scalar(de_w)
            else:
                de_v = de_w = 0.0
            I_v += h * e_v
            I_w += h * e_w
            v, terms_v = loop_command(lin, e_v, de_v, I_v)
            w, terms_w = loop_command(ang, e_w, de_w, I_w)
            return v, w, terms_v, terms_w

        def outfcn(t, state, u, params):
            v, w, terms_v, terms_w = step_terms(t, state, u, resolve(params))
            if not (isfinite(v) and isfinite(w)):
                raise ValueError(
                    f"{prefix}non-finite command (v, omega) = ({v!r}, {w!r}) "
                    f"at t = {t} s; loop terms (e, de, e_hat, de_hat, K'p, "
                    f"K'd, alpha, Kp, Ki, Kd, I): v {terms_v}, omega "
                    f"{terms_w}")
            return v, w

        def updfcn(t, state, u, params):
            I_v, I_w, _, _, _ = state_of(t, state)
            e_v, e_w = errors(t, u)
            return I_v + h * e_v, I_w + h * e_w, e_v, e_w, 1.0

        super().__init__(updfcn, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, states=FUZZY_PID_STATES,
                         name=name, dt=h, params=defaults)
        self._step_terms = step_terms
        initial = np.zeros(len(FUZZY_PID_STATES))
        initial.setflags(write=False)
        self.initial_state = initial

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops
        (:class:`~.fuzzy_pid_batch.FuzzyPIDBatch`)."""
        from .fuzzy_pid_batch import FuzzyPIDBatch
        return FuzzyPIDBatch(self, params)

    def _loops(self, params=None):
        return self._resolve(dict(self.params, **(params or {})))

    @property
    def loops(self):
        """Gain ranges and normalisation constants per loop (current
        params)."""
        return {loop.name: loop.as_dict() for loop in self._loops()}

    def gains(self, e_hat, de_hat, loop="v", params=None):
        """Scheduled ``(Kp, Ki, Kd)`` of a loop at normalised inputs.

        Parameters
        ----------
        e_hat, de_hat : float
            Normalised error and error change, in [-1, 1] (clipped).
        loop : {"v", "omega"}
        params : dict, optional
            Overrides of the controller's params (as in a simulation).

        Returns
        -------
        tuple of float
            ``Kp`` (1/s), ``Ki`` (1/s^2), ``Kd`` (dimensionless).
        """
        spec = {lp.name: lp for lp in self._loops(params)}
        if loop not in spec:
            raise ValueError(f"unknown loop {loop!r}; choose 'v' or 'omega'")
        lp = spec[loop]
        e_hat = min(max(float(e_hat), -1.0), 1.0)
        de_hat = min(max(float(de_hat), -1.0), 1.0)
        kp_s, kd_s, alpha = self.engine.evaluate_one((e_hat, de_hat))
        kp = lp.kp_min + kp_s * (lp.kp_max - lp.kp_min)
        kd = lp.kd_min + kd_s * (lp.kd_max - lp.kd_min)
        return kp, kp * kp / (alpha * kd), kd

    def step_terms(self, state, u, t=0.0, params=None):
        """Every intermediate of one output evaluation, for inspection.

        Parameters
        ----------
        state : array_like, shape (5,)
        u : array_like, shape (5,)
            ``xr, yr, x, y, theta``.
        t : float, default 0
            Time, s (for messages).
        params : dict, optional
            Overrides of the controller's params (as in a simulation).

        Returns
        -------
        dict
            ``"v"``, ``"omega"`` (the command) and, per loop, a dict with
            ``e, de, e_hat, de_hat, Kp_prime, Kd_prime, alpha, Kp, Ki, Kd,
            I`` (``I`` already includes ``h e_k``).
        """
        keys = ("e", "de", "e_hat", "de_hat", "Kp_prime", "Kd_prime",
                "alpha", "Kp", "Ki", "Kd", "I")
        v, w, tv, tw = self._step_terms(t, np.asarray(state, dtype=float),
                                        np.asarray(u, dtype=float),
                                        self._loops(params))
        return {"v": v, "omega": w, "loop_v": dict(zip(keys, tv)),
                "loop_omega": dict(zip(keys, tw))}

    def recorded_firing(self, response, params=None):
        """The gain scheduler's rule activations at every step of a run.

        Each loop evaluates the Mamdani engine at its normalised ``(e_hat,
        de_hat)``; these are recomputed from the run's states and inputs
        by :meth:`step_terms` (the output function's own arithmetic), then
        the engine's rule strengths
        (:func:`~zfl_analysis.fuzzy.firing.rule_firing`).

        Parameters
        ----------
        response : control.TimeResponseData
            A closed loop's response: inputs ``xr, yr``, outputs ``x, y,
            theta``, and this controller's states (``<name>_I_v``, ...).
        params : dict, optional
            The run's params.

        Returns
        -------
        dict of str -> RuleFiring
            ``{"v": ..., "omega": ...}``, each with ``values`` of shape
            ``(T, 49)`` (min of the antecedent grades) and ``time`` set.
        """
        import dataclasses

        from ...fuzzy.firing import rule_firing

        def rows(labels, names, what):
            labels = list(labels)
            missing = [n for n in names if n not in labels]
            if missing:
                raise ValueError(
                    f"{self.name}: the response has no {what} {missing} to "
                    f"recompute the rule activations from ({what}: "
                    f"{labels})")
            return [labels.index(n) for n in names]

        X = response.states[rows(response.state_labels,
                                 [f"{self.name}_{s}" for s in
                                  FUZZY_PID_STATES], "states")]
        U = np.vstack([
            response.inputs[rows(response.input_labels, ("xr", "yr"),
                                 "inputs")],
            response.outputs[rows(response.output_labels,
                                  ("x", "y", "theta"), "outputs")]])
        time = np.asarray(response.time, dtype=float)
        loops = self._loops(params)
        obs = {"v": [], "omega": []}
        for k, t in enumerate(time.tolist()):
            _, _, tv, tw = self._step_terms(t, X[:, k], U[:, k], loops)
            obs["v"].append(tv[2:4])            # (e_hat, de_hat)
            obs["omega"].append(tw[2:4])
        return {loop: dataclasses.replace(
            rule_firing(self.engine, np.array(o, dtype=float).reshape(
                -1, 2)), time=time) for loop, o in obs.items()}

    def __str__(self):
        return (super().__str__() + f"\nGain scheduler: Mamdani "
                f"({self.engine.defuzzification} centroid) from "
                f"{self.engine.source}\nLoops: {self.loops}")


def fuzzy_pid_controller(*, dt=0.05,
                         kp_v=(0.5, 1.5), kd_v=(0.1, 0.3),
                         e_scale_v=1.0, de_scale_v=1.0,
                         kp_omega=(1.5, 4.0), kd_omega=(0.3, 0.8),
                         e_scale_omega=math.pi, de_scale_omega=2.0,
                         defuzzification="exact", tables=None,
                         name="flpid", scenario=None):
    """Build the FL-PID controller (two Zhao fuzzy gain-scheduled PIDs).

    Parameters
    ----------
    dt : float, default 0.05
        Sample time h, s (``zfl.run`` passes the scenario's).
    kp_v, kd_v : (float, float)
        Linear loop gain ranges ``(min, max)``: Kp in 1/s (default
        0.5-1.5), Kd dimensionless (default 0.1-0.3); ``0 <= kp_min <=
        kp_max``, ``0 < kd_min <= kd_max``.
    e_scale_v, de_scale_v : float
        Normalisation of the linear loop: ``e_hat = e_v / E_v`` with
        ``E_v`` = 1 m, ``de_hat = de_v / (Edot_v h)`` with ``Edot_v`` = 1 m/s.
    kp_omega, kd_omega : (float, float)
        Angular loop gain ranges (defaults 1.5-4.0 1/s and 0.3-0.8).
    e_scale_omega, de_scale_omega : float
        ``E_omega`` = pi rad, ``Edot_omega`` = 2 rad/s.
    defuzzification : {"exact", "grid"}, default "exact"
        Centroid computed exactly on the piecewise-linear aggregate, or on
        the file's grids (201 points for K'p, K'd; 301 for alpha).
    tables : str, Path or MamdaniInference, optional
        Rule tables (default ``data/zhao_fgs_pid.toml``); an engine must
        have outputs ``Kp_prime, Kd_prime, alpha`` and two inputs whose
        terms cover [-1, 1] (the loops clip the normalised errors there).
    name : str, default "flpid"
    scenario : Scenario, optional
        Ignored (accepted because the registry passes it).

    Returns
    -------
    FuzzyPIDController
        Discrete-time nlsys, inputs ``xr, yr, x, y, theta``, outputs ``v,
        omega``, states :data:`FUZZY_PID_STATES`.

    Raises
    ------
    ValueError, TypeError
        For a bad sample time, gain range or normalisation constant (the
        message names the parameter), or malformed tables.
    """
    del scenario
    h = check_positive(dt, "dt")
    if defuzzification not in DEFUZZIFICATIONS:
        raise ValueError(
            f"unknown defuzzification {defuzzification!r}; choose one of "
            + ", ".join(repr(d) for d in DEFUZZIFICATIONS))
    if isinstance(tables, MamdaniInference):
        engine = tables
        if engine.defuzzification != defuzzification:
            raise ValueError(
                f"tables engine uses {engine.defuzzification!r} "
                f"defuzzification but {defuzzification!r} was asked for")
    else:
        engine = load_mamdani(tables or default_fuzzy_pid_tables_path(),
                              defuzzification=defuzzification)
    if (len(engine.input_names) != 2
            or tuple(engine.output_names) != _GAIN_OUTPUTS):
        raise ValueError(
            f"FL-PID tables {engine.source} must have two inputs (e, de) and "
            f"the outputs {_GAIN_OUTPUTS}, got inputs {engine.input_names} "
            f"and outputs {engine.output_names}")
    for input_name, tri in zip(engine.input_names, engine.input_tri):
        gap = uncovered_point(tri, -1.0, 1.0)
        if gap is not None:      # the loops clip e_hat, de_hat to [-1, 1]
            raise RuleBaseError(
                f"FL-PID tables {engine.source}: no term of input "
                f"{input_name!r} covers {gap!r}, but the loops feed it any "
                "value in [-1, 1]; no rule would fire there")
    for o, (lo, hi) in zip(_GAIN_OUTPUTS, engine.universes):
        if o != "alpha" and (lo < 0.0 or hi > 1.0):
            raise ValueError(f"FL-PID tables {engine.source}: {o} must live "
                             f"on [0, 1], got universe [{lo}, {hi}]")
        if o == "alpha" and not lo > 0.0:
            raise ValueError(f"FL-PID tables {engine.source}: alpha must be "
                             f"positive, got universe [{lo}, {hi}]")
    loops = (_Loop("v", kp_v, kd_v, e_scale_v, de_scale_v, h, wrap=False),
             _Loop("omega", kp_omega, kd_omega, e_scale_omega,
                   de_scale_omega, h, wrap=True))
    return FuzzyPIDController(engine, loops, h, name)


# -------------------------------------------------------------------- spec
SPECS = (
    ControllerSpec(
        "flpid", fuzzy_pid_controller, "FL-PID",
        "Zhao fuzzy gain-scheduled PID, two loops (Mamdani min-max, centroid)",
        group="paper", order=3, needs_scenario=True, cost=2.0,
        options=(
            Option("dt", "sample time h, s", kind="float", low=0.0,
                   open_low=True),
            Option("kp_v", "(min, max) proportional gain of the speed loop, 1/s"),
            Option("kd_v", "(min, max) derivative gain of the speed loop"),
            Option("e_scale_v", "error normalisation of the speed loop, m",
                   kind="float", low=_SCALE_MIN, high=_SCALE_MAX),
            Option("de_scale_v", "error-rate normalisation of the speed "
                   "loop, m/s", kind="float", low=_SCALE_MIN,
                   high=_SCALE_MAX),
            Option("kp_omega", "(min, max) proportional gain of the heading "
                   "loop, 1/s"),
            Option("kd_omega", "(min, max) derivative gain of the heading loop"),
            Option("e_scale_omega", "error normalisation of the heading "
                   "loop, rad", kind="float", low=_SCALE_MIN,
                   high=_SCALE_MAX),
            Option("de_scale_omega", "error-rate normalisation of the "
                   "heading loop, rad/s", kind="float", low=_SCALE_MIN,
                   high=_SCALE_MAX),
            Option("defuzzification", "exact or grid centroid", kind="str",
                   presets=DEFUZZIFICATIONS),
            Option("tables", "TOML file of the gain-scheduling rule tables"),
            Option("name", "system name", kind="str"),
            Option("scenario", "the reference (zfl.run passes it; unused)")),
        tunable=(Tunable("e_scale_v", 0.1, 10.0, "log"),
                 Tunable("de_scale_v", 0.1, 10.0, "log"),
                 Tunable("e_scale_omega", 0.3, 10.0, "log"),
                 Tunable("de_scale_omega", 0.2, 20.0, "log"))),
)
