"""The MuJoCo Pioneer 3DX plant against truths independent of the code.

Truths: rolling-without-slip kinematics (eq. 1-2: the straight line, the
turn on the spot, the arc ``R = L (wr + wl) / (2 (wr - wl))``), Newton's
law with the torque limit (the largest acceleration the motors allow,
from masses, inertias and the wheel radius written out here), kinetic
energy ``M v^2 / 2 + J w^2`` and the rest state; plus determinism
(a run is a pure function of its inputs), the unicycle's clip-then-disturb
rule, and both simulators agreeing.

Tolerances (measured values in brackets): steady speed and yaw rate 0.5 %
of the unicycle's [0.14 %, 0.14 %]; start-up offset 2 cm [0.9 cm]; the
arc's radius 0.5 % of the one its steady wheel speeds give [< 0.1 %] and
2.5 % of the one its commanded wheel speeds give [1.7 %: the proportional
servo leaves a steady speed error under the turning load]; the pose 5 s
along that arc within 1 % of the arc [0.5 %]; peak
acceleration within 1 % above the torque bound [0.1-0.4 %, the soft
contact shortens the rolling radius by 0.3 mm].
"""
import math

import control as ct
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import zfl_analysis as zfl  # noqa: E402
from zfl_analysis.signals import PLANT_INPUTS, POSE  # noqa: E402
from zfl_analysis.systems import WheelGeometry, named_plant, unicycle  # noqa: E402
from zfl_analysis.systems.p3dx import P3DX, p3dx_mjcf, p3dx_plant  # noqa: E402
from zfl_analysis.systems.unicycle import unicycle_step  # noqa: E402

TRACK, RADIUS = 0.331, 0.0975            # the plant's defaults
GEOMETRY = WheelGeometry(track=TRACK, wheel_radius=RADIUS)
MASS, WHEEL_MASS, ARMATURE = 9.0, 0.5, 0.005


@pytest.fixture(scope="module")
def plant():
    return p3dx_plant(dt=0.05)


def drive(p, v, omega, T, pose=(0.0, 0.0, 0.0), dwr=0.0, dwl=0.0):
    """Constant command (v, omega) for T seconds from rest at `pose`."""
    t = np.arange(round(T / p.dt) + 1) * p.dt
    U = np.zeros((4, t.size))
    U[0], U[1], U[2], U[3] = v, omega, dwr, dwl
    return ct.input_output_response(p, t, U, p.state_from_pose(pose))


def body_velocities(p, resp):
    return np.array([p.physics.body_velocity(resp.states[:, k])
                     for k in range(resp.time.size)])


# --- interface ---------------------------------------------------------------

def test_signals_state_and_time_base(plant):
    assert plant.input_labels == list(PLANT_INPUTS)
    assert plant.output_labels == list(POSE)
    assert plant.dt == 0.05 and plant.physics.substeps == 5
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    m = plant.physics.model
    assert plant.nstates == mujoco.mj_stateSize(m, spec)
    assert len(set(plant.state_labels)) == plant.nstates
    assert {"qpos_root_x", "qvel_right", "ctrl_left",
            "qacc_warmstart_0"} <= set(plant.state_labels)
    assert p3dx_plant(dt=1.0).physics.substeps == 100


def test_outputs_from_state_only(plant):
    x0 = plant.state_from_pose((1.5, -2.0, 0.7))
    a = plant.output(0.0, x0, np.zeros(4))
    b = plant.output(3.0, x0, np.array([0.5, -3.0, 1.0, 2.0]))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(a, [1.5, -2.0, 0.7], rtol=0, atol=1e-12)


@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5, math.pi, -math.pi])
def test_state_from_pose_round_trip_and_rest_contacts(plant, theta):
    x0 = plant.state_from_pose((0.3, 4.0, theta))
    x, y, th = plant.physics.pose(x0)
    assert (x, y) == (0.3, 4.0)
    assert -math.pi < th <= math.pi
    assert abs(math.remainder(th - theta, 2 * math.pi)) < 1e-12
    touching = sorted(g for g1, g2, _ in plant.physics.contacts(x0)
                      for g in (g1, g2) if g != "floor")
    assert touching == ["caster", "left_contact", "right_contact"]
    assert np.all(plant.physics.qvel(x0) == 0.0)


def test_wheel_commands_are_the_unicycles_clip_then_disturb(plant):
    # The commands MuJoCo receives are in the state (ctrl); the unicycle's
    # apply_wheel_limits is the oracle for what reaches the wheels.
    i = plant.state_labels.index("ctrl_right")
    x0 = plant.state_from_pose((0.0, 0.0, 0.0))
    rng = np.random.default_rng(3)
    for v, omega, dwr, dwl in [(0.5, 6.0, 0.0, 0.0), (1.5, 0.0, 0.7, -0.2),
                               (-0.3, -9.0, 0.1, 0.3),
                               *rng.normal(0, [1, 6, 1, 1], size=(5, 4))]:
        x1 = plant.dynamics(0.0, x0, np.array([v, omega, dwr, dwl]))
        wr, wl = x1[i], x1[i + 1]
        want = np.clip(GEOMETRY.to_wheels(v, omega), -12, 12) + [dwr, dwl]
        np.testing.assert_allclose([wr, wl], want, rtol=1e-15, atol=1e-15)
        # the wheel limit is a run-time param: a call's value is the clip
        x1 = plant.dynamics(0.0, x0, np.array([v, omega, dwr, dwl]),
                            params={"wheel_speed_limit": 5.0})
        want = np.clip(GEOMETRY.to_wheels(v, omega), -5, 5) + [dwr, dwl]
        np.testing.assert_allclose(x1[i:i + 2], want, rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(
            GEOMETRY.to_body(wr, wl),
            zfl.systems.apply_wheel_limits(v, omega, dwr, dwl, GEOMETRY),
            rtol=1e-14, atol=1e-14)


# --- kinematics at low speed ---------------------------------------------------

def test_straight_line_matches_unicycle(plant):
    v, T = 0.2, 10.0
    resp = drive(plant, v, 0.0, T)
    kin = ct.input_output_response(unicycle(0.05, GEOMETRY), resp.time,
                                   resp.inputs, [0.0, 0.0, 0.0])
    x, y, th = resp.outputs
    speed = np.diff(x[-41:]).mean() / 0.05       # last 2 s
    assert abs(speed / v - 1) < 0.005
    assert abs(x[-1] - kin.outputs[0, -1]) < 0.02 + 0.005 * v * T
    assert np.abs(y).max() < 1e-9 and np.abs(th).max() < 1e-9


def test_turn_on_the_spot_matches_unicycle(plant):
    omega, T = 0.5, 4 * math.pi                  # one full turn
    resp = drive(plant, 0.0, omega, T)
    theta = np.unwrap(resp.outputs[2])
    rate = np.diff(theta[-41:]).mean() / 0.05
    assert abs(rate / omega - 1) < 0.005
    assert abs(theta[-1] - omega * T) < 0.05     # 0.8 % of the turn
    assert np.hypot(*resp.outputs[:2]).max() < 0.005


def test_constant_wheel_speed_arc_after_start_up():
    p = p3dx_plant(dt=0.05)
    wr, wl = 4.0, 2.0
    v, omega = (float(a) for a in GEOMETRY.to_body(wr, wl))
    resp = drive(p, v, omega, 20.0)
    k0 = 40                                      # 2 s of start-up
    X, Y = resp.outputs[0, k0:], resp.outputs[1, k0:]
    # least-squares circle through the steady part
    A = np.column_stack([2 * X, 2 * Y, np.ones_like(X)])
    cx, cy, c = np.linalg.lstsq(A, X ** 2 + Y ** 2, rcond=None)[0]
    R = math.sqrt(c + cx ** 2 + cy ** 2)
    assert np.abs(np.hypot(X - cx, Y - cy) - R).max() < 1e-4   # a circle
    # the arc of the wheel speeds the robot actually has
    qv = p.physics.qvel(resp.states[:, -1])
    wr_a, wl_a = qv[6], qv[7]
    R_actual = TRACK * (wr_a + wl_a) / (2 * (wr_a - wl_a))
    assert abs(R / R_actual - 1) < 0.005
    # and of the commanded ones, less the servo's steady error
    assert abs(R / (v / omega) - 1) < 0.025
    assert abs(wr_a / wr - 1) < 0.015 and abs(wl_a / wl - 1) < 0.015
    # the analytic arc from the pose at the end of the start-up, 5 s on
    v_a, om_a = (float(a) for a in GEOMETRY.to_body(wr_a, wl_a))
    x5, y5, th5 = unicycle_step(*resp.outputs[:, k0], v_a, om_a, 5.0)
    x, y, th = resp.outputs[:, k0 + 100]
    assert math.hypot(x - x5, y - y5) < 0.01 * v_a * 5.0
    assert abs(math.remainder(th - th5, 2 * math.pi)) < 0.01 * om_a * 5.0


# --- torque limit ------------------------------------------------------------

def _bounds(tau):
    """Largest linear and yaw acceleration the motors allow (Newton-Euler,
    rolling without slip), from the model's parameters written out here."""
    L, r = TRACK, RADIUS
    M = MASS + 2 * WHEEL_MASS
    J = 0.5 * WHEEL_MASS * r ** 2 + ARMATURE          # about the axle
    a_max = 2 * tau / (r * (M + 2 * J / r ** 2))
    length, width, _ = P3DX().body_size
    offset = P3DX().body_offset_x
    Iz = (MASS * (length ** 2 + width ** 2) / 12 + MASS * offset ** 2
          + 2 * (WHEEL_MASS * (3 * r ** 2 + P3DX().wheel_width ** 2) / 12
                 + WHEEL_MASS * (L / 2) ** 2)
          + 2 * J * (L / (2 * r)) ** 2)               # spin of the wheels
    alpha_max = (tau * L / r) / Iz
    return a_max, alpha_max


@pytest.mark.parametrize("tau", [0.5, 2.0])
def test_acceleration_bounded_by_torque_limit(tau):
    p = p3dx_plant(dt=0.01, torque_limit=tau)
    a_max, alpha_max = _bounds(tau)
    resp = drive(p, 1.0, 0.0, 1.5)
    vel = body_velocities(p, resp)
    accel = np.diff(vel[:, 0]) / 0.01
    assert accel.max() <= 1.01 * a_max
    assert accel.max() >= 0.97 * a_max           # the limit is what binds
    # time to 0.9 m/s no shorter than the bound allows
    k = np.argmax(vel[:, 0] >= 0.9)
    assert vel[-1, 0] > 0.95 and resp.time[k] >= 0.9 / a_max
    resp = drive(p, 0.0, 5.0, 0.5)
    alpha = np.diff(body_velocities(p, resp)[:, 1]) / 0.01
    assert 0.97 * alpha_max <= alpha.max() <= 1.01 * alpha_max


# --- energy and penetration --------------------------------------------------

def test_rest_stays_at_rest(plant):
    resp = drive(plant, 0.0, 0.0, 10.0, pose=(1.0, 2.0, 0.3))
    assert np.abs(resp.outputs - [[1.0], [2.0], [0.3]]).max() < 1e-6
    assert plant.physics.kinetic_energy(resp.states[:, -1]) < 1e-9


def test_kinetic_energy_and_braking(plant):
    v = 0.5
    resp = drive(plant, v, 0.0, 3.0)
    J = 0.5 * WHEEL_MASS * RADIUS ** 2 + ARMATURE
    want = 0.5 * (MASS + 2 * WHEEL_MASS) * v ** 2 + J * (v / RADIUS) ** 2
    E = plant.physics.kinetic_energy(resp.states[:, -1])
    assert abs(E / want - 1) < 0.01
    # zero command: the servos only brake, energy never rises
    t = np.arange(41) * 0.05
    brake = ct.input_output_response(plant, t, np.zeros((4, t.size)),
                                     resp.states[:, -1])
    E = [plant.physics.kinetic_energy(s) for s in brake.states.T]
    assert np.all(np.diff(E) <= 1e-12) and E[-1] < 1e-6 * E[0]


def test_closed_loop_contacts_penetration_and_upright():
    p = p3dx_plant(dt=0.05)
    res = zfl.run("zfl", "circle", noise="high", seed=2, plant=p)
    ph = p.physics
    states = res.response.states[-p.nstates:]   # controller's, then plant's
    rest_z = ph.state_from_pose((0, 0, 0))[ph.i_qpos + 2]
    worst = 0.0
    for s in states[:, ::5].T:
        contacts = ph.contacts(s)
        # only the wheel spheres and the caster ever touch the floor
        assert all("floor" in (g1, g2) and ({g1, g2} - {"floor"}) <= {
            "caster", "left_contact", "right_contact"}
            for g1, g2, _ in contacts)
        worst = min([worst] + [dist for _, _, dist in contacts])
        assert ph.tilt(s) < math.radians(3)
        assert abs(s[ph.i_qpos + 2] - rest_z) < 0.002
    assert -0.001 < worst < 0.0                 # penetration below 1 mm


# --- determinism and simulators ---------------------------------------------

def test_pure_function_of_inputs_bit_for_bit(plant):
    rng = np.random.default_rng(11)
    t = np.arange(61) * 0.05
    U1 = np.vstack([rng.uniform(-0.5, 1, t.size), rng.uniform(-5, 5, t.size),
                    rng.normal(0, 1, (2, t.size))])
    U2 = U1[:, ::-1].copy()
    x0 = plant.state_from_pose((0.2, 0.1, -1.0))
    a = ct.input_output_response(plant, t, U1, x0)
    ct.input_output_response(plant, t, U2, plant.state_from_pose((5, 5, 2)))
    b = ct.input_output_response(plant, t, U1, x0)
    fresh = p3dx_plant(dt=0.05)
    c = ct.input_output_response(fresh, t, U1, fresh.state_from_pose(
        (0.2, 0.1, -1.0)))
    for other in (b, c):
        np.testing.assert_array_equal(a.states, other.states)
        np.testing.assert_array_equal(a.outputs, other.outputs)
    # restarting mid-run from a recorded state reproduces the rest
    k = 30
    d = ct.input_output_response(plant, t[k:] - t[k], U1[:, k:],
                                 a.states[:, k])
    np.testing.assert_array_equal(d.states, a.states[:, k:])


@pytest.mark.parametrize("real_robot", [False, True])
def test_run_fused_equals_interconnect(real_robot):
    kw = dict(noise="high", seed=1, plant="p3dx", real_robot=real_robot)
    a = zfl.run("zfl", "circle", method="fused", **kw)
    b = zfl.run("zfl", "circle", method="interconnect", **kw)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.response.states, b.response.states,
                               rtol=0, atol=1e-12)
    assert a.info["plant"] == "p3dx"
    assert a.response.time[1] == (1.0 if real_robot else 0.05)


def test_a_smooth_tracking_law_tracks_on_the_physics_plant():
    # Kanayama's law is continuous in the pose error, so the robot's
    # inertia costs it little; the bang-bang-like fuzzy maps are another
    # matter (docs/method.md, "Physics plant (MuJoCo)").
    if "kanayama" not in zfl.available_controllers():
        pytest.skip("kanayama controller not registered")
    kin = zfl.run("kanayama", "circle")
    phys = zfl.run("kanayama", "circle", plant="p3dx")
    assert phys.signal("D")[-1] < 0.05
    assert phys.metrics["IAE_D"] < 1.3 * kin.metrics["IAE_D"]


# --- errors --------------------------------------------------------------------

def test_nan_input_is_a_clear_error(plant):
    t = np.arange(5) * 0.05
    U = np.zeros((4, t.size))
    U[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"p3dx: input omega must be finite "
                                         r"at t = 0\.1"):
        ct.input_output_response(plant, t, U, plant.state_from_pose((0, 0, 0)))
    with pytest.raises(ValueError, match="initial pose theta"):
        plant.state_from_pose((0, 0, np.inf))


def test_divergence_is_an_error_not_a_silent_reset(plant, tmp_path,
                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)           # where MuJoCo would log warnings
    x0 = plant.state_from_pose((0.0, 0.0, 0.0))
    x0[plant.state_labels.index("qvel_root_vx")] = 1e300
    with pytest.raises(ValueError, match="p3dx: the physics diverged during "
                                         "the step from t = 0.0 s"):
        plant.dynamics(0.0, x0, np.zeros(4))
    # an unstable parameter set is refused when the plant is built
    with pytest.raises(ValueError, match="unstable at rest"):
        p3dx_plant(dt=0.2, substeps=1, velocity_gain=1e4, torque_limit=1e4)
    assert not list(tmp_path.iterdir())   # and MuJoCo stayed quiet


@pytest.mark.parametrize("kw", [dict(dt=0), dict(track=-1), dict(mass=np.nan),
                                dict(torque_limit=None), dict(substeps=0),
                                dict(armature=-1.0), dict(friction=True)])
def test_bad_parameters(kw):
    with pytest.raises(ValueError):
        p3dx_plant(**kw)


def test_named_plants():
    with pytest.raises(ValueError, match="unknown plant 'segway'"):
        zfl.run("zfl", "line", plant="segway")
    a = zfl.run("fl1", "line", plant="unicycle")
    b = zfl.run("fl1", "line")
    np.testing.assert_array_equal(a.response.outputs, b.response.outputs)
    # a geometry reaches both the model and eq. 2 of the physics plant
    p = named_plant("p3dx", 0.05, geometry=WheelGeometry())
    assert p.physics.geometry == WheelGeometry()
    m = p.physics.model
    right = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "right_wheel")
    np.testing.assert_allclose(m.body_pos[right], [0, -0.195, 0])
    assert m.geom_size[mujoco.mj_name2id(
        m, mujoco.mjtObj.mjOBJ_GEOM, "right_contact")][0] == 0.10
    assert "<mujoco" in p3dx_mjcf(track=0.39, wheel_radius=0.10)


# --- the experiments command ---------------------------------------------------
#: The tests reading the one ``reproduce --plant p3dx`` command run of
#: `p3dx_command`: one worker runs them under ``--dist loadgroup``.
P3DX_COMMAND = pytest.mark.xdist_group("p3dx_command")


@pytest.fixture(scope="module")
def p3dx_command(tmp_path_factory):
    """``reproduce --plant p3dx --quick --controllers fl1 --scenarios line
    --jobs 2``, run once by the CLI: (status, stdout, output folder)."""
    import contextlib
    import io

    from zfl_analysis.cli import main

    out = tmp_path_factory.mktemp("p3dx_command") / "figs"
    with contextlib.redirect_stdout(io.StringIO()) as stdout:
        status = main(["reproduce", "--plant", "p3dx", "--quick",
                       "--controllers", "fl1", "--scenarios", "line",
                       "--jobs", "2", "--out", str(out)])
    return status, stdout.getvalue(), out


@P3DX_COMMAND
def test_reproduce_plant_p3dx_smoke(p3dx_command):
    import csv

    from zfl_analysis.paper.p3dx_experiments import kendall_tau

    assert kendall_tau("abc", "abc") == 1.0 and kendall_tau("abc", "cba") == -1
    rc, stdout, out = p3dx_command
    assert rc == 0
    names = sorted(p.name for p in out.iterdir())
    assert all(n.startswith("p3dx_") for n in names)
    assert {"p3dx_metrics.csv", "p3dx_fig_tracking_line.png",
            "p3dx_fig_summary_high.png", "p3dx_kinematic_vs_physics.csv",
            "p3dx_kinematic_vs_physics.md", "p3dx_sensitivity.csv",
            "p3dx_fig_kinematic_vs_physics.png",
            "p3dx_fig_tracking_line_50ms.png"} <= set(names)
    with open(out / "p3dx_metrics.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["noise"] for r in rows} == {"none", "low", "high"}
    # the Sec. V grid is the physics plant at h = 1 s with its options
    res = zfl.run("fl1", "line", real_robot=True, plant="p3dx",
                  omega_max="rpm")
    got = {r["metric"]: float(r["value"]) for r in rows
           if r["noise"] == "none"}
    assert got["IAE_D"] == float(f"{res.metrics['IAE_D']:.6g}")  # 6 digits
    md = (out / "p3dx_kinematic_vs_physics.md").read_text("utf-8")
    assert "## h = 0.05 s (Sec. IV)" in md and "## Sensitivity" in md
    assert "runs on the MuJoCo Pioneer 3DX" in stdout


def test_p3dx_grid_does_not_depend_on_the_number_of_jobs(tmp_path):
    """``reproduce --plant p3dx`` runs its distinct runs through
    reproduce's executors: one process (each controller's runs one chunk
    of lock-step batches) and two local processes (one run per chunk)
    write the same files, and the
    progress counts every distinct run."""
    from zfl_analysis.paper.p3dx_experiments import (build_p3dx_tasks,
                                                     reproduce_p3dx)
    from zfl_analysis.paper.p3dx_experiments.runs import run_spec

    class Count:
        def __init__(self):
            self.done, self.labels, self.lines = 0, [], []

        def update(self, n=1, what=""):
            self.done += n
            self.labels.append(what)

        def message(self, text):
            self.lines.append(text)

    args = (["fl1"], ["line"], 1)
    distinct = {run_spec(t) for v in build_p3dx_tasks(*args).values()
                for t in v}
    one = reproduce_p3dx(tmp_path / "one", *args, jobs=1, progress=False)
    counted = Count()
    two = reproduce_p3dx(tmp_path / "two", *args, jobs=2, progress=counted,
                         max_runs=1)
    assert one["distinct"] == two["distinct"] == len(distinct) \
        == counted.done
    assert two["executor"] == "2 local process(es)"
    assert any("(friction 0.6)" in label for label in counted.labels)
    names = sorted(p.name for p in one["files"])
    assert names == sorted(p.name for p in two["files"])
    assert "p3dx_timings.csv" in names           # wall clock: may differ
    for name in names:
        if name != "p3dx_timings.csv":
            assert ((tmp_path / "one" / name).read_bytes()
                    == (tmp_path / "two" / name).read_bytes()), name
    # 6 significant digits, as every table
    with open(tmp_path / "one" / "p3dx_metrics.csv", encoding="utf-8") as fh:
        values = [line.rsplit(",", 1)[1] for line in fh.read().split()[1:]]
    assert all(v == f"{float(v):.6g}" for v in values)
