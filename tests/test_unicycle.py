"""Tests of the unicycle plant against truths independent of the code:
numerical integration of eq. 1, the closed-form circle, eq. 2 worked by
hand, and the clip-then-disturb order of zfl-method.md sections 4.3, 6.1."""
import dataclasses
import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from zfl_analysis.systems import (WheelGeometry, apply_wheel_limits, unicycle,
                                  unicycle_continuous, unicycle_step,
                                  unicycle_step_scalar, wrap_angle,
                                  wrap_angle_scalar)

NO_CLIP = WheelGeometry(wheel_speed_limit=None)


def angle_diff(a, b):
    return abs(math.remainder(a - b, 2 * math.pi))


def integrate_eq1(pose, v, omega, h):
    """Oracle: eq. 1 integrated numerically with constant (v, omega)."""
    sol = solve_ivp(lambda t, z: [v * math.cos(z[2]), v * math.sin(z[2]),
                                  omega],
                    (0.0, h), list(pose), method="DOP853",
                    rtol=1e-13, atol=1e-13)
    assert sol.success
    return sol.y[:, -1]


# --- exact step vs numerical integration -----------------------------------

def _random_cases(n=150, seed=1):
    rng = np.random.default_rng(seed)
    omegas = [0.0, -0.0, 1e-300, 1e-13, -1e-9, 1e-6]
    for k in range(n):
        pose = (rng.uniform(-5, 5), rng.uniform(-5, 5),
                rng.uniform(-math.pi, math.pi))
        v = rng.uniform(-1.5, 1.5)
        if k < len(omegas):
            omega = omegas[k]
        elif k % 3 == 0:
            omega = rng.uniform(-40, 40)       # omega*h up to 40 rad
        else:
            omega = rng.uniform(-3, 3)
        h = float(rng.choice([0.05, 0.5, 1.0]))
        yield pose, v, omega, h


@pytest.mark.parametrize("pose, v, omega, h", list(_random_cases()))
def test_step_matches_numerical_integration(pose, v, omega, h):
    ref = integrate_eq1(pose, v, omega, h)
    got = unicycle_step(*pose, v, omega, h)
    np.testing.assert_allclose(got[:2], ref[:2], rtol=1e-12, atol=1e-12)
    assert angle_diff(got[2], ref[2]) < 1e-12
    assert -math.pi < got[2] <= math.pi


def test_closed_form_circle():
    # Constant (v, omega) from (x0, y0, th0) runs on the circle of radius
    # v/omega about (x0 - R sin th0, y0 + R cos th0).
    x0, y0, th0, v, omega, h = 1.0, -2.0, 0.4, 0.3, 0.7, 0.05
    R = v / omega
    cx, cy = x0 - R * math.sin(th0), y0 + R * math.cos(th0)
    pose = (x0, y0, th0)
    for k in range(1, 2001):
        pose = unicycle_step_scalar(*pose, v, omega, h)
        phase = th0 + omega * k * h
        assert pose[0] == pytest.approx(cx + R * math.sin(phase), abs=1e-12)
        assert pose[1] == pytest.approx(cy - R * math.cos(phase), abs=1e-12)
        assert angle_diff(pose[2], phase) < 1e-11
        assert math.hypot(pose[0] - cx, pose[1] - cy) == pytest.approx(
            R, abs=1e-12)


@pytest.mark.parametrize("steps", [1, 7, 40, 360])
def test_full_turn_returns_to_start(steps):
    h = 0.05
    omega = -2 * math.pi / (steps * h)
    start = (0.3, -1.2, 2.0)
    pose = start
    for _ in range(steps):
        pose = unicycle_step_scalar(*pose, 0.4, omega, h)
    assert pose[:2] == pytest.approx(start[:2], abs=1e-12)
    assert angle_diff(pose[2], start[2]) < 1e-12


def test_straight_line_and_continuity_at_zero_turn_rate():
    x, y, th, v, h = 1.0, 2.0, 0.3, 0.5, 0.05
    straight = unicycle_step_scalar(x, y, th, v, 0.0, h)
    assert straight == (x + v * h * math.cos(th), y + v * h * math.sin(th),
                        th)
    previous = straight
    for omega in (1e-300, 1e-15, 1e-12, 1e-9, 1e-7, 1e-5):
        pose = unicycle_step_scalar(x, y, th, v, omega, h)
        # The displacement changes smoothly: O(omega h^2) from the line.
        assert math.dist(pose[:2], straight[:2]) <= v * h * omega * h
        assert math.dist(pose[:2], previous[:2]) <= v * h * omega * h
        previous = pose


def test_sinc_branch_is_seamless():
    # Around the series/sin(a)/a switch (|omega h / 2| = 2**-20) the step
    # must be smooth: neighbouring turn rates give neighbouring poses.
    h = 1.0
    a = 2.0 ** -20
    omegas = np.array([2 * a * (1 - 1e-12), 2 * a, 2 * a * (1 + 1e-12)])
    xs = [unicycle_step_scalar(0.0, 0.0, 0.0, 1.0, w, h)[0] for w in omegas]
    assert np.ptp(xs) < 1e-15


# --- scalar and array paths --------------------------------------------------

def test_scalar_and_array_steps_are_bit_identical():
    rng = np.random.default_rng(7)
    n = 20_000
    x, y = rng.uniform(-5, 5, (2, n))
    th = rng.uniform(-math.pi, math.pi, n)
    v = rng.uniform(-1, 1, n)
    omega = np.concatenate([rng.uniform(-50, 50, n - 6),
                            [0.0, -0.0, 1e-300, 2.0 ** -19, -1e-12, 1e-5]])
    h = rng.choice([0.05, 1.0], n)
    arrays = unicycle_step(x, y, th, v, omega, h)
    scalars = np.array([unicycle_step_scalar(*row) for row in zip(
        x.tolist(), y.tolist(), th.tolist(), v.tolist(), omega.tolist(),
        h.tolist())]).T
    for got, want in zip(arrays, scalars):
        # 1e-15 closeness is the promise everywhere; on this platform the
        # bits are identical too.
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
        assert got.tobytes() == want.tobytes()


@given(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4),
       st.floats(-2, 2), st.floats(-100, 100), st.floats(1e-3, 2.0))
def test_scalar_and_array_steps_property(x, y, th, v, omega, h):
    got = unicycle_step(x, y, th, v, omega, h)
    want = unicycle_step_scalar(x, y, th, v, omega, h)
    assert [float(g).hex() for g in got] == [w.hex() for w in want]
    assert -math.pi < want[2] <= math.pi


def test_step_broadcasts():
    x, y, th = unicycle_step(0.0, 0.0, 0.0, np.array([[0.1], [0.2]]),
                             np.array([0.0, 1.0, 2.0]), 0.05)
    assert x.shape == y.shape == th.shape == (2, 3)


# --- heading wrap ------------------------------------------------------------

@pytest.mark.parametrize("angle, expected", [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi,
                                                          math.pi),
    (-3 * math.pi, math.pi), (2 * math.pi, 0.0), (1.5 * math.pi,
                                                  -0.5 * math.pi),
])
def test_wrap_known_values(angle, expected):
    assert wrap_angle_scalar(angle) == pytest.approx(expected, abs=1e-15)
    assert wrap_angle(angle) == wrap_angle_scalar(angle)


@given(st.floats(-1e4, 1e4))
def test_wrap_range_and_congruence(angle):
    w = wrap_angle_scalar(angle)
    assert -math.pi < w <= math.pi
    assert abs(math.remainder(w - angle, 2 * math.pi)) < 1e-11
    if -math.pi < angle <= math.pi:
        assert w == angle                      # untouched, no drift
    assert float(wrap_angle(angle)).hex() == w.hex()


# --- wheel mapping (eq. 2) and the clip -------------------------------------

def test_eq2_hand_worked():
    g = WheelGeometry()
    assert g.to_wheels(0.5, 0.0) == pytest.approx((5.0, 5.0))
    assert g.to_wheels(0.0, 1.0) == pytest.approx((1.95, -1.95))
    assert g.to_body(5.0, 5.0) == pytest.approx((0.5, 0.0))
    assert g.to_body(1.0, -1.0) == pytest.approx((0.0, 0.2 / 0.39))


@given(st.floats(-2, 2), st.floats(-20, 20))
def test_eq2_round_trip(v, omega):
    g = WheelGeometry(track=0.33, wheel_radius=0.0975)
    back = g.to_body(*g.to_wheels(v, omega))
    assert back == pytest.approx((v, omega), rel=1e-14, abs=1e-14)


def test_clip_hand_worked():
    # v = 0.5, omega = 6: omega L/2 = 1.17, wheels (0.5 +- 1.17)/0.1 =
    # 16.7 / -6.7 rad/s; the right one is clipped to 12.
    g = WheelGeometry()
    assert g.to_wheels(0.5, 6.0) == pytest.approx((16.7, -6.7))
    v, omega = apply_wheel_limits(0.5, 6.0, 0.0, 0.0, g)
    assert v == pytest.approx((12 - 6.7) * 0.1 / 2)
    assert omega == pytest.approx((12 + 6.7) * 0.1 / 0.39)
    # Mirror image: both negative limits.
    v, omega = apply_wheel_limits(-0.5, -6.0, 0.0, 0.0, g)
    assert v == pytest.approx(-(12 - 6.7) * 0.1 / 2)
    assert omega == pytest.approx(-(12 + 6.7) * 0.1 / 0.39)
    # Both wheels beyond the limit: straight at 1.2 m/s.
    assert apply_wheel_limits(2.0, 0.0, 0.0, 0.0, g) == pytest.approx(
        (1.2, 0.0))


def test_disturbance_added_after_clip_and_not_reclipped():
    g = WheelGeometry()
    # Right wheel commanded 16.7 -> 12, then +1 rad/s of noise -> 13.
    v, omega = apply_wheel_limits(0.5, 6.0, 1.0, 0.0, g)
    assert v == pytest.approx((13 - 6.7) * 0.1 / 2)
    assert omega == pytest.approx((13 + 6.7) * 0.1 / 0.39)
    # Noise pushes the left wheel past the limit: not clipped back.
    v, omega = apply_wheel_limits(0.0, 0.0, 0.0, -15.0, g)
    assert v == pytest.approx(-15 * 0.1 / 2)


def test_noise_scale_of_design():
    # zfl-method.md 6.1: 1 rad/s on one wheel moves v by 0.05 m/s and omega
    # by 0.26 rad/s.
    v, omega = apply_wheel_limits(0.2, 0.1, 1.0, 0.0)
    assert v - 0.2 == pytest.approx(0.05)
    assert omega - 0.1 == pytest.approx(0.1 / 0.39)
    assert 0.1 / 0.39 == pytest.approx(0.26, abs=0.005)


def test_no_clip_passes_command_through():
    v, omega = apply_wheel_limits(3.0, 40.0, 0.0, 0.0, NO_CLIP)
    assert (v, omega) == pytest.approx((3.0, 40.0), rel=1e-14)


@pytest.mark.parametrize("kwargs", [
    {"track": 0.0}, {"track": -0.39}, {"wheel_radius": math.nan},
    {"wheel_radius": math.inf}, {"wheel_speed_limit": 0.0},
    {"wheel_speed_limit": -1.0}, {"wheel_speed_limit": math.inf},
])
def test_geometry_validation(kwargs):
    name = next(iter(kwargs))
    with pytest.raises(ValueError, match=f"WheelGeometry.{name}"):
        WheelGeometry(**kwargs)


def test_geometry_is_frozen_and_has_paper_defaults():
    g = WheelGeometry()
    assert (g.track, g.wheel_radius, g.wheel_speed_limit) == (0.39, 0.10,
                                                              12.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.track = 1.0
    with pytest.raises(TypeError, match="WheelGeometry"):
        unicycle(geometry={"track": 0.39})


# --- the python-control systems ---------------------------------------------

def test_discrete_system_signals_and_time_base():
    plant = unicycle()
    assert plant.name == "unicycle"
    assert plant.input_labels == ["v", "omega", "dwr", "dwl"]
    assert plant.state_labels == ["x", "y", "theta"]
    assert plant.output_labels == ["x", "y", "theta"]
    assert plant.dt == 0.05
    # the geometry, as run-time params (the paper's robot by default)
    assert plant.params == {"track": 0.39, "wheel_radius": 0.10,
                            "wheel_speed_limit": 12.0}
    assert unicycle(dt=1, name="p3dx").dt == 1.0


@pytest.mark.parametrize("dt", [0, -0.05, math.nan, math.inf, True, None,
                                "0.05"])
def test_discrete_system_rejects_bad_dt(dt):
    with pytest.raises(ValueError, match="dt"):
        unicycle(dt=dt)


@pytest.mark.parametrize("geometry", [None, NO_CLIP])
def test_response_equals_repeated_steps(geometry):
    h, n = 0.05, 200
    v, omega, dwr, dwl = 0.9, 5.0, 0.3, -0.2     # clip active (wr > 12)
    plant = unicycle(dt=h, geometry=geometry)
    t = np.arange(n) * h
    u = np.tile([[v], [omega], [dwr], [dwl]], (1, n))
    x0 = [5.25, 4.0, -math.pi]
    resp = ct.input_output_response(plant, t, u, X0=x0)
    np.testing.assert_array_equal(resp.outputs, resp.states)
    v_a, omega_a = apply_wheel_limits(v, omega, dwr, dwl, geometry)
    pose = tuple(x0)
    for k in range(n):
        assert resp.states[:, k].tolist() == list(pose)
        pose = unicycle_step_scalar(*pose, float(v_a), float(omega_a), h)


def test_update_equals_clip_then_step_on_random_inputs():
    rng = np.random.default_rng(11)
    plant = unicycle(dt=0.05)
    for _ in range(500):
        state = rng.uniform([-5, -5, -math.pi], [5, 5, math.pi])
        u = rng.uniform([-2, -15, -2, -2], [2, 15, 2, 2])
        v_a, omega_a = apply_wheel_limits(*u)
        want = unicycle_step(*state, v_a, omega_a, 0.05)
        got = plant.dynamics(0.0, state, u)
        assert got.tolist() == [float(w) for w in want]


@pytest.mark.parametrize("index, signal", list(enumerate(["v", "omega",
                                                           "dwr", "dwl"])))
def test_non_finite_command_names_signal_and_time(index, signal):
    h, n = 0.05, 6
    t = np.arange(n) * h
    u = np.zeros((4, n))
    u[index, 3] = math.nan
    with pytest.raises(ValueError,
                       match=rf"robot: input {signal} must be finite at "
                             rf"t = 0\.15"):
        ct.input_output_response(unicycle(name="robot"), t, u,
                                 X0=[0, 0, 0])


def test_non_finite_initial_state_is_reported():
    with pytest.raises(ValueError, match="state theta must be finite"):
        ct.input_output_response(unicycle(), np.array([0.0, 0.05]),
                                 np.zeros((4, 2)),
                                 X0=[0, 0, math.inf])


def test_step_functions_validate():
    with pytest.raises(ValueError, match="command omega must be finite"):
        unicycle_step_scalar(0, 0, 0, 1, math.nan, 0.05)
    with pytest.raises(ValueError, match="pose y must be finite"):
        unicycle_step([0, 0], [0, math.inf], 0, 1, 0, 0.05)
    for fn in (unicycle_step, unicycle_step_scalar):
        with pytest.raises(ValueError, match="step h must be positive"):
            fn(0, 0, 0, 1, 0, 0.0)
    with pytest.raises(ValueError, match="disturbance dwl must be finite"):
        apply_wheel_limits(0, 0, 0, math.nan)


def test_continuous_system_matches_exact_steps():
    plant = unicycle_continuous()
    assert plant.dt == 0
    assert plant.input_labels == ["v", "omega", "dwr", "dwl"]
    assert plant.output_labels == plant.state_labels == ["x", "y", "theta"]
    h, n = 0.05, 101
    v, omega, dwr, dwl = 0.9, 5.0, 0.3, -0.2
    t = np.arange(n) * h
    u = np.tile([[v], [omega], [dwr], [dwl]], (1, n))
    x0 = [0.5, -0.5, 1.0]
    resp = ct.input_output_response(plant, t, u, X0=x0,
                                    solve_ivp_kwargs={"rtol": 1e-11,
                                                      "atol": 1e-11})
    v_a, omega_a = apply_wheel_limits(v, omega, dwr, dwl)
    pose = tuple(x0)
    for k in range(n):
        assert resp.states[:2, k] == pytest.approx(pose[:2], abs=1e-8)
        assert angle_diff(resp.states[2, k], pose[2]) < 1e-8
        pose = unicycle_step_scalar(*pose, float(v_a), float(omega_a), h)


def test_continuous_system_reports_non_finite_input():
    plant = unicycle_continuous(name="ct_robot")
    with pytest.raises(ValueError, match="ct_robot: input v must be finite"):
        plant.dynamics(0.0, [0, 0, 0], [math.nan, 0, 0, 0])


@settings(max_examples=50, deadline=None)
@given(st.floats(-1, 1), st.floats(-20, 20), st.floats(-1, 1),
       st.floats(-1, 1))
def test_nlsys_update_bit_identical_to_array_path(v, omega, dwr, dwl):
    state = np.array([1.0, -1.0, 0.5])
    got = unicycle(dt=0.05).dynamics(0.0, state, [v, omega, dwr, dwl])
    v_a, omega_a = apply_wheel_limits(v, omega, dwr, dwl)
    want = unicycle_step(*state, v_a, omega_a, 0.05)
    assert [g.hex() for g in got.tolist()] == [float(w).hex() for w in want]
