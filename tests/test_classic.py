"""Classic trackers (Kanayama et al. 1990, pure pursuit) against truths
independent of the code: the laws worked by hand on chosen poses, circle
geometry for the pursuit curvature, convergence and Kanayama's Lyapunov
function in closed loop, the two simulators, bounds and errors."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import zfl_analysis as zfl
from zfl_analysis.scenarios import LineReference, Scenario
from zfl_analysis.systems.controllers import needs_scenario
from zfl_analysis.systems.controllers.classic import (KANAYAMA_GAINS,
                                                      LOOKAHEAD_TIME,
                                                      kanayama, purepursuit)

CLASSIC = ("kanayama", "purepursuit")
SQ3 = math.sqrt(3.0)

# The paper's circle (eq. 24): centre (4, 3.15), radius 1, rate 0.3 rad/s,
# counter-clockwise. At t = 0 the reference is at (5, 3.15), heading north
# (pi/2), speed 0.3 m/s, turn rate 0.3 rad/s.
CIRCLE_T0 = (5.0, 3.15)


def _command(ctrl, t, xr, yr, x, y, theta):
    """The system's own output (not the law method): what the loop sees."""
    v, omega = ctrl.output(t, [], [xr, yr, x, y, theta])
    return float(v), float(omega)


# --- Kanayama's law by hand -----------------------------------------------

@pytest.fixture(scope="module")
def kan():
    # round gains so that the expected values are worked by hand below
    return kanayama(scenario="circle", K_x=1.0, K_y=4.0, K_theta=2.0)


@pytest.mark.parametrize("pose, expected", [
    # robot at (4.95, 3.05) heading north (= reference heading): p_r - p =
    # (0.05, 0.1), so e_x = 0.1 (ahead), e_y = -0.05 (right), e_theta = 0:
    # v = 0.3 + 1*0.1 = 0.4; omega = 0.3 + 0.3*(4*(-0.05)) = 0.24
    ((4.95, 3.05, math.pi / 2), (0.4, 0.24)),
    # on the reference, heading pi/3 (e_theta = pi/6):
    # v = 0.3 cos(pi/6) = 0.15 sqrt(3); omega = 0.3 + 0.3*2*sin(pi/6) = 0.6
    ((5.0, 3.15, math.pi / 3), (0.15 * SQ3, 0.6)),
    # heading east, reference 0.1 to the left (e = (0, 0.1), e_theta = pi/2):
    # v = 0.3 cos(pi/2) = 0; omega = 0.3 + 0.3*(4*0.1 + 2*1) = 1.02
    ((5.0, 3.05, 0.0), (0.0, 1.02)),
    # heading south (e_theta = pi), reference 0.2 behind (e = (-0.2, 0)):
    # v = -0.3 - 0.2 < 0 -> 0 (bound); omega = 0.3 + 0.3*2*sin(pi) = 0.3
    ((5.0, 2.95, -math.pi / 2), (0.0, 0.3)),
    # heading north, reference 10 m to the left: e_y = 10, omega =
    # 0.3 + 0.3*40 = 12.3 -> 6 (bound); e_x = 0, v = 0.3
    ((15.0, 3.15, math.pi / 2), (0.3, 6.0)),
])
def test_kanayama_law_by_hand(kan, pose, expected):
    v, omega = _command(kan, 0.0, *CIRCLE_T0, *pose)
    assert v == pytest.approx(expected[0], abs=1e-12)
    assert omega == pytest.approx(expected[1], abs=1e-12)


def test_kanayama_uses_the_reference_at_the_controller_time(kan):
    # a quarter of the circle later (w t = pi/2) the reference is at
    # (4, 4.15) heading west (pi). Robot on it, heading west: feed-forward
    # only, v = v_r = 0.3, omega = omega_r = 0.3. Heading north instead
    # (e_theta = pi/2): v = 0, omega = 0.3 + 0.3*2 = 0.9.
    t = (math.pi / 2) / 0.3
    assert _command(kan, t, 4.0, 4.15, 4.0, 4.15, math.pi) == pytest.approx(
        (0.3, 0.3), abs=1e-12)
    assert _command(kan, t, 4.0, 4.15, 4.0, 4.15, math.pi / 2) == \
        pytest.approx((0.0, 0.9), abs=1e-12)


def test_kanayama_line_reference_and_headings_mod_2pi():
    # line (eq. 23): heading pi/4, speed 0.3 sqrt 2, turn rate 0; robot on
    # the reference at t = 2 s, heading pi/4 + 2 pi k: v = 0.3 sqrt 2, omega 0
    ctrl = kanayama(scenario="line")
    xr, yr = 3.15 + 0.6, 3.15 + 0.6
    for k in (-3, 0, 5):
        v, omega = _command(ctrl, 2.0, xr, yr, xr, yr, math.pi / 4 + 2 * k * math.pi)
        assert v == pytest.approx(0.3 * math.sqrt(2), abs=1e-12)
        assert omega == pytest.approx(0.0, abs=1e-12)


def test_kanayama_reverse_and_rpm_bounds():
    ctrl = kanayama(scenario="circle", K_x=1.0, K_y=4.0, K_theta=2.0,
                    v_min=-0.5, omega_max="rpm")
    # heading south, reference 0.2 behind: unclipped v = -0.5, allowed now
    v, omega = _command(ctrl, 0.0, *CIRCLE_T0, 5.0, 2.95, -math.pi / 2)
    assert v == pytest.approx(-0.5, abs=1e-12)
    # reference 10 m to the left: omega at the 6 rpm bound
    _, omega = _command(ctrl, 0.0, *CIRCLE_T0, 15.0, 3.15, math.pi / 2)
    assert omega == pytest.approx(6 * 2 * math.pi / 60, abs=1e-15)


def test_kanayama_default_gains_are_critically_damped():
    # docs/method.md: K_theta = 2 sqrt(K_y) (zeta = 1 in the linearisation)
    g = KANAYAMA_GAINS
    assert g["K_theta"] == pytest.approx(2 * math.sqrt(g["K_y"]))
    ctrl = zfl.controller("kanayama", scenario="circle")
    assert (ctrl.K_x, ctrl.K_y, ctrl.K_theta) == (g["K_x"], g["K_y"],
                                                  g["K_theta"])


# --- pure pursuit geometry by hand ----------------------------------------

def _still(T=10.0):
    """A reference at rest at the origin: the look-ahead point is (xr, yr)."""
    return Scenario("still", T, 0.05, (0.0, 0.0, 0.0),
                    LineReference((0.0, 0.0), (0.0, 0.0)))


@pytest.mark.parametrize("goal, kappa, arc", [
    # circle tangent to the x axis at the origin through (1, 1): centre
    # (0, R), R^2 = 1 + (1 - R)^2 -> R = 1; a quarter turn, arc pi/2
    ((1.0, 1.0), 1.0, math.pi / 2),
    # through (0, 1): centre (0, 1/2), a half turn, arc pi/2
    ((0.0, 1.0), 2.0, math.pi / 2),
    # mirror image: to the right
    ((1.0, -1.0), -1.0, math.pi / 2),
    # straight ahead 2 m
    ((2.0, 0.0), 0.0, 2.0),
    # through (sqrt 3, 1): R^2 = 3 + (1 - R)^2 -> R = 2; angle pi/3, arc 2pi/3
    ((SQ3, 1.0), 0.5, 2 * math.pi / 3),
])
def test_pursuit_curvature_and_arc_from_geometry(goal, kappa, arc):
    tau = 10.0                       # slow: no bound is active
    ctrl = purepursuit(scenario=_still(), lookahead_time=tau)
    L_d, alpha, k, s = ctrl.geometry(3.0, *goal, 0.0, 0.0, 0.0)
    assert L_d == pytest.approx(math.hypot(*goal), abs=1e-15)
    assert k == pytest.approx(kappa, abs=1e-12)
    assert s == pytest.approx(arc, abs=1e-12)
    v, omega = _command(ctrl, 3.0, *goal, 0.0, 0.0, 0.0)
    assert v == pytest.approx(arc / tau, abs=1e-12)
    assert omega == pytest.approx(kappa * arc / tau, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(gx=st.floats(-20, 20), gy=st.floats(-20, 20),
       x=st.floats(-20, 20), y=st.floats(-20, 20),
       theta=st.floats(-10, 10))
def test_pursuit_arc_is_tangent_and_passes_through_the_goal(gx, gy, x, y,
                                                            theta):
    # Goal in front (|alpha| < pi/2): the circle of curvature kappa tangent
    # to the heading at the robot passes through the goal.
    ctrl = purepursuit(scenario=_still())
    c, s = math.cos(theta), math.sin(theta)
    ahead = c * (gx - x) + s * (gy - y)
    if ahead < 1e-3 or math.hypot(gx - x, gy - y) < 1e-2:
        return
    _, _, kappa, _ = ctrl.geometry(0.0, gx, gy, x, y, theta)
    if abs(kappa) < 1e-9:
        lateral = c * (gy - y) - s * (gx - x)
        assert abs(lateral) < 1e-6
        return
    R = 1.0 / kappa
    cx, cy = x - R * s, y + R * c           # centre on the left normal
    assert math.hypot(gx - cx, gy - cy) == pytest.approx(abs(R), rel=1e-9)


def test_pursuit_goal_behind_turns_tightly():
    ctrl = purepursuit(scenario=_still(), lookahead_time=10.0)
    # goal 1 m exactly behind: alpha = pi, kappa = +2/L (turn left), s = L pi/2
    L_d, alpha, kappa, s = ctrl.geometry(0.0, -1.0, 0.0, 0.0, 0.0, 0.0)
    assert (alpha, kappa, s) == pytest.approx((math.pi, 2.0, math.pi / 2))
    # behind to the right: alpha = -3 pi/4, kappa = -2/sqrt 2
    _, alpha, kappa, _ = ctrl.geometry(0.0, -1.0, -1.0, 0.0, 0.0, 0.0)
    assert alpha == pytest.approx(-3 * math.pi / 4)
    assert kappa == pytest.approx(-math.sqrt(2))


def test_pursuit_lowers_speed_not_curvature_at_the_yaw_bound():
    ctrl = purepursuit(scenario=_still(), lookahead_time=0.1)
    # goal (0.1, 0.1): kappa = 2 sin(pi/4)/(0.1 sqrt 2) = 10 1/m; s/tau =
    # (0.1 pi/2)/0.1 = 1.57 -> v_max 0.5 -> omega 5 (< 6, speed bound only)
    assert _command(ctrl, 0.0, 0.1, 0.1, 0, 0, 0) == pytest.approx((0.5, 5.0))
    # goal (0.05, 0.05): kappa = 20, v = omega_max/kappa = 0.3, omega = 6
    assert _command(ctrl, 0.0, 0.05, 0.05, 0, 0, 0) == pytest.approx((0.3, 6.0))
    # on the goal: stop
    assert _command(ctrl, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0) == (0.0, 0.0)


@pytest.mark.parametrize("tau", [0.25, LOOKAHEAD_TIME, 2.0])
def test_pursuit_on_the_reference_commands_the_reference_motion(tau):
    # On the circle, tangent to it: the pursuit arc to p_r(t + tau) is the
    # reference arc itself, so v = 0.3 m/s and omega = 0.3 rad/s exactly.
    ctrl = purepursuit(scenario="circle", lookahead_time=tau)
    t = 4.0
    xr, yr = 4 + math.cos(0.3 * t), 3.15 + math.sin(0.3 * t)
    v, omega = _command(ctrl, t, xr, yr, xr, yr, 0.3 * t + math.pi / 2)
    assert (v, omega) == pytest.approx((0.3, 0.3), abs=1e-12)
    # On the line, with its heading: straight at the reference speed.
    ctrl = purepursuit(scenario="line", lookahead_time=tau)
    v, omega = _command(ctrl, t, 4.35, 4.35, 4.35, 4.35, math.pi / 4)
    assert (v, omega) == pytest.approx((0.3 * math.sqrt(2), 0.0), abs=1e-12)
    # lagging 0.1 m behind along the line: catch-up 0.1/tau on top
    v, omega = _command(ctrl, t, 4.35, 4.35, 4.35 - 0.1 / math.sqrt(2),
                        4.35 - 0.1 / math.sqrt(2), math.pi / 4)
    assert v == pytest.approx(min(0.3 * math.sqrt(2) + 0.1 / tau, 0.5))


# --- closed loop ----------------------------------------------------------

def _window_maxima(D, n):
    return np.array([D[i:i + n].max() for i in range(0, D.size - n + 1, n)])


@pytest.mark.parametrize("name", CLASSIC)
@pytest.mark.parametrize("scenario, window", [("circle", 2.0), ("line", 1.0)])
def test_converges_noise_free(name, scenario, window):
    res = zfl.run(name, scenario)
    D, t = res.signal("D"), res.response.time
    tail = t >= t[-1] - (5.0 if scenario == "circle" else 1.0)
    assert D[tail].max() < 2e-3 * D[0]
    # roughly monotone envelope: maxima over successive windows shrink
    env = _window_maxima(D, int(round(window / res.scenario.h)))
    assert np.all(np.diff(env) <= 1e-9 + 0.05 * env[:-1])


@pytest.mark.parametrize("scenario", ["circle", "line"])
def test_kanayama_lyapunov_function_never_increases(scenario):
    # V = (e_x^2 + e_y^2)/2 + (1 - cos e_theta)/K_y (Kanayama 1990, eq. 25)
    # from the recorded poses and the analytic reference, computed here.
    res = zfl.run("kanayama", scenario)
    out = dict(zip(res.response.output_labels, res.response.outputs))
    t = res.response.time
    if scenario == "circle":
        theta_r = 0.3 * t + math.pi / 2
    else:
        theta_r = np.full_like(t, math.pi / 4)
    dx, dy, th = out["xr_out"] - out["x"], out["yr_out"] - out["y"], out["theta"]
    e_x = np.cos(th) * dx + np.sin(th) * dy
    e_y = -np.sin(th) * dx + np.cos(th) * dy
    V = 0.5 * (e_x ** 2 + e_y ** 2) + (1 - np.cos(theta_r - th)) / KANAYAMA_GAINS["K_y"]
    assert np.all(np.diff(V) <= 1e-12)
    assert V[-1] < 1e-6 * V[0]


@pytest.mark.parametrize("scenario", zfl.SCENARIOS)
@pytest.mark.parametrize("name", CLASSIC)
def test_fused_equals_interconnect_and_bounds(name, scenario):
    a = zfl.run(name, scenario, noise="high", seed=4, method="fused")
    b = zfl.run(name, scenario, noise="high", seed=4, method="interconnect")
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.response.states, b.response.states,
                               rtol=0, atol=1e-12)
    v, omega = a.signal("v"), a.signal("omega")
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(omega))
    assert v.min() >= 0.0 and v.max() <= 0.5
    assert np.abs(omega).max() <= 6.0


def test_registry_and_factory_time_base():
    ctrls = zfl.available_controllers()
    for name in CLASSIC:
        assert name in ctrls and needs_scenario(name)
        sc = zfl.scenario("circle", real_robot=True)
        ctrl = zfl.controller(name, scenario=sc, dt=sc.h)
        assert ctrl.dt == 1.0
        assert ctrl.input_labels == ["xr", "yr", "x", "y", "theta"]
        assert ctrl.output_labels == ["v", "omega"]
        assert ctrl.nstates == 0
        assert zfl.controller(name, scenario="circle").dt is None


def test_run_records_options():
    res = zfl.run("purepursuit", "circle", lookahead_time=0.75, omega_max="rpm")
    assert res.info["lookahead_time"] == 0.75
    assert np.abs(res.signal("omega")).max() <= 6 * 2 * math.pi / 60 + 1e-15


# --- any finite input: finite, in bounds ----------------------------------

_BUILT = {(name, sc): zfl.controller(name, scenario=sc)
          for name in CLASSIC for sc in ("circle", "bspline2", "lemniscate")}
_REVERSE = kanayama(scenario="bspline1", v_min=-0.5, omega_max="rpm")
finite = st.floats(allow_nan=False, allow_infinity=False)


# the loop's range of a position or a heading (zfl_analysis._checks)
LIMIT = 2.0 ** 23
in_range = st.floats(-LIMIT, LIMIT, exclude_min=True, exclude_max=True)


@settings(max_examples=300, deadline=None)
@given(which=st.sampled_from(sorted(_BUILT) + [("reverse", "bspline1")]),
       frac=st.floats(0.0, 1.0),
       u=st.tuples(in_range, in_range, in_range, in_range, in_range))
def test_any_input_in_range_gives_bounded_finite_command(which, frac, u):
    ctrl = _REVERSE if which[0] == "reverse" else _BUILT[which]
    t = frac * ctrl.scenario.T
    v, omega = ctrl.output(t, [], list(u))
    assert math.isfinite(v) and math.isfinite(omega)
    assert ctrl.v_min <= v <= ctrl.v_max
    assert abs(omega) <= ctrl.omega_max


@settings(max_examples=100, deadline=None)
@given(which=st.sampled_from(sorted(_BUILT)), index=st.integers(0, 4),
       big=st.floats(LIMIT, 1.7976931348623157e308), sign=st.sampled_from([-1, 1]))
def test_finite_input_out_of_range_is_named(which, index, big, sign):
    ctrl = _BUILT[which]
    u = [5.0, 3.15, 5.25, 4.0, 1.0]
    u[index] = sign * big
    label = ["reference xr", "reference yr", "pose x", "pose y",
             "pose theta"][index]
    with pytest.raises(ValueError, match=f"{which[0]}: at t = 1.0 s, {label} "
                                         r"= .* is out of range"):
        ctrl.output(1.0, [], u)


# --- bad input ------------------------------------------------------------

@pytest.mark.parametrize("name", CLASSIC)
@pytest.mark.parametrize("index, label", [(0, "reference xr"), (3, "pose y"),
                                          (4, "pose theta")])
def test_nonfinite_signal_is_named(name, index, label):
    ctrl = zfl.controller(name, scenario="circle")
    u = [5.0, 3.15, 5.25, 4.0, 1.0]
    u[index] = math.nan
    with pytest.raises(ValueError, match=f"{name}: at t = 2.0 s, {label} must"
                                         " be finite"):
        ctrl.output(2.0, [], u)
    u[index] = math.inf
    with pytest.raises(ValueError, match=label):
        ctrl.output(2.0, [], u)


@pytest.mark.parametrize("name", CLASSIC)
def test_nonfinite_time_is_an_error(name):
    ctrl = zfl.controller(name, scenario="circle")
    with pytest.raises(ValueError, match="time t must be finite"):
        ctrl.output(math.nan, [], [5.0, 3.15, 5.25, 4.0, 1.0])


@pytest.mark.parametrize("name, options, error, match", [
    ("kanayama", {}, TypeError, "needs the reference trajectory"),
    ("purepursuit", {}, TypeError, "pass scenario="),
    ("kanayama", dict(scenario=3.0), TypeError, "lacks"),
    ("kanayama", dict(scenario="square"), ValueError, "scenario"),
    ("kanayama", dict(scenario="circle", K_x=-1), ValueError, "K_x"),
    ("kanayama", dict(scenario="circle", K_y=math.nan), ValueError, "K_y"),
    ("kanayama", dict(scenario="circle", K_theta="big"), TypeError, "K_theta"),
    ("kanayama", dict(scenario="circle", v_min=0.1), ValueError, "v_min"),
    ("kanayama", dict(scenario="circle", v_min=-1.0), ValueError, "v_min"),
    ("kanayama", dict(scenario="circle", v_max=0), ValueError, "v_max"),
    ("kanayama", dict(scenario="circle", omega_max="deg"), ValueError,
     "omega_max must be .* one of 'rad_s', 'rpm', got 'deg'"),
    ("purepursuit", dict(scenario="circle", lookahead_time=0), ValueError,
     "lookahead_time"),
    ("purepursuit", dict(scenario="circle", omega_max=-1), ValueError,
     "omega_max"),
    ("purepursuit", dict(scenario="circle", K_x=1), TypeError, "K_x"),
])
def test_bad_options(name, options, error, match):
    with pytest.raises(error, match=match):
        zfl.controller(name, **options)

