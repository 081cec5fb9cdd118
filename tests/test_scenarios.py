"""Scenarios against truths that do not come from the package.

Oracles: the paper's formulas (eqs. 23-25) typed out here; for the
B-splines the paper's eqs. 26-30 worked by hand in plain Python below, the
derivatives by differentiating eq. 27's recursion (product rule, not the
textbook derivative formula the package and SciPy use), and
``scipy.interpolate.BSpline`` as a second library oracle; finite differences for the
derivatives of the closed forms, and the paper's table of T, h and initial poses (design note
zfl-method.md Sec. 6.2).
"""
import dataclasses

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from zfl_analysis.scenarios import (SCENARIOS, BSplineReference, Scenario,
                                    scenario)

# Paper Sec. IV-B, typed again rather than imported: the test must not
# share a typo with the code.
PAPER_BSPLINES = {
    "bspline1": dict(
        T=28.0,
        knots=[0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 10],
        x=[0.61, 1.27, 1.91, 1.62, 1.58, 0.67, 1.07, 0.35, 0.36, 1.17, 1.59,
           1.86, 1.97],
        y=[3.17, 3.31, 3.17, 2.46, 2.21, 2.38, 1.12, 1.57, 0.60, 0.78, 0.69,
           0.69, 0.67]),
    "bspline2": dict(
        T=25.0,
        knots=[0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 9],
        x=[1.61, 1.92, 1.76, 0.60, 0.59, 1.76, 1.87, 0.43, 0.59, 1.54, 1.81,
           1.66],
        y=[3.15, 2.80, 2.53, 2.79, 1.88, 2.19, 1.32, 1.61, 0.77, 0.94, 0.97,
           0.92]),
}

# (T, H at h = 0.05, initial position, D0 in m, phi_e0 in deg), Sec. 6.2.
PAPER_TABLE = {
    "line": (7, 141, (5.25, 4.0), 2.266, 22.0),
    "circle": (25, 501, (5.25, 4.0), 0.886, 73.6),
    "lemniscate": (25, 501, (5.25, 4.0), 1.512, 34.2),
    "bspline1": (28, 561, (1.0, 3.0), 0.425, -23.6),
    "bspline2": (25, 501, (1.5, 3.0), 0.186, -126.3),
}

CLOSED_FORMS = {
    "line": lambda t: (0.3 * t + 3.15, 0.3 * t + 3.15),
    "circle": lambda t: (np.cos(0.3 * t) + 4, np.sin(0.3 * t) + 3.15),
    "lemniscate": lambda t: (np.sin(0.3 * t) + 4,
                             np.sin(0.3 * t) * np.cos(0.3 * t) + 3.15),
}


def paper_basis(knots, order, u):
    """Eqs. 27-29 at one parameter value `u`, by hand: the B-spline basis
    of order `order` and its first and second derivatives in u.

    The derivatives come from differentiating eq. 27 with the product rule
    (``dw_{c,k}/du = 1 / (u_{c+k-1} - u_c)``, zero where eq. 29 gives 0).
    Eq. 28's intervals are half-open; at ``u = u_L`` the last non-empty
    interval is taken closed, the left limit the package documents.
    """
    L = len(knots)
    last = max(c for c in range(L - 1) if knots[c] < knots[c + 1])
    B = [1.0 if knots[c] <= u < knots[c + 1]
         or (u == knots[-1] and c == last) else 0.0
         for c in range(L - 1)]                                # eq. 28
    dB, d2B = [0.0] * (L - 1), [0.0] * (L - 1)

    def w(c, k):                                               # eq. 29
        den = knots[c + k - 1] - knots[c]
        return ((u - knots[c]) / den, 1.0 / den) if den != 0 else (0.0, 0.0)

    for k in range(2, order + 1):                              # eq. 27
        nB, ndB, nd2B = [], [], []
        for c in range(L - k):
            w0, w0u = w(c, k)
            w1, w1u = w(c + 1, k)
            nB.append(w0 * B[c] + (1 - w1) * B[c + 1])
            ndB.append(w0u * B[c] + w0 * dB[c]
                       - w1u * B[c + 1] + (1 - w1) * dB[c + 1])
            nd2B.append(2 * w0u * dB[c] + w0 * d2B[c]
                        - 2 * w1u * dB[c + 1] + (1 - w1) * d2B[c + 1])
        B, dB, d2B = nB, ndB, nd2B
    return B, dB, d2B


def paper_path(knots, x, y, T, t):
    """Eqs. 26 and 30 at times `t` (s): position, velocity, acceleration,
    each an array of shape (2, len(t)), in m, m/s, m/s^2."""
    knots = [float(v) for v in knots]
    order = len(knots) - len(x)
    du_dt = (knots[-1] - knots[0]) / T
    out = np.zeros((3, 2, len(t)))
    for j, tj in enumerate(np.atleast_1d(t)):
        u = knots[0] + tj / T * (knots[-1] - knots[0])         # eq. 30
        for d, basis in enumerate(paper_basis(knots, order, u)):
            out[d, 0, j] = sum(b * p for b, p in zip(basis, x))  # eq. 26
            out[d, 1, j] = sum(b * p for b, p in zip(basis, y))
            out[d, :, j] *= du_dt ** d
    return out


def paper_spline(name, t):
    spec = PAPER_BSPLINES[name]
    assert len(spec["knots"]) - len(spec["x"]) == 4        # k = L - NC
    return paper_path(spec["knots"], spec["x"], spec["y"], spec["T"], t)


def central_difference(fun, t, step=1e-5):
    ahead, behind = np.array(fun(t + step)), np.array(fun(t - step))
    return (ahead - behind) / (2 * step)


# -- the paper's table -----------------------------------------------------

@pytest.mark.parametrize("name", SCENARIOS)
def test_paper_T_h_H_and_initial_pose(name):
    T, H, start, _, _ = PAPER_TABLE[name]
    sc = scenario(name)
    assert (sc.name, sc.T, sc.h, sc.H) == (name, T, 0.05, H)
    assert sc.initial_pose == (*start, -np.pi)
    assert sc.real_robot is False


@pytest.mark.parametrize("name", SCENARIOS)
def test_timepts_are_exact_multiples_of_h(name):
    sc = scenario(name)
    H = PAPER_TABLE[name][1]
    np.testing.assert_array_equal(sc.timepts, np.arange(H) * 0.05)
    assert sc.timepts[-1] == pytest.approx(sc.T, abs=1e-12)


@pytest.mark.parametrize("name", SCENARIOS)
def test_initial_distance_and_heading_error(name):
    _, _, _, D0, phi0_deg = PAPER_TABLE[name]
    sc = scenario(name)
    x, y, theta = sc.initial_pose
    xr, yr = sc.reference(0.0)
    assert np.hypot(xr - x, yr - y) == pytest.approx(D0, abs=5e-4)
    los = np.arctan2(yr - y, xr - x)
    phi = np.degrees(np.arctan2(np.sin(los - theta), np.cos(los - theta)))
    assert phi == pytest.approx(phi0_deg, abs=0.05)


@pytest.mark.parametrize("name", SCENARIOS)
def test_real_robot_configuration(name):
    T, _, start, _, _ = PAPER_TABLE[name]
    sc = scenario(name, real_robot=True)
    assert sc.h == 1.0 and sc.H == T + 1 and sc.real_robot is True
    assert sc.initial_pose == (*start, 0.0)
    np.testing.assert_array_equal(sc.timepts, np.arange(T + 1.0))
    # Same reference as in simulation.
    np.testing.assert_allclose(np.vstack(sc.reference(sc.timepts)),
                               np.vstack(scenario(name).reference(sc.timepts)),
                               atol=1e-15)


@pytest.mark.parametrize("name, mean, peak", [
    ("line", 0.424, 0.424), ("circle", 0.300, 0.300),
    ("lemniscate", 0.292, 0.424), ("bspline1", 0.213, 0.721),
    ("bspline2", 0.247, 0.503)])
def test_reference_speed_figures(name, mean, peak):
    # Sec. 6.2 quotes these from a prototype to about 3 digits; the peaks
    # of the B-splines depend on how densely it sampled, hence 5e-3.
    sc = scenario(name)
    speed = np.hypot(*np.diff(sc.reference_inputs(), axis=1)) / sc.h
    assert speed.mean() == pytest.approx(mean, abs=1.5e-3)
    assert sc.reference_speed(sc.timepts).max() == pytest.approx(peak,
                                                                 abs=5e-3)


# -- analytic references ------------------------------------------------------

@pytest.mark.parametrize("name", ["line", "circle", "lemniscate"])
def test_analytic_reference_matches_paper_formula(name):
    sc = scenario(name)
    t = np.linspace(-3.0, 40.0, 977)
    np.testing.assert_allclose(np.vstack(sc.reference(t)),
                               np.vstack(CLOSED_FORMS[name](t)), atol=1e-14)


@pytest.mark.parametrize("name", ["line", "circle", "lemniscate"])
def test_analytic_derivatives_match_finite_differences(name):
    sc = scenario(name)
    t = np.linspace(0.0, sc.T, 97)
    np.testing.assert_allclose(np.vstack(sc.reference_velocity(t)),
                               central_difference(CLOSED_FORMS[name], t),
                               atol=1e-8)
    np.testing.assert_allclose(
        np.vstack(sc.reference_acceleration(t)),
        central_difference(lambda s: np.vstack(sc.reference_velocity(s)), t),
        atol=1e-8)


def test_closed_form_derivatives_of_circle_and_lemniscate():
    t = np.linspace(0, 25, 51)
    circle, lem = scenario("circle"), scenario("lemniscate")
    np.testing.assert_allclose(
        np.vstack(circle.reference_acceleration(t)),
        -0.09 * np.vstack([np.cos(0.3 * t), np.sin(0.3 * t)]), atol=1e-15)
    np.testing.assert_allclose(
        np.vstack(lem.reference_velocity(t)),
        0.3 * np.vstack([np.cos(0.3 * t), np.cos(0.6 * t)]), atol=1e-15)
    # Line: constant velocity, no acceleration.
    line = scenario("line")
    np.testing.assert_array_equal(np.vstack(line.reference_velocity(t)), 0.3)
    np.testing.assert_array_equal(np.vstack(line.reference_acceleration(t)),
                                  0.0)


def test_heading_speed_and_turn_rate_of_analytic_references():
    t = np.linspace(0, 25, 101)
    circle = scenario("circle")
    np.testing.assert_allclose(circle.reference_speed(t), 0.3, atol=1e-15)
    np.testing.assert_allclose(circle.reference_turn_rate(t), 0.3,
                               atol=1e-14)
    expected = np.angle(np.exp(1j * (0.3 * t + np.pi / 2)))
    np.testing.assert_allclose(np.exp(1j * circle.reference_heading(t)),
                               np.exp(1j * expected), atol=1e-12)
    line = scenario("line")
    np.testing.assert_allclose(line.reference_heading(t), np.pi / 4)
    np.testing.assert_allclose(line.reference_speed(t), 0.3 * np.sqrt(2))
    np.testing.assert_array_equal(line.reference_turn_rate(t), 0.0)


@pytest.mark.parametrize("name", SCENARIOS)
def test_turn_rate_is_derivative_of_heading(name):
    sc = scenario(name)
    t = np.linspace(0.05, sc.T - 0.05, 301)
    step = 1e-6
    dheading = np.angle(np.exp(1j * (sc.reference_heading(t + step)
                                     - sc.reference_heading(t - step))))
    np.testing.assert_allclose(sc.reference_turn_rate(t),
                               dheading / (2 * step), atol=1e-5)


def test_heading_range_is_half_open():
    # Heading due west must be +pi, never -pi.
    west = Scenario("west", 1.0, 0.5, (0, 0, 0), scenario("circle").path)
    assert west.reference_heading(np.pi / 2 / 0.3) == pytest.approx(np.pi)
    heading = scenario("lemniscate").reference_heading(np.linspace(0, 25, 999))
    assert np.all((heading > -np.pi) & (heading <= np.pi))


# -- B-splines (eqs. 26-30) ------------------------------------------------

@pytest.mark.parametrize("name", ["bspline1", "bspline2"])
def test_bspline_is_eqs_26_30_on_the_time_grid(name):
    sc = scenario(name)
    t = sc.timepts
    pos, vel, acc = paper_spline(name, t)
    np.testing.assert_allclose(np.vstack(sc.reference(t)), pos,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.vstack(sc.reference_velocity(t)), vel,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.vstack(sc.reference_acceleration(t)), acc,
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["bspline1", "bspline2"])
def test_bspline_end_is_left_limit(name):
    sc = scenario(name)
    spec = PAPER_BSPLINES[name]
    T = spec["T"]
    xr, yr = sc.reference(T)
    assert (xr, yr) == pytest.approx((spec["x"][-1], spec["y"][-1]),
                                     abs=1e-12)
    # First derivative at the end is the left limit, not zero: for clamped
    # knots (k-1)(P_NC - P_NC-1)/(u_L - u_{L-k+1}) du/dt, worked by hand.
    k, u = 4, spec["knots"]
    hand = [(k - 1) * (p[-1] - p[-2]) / (u[-1] - u[-k - 1]) * u[-1] / T
            for p in (spec["x"], spec["y"])]
    vel = np.array(sc.reference_velocity(T))
    np.testing.assert_allclose(vel, hand, rtol=0, atol=1e-12)
    np.testing.assert_allclose(vel, paper_spline(name, [T])[1][:, 0],
                               rtol=0, atol=1e-12)
    assert np.hypot(*vel) > 0.01
    # And at the start, the first control point.
    assert sc.reference(0.0) == pytest.approx((spec["x"][0], spec["y"][0]),
                                              abs=1e-12)


@pytest.mark.parametrize("name", ["bspline1", "bspline2"])
def test_bspline_at_interior_knots_is_eqs_26_30(name):
    sc = scenario(name)
    spec = PAPER_BSPLINES[name]
    u_end = spec["knots"][-1]
    t = np.arange(0, u_end + 1) / u_end * spec["T"]
    np.testing.assert_allclose(np.vstack(sc.reference(t)),
                               paper_spline(name, t)[0], atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(name=st.sampled_from(["bspline1", "bspline2"]),
       fraction=st.floats(0.0, 1.0))
def test_bspline_is_eqs_26_30_anywhere(name, fraction):
    sc = scenario(name)
    t = fraction * PAPER_BSPLINES[name]["T"]
    pos, vel, acc = paper_spline(name, [t])
    np.testing.assert_allclose(sc.reference(t), pos[:, 0], atol=1e-12)
    np.testing.assert_allclose(sc.reference_velocity(t), vel[:, 0],
                               atol=1e-12)
    np.testing.assert_allclose(sc.reference_acceleration(t), acc[:, 0],
                               atol=1e-12)


@pytest.mark.parametrize("name", ["bspline1", "bspline2"])
def test_bspline_is_scipy_to_1e_12(name):
    # scipy.interpolate.BSpline (degree k - 1) and its derivative splines
    # give the package's references to 1e-12 (docs/method.md §8: the last
    # bits differ, which is why the package keeps its own recursion).
    spec = PAPER_BSPLINES[name]
    knots = np.array(spec["knots"], dtype=float)
    spline = BSpline(knots, np.column_stack([spec["x"], spec["y"]]), 3)
    sc = scenario(name)
    t = sc.timepts
    u, du_dt = t / spec["T"] * knots[-1], knots[-1] / spec["T"]
    for d, method in enumerate(("reference", "reference_velocity",
                                "reference_acceleration")):
        np.testing.assert_allclose(
            np.vstack(getattr(sc, method)(t)),
            spline.derivative(d)(u).T * du_dt ** d if d else spline(u).T,
            rtol=0, atol=1e-12)


def test_hand_basis_is_a_partition_of_unity():
    # The oracle itself, against a truth of B-splines: on clamped knots the
    # basis sums to 1 (and its derivatives to 0) everywhere in [u_1, u_L].
    knots = PAPER_BSPLINES["bspline1"]["knots"]
    for u in np.linspace(0, 10, 41):
        B, dB, d2B = paper_basis([float(v) for v in knots], 4, u)
        assert sum(B) == pytest.approx(1, abs=1e-14)
        assert min(B) >= 0
        assert sum(dB) == pytest.approx(0, abs=1e-12)
        assert sum(d2B) == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("name", ["bspline1", "bspline2"])
def test_bspline_is_held_outside_the_run(name):
    spec = PAPER_BSPLINES[name]
    sc = scenario(name)
    T = spec["T"]
    assert sc.reference(T + 3.0) == pytest.approx(
        (spec["x"][-1], spec["y"][-1]), abs=1e-12)
    assert sc.reference(-2.0) == pytest.approx((spec["x"][0], spec["y"][0]),
                                               abs=1e-12)
    for t in (-2.0, T + 3.0):
        assert sc.reference_velocity(t) == (0.0, 0.0)
        assert sc.reference_acceleration(t) == (0.0, 0.0)
        assert sc.reference_turn_rate(t) == 0.0
    # The held reference keeps its final heading.
    assert sc.reference_heading(T + 3.0) == pytest.approx(
        sc.reference_heading(T))


def test_bspline_last_sample_moves_despite_rounding():
    sc = scenario("bspline2", T=0.3, h=0.1)
    assert sc.timepts[-1] > 0.3            # 3 * 0.1 rounds up
    spec = PAPER_BSPLINES["bspline2"]
    end = paper_path(spec["knots"], spec["x"], spec["y"], 0.3, [0.3])[1]
    np.testing.assert_allclose(sc.reference_velocity(sc.timepts[-1]),
                               end[:, 0], rtol=1e-9)


def test_bspline_T_override_follows_eq_30():
    # Same path traversed twice as fast.
    fast = scenario("bspline1", T=14)
    slow = scenario("bspline1")
    t = np.linspace(0, 14, 57)
    np.testing.assert_allclose(np.vstack(fast.reference(t)),
                               np.vstack(slow.reference(2 * t)), atol=1e-14)
    np.testing.assert_allclose(np.vstack(fast.reference_velocity(t)),
                               2 * np.vstack(slow.reference_velocity(2 * t)),
                               atol=1e-13)


def test_bspline_reference_of_lower_order_is_eqs_26_30():
    # A custom quadratic spline, non-uniform knots.
    knots = [0, 0, 0, 0.5, 2, 3, 3, 3]
    points = ([0, 1, 3, 2, 5], [1, -1, 0, 2, 2])
    path = BSplineReference(knots, points, duration=6.0)
    t = np.linspace(0, 6, 61)
    pos, vel, acc = paper_path(knots, *points, 6.0, t)
    np.testing.assert_allclose(np.vstack(path.position(t)), pos, atol=1e-12)
    np.testing.assert_allclose(np.vstack(path.velocity(t)), vel, atol=1e-12)
    np.testing.assert_allclose(np.vstack(path.acceleration(t)), acc,
                               atol=1e-12)
    # a linear spline's second derivative is zero (no derivative spline)
    line = BSplineReference([0, 0, 1, 2, 2], ([0, 1, 3], [0, 0, 1]), 2.0)
    np.testing.assert_array_equal(np.vstack(line.acceleration(t / 3)), 0.0)
    pos, vel, _ = paper_path([0, 0, 1, 2, 2], [0, 1, 3], [0, 0, 1], 2.0,
                             t / 3)
    np.testing.assert_allclose(np.vstack(line.position(t / 3)), pos,
                               atol=1e-12)
    np.testing.assert_allclose(np.vstack(line.velocity(t / 3)), vel,
                               atol=1e-12)


# -- interface ---------------------------------------------------------------

@pytest.mark.parametrize("alias, name", [
    ("b-spline 1", "bspline1"), ("bspline_1", "bspline1"),
    ("B-Spline 2", "bspline2"), ("BSPLINE2", "bspline2"),
    ("Circle", "circle"), (" line ", "line"), ("LEMNISCATE", "lemniscate")])
def test_name_aliases(alias, name):
    assert scenario(alias) == scenario(name)


def test_unknown_name_lists_valid_names():
    with pytest.raises(ValueError, match="unknown scenario") as info:
        scenario("spiral")
    for name in SCENARIOS:
        assert repr(name) in str(info.value)


def test_non_string_name():
    with pytest.raises(TypeError, match="string"):
        scenario(3)


def test_reference_inputs_shape_and_content():
    sc = scenario("lemniscate")
    inputs = sc.reference_inputs()
    assert inputs.shape == (2, 501)
    np.testing.assert_allclose(inputs, np.vstack(
        CLOSED_FORMS["lemniscate"](np.arange(501) * 0.05)), atol=1e-14)


def test_scalar_in_scalar_out_and_array_shape_kept():
    sc = scenario("circle")
    xr, yr = sc.reference(1.0)
    assert np.ndim(xr) == 0 and np.ndim(yr) == 0
    assert np.ndim(sc.reference_heading(1.0)) == 0
    grid = np.zeros((3, 4))
    assert sc.reference_velocity(grid)[0].shape == (3, 4)
    assert scenario("bspline2").reference(grid)[1].shape == (3, 4)


def test_python_control_discrete_simulation_accepts_timepts():
    sc = scenario("line", real_robot=True)
    # Discrete integrator of the reference x coordinate.
    acc = control.nlsys(lambda t, x, u, params: x + u[:1],
                        lambda t, x, u, params: x, inputs=("xr", "yr"),
                        outputs=1, states=1, dt=sc.h)
    resp = control.input_output_response(acc, sc.timepts,
                                         sc.reference_inputs())
    assert resp.time.shape == (sc.H,)
    xr = sc.reference_inputs()[0]
    np.testing.assert_allclose(np.ravel(resp.outputs)[-1], xr[:-1].sum())


def test_scenario_is_frozen():
    sc = scenario("circle")
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.T = 3.0


@pytest.mark.parametrize("bad", [np.nan, np.inf, [0.0, np.nan]])
def test_non_finite_time_is_rejected(bad):
    with pytest.raises(ValueError, match="finite"):
        scenario("circle").reference(bad)


def test_bad_T_or_h():
    with pytest.raises(ValueError, match="whole number"):
        scenario("circle", T=1.0, h=0.3)
    with pytest.raises(ValueError, match="T > 0"):
        scenario("line", T=-1.0)
    with pytest.raises(ValueError, match="T > 0"):
        scenario("line", h=0.0)
    with pytest.raises(ValueError, match="finite"):
        scenario("circle", T=np.nan)


def test_bad_initial_pose():
    path = scenario("circle").path
    with pytest.raises(ValueError, match="initial_pose"):
        Scenario("c", 1.0, 0.5, (0.0, 0.0), path)
    with pytest.raises(ValueError, match="initial_pose"):
        Scenario("c", 1.0, 0.5, (0.0, np.nan, 0.0), path)


def test_bad_bspline_definition():
    with pytest.raises(ValueError, match="non-decreasing"):
        BSplineReference([0, 1, 0.5, 2], ([0, 1], [0, 1]), duration=1.0)
    with pytest.raises(ValueError, match="control points"):
        BSplineReference([0, 1], ([0, 1, 2], [0, 1, 2]), duration=1.0)
    with pytest.raises(ValueError, match="duration"):
        BSplineReference([0, 0, 1, 1], ([0, 1], [0, 1]), duration=0.0)
