"""A Pioneer-3DX-like robot in MuJoCo, as a discrete-time python-control plant.

The kinematic :func:`~zfl_analysis.systems.unicycle` cannot show wheel slip,
inertia or actuator limits; this plant can.  :func:`p3dx_mjcf` writes the
MJCF model (chassis box, two driven wheels with velocity servos and torque
limits, a rear caster); :func:`p3dx_plant` wraps it as a
``control.NonlinearIOSystem`` with the unicycle's signals:

- inputs ``v`` (m/s), ``omega`` (rad/s), ``dwr``, ``dwl`` (rad/s);
- outputs ``x``, ``y`` (m, the midpoint of the wheel axle) and ``theta``
  (rad, yaw of the chassis, wrapped to ``(-pi, pi]``), from the state only;
- state: the *whole* MuJoCo integration state (``mj_getState`` with
  ``mjSTATE_INTEGRATION``: time, qpos, qvel, act, warm-start accelerations,
  ctrl, applied forces, ...), so ``control.input_output_response`` owns it
  and a run is a pure function of its inputs, bit for bit.

Each control period the update function loads the state vector into the
one ``MjData`` built by the factory, sets the wheel-speed commands, takes
``substeps`` physics steps and reads the state back.  Wheel commands come
from ``(v, omega)`` by eq. 2 with the same clip-then-disturb rule as the
unicycle (``+-wheel_speed_limit`` before the disturbance, not re-clipped).

Modelling choices (``docs/method.md``, "Physics plant (MuJoCo)"):

- each wheel touches the ground through a *sphere* of the wheel radius
  (condim 3).  Cylinder contacts scrub in turns (the robot yaws only about
  65 % as fast as commanded); a sphere has one contact point under the
  axle, so steady speed and yaw rate match the unicycle within 0.5 %;
- the caster is a frictionless sphere (condim 1, a swivel caster that
  never scrubs); the floor is condim 1 too, so each contact gets the
  larger condim of its two geoms: 3 at the wheels, 1 at the caster;
- velocity servos ``tau = kv (w_cmd - w)`` (proportional: a steady load
  leaves a steady speed error ``load / kv``), clamped to
  ``+-torque_limit``; gear-motor rotor inertia as joint armature;
- 4th-order Runge-Kutta at 10 ms: within 0.6 mm of a 0.5 ms solution over
  a 25 s run of bang-bang commands, and stable over friction 0.1-2, torque
  limits 0.5-10 N m and servo gains 2.5-10.  ``implicitfast`` was 10-20 cm
  off at 5 ms: its implicit velocity derivative keeps the servo damping while the
  torque is clamped, so a saturated robot is too sluggish.  MuJoCo's
  auto-reset on a blow-up is disabled (it would silently put the robot
  back at the origin); the plant raises an error instead.

``mujoco`` is imported on first use, so the rest of the package works
without it (``pip install "zfl_analysis[physics]"``).
"""
import dataclasses
import math
import numbers
from dataclasses import dataclass
from math import isfinite

import control as ct
import numpy as np

from .._params import RuntimeParams
from ..signals import PLANT_INPUTS, POSE
from .p3dx_physics import (P3DXPhysics, _mujoco, _Warnings, _yaw, advance_fn,
                           bad_state, check_mujoco, diverged)
from .unicycle import WHEEL_PARAM_CHECKS, WheelGeometry, wheel_speed_fn

__all__ = ["P3DX", "P3DXPlant", "p3dx_mjcf", "p3dx_plant", "P3DXPhysics",
           "check_mujoco"]


@dataclass(frozen=True)
class P3DX:
    """Fixed body dimensions of the model (Pioneer 3DX data sheet), m."""

    #: Chassis box length, width, height.
    body_size: tuple = (0.485, 0.381, 0.217)
    #: Chassis box centre behind the wheel axle (the drive wheels sit in
    #: the front half; the caster carries about a third of the chassis).
    body_offset_x: float = -0.08
    #: Ground clearance of the chassis box.
    body_clearance: float = 0.02
    #: Tyre width (visual and wheel inertia only).
    wheel_width: float = 0.0475
    #: Caster ball radius and its position behind the axle.
    caster_radius: float = 0.0375
    caster_x: float = -0.22


def _nonnegative(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not (isfinite(value) and value >= 0):
        raise ValueError(f"p3dx {name} must be a non-negative, finite "
                         f"number, got {value!r}")
    return float(value)


def _positive(value, name, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not (isfinite(value) and value > 0):
        raise ValueError(f"p3dx {name} must be a positive, finite number, "
                         f"got {value!r}")
    return float(value)


def p3dx_mjcf(track=0.331, wheel_radius=0.0975, mass=9.0, wheel_mass=0.5,
              friction=1.0, torque_limit=2.0, velocity_gain=2.5,
              armature=0.005, timestep=0.01):
    """MJCF text of the Pioneer-3DX-like robot on a flat floor.

    Parameters
    ----------
    track : float
        Distance between the wheel contact points, m (real robot 0.331; the
        paper's L = 0.39).
    wheel_radius : float
        m (real robot 0.0975; the paper's r_w = 0.10).
    mass : float
        Chassis mass, kg (a uniform 485 x 381 x 217 mm box).
    wheel_mass : float
        Mass of each drive wheel, kg (a uniform cylinder).
    friction : float
        Sliding friction coefficient wheel-floor.
    torque_limit : float
        Each servo's torque is clamped to ``+-torque_limit``, N m.
    velocity_gain : float
        Servo gain kv, N m s/rad.
    armature : float
        Reflected rotor inertia of each gear motor, kg m^2 (added to the
        wheel's inertia about its axle).
    timestep : float
        Physics time step, s.

    Returns
    -------
    str
        MJCF (bodies ``chassis``, ``right_wheel``, ``left_wheel``; joints
        ``root`` (free), ``right``, ``left``; actuators ``right``, ``left``;
        contact geoms ``right_contact``, ``left_contact``, ``caster``,
        ``floor``).  The chassis frame sits at the midpoint of the axle, x
        forward, z up; the right wheel is at ``y = -track / 2``.
    """
    d = P3DX()
    r = wheel_radius
    hx, hy, hz = (0.5 * s for s in d.body_size)
    body_z = d.body_clearance + hz - r           # box centre above the axle
    limit = (f' forcelimited="true" forcerange="{-torque_limit!r} '
             f'{torque_limit!r}"')

    def wheel(side, y):
        return f"""
      <body name="{side}_wheel" pos="0 {y!r} 0">
        <joint name="{side}" type="hinge" axis="0 1 0" armature="{armature!r}"/>
        <geom name="{side}_tyre" type="cylinder" size="{r!r} {0.5 * d.wheel_width!r}"
              zaxis="0 1 0" mass="{wheel_mass!r}" contype="0" conaffinity="0"
              rgba="0.1 0.1 0.1 1"/>
        <geom name="{side}_contact" type="sphere" size="{r!r}" mass="0"
              condim="3" friction="{friction!r} 0 0" group="3"/>
      </body>"""

    return f"""<mujoco model="p3dx">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="RK4" cone="elliptic">
    <flag autoreset="disable"/>
  </option>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1" condim="1"
          friction="{friction!r} 0 0" rgba="0.8 0.8 0.8 1"/>
    <body name="chassis" pos="0 0 {r!r}">
      <freejoint name="root"/>
      <geom name="body" type="box" size="{hx!r} {hy!r} {hz!r}"
            pos="{d.body_offset_x!r} 0 {body_z!r}" mass="{mass!r}" condim="1"
            rgba="0.75 0.1 0.1 1"/>
      <geom name="caster" type="sphere" size="{d.caster_radius!r}"
            pos="{d.caster_x!r} 0 {d.caster_radius - r!r}" mass="0" condim="1"/>
{wheel("right", -0.5 * track)}
{wheel("left", 0.5 * track)}
    </body>
  </worldbody>
  <actuator>
    <velocity name="right" joint="right" kv="{velocity_gain!r}"{limit}/>
    <velocity name="left" joint="left" kv="{velocity_gain!r}"{limit}/>
  </actuator>
</mujoco>
"""


class P3DXPlant(ct.NonlinearIOSystem):
    """The system :func:`p3dx_plant` returns: an nlsys with lock-step batches.

    A ``control.NonlinearIOSystem`` in every respect (build it with
    :func:`p3dx_plant`); it adds :meth:`batch`, the lock-step evaluator of
    the batch protocol (:class:`~zfl_analysis.systems.protocols.HasBatch`).
    """

    #: Default ``threads`` of :meth:`batch` (``p3dx_plant(batch_threads=)``).
    batch_threads = 1

    def batch(self, n, params, *, threads=None):
        """A lock-step evaluator of this plant for `n` closed loops.

        Parameters
        ----------
        n : int
            Number of loops, >= 1.
        params : sequence of n dicts
            For loop i, the params python-control would pass this plant
            (only ``wheel_speed_limit`` is read; other keys belong to other
            blocks).  Each value is checked as the per-run plant checks it.
        threads : int, optional
            Threads stepping the loops' physics in parallel (default
            ``self.batch_threads``, 1).  Every row is the same whatever
            the number.

        Returns
        -------
        P3DXBatch
            ``output(t, X, U) -> (n, 3)`` and ``dynamics(t, X, U) -> (n,
            nstates)`` with ``X`` of shape ``(n, nstates)``, ``U`` of shape
            ``(n, 4)``: row i equals this plant's ``output``/``dynamics``
            for loop i bit for bit (one ``MjData`` per loop, stepped by the
            same code; :mod:`~zfl_analysis.systems.p3dx_batch`).

        Raises
        ------
        TypeError, ValueError
            For a bad `n`, a `params` that is not n dicts, or a bad
            ``wheel_speed_limit`` (naming the loop).

        Examples
        --------
        >>> import numpy as np
        >>> import zfl_analysis as zfl
        >>> plant = zfl.p3dx_plant(dt=0.05)
        >>> b = plant.batch(2, [plant.params, plant.params])
        >>> X = np.array([plant.state_from_pose((0, 0, 0)),
        ...               plant.state_from_pose((1, 0, 0))])
        >>> U = np.array([[0.2, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0]])
        >>> b.dynamics(0.0, X, U).shape
        (2, 60)
        """
        from .p3dx_batch import P3DXBatch
        return P3DXBatch(self, n, params, self.batch_threads
                         if threads is None else threads)


def p3dx_plant(dt=0.05, track=0.331, wheel_radius=0.0975, mass=9.0,
               wheel_mass=0.5, friction=1.0, torque_limit=2.0,
               velocity_gain=2.5, armature=0.005, wheel_speed_limit=12.0,
               timestep=0.01, substeps=None, batch_threads=1, name="p3dx",
               friction_window=None):
    """Pioneer-3DX-like robot simulated by MuJoCo, as a discrete-time nlsys.

    Parameters
    ----------
    dt : float, default 0.05
        Control period h, s (paper: 0.05; real robot: 1).
    track, wheel_radius : float
        m; used by the model *and* by eq. 2.  Defaults: the real Pioneer
        3DX (0.331, 0.0975); the paper's figures are (0.39, 0.10).
    mass, wheel_mass : float
        Chassis and per-wheel mass, kg (total 10 kg by default).
    friction : float, default 1.0
        Sliding friction coefficient between tyre and floor.
    torque_limit : float, default 2.0
        Servo torque limit per wheel, N m: the 10 kg robot accelerates at
        up to about 3.5 m/s^2 and 16 rad/s^2, below the grip limit (each
        wheel carries about 33 N, so at friction 1 it slips above about
        3.2 N m).
    velocity_gain : float, default 2.5
        Wheel-speed servo gain kv, N m s/rad (about 20-30 ms time constant
        with the robot's inertia when not torque-limited).
    armature : float, default 0.005
        Reflected rotor inertia of each gear motor, kg m^2.
    wheel_speed_limit : float or None, default 12.0
        Commanded wheel speeds are clipped to this, rad/s, before the
        disturbances ``dwr, dwl`` are added (as the unicycle).
    timestep : float, default 0.01
        Largest physics step, s; the control period is split into
        ``substeps = ceil(dt / timestep)`` equal steps unless given
        (5 at dt = 0.05 s, 100 at dt = 1 s).
    substeps : int, optional
        Physics steps per control period (overrides `timestep`).
    batch_threads : int, default 1
        Threads of the lock-step batches of this plant
        (:meth:`P3DXPlant.batch`); results do not depend on it.
    name : str, default "p3dx"
    friction_window : (float, float, float), optional
        ``(friction, start, stop)``: the tyre-floor friction is `friction`
        for ``start <= t < stop`` (s) instead of `friction` above (wheel
        slip on a slippery patch; ``zfl.perturbations.GroundFriction``).
        The plant then steps a second MuJoCo model, the same but for the
        friction, inside the window, and is named ``"p3dx_slip"`` unless
        `name` is given.

    Returns
    -------
    P3DXPlant
        A ``control.NonlinearIOSystem`` with :meth:`P3DXPlant.batch`.
        Discrete-time (``dt`` = `dt`); inputs ``v, omega, dwr, dwl``;
        outputs ``x, y, theta`` computed from the state only (no direct
        feedthrough); states: the MuJoCo integration state (labels such as
        ``qpos_root_x``, ``qvel_right``, ``qacc_warmstart_3``).
        ``params``: ``wheel_speed_limit`` (rad/s or None), honoured per
        call; everything else is in the MuJoCo model, fixed when it is
        built.  Extra
        attributes: ``physics`` (:class:`P3DXPhysics`),
        ``wheel_speeds`` (the ``RuntimeParams`` resolving ``params`` to
        eq. 2's wheel-speed function), ``batch_threads`` and
        ``state_from_pose(pose)`` (the state vector of the robot at rest at
        ``(x, y, theta)``, used by :meth:`ClosedLoop.initial_state`).

    Raises
    ------
    ValueError
        For a bad parameter; during simulation for a non-finite input or
        state (naming the signal and the time), or if the physics diverges
        (MuJoCo's bad-acceleration reset).
    ImportError
        If ``mujoco`` is not installed.
    """
    h = _positive(dt, "dt")
    geometry = WheelGeometry(track=_positive(track, "track"),
                             wheel_radius=_positive(wheel_radius,
                                                    "wheel_radius"),
                             wheel_speed_limit=_positive(
                                 wheel_speed_limit, "wheel_speed_limit",
                                 allow_none=True))
    model_params = dict(mass=_positive(mass, "mass"),
                  wheel_mass=_positive(wheel_mass, "wheel_mass"),
                  friction=_positive(friction, "friction"),
                  torque_limit=_positive(torque_limit, "torque_limit"),
                  velocity_gain=_positive(velocity_gain, "velocity_gain"),
                  armature=_nonnegative(armature, "armature"))
    if substeps is None:
        substeps = max(1, math.ceil(h / _positive(timestep, "timestep")
                                    - 1e-9))
    elif isinstance(substeps, bool) or not isinstance(
            substeps, numbers.Integral) or substeps < 1:
        raise ValueError(f"p3dx substeps must be a positive integer, got "
                         f"{substeps!r}")
    substeps = int(substeps)
    if isinstance(batch_threads, bool) or not isinstance(
            batch_threads, numbers.Integral) or batch_threads < 1:
        raise ValueError(f"p3dx batch_threads must be a positive integer, "
                         f"got {batch_threads!r}")
    mj = _mujoco()
    model = mj.MjModel.from_xml_string(p3dx_mjcf(
        track=geometry.track, wheel_radius=geometry.wheel_radius,
        timestep=h / substeps, **model_params))
    physics = P3DXPhysics(model, geometry, substeps)
    defaults = {"wheel_speed_limit": geometry.wheel_speed_limit}
    wheels_for = RuntimeParams(
        name, defaults,
        {"wheel_speed_limit": WHEEL_PARAM_CHECKS["wheel_speed_limit"]},
        lambda wheel_speed_limit: wheel_speed_fn(dataclasses.replace(
            geometry, wheel_speed_limit=wheel_speed_limit)),
        default_settings=wheel_speed_fn(geometry))
    advance = advance_fn(physics)
    data = physics.data
    warnings = _Warnings(mj, data)
    window = None
    if friction_window is not None:
        try:
            f2, start, stop = (float(v) for v in friction_window)
        except (TypeError, ValueError):
            raise ValueError(f"p3dx friction_window must be (friction, start"
                             f" s, stop s), got {friction_window!r}") from None
        f2 = _positive(f2, "friction_window friction")
        if not (0.0 <= start < stop):
            raise ValueError(f"p3dx friction_window needs 0 <= start < stop,"
                             f" got start = {start!r}, stop = {stop!r}")
        model2 = mj.MjModel.from_xml_string(p3dx_mjcf(
            track=geometry.track, wheel_radius=geometry.wheel_radius,
            timestep=h / substeps, **dict(model_params, friction=f2)))
        physics2 = P3DXPhysics(model2, geometry, substeps)
        if physics2.state_labels != physics.state_labels:   # pragma: no cover
            raise ValueError("p3dx friction_window: the two models differ")
        window = (start, stop, physics2, advance_fn(physics2),
                  physics2.data, _Warnings(mj, physics2.data))
        if name == "p3dx":
            name = "p3dx_slip"        # the loop's print shows the window
    nstate, q = physics.nstate, physics.i_qpos

    def updfcn(t, state, u, params):
        v, omega, dwr, dwl = inputs = u.tolist()
        if not (isfinite(v) and isfinite(omega) and isfinite(dwr)
                and isfinite(dwl)):
            for signal, value in zip(PLANT_INPUTS, inputs):
                if not isfinite(value):
                    raise ValueError(f"{name}: input {signal} must be finite "
                                     f"at t = {t} s, got {value!r}")
        wr, wl = wheels_for(params)(v, omega, dwr, dwl)
        state = np.ascontiguousarray(state, dtype=float)
        error = bad_state(physics, state, name, t)
        if error is not None:
            raise error
        out = np.empty(nstate)
        if window is not None and window[0] <= t < window[1]:
            step, dat, warn = window[3:]
        else:
            step, dat, warn = advance, data, warnings
        if not step(state, wr, wl, dat, warn, out) \
                or bad_state(physics, out, name, t) is not None:
            raise diverged(name, t, data)
        return out

    def outfcn(t, state, u, params):
        return (state[q], state[q + 1],
                _yaw(state[q + 3], state[q + 4], state[q + 5], state[q + 6]))

    sys = P3DXPlant(updfcn, outfcn, inputs=PLANT_INPUTS, outputs=POSE,
                    states=physics.state_labels, dt=h, name=name,
                    params=defaults)
    sys.physics = physics
    sys.friction_window = window
    sys.wheel_speeds = wheels_for
    sys.batch_threads = int(batch_threads)
    sys.state_from_pose = physics.state_from_pose
    return sys
