"""The MuJoCo side of the Pioneer 3DX plant: model data, state layout, checks.

:class:`P3DXPhysics` holds the compiled model and the helpers that read a
state vector (pose, velocities, energy, contacts); :func:`advance_fn`
builds the one per-control-period step shared by the per-run plant
(:func:`~zfl_analysis.systems.p3dx.p3dx_plant`) and its lock-step batch
(:mod:`~zfl_analysis.systems.p3dx_batch`), so both do the same
floating-point operations in the same order.

``mujoco`` is imported on first use (:func:`check_mujoco`).
"""
import math
from math import isfinite

import numpy as np

from ..signals import POSE

__all__ = ["P3DXPhysics", "check_mujoco", "advance_fn", "bad_state",
           "diverged"]

_PI = math.pi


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
    """The MuJoCo side of one :func:`~zfl_analysis.systems.p3dx.p3dx_plant`:
    model, data and helpers.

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
        warnings = _Warnings(mj, d)
        mj.mj_step(model, d, nstep=max(1, round(settle_time
                                                 / model.opt.timestep)))
        if warnings.fired() or not (np.isfinite(d.qpos).all()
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


class _Warnings:
    """The instability warning counters of one ``MjData``, quietened.

    MuJoCo prints a warning (and appends it to ``MUJOCO_LOG.TXT`` in the
    working directory) only when its counter is 0; :meth:`quiet` sets the
    counters to 1, and a counter above 1 afterwards (:meth:`fired`)
    reports the event.  The hot path compares the bytes of the whole
    counter array (one NumPy view of ``data.warning.number``) with those
    left by the last :meth:`quiet`: under a microsecond when nothing
    happened, which is every control period of a healthy run; only a
    mismatch (an event, or counters reset from outside) looks closer.
    """

    __slots__ = ("number", "index", "pattern")

    def __init__(self, mj, data):
        self.number = data.warning.number          # a view into `data`
        self.index = np.array([int(getattr(mj.mjtWarning, key))
                               for key in _INSTABILITY_WARNINGS])
        self.pattern = b""
        self.quiet()

    def quiet(self):
        """Set the counters to 1 (unless they are; call before a step)."""
        if self.number.tobytes() != self.pattern:
            self.number[self.index] = 1
            self.pattern = self.number.tobytes()

    def fired(self):
        """Whether an instability warning was raised since :meth:`quiet`."""
        return (self.number.tobytes() != self.pattern
                and bool(self.number[self.index].max() > 1))


def advance_fn(physics):
    """The step of one control period, shared by the plant and its batch.

    Returns ``advance(state, wr, wl, data, warnings, out) -> ok``: load
    `state` (a C-contiguous float vector of ``physics.nstate``) into
    `data`, command the wheel speeds `wr`, `wl` (rad/s), take
    ``physics.substeps`` physics steps and write the new state into `out`
    (a C-contiguous float vector, e.g. a row of an ``(n, nstate)`` array).
    `warnings` is the :class:`_Warnings` of `data`; ``ok`` is False if
    MuJoCo raised an instability warning during the steps.  The MuJoCo
    calls are the same, in the same order, whoever calls it, so the
    per-run plant and every row of a batch get the same bits for the same
    inputs; the callers check states for finiteness (the per-run plant
    per call, the batch on whole arrays, :func:`bad_state`) and raise
    :func:`diverged` errors.
    """
    mj, model, spec = physics.mujoco, physics.model, physics.spec
    substeps = physics.substeps
    set_state, get_state, step = mj.mj_setState, mj.mj_getState, mj.mj_step

    def advance(state, wr, wl, data, warnings, out):
        set_state(model, data, state, spec)
        ctrl = data.ctrl
        ctrl[0] = wr
        ctrl[1] = wl
        warnings.quiet()
        step(model, data, nstep=substeps)
        get_state(model, data, out, spec)
        return not warnings.fired()
    return advance


def bad_state(physics, state, who, t):
    """The error for a non-finite entry of `state` (None if all finite)."""
    # the sum is finite iff every entry is (bar an overflow, which the
    # exact test then clears): one reduction in the common case
    if isfinite(state.sum()) or np.isfinite(state).all():
        return None
    bad = physics.state_labels[int(np.argmin(np.isfinite(state)))]
    return ValueError(f"{who}: state {bad} must be finite at t = {t} s")


def diverged(who, t, data):
    """The error for a physics step that diverged, naming `t` and the
    wheel commands left in ``data.ctrl``."""
    return ValueError(f"{who}: the physics diverged during the step from "
                      f"t = {t} s (wheel commands {data.ctrl[0]!r}, "
                      f"{data.ctrl[1]!r} rad/s)")


def _yaw(qw, qx, qy, qz):
    """Heading of the chassis x axis in the ground plane, in (-pi, pi]."""
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    return _PI if yaw == -_PI else yaw


