"""Tests of the DH block (eqs. 9-10) against truths independent of the code:
the literal eq. 10, geometry (sign convention, rigid-motion invariance,
mirror symmetry) and the degenerate cases of zfl-method.md section 5."""
import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from zfl_analysis.systems import (D_MIN, tracking_error, tracking_error_paper,
                                  tracking_error_scalar, tracking_error_system,
                                  unicycle, unicycle_step_scalar)
from zfl_analysis.systems import apply_wheel_limits

coord = st.floats(-50.0, 50.0, allow_nan=False)
angle = st.floats(-10.0, 10.0, allow_nan=False)

SIGNALS = ("xr", "yr", "x", "y", "theta")


def random_scenes(n, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-5, 5, n), rng.uniform(-5, 5, n),
            rng.uniform(-5, 5, n), rng.uniform(-5, 5, n),
            rng.uniform(-4 * np.pi, 4 * np.pi, n))


# --- sign convention and special directions --------------------------------

@pytest.mark.parametrize("theta, target, expected", [
    (0.0, (0.0, 1.0), math.pi / 2),            # east, target north: left
    (0.0, (0.0, -1.0), -math.pi / 2),          # east, target south: right
    (math.pi / 2, (1.0, 0.0), -math.pi / 2),   # north, target east: right
    (math.pi / 2, (-1.0, 0.0), math.pi / 2),   # north, target west: left
    (0.0, (1.0, 1.0), math.pi / 4),
    (0.0, (1.0, 0.0), 0.0),                    # ahead
    (0.0, (-1.0, 0.0), math.pi),               # exactly behind -> +pi
    (math.pi / 4, (2.0, 2.0), 0.0),
])
def test_sign_convention(theta, target, expected):
    for fn in (tracking_error, tracking_error_scalar):
        D, phi = fn(target[0], target[1], 0.0, 0.0, theta)
        assert D == pytest.approx(math.hypot(*target), rel=1e-15)
        assert phi == pytest.approx(expected, abs=1e-15)


def test_target_behind_is_plus_pi_not_literal_zero():
    # Eq. 10 literally gives sgn(0) * pi = 0 ("aligned"): the design returns
    # +pi so the robot turns round instead of driving away.
    assert tracking_error_paper(-1.0, 0.0, 0.0, 0.0, 0.0)[1] == 0.0
    assert tracking_error(-1.0, 0.0, 0.0, 0.0, 0.0)[1] == math.pi
    assert tracking_error_scalar(-1.0, 0.0, 0.0, 0.0, 0.0)[1] == math.pi


def test_negative_zero_behind_maps_to_plus_pi():
    # theta = -0.0 and Y_e = -0.0 make q_z = -0.0, and atan2(-0.0, c < 0) is
    # -pi in IEEE arithmetic; the range is (-pi, pi], so +pi is expected.
    assert math.atan2(-0.0, -1.0) == -math.pi
    args = (-1.0, -0.0, 0.0, 0.0, -0.0)
    assert tracking_error(*args)[1] == math.pi
    assert tracking_error_scalar(*args)[1] == math.pi


@pytest.mark.parametrize("offset", [0.0, 1e-12, 0.9 * D_MIN])
def test_on_target_gives_zero_heading_error(offset):
    for fn in (tracking_error, tracking_error_scalar):
        D, phi = fn(1.0 + offset, 2.0, 1.0, 2.0, 0.7)
        assert D < D_MIN
        assert phi == 0.0


def test_just_beyond_d_min_is_not_forced_to_zero():
    D, phi = tracking_error_scalar(0.0, 2 * D_MIN, 0.0, 0.0, 0.0)
    assert D == 2 * D_MIN
    assert phi == pytest.approx(math.pi / 2, abs=1e-12)


def test_all_zero_inputs_are_tolerated():
    assert tracking_error_scalar(0.0, 0.0, 0.0, 0.0, 0.0) == (0.0, 0.0)
    np.testing.assert_array_equal(tracking_error_system()([0.0] * 5), [0, 0])


# --- agreement with the literal eq. 10 --------------------------------------

def test_matches_literal_eq10_on_random_poses():
    xr, yr, x, y, theta = random_scenes(200_000)
    D, phi = tracking_error(xr, yr, x, y, theta)
    D_p, phi_p = tracking_error_paper(xr, yr, x, y, theta)
    # arccos loses digits near +-1: compare where its argument is away from
    # there (and q_z != 0, where eq. 10 is well defined).
    cosine = np.cos(phi)
    ok = (np.abs(cosine) < 1 - 1e-6) & (D > 1e-6)
    assert ok.mean() > 0.99
    np.testing.assert_allclose(D, D_p, rtol=1e-15, atol=0)
    np.testing.assert_allclose(phi[ok], phi_p[ok], rtol=0, atol=1e-9)


@given(coord, coord, coord, coord, angle)
def test_matches_literal_eq10_property(xr, yr, x, y, theta):
    D, phi = tracking_error_scalar(xr, yr, x, y, theta)
    _, phi_p = tracking_error_paper(xr, yr, x, y, theta)
    if D > 1e-6 and abs(math.cos(phi)) < 1 - 1e-6:
        assert abs(phi - phi_p) < 1e-9


@given(coord, coord, coord, coord, angle)
def test_range_and_geometry(xr, yr, x, y, theta):
    D, phi = tracking_error_scalar(xr, yr, x, y, theta)
    assert -math.pi < phi <= math.pi
    # D is sqrt(X_e^2 + Y_e^2), which underflows to 0 below ~1e-154 m where
    # hypot would not: harmless, being far below D_MIN.
    assert D == pytest.approx(math.hypot(xr - x, yr - y), rel=1e-15,
                              abs=1e-150)
    if D > 1e-6:
        # The heading turned by phi_e points at the target.
        heading = theta + phi
        assert xr == pytest.approx(x + D * math.cos(heading), abs=1e-9 * D)
        assert yr == pytest.approx(y + D * math.sin(heading), abs=1e-9 * D)


@given(coord, coord, coord, coord, angle,
       st.floats(-np.pi, np.pi), coord, coord)
@settings(max_examples=200)
def test_invariant_under_rigid_motion(xr, yr, x, y, theta, rot, tx, ty):
    # Rotating and translating the whole scene changes neither the distance
    # nor the angle at which the robot sees the target.
    D, phi = tracking_error_scalar(xr, yr, x, y, theta)
    c, s = math.cos(rot), math.sin(rot)

    def move(px, py):
        return c * px - s * py + tx, s * px + c * py + ty

    D2, phi2 = tracking_error_scalar(*move(xr, yr), *move(x, y), theta + rot)
    assert D2 == pytest.approx(D, abs=1e-12)
    if D > 1e-3:
        diff = math.remainder(phi2 - phi, 2 * math.pi)
        assert abs(diff) < 1e-9


@given(coord, coord, coord, coord, angle)
def test_mirror_flips_sign(xr, yr, x, y, theta):
    # Reflecting the scene in the x axis swaps left and right.
    D, phi = tracking_error_scalar(xr, yr, x, y, theta)
    D2, phi2 = tracking_error_scalar(xr, -yr, x, -y, -theta)
    assert D2 == D
    if D > 1e-6 and abs(abs(phi) - math.pi) > 1e-6:
        assert phi2 == pytest.approx(-phi, abs=1e-9)


# --- scalar and vectorised paths are bit-identical --------------------------

def test_scalar_and_vectorised_are_bit_identical():
    n = 20_000
    xr, yr, x, y, theta = random_scenes(n, seed=3)
    # Add degenerate cases: on target, nearly on target, exactly behind and
    # ahead, the -0.0 case.
    extra = np.array([
        [1.0, 1.0, 1.0, 1.0, 0.3], [1.0 + 1e-10, 1.0, 1.0, 1.0, 0.3],
        [-1.0, 0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0],
        [-1.0, -0.0, 0.0, 0.0, -0.0], [0.0, 0.0, 0.0, 0.0, 0.0],
        [1e-300, 0.0, 0.0, 0.0, 5.0], [3.0, 4.0, 0.0, 0.0, 1e6],
    ]).T
    xr, yr, x, y, theta = (np.concatenate([a, e])
                           for a, e in zip((xr, yr, x, y, theta), extra))
    D, phi = tracking_error(xr, yr, x, y, theta)
    D_s, phi_s = np.array([tracking_error_scalar(*row) for row in
                           zip(xr.tolist(), yr.tolist(), x.tolist(),
                               y.tolist(), theta.tolist())]).T
    assert D.tobytes() == D_s.tobytes()
    assert phi.tobytes() == phi_s.tobytes()


@given(coord, coord, coord, coord, angle)
def test_scalar_and_vectorised_bit_identical_property(xr, yr, x, y, theta):
    D, phi = tracking_error(xr, yr, x, y, theta)
    D_s, phi_s = tracking_error_scalar(xr, yr, x, y, theta)
    assert float(D).hex() == D_s.hex()
    assert float(phi).hex() == phi_s.hex()


def test_broadcasting():
    theta = np.linspace(-3, 3, 4)
    D, phi = tracking_error(1.0, 2.0, 0.0, np.zeros((3, 1)), theta)
    assert D.shape == phi.shape == (3, 4)
    assert np.all(D == math.sqrt(5.0))
    for i in range(3):
        for j in range(4):
            assert phi[i, j] == tracking_error_scalar(1.0, 2.0, 0.0, 0.0,
                                                      theta[j])[1]
    D, phi = tracking_error(1.0, 2.0, 0.0, 0.0, 0.5)
    assert np.ndim(D) == np.ndim(phi) == 0


# --- validation --------------------------------------------------------------

@pytest.mark.parametrize("index", range(5))
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_raises_naming_signal(index, bad):
    args = [1.0, 2.0, 0.0, 0.0, 0.0]
    args[index] = bad
    pattern = rf"{SIGNALS[index]} must be finite"
    with pytest.raises(ValueError, match=pattern):
        tracking_error(*args)
    with pytest.raises(ValueError, match=pattern):
        tracking_error_scalar(*args)
    with pytest.raises(ValueError, match=pattern):
        tracking_error_paper(*args)
    with pytest.raises(ValueError, match=pattern):
        tracking_error_system()(args)


def test_message_names_kind_of_signal():
    with pytest.raises(ValueError,
                       match=r"^pose theta must be finite, got nan"):
        tracking_error_scalar(0.0, 0.0, 0.0, 0.0, math.nan)
    with pytest.raises(ValueError, match=r"reference xr must be finite"):
        tracking_error([0.0, math.inf], 0.0, 0.0, 0.0, 0.0)


def test_system_reports_time_of_bad_input():
    dh = tracking_error_system(name="dh")
    t = np.arange(4) * 0.05
    u = np.zeros((5, 4))
    u[4, 2] = np.nan
    with pytest.raises(ValueError, match=r"dh: at t = 0\.1 s, pose theta"):
        ct.input_output_response(dh, t, u)


# --- the python-control system ----------------------------------------------

def test_system_signals_and_time_base():
    dh = tracking_error_system()
    assert dh.name == "tracking_error"
    assert dh.input_labels == ["xr", "yr", "x", "y", "theta"]
    assert dh.output_labels == ["D", "phi_e"]
    assert dh.nstates == 0
    assert dh.dt is None
    assert dh.params == {}
    assert tracking_error_system(name="e", dt=0.05).dt == 0.05


def test_system_output_equals_scalar_function():
    dh = tracking_error_system()
    for row in zip(*random_scenes(50, seed=5)):
        np.testing.assert_array_equal(dh(list(row)),
                                      tracking_error_scalar(*row))


def _p_controller():
    # A simple static proportional law, local to the test: enough to close
    # the loop and check that the static DH block adopts dt = 0.05.
    def out(t, x, u, params):
        D, phi = u
        return [0.5 * D * math.cos(phi), 2.0 * phi]
    return ct.nlsys(None, out, inputs=["D", "phi_e"], outputs=["v", "omega"],
                    name="p_ctrl", dt=None)


def test_static_block_joins_discrete_loop():
    h = 0.05
    loop = ct.interconnect(
        [tracking_error_system(), _p_controller(), unicycle(dt=h)],
        inputs=["xr", "yr", "dwr", "dwl"], outputs=["x", "y", "theta", "D",
                                                    "phi_e"])
    assert loop.dt == h
    n = 120
    t = np.arange(n) * h
    u = np.zeros((4, n))
    u[0], u[1] = 1.0, 1.0                     # fixed target at (1, 1)
    resp = ct.input_output_response(loop, t, u, X0=[0.0, 0.0, -math.pi])
    D = resp.outputs[3]
    assert D[0] == pytest.approx(math.sqrt(2.0))
    assert D[-1] < 0.1 * D[0]

    # The same loop written by hand with the scalar functions, step by step.
    pose = (0.0, 0.0, -math.pi)
    for k in range(n):
        assert resp.states[:, k].tolist() == list(pose)
        D_k, phi_k = tracking_error_scalar(1.0, 1.0, *pose)
        assert resp.outputs[3, k] == D_k and resp.outputs[4, k] == phi_k
        v, omega = 0.5 * D_k * math.cos(phi_k), 2.0 * phi_k
        v_a, omega_a = apply_wheel_limits(v, omega, 0.0, 0.0)
        pose = unicycle_step_scalar(*pose, float(v_a), float(omega_a), h)
