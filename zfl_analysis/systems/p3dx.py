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
from .unicycle import WHEEL_PARAM_CHECKS, WheelGeometry, wheel_speed_fn

__all__ = ["P3DX", "p3dx_mjcf", "p3dx_plant", "P3DXPhysics"]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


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


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:          # pragma: no cover - env dependent
        raise ImportError(
            "the physics plant needs MuJoCo: pip install "
            "'zfl_analysis[physics]' (or pip install 'mujoco>=3.1')") from exc
    return mujoco


def check_mujoco():
    """Raise ``ImportError`` (with the install command) if MuJoCo is missing."""
    _mujoco()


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


def _state_labels(mujoco, model, spec):
    """Names of the entries of ``mj_getState(..., spec)``, in order."""
    qpos_names = ["root_x", "root_y", "root_z", "root_qw", "root_qx",
                  "root_qy", "root_qz", "right", "left"]
    qvel_names = ["root_vx", "root_vy", "root_vz", "root_wx", "root_wy",
                  "root_wz", "right", "left"]
    assert model.nq == len(qpos_names) and model.nv == len(qvel_names)
    named = {"mjSTATE_QPOS": ("qpos", qpos_names),
             "mjSTATE_QVEL": ("qvel", qvel_names),
             "mjSTATE_CTRL": ("ctrl", ["right", "left"]),
             "mjSTATE_WARMSTART": ("qacc_warmstart", None)}
    bits = sorted((int(v), k) for k, v in mujoco.mjtState.__members__.items()
                  if int(v) & (int(v) - 1) == 0 and int(v) & spec)
    labels = []
    for bit, key in bits:
        size = mujoco.mj_stateSize(model, bit)
        prefix, names = named.get(key, (key[len("mjSTATE_"):].lower(), None))
        if names is None or len(names) != size:
            names = [str(i) for i in range(size)] if size > 1 else [""]
        labels += [f"{prefix}_{n}" if n else prefix for n in names][:size]
    assert len(labels) == mujoco.mj_stateSize(model, spec)
    return labels


class P3DXPhysics:
    """The MuJoCo side of one :func:`p3dx_plant`: model, data and helpers.

    Built once by the factory; ``plant.physics`` holds it.  The helpers load
    a state vector into a *scratch* ``MjData`` (never the plant's own), so
    they can be called while a simulation runs.

    Attributes
    ----------
    model : mujoco.MjModel
    data : mujoco.MjData
        The data the update function steps.
    spec : int
        ``mjSTATE_INTEGRATION``, the state signature.
    state_labels : list of str
    substeps : int
        Physics steps per control period.
    geometry : WheelGeometry
        Track, wheel radius and wheel-speed limit used by eq. 2.
    """

    def __init__(self, model, geometry, substeps, settle_time=1.0):
        mj = _mujoco()
        self.mujoco = mj
        self.model = model
        self.data = mj.MjData(model)
        self._scratch = mj.MjData(model)
        self.spec = int(mj.mjtState.mjSTATE_INTEGRATION)
        self.nstate = mj.mj_stateSize(model, self.spec)
        self.state_labels = _state_labels(mj, model, self.spec)
        self.substeps = substeps
        self.geometry = geometry
        index = {name: i for i, name in enumerate(self.state_labels)}
        self.i_qpos = index["qpos_root_x"]
        self.i_qvel = index["qvel_root_vx"]
        self.i_ctrl = index.get("ctrl_right")
        # Rest pose: drop from exact contact and let the soft contacts
        # settle with the servos holding the wheels; keep height and tilt.
        d = self._scratch
        mj.mj_resetData(model, d)
        counters = _warning_counters(mj, d)
        mj.mj_step(model, d, nstep=max(1, round(settle_time
                                                 / model.opt.timestep)))
        if _unstable(counters) or not (np.isfinite(d.qpos).all()
                                       and np.isfinite(d.qvel).all()):
            raise ValueError(
                "p3dx: the model is unstable at rest with these parameters "
                f"(physics step {model.opt.timestep!r} s); use more substeps"
                " or a lower velocity_gain")
        self._rest_z = float(d.qpos[2])
        self._rest_quat = np.array(d.qpos[3:7], dtype=float)
        self._rest_wheels = np.array(d.qpos[7:9], dtype=float)

    # ---------------------------------------------------------- states
    def state_from_pose(self, pose):
        """Full state vector of the robot at rest at ``(x, y, theta)``.

        Height and tilt come from the settled rest pose; velocities, warm
        start, controls and time are zero.
        """
        x, y, theta = (float(p) for p in pose)
        for value, name in zip((x, y, theta), POSE):
            if not isfinite(value):
                raise ValueError(f"p3dx initial pose {name} must be finite, "
                                 f"got {value!r}")
        mj, m, d = self.mujoco, self.model, self._scratch
        mj.mj_resetData(m, d)
        yaw = np.array([math.cos(0.5 * theta), 0.0, 0.0,
                        math.sin(0.5 * theta)])
        quat = np.empty(4)
        mj.mju_mulQuat(quat, yaw, self._rest_quat)
        d.qpos[:] = [x, y, self._rest_z, *quat, *self._rest_wheels]
        state = np.empty(self.nstate)
        mj.mj_getState(m, d, state, self.spec)
        return state

    def _load(self, state):
        mj, m, d = self.mujoco, self.model, self._scratch
        mj.mj_setState(m, d, np.ascontiguousarray(state, dtype=float),
                       self.spec)
        mj.mj_forward(m, d)
        return d

    def pose(self, state):
        """``(x, y, theta)`` of a state vector (the plant's output)."""
        q = self.i_qpos
        return (float(state[q]), float(state[q + 1]),
                _yaw(state[q + 3], state[q + 4], state[q + 5], state[q + 6]))

    def qpos(self, state):
        return np.asarray(state)[self.i_qpos:self.i_qpos + self.model.nq]

    def qvel(self, state):
        return np.asarray(state)[self.i_qvel:self.i_qvel + self.model.nv]

    def body_velocity(self, state):
        """Forward speed (m/s, chassis x axis) and yaw rate (rad/s)."""
        qv = self.qvel(state)
        _, _, theta = self.pose(state)
        # free-joint linear velocity is in the world frame
        return (float(qv[0] * math.cos(theta) + qv[1] * math.sin(theta)),
                float(qv[5]))

    def kinetic_energy(self, state):
        """Kinetic energy of the robot, J (``mj_energyVel``)."""
        d = self._load(state)
        self.mujoco.mj_energyVel(self.model, d)
        return float(d.energy[1])

    def contacts(self, state):
        """Active contacts as ``(geom1, geom2, distance)``; distance < 0 is
        penetration, m."""
        d = self._load(state)
        mj, m = self.mujoco, self.model
        name = lambda g: mj.mj_id2name(m, mj.mjtObj.mjOBJ_GEOM, g)  # noqa: E731
        return [(name(c.geom1), name(c.geom2), float(c.dist))
                for c in d.contact[:d.ncon]]

    def tilt(self, state):
        """Angle between the chassis z axis and the vertical, rad."""
        qw, qx, qy, qz = self.qpos(state)[3:7]
        norm2 = qw * qw + qx * qx + qy * qy + qz * qz
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy) / norm2
        return float(math.acos(max(-1.0, min(1.0, cos_tilt))))


#: MuJoCo warnings that mean the simulation is no longer trustworthy.
_INSTABILITY_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC",
                         "mjWARN_BADCTRL", "mjWARN_INERTIA")


def _warning_counters(mj, data):
    """The instability warning counters of `data`, each set to 1.

    MuJoCo prints a warning (and appends it to ``MUJOCO_LOG.TXT`` in the
    working directory) only when its counter is 0; starting at 1 keeps it
    quiet, and a counter above 1 afterwards reports the event.
    """
    counters = [data.warning[int(getattr(mj.mjtWarning, key))]
                for key in _INSTABILITY_WARNINGS]
    for w in counters:
        w.number = 1
    return counters


def _unstable(counters):
    return any(w.number > 1 for w in counters)


def _yaw(qw, qx, qy, qz):
    """Heading of the chassis x axis in the ground plane, in (-pi, pi]."""
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    return _PI if yaw == -_PI else yaw


def p3dx_plant(dt=0.05, track=0.331, wheel_radius=0.0975, mass=9.0,
               wheel_mass=0.5, friction=1.0, torque_limit=2.0,
               velocity_gain=2.5, armature=0.005, wheel_speed_limit=12.0,
               timestep=0.01, substeps=None, name="p3dx"):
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
    name : str, default "p3dx"

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time (``dt`` = `dt`); inputs ``v, omega, dwr, dwl``;
        outputs ``x, y, theta`` computed from the state only (no direct
        feedthrough); states: the MuJoCo integration state (labels such as
        ``qpos_root_x``, ``qvel_right``, ``qacc_warmstart_3``).
        ``params``: ``wheel_speed_limit`` (rad/s or None), honoured per
        call; everything else is in the MuJoCo model, fixed when it is
        built.  Extra
        attributes: ``physics`` (:class:`P3DXPhysics`) and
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
    mj = _mujoco()
    model = mj.MjModel.from_xml_string(p3dx_mjcf(
        track=geometry.track, wheel_radius=geometry.wheel_radius,
        timestep=h / substeps, **model_params))
    physics = P3DXPhysics(model, geometry, substeps)
    data, spec, nstate = physics.data, physics.spec, physics.nstate
    ctrl = data.ctrl
    defaults = {"wheel_speed_limit": geometry.wheel_speed_limit}
    wheels_for = RuntimeParams(
        name, defaults,
        {"wheel_speed_limit": WHEEL_PARAM_CHECKS["wheel_speed_limit"]},
        lambda wheel_speed_limit: wheel_speed_fn(dataclasses.replace(
            geometry, wheel_speed_limit=wheel_speed_limit)),
        default_settings=wheel_speed_fn(geometry))
    set_state, get_state, step = mj.mj_setState, mj.mj_getState, mj.mj_step
    q = physics.i_qpos
    labels = physics.state_labels
    unstable = _warning_counters(mj, data)

    def updfcn(t, state, u, params):
        v, omega, dwr, dwl = inputs = u.tolist()
        if not (isfinite(v) and isfinite(omega) and isfinite(dwr)
                and isfinite(dwl)):
            for signal, value in zip(PLANT_INPUTS, inputs):
                if not isfinite(value):
                    raise ValueError(f"{name}: input {signal} must be finite "
                                     f"at t = {t} s, got {value!r}")
        state = np.ascontiguousarray(state, dtype=float)
        if not np.isfinite(state).all():
            bad = labels[int(np.argmin(np.isfinite(state)))]
            raise ValueError(f"{name}: state {bad} must be finite at "
                             f"t = {t} s")
        set_state(model, data, state, spec)
        ctrl[0], ctrl[1] = wheels_for(params)(v, omega, dwr, dwl)
        for w in unstable:              # see _warning_counters
            w.number = 1
        step(model, data, nstep=substeps)
        out = np.empty(nstate)
        get_state(model, data, out, spec)
        if _unstable(unstable) or not np.isfinite(out).all():
            raise ValueError(
                f"{name}: the physics diverged during the step from t = {t} s"
                f" (wheel commands {ctrl[0]!r}, {ctrl[1]!r} rad/s)")
        return out

    def outfcn(t, state, u, params):
        return (state[q], state[q + 1],
                _yaw(state[q + 3], state[q + 4], state[q + 5], state[q + 6]))

    sys = ct.nlsys(updfcn, outfcn, inputs=PLANT_INPUTS, outputs=POSE,
                   states=labels, dt=h, name=name, params=defaults)
    sys.physics = physics
    sys.state_from_pose = physics.state_from_pose
    return sys
