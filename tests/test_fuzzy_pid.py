"""FL-PID controller (zfl_analysis/systems/controllers/fuzzy_pid.py).

Truths: a 4-step PID sequence worked by hand (errors at the rule-table
cores, so every scheduled gain is a table lookup); the gains at hand-picked
points; python-control's own simulator versus the fused loop; properties.
"""
import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import zfl_analysis as zfl
from zfl_analysis.systems.controllers.fuzzy_pid import (
    FUZZY_PID_STATES, FuzzyPIDController, fuzzy_pid_controller)

H = 0.05
# Default gain ranges and normalisation of zfl-method.md section 4.3.
KP_V, KD_V, KP_W, KD_W = (0.5, 1.5), (0.1, 0.3), (1.5, 4.0), (0.3, 0.8)


def _pose_inputs(D, phi):
    """Robot at the origin heading east, reference at distance D, bearing phi."""
    return [D * math.cos(phi), D * math.sin(phi), 0.0, 0.0, 0.0]


def _gains(k, kp_range, kd_range):
    """Kp, Ki, Kd from (K'p, K'd, alpha) by steps 7 of section 4.3."""
    kp_s, kd_s, alpha = k
    kp = kp_range[0] + kp_s * (kp_range[1] - kp_range[0])
    kd = kd_range[0] + kd_s * (kd_range[1] - kd_range[0])
    return kp, kp * kp / (alpha * kd), kd


def test_registered_and_built_by_name():
    assert "flpid" in zfl.available_controllers()
    c = zfl.controller("flpid")
    assert isinstance(c, FuzzyPIDController)
    assert c.input_labels == ["xr", "yr", "x", "y", "theta"]
    assert c.output_labels == ["v", "omega"]
    assert c.state_labels == list(FUZZY_PID_STATES)
    assert c.dt == 0.05 and c.h == 0.05
    np.testing.assert_array_equal(c.initial_state, np.zeros(5))
    assert not c.initial_state.flags.writeable
    assert c.loops["omega"]["kp"] == KP_W
    assert "Mamdani" in str(c)
    assert zfl.controller("flpid", dt=1.0).dt == 1.0


def test_hand_worked_pid_sequence():
    # Reference at D = 2/3 and bearing 0, pi/3, 2pi/3, -2pi/3 from a robot
    # at the origin heading east, so
    #   e_v = D cos(phi) = 2/3, 1/3, -1/3, -1/3     (E_v = 1: e_hat = e_v)
    #   e_w = phi        = 0, pi/3, 2pi/3, -2pi/3   (E_w = pi: 0, 1/3, 2/3, -2/3)
    #   de_v = 0, -1/3, -2/3, 0  -> de_hat = ZO, NB, NB, ZO (|de| > 0.05 m
    #        saturates at Edot_v h = 0.05)
    #   de_w = 0, pi/3, pi/3, wrap(-4pi/3) = +2pi/3 -> ZO, PB, PB, PB
    # Each (e_hat, de_hat) is a pair of cores: one rule at grade 1; the
    # centroid of the whole term is 1/3 (Small), 2/3 (Big), and for alpha
    # 7/3 ('2'), 3 ('3'), 4 ('4').  From the tables of section 4.3:
    #   v: (PM,ZO) B S 2; (PS,NB) S B 4; (NS,NB) S B 4; (NS,ZO) B S 2
    #   w: (ZO,ZO) B B 3; (PS,PB) S B 4; (PM,PB) S B 3; (NM,PB) S B 3
    phis = [0.0, math.pi / 3, 2 * math.pi / 3, -2 * math.pi / 3]
    e_v = [2 / 3, 1 / 3, -1 / 3, -1 / 3]
    e_w = phis
    de_v = [0.0, -1 / 3, -2 / 3, 0.0]
    de_w = [0.0, math.pi / 3, math.pi / 3, 2 * math.pi / 3]
    k_v = [(2 / 3, 1 / 3, 7 / 3), (1 / 3, 2 / 3, 4), (1 / 3, 2 / 3, 4),
           (2 / 3, 1 / 3, 7 / 3)]
    k_w = [(2 / 3, 2 / 3, 3), (1 / 3, 2 / 3, 4), (1 / 3, 2 / 3, 3),
           (1 / 3, 2 / 3, 3)]
    I_v = I_w = 0.0
    want_out, want_state = [], []
    for k in range(4):
        want_state.append([I_v, I_w, e_v[k - 1] if k else 0.0,
                           e_w[k - 1] if k else 0.0, 1.0 if k else 0.0])
        I_v += H * e_v[k]
        I_w += H * e_w[k]
        kp, ki, kd = _gains(k_v[k], KP_V, KD_V)
        v = kp * e_v[k] + ki * I_v + kd * de_v[k] / H
        kp, ki, kd = _gains(k_w[k], KP_W, KD_W)
        w = kp * e_w[k] + ki * I_w + kd * de_w[k] / H
        want_out.append([v, w])
    # first step by hand, in numbers: Kp = 0.5 + 2/3 = 7/6, Kd = 0.1 + 0.2/3,
    # Ki = Kp^2 / (7/3 Kd), I = 0.05 * 2/3
    kd0 = 0.1 + 0.2 / 3
    assert want_out[0][0] == pytest.approx(
        7 / 6 * 2 / 3 + (7 / 6) ** 2 / (7 / 3 * kd0) * (0.05 * 2 / 3))
    assert want_out[0][1] == 0.0

    ctrl = zfl.controller("flpid")
    U = np.array([_pose_inputs(2 / 3, p) for p in phis]).T
    resp = ct.input_output_response(ctrl, np.arange(4) * H, U,
                                    ctrl.initial_state)
    np.testing.assert_allclose(resp.outputs.T, want_out, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(resp.states.T, want_state, rtol=1e-12,
                               atol=1e-15)
    # the intermediates, for the last step
    x = resp.states[:, 3]
    terms = ctrl.step_terms(x, U[:, 3])
    assert terms["loop_omega"]["de"] == pytest.approx(2 * math.pi / 3)
    assert terms["loop_omega"]["de_hat"] == 1.0
    assert terms["loop_v"]["alpha"] == pytest.approx(7 / 3)
    assert terms["v"] == pytest.approx(want_out[3][0], rel=1e-9)


def test_first_step_has_zero_error_change():
    # de_0 = 0 comes from the "started" flag, whatever the first error is,
    # and the output function does not touch the state
    ctrl = zfl.controller("flpid")
    x0 = ctrl.initial_state.copy()
    u = np.array(_pose_inputs(0.5, 1.0))
    first = ctrl.output(0.0, x0, u)
    again = ctrl.output(0.0, x0, u)
    np.testing.assert_array_equal(first, again)
    np.testing.assert_array_equal(x0, ctrl.initial_state)
    t = ctrl.step_terms(x0, u)
    assert t["loop_v"]["de"] == 0.0 and t["loop_omega"]["de"] == 0.0
    nxt = ctrl.dynamics(0.0, x0, u)
    np.testing.assert_allclose(nxt, [H * 0.5 * math.cos(1.0), H * 1.0,
                                     0.5 * math.cos(1.0), 1.0, 1.0],
                               rtol=1e-15)
    # a warm state with the same previous error has de = 0 too
    warm = ctrl.step_terms(nxt * [0, 0, 1, 1, 1], u)
    assert warm["loop_v"]["de"] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("e_hat,de_hat,k", [
    (0.0, 0.0, (2 / 3, 2 / 3, 3)),
    (1.0, 1.0, (2 / 3, 1 / 3, 7 / 3)),
    (0.0, -1.0, (1 / 3, 2 / 3, 14 / 3)),
    # ZO 0.5 / PS 0.5: Big clipped at 1/2 -> 11/18; S and B at 1/2 -> 1/2;
    # alpha: 121/42 (tests/test_mamdani.py works it out)
    (1 / 6, 0.0, (11 / 18, 1 / 2, 121 / 42)),
    (5.0, -7.0, (2 / 3, 1 / 3, 7 / 3)),           # clipped to (PB, NB)
])
def test_scheduled_gains_by_hand(e_hat, de_hat, k):
    ctrl = zfl.controller("flpid")
    np.testing.assert_allclose(ctrl.gains(e_hat, de_hat, "v"),
                               _gains(k, KP_V, KD_V), rtol=1e-12)
    np.testing.assert_allclose(ctrl.gains(e_hat, de_hat, "omega"),
                               _gains(k, KP_W, KD_W), rtol=1e-12)
    custom = fuzzy_pid_controller(kp_v=(1.0, 1.0), kd_v=(2.0, 4.0))
    kp, ki, kd = custom.gains(e_hat, de_hat)
    assert kp == 1.0 and kd == pytest.approx(2.0 + 2.0 * k[1])
    with pytest.raises(ValueError, match="loop"):
        ctrl.gains(0, 0, "x")


def test_normalisation_constants_are_used():
    # e_v = 0.25 m: e_hat = 0.25 with E_v = 1, = 0.5 with E_v = 0.5
    u = np.array(_pose_inputs(0.25, 0.0))
    x0 = np.zeros(5)
    a = fuzzy_pid_controller().step_terms(x0, u)["loop_v"]
    b = fuzzy_pid_controller(e_scale_v=0.5).step_terms(x0, u)["loop_v"]
    assert a["e_hat"] == pytest.approx(0.25)
    assert b["e_hat"] == pytest.approx(0.5)
    # de_hat = de / (Edot h)
    warm = np.array([0.0, 0.0, 0.24, 0.0, 1.0])
    c = fuzzy_pid_controller(de_scale_v=0.5).step_terms(warm, u)["loop_v"]
    assert c["de_hat"] == pytest.approx(0.01 / (0.5 * H))
    d = fuzzy_pid_controller(de_scale_omega=4.0, dt=0.1).step_terms(
        np.array([0, 0, 0, -0.1, 1.0]), np.array(_pose_inputs(1, 0.1)))
    assert d["loop_omega"]["de_hat"] == pytest.approx(0.2 / (4.0 * 0.1))


@pytest.mark.parametrize("method", ["fused", "interconnect"])
def test_run_by_name(method):
    res = zfl.run("flpid", "circle", method=method)
    assert res.controller == "flpid"
    assert np.all(np.isfinite(res.response.outputs))


@pytest.mark.parametrize("scenario", zfl.SCENARIOS)
def test_fused_equals_interconnect(scenario):
    sc = zfl.scenario(scenario)
    a = zfl.run("flpid", sc, method="fused")
    b = zfl.run("flpid", sc, method="interconnect")
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.response.states, b.response.states,
                               rtol=0, atol=1e-12)
    assert a.response.state_labels[:5] == [f"flpid_{s}"
                                           for s in FUZZY_PID_STATES]


def test_fused_equals_interconnect_noisy_grid_real_robot():
    sc = zfl.scenario("lemniscate", real_robot=True)
    kw = dict(noise="high", seed=4, defuzzification="grid")
    a = zfl.run("flpid", sc, method="fused", **kw)
    b = zfl.run("flpid", sc, method="interconnect", **kw)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)


def test_tracks_the_circle():
    res = zfl.run("flpid", "circle")
    D = res.signal("D")
    assert 1.0 < res.metrics["IAE_D"] < 8.0          # prototype: 1.7-6.0
    assert D[0] > 0.88
    assert D[len(D) // 2:].mean() < 0.25             # converged near target
    assert D[-1] < 0.3


def test_state_lives_in_the_system_not_in_closures():
    ctrl = zfl.controller("flpid")
    a = zfl.run(ctrl, "bspline2")
    b = zfl.run(ctrl, "bspline2")                    # same object again
    np.testing.assert_array_equal(a.response.outputs, b.response.outputs)
    # the integral really is integrated: I_v(k+1) = I_v(k) + h e_v(k)
    r = a.response
    s = dict(zip(r.state_labels, r.states))
    o = dict(zip(r.output_labels, r.outputs))
    e_v = o["D"] * np.cos(o["phi_e"])
    np.testing.assert_allclose(np.diff(s["flpid_I_v"]), H * e_v[:-1],
                               atol=1e-14)
    np.testing.assert_allclose(s["flpid_e_v_prev"][1:], e_v[:-1], atol=1e-14)
    np.testing.assert_array_equal(s["flpid_started"], [0] + [1] * (len(e_v) - 1))


def test_no_bound_in_the_controller():
    # far target: the linear loop commands more than any fuzzy bound; the
    # plant's wheel clip, not the controller, limits the robot
    ctrl = zfl.controller("flpid")
    v, w = ctrl.output(0.0, ctrl.initial_state,
                       np.array(_pose_inputs(5.0, 3.0)))
    assert abs(w) > 6.0
    v, w = ctrl.output(0.0, np.array([50.0, 0, 0, 0, 0]),
                       np.array(_pose_inputs(5.0, 0.0)))
    assert v > 10.0


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=150, deadline=None)
@given(u=st.lists(finite, min_size=5, max_size=5),
       I=st.lists(st.floats(-1e4, 1e4), min_size=2, max_size=2),
       prev=st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=2),
       started=st.sampled_from([0.0, 1.0]))
def test_property_finite_outputs_and_state(u, I, prev, started):
    ctrl = _SHARED
    x = np.array(I + prev + [started])
    u = np.array(u)
    y = ctrl.output(0.0, x, u)
    assert np.all(np.isfinite(y))
    nxt = ctrl.dynamics(0.0, x, u)
    assert np.all(np.isfinite(nxt))
    assert nxt[4] == 1.0
    terms = ctrl.step_terms(x, u)
    for loop in ("loop_v", "loop_omega"):
        t = terms[loop]
        assert -1.0 <= t["e_hat"] <= 1.0 and -1.0 <= t["de_hat"] <= 1.0
        assert 1 / 3 - 1e-12 <= t["Kp_prime"] <= 2 / 3 + 1e-12
        assert 7 / 3 - 1e-12 <= t["alpha"] <= 14 / 3 + 1e-12
    if started:                     # the angular change is wrapped
        assert -math.pi < terms["loop_omega"]["de"] <= math.pi


_SHARED = fuzzy_pid_controller()


@pytest.mark.parametrize("kwargs,exc,match", [
    (dict(kp_v=(2.0, 1.0)), ValueError, r"kp_v: kp_min \(2.0\) must be <= kp_max \(1.0\)"),
    (dict(kd_omega=(0.9, 0.8)), ValueError, r"kd_omega: kd_min"),
    (dict(kd_v=(0.0, 0.3)), ValueError, r"kd_v: kd_min must be >= 1e-06"),
    (dict(kd_v=(1e-300, 0.3)), ValueError, r"kd_v: kd_min must be >= 1e-06"),
    (dict(kp_v=(0.5, 1e7)), ValueError, r"kp_v: kp_max must be <= 1e\+06"),
    (dict(kp_v=(True, 2.0)), TypeError, r"kp_v\[0\] must be a real number"),
    (dict(kp_v=("0.5", 2.0)), TypeError, r"kp_v\[0\] must be a real number"),
    (dict(kp_omega=(-1.0, 2.0)), ValueError, r"kp_omega: kp_min must be >= 0"),
    (dict(kp_v=(0.5, np.inf)), ValueError, "kp_v must be finite"),
    (dict(kp_v=0.5), TypeError, r"kp_v must be a pair"),
    (dict(kp_v=(1, 2, 3)), TypeError, r"kp_v must be a pair"),
    (dict(e_scale_v=0.0), ValueError, r"e_scale_v must be a number in \[1e-06, 1e\+06\]"),
    (dict(de_scale_omega=np.nan), ValueError, r"de_scale_omega must be a number in \[1e-06, 1e\+06\]"),
    (dict(de_scale_omega=1e-300), ValueError, r"de_scale_omega must be a number in \[1e-06, 1e\+06\]"),
    (dict(e_scale_omega="pi"), TypeError, "e_scale_omega must be a number"),
    (dict(dt=0.0), ValueError, r"dt must be a number in \(0, inf\]"),
    (dict(dt=-0.05), ValueError, r"dt must be a number in \(0, inf\]"),
    (dict(defuzzification="bisector"), ValueError, "defuzzification"),
    (dict(tables="/nonexistent/zhao.toml"), ValueError, "cannot read"),
])
def test_bad_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        zfl.controller("flpid", **kwargs)


def test_bad_tables_engine():
    from zfl_analysis.fuzzy.mamdani import MamdaniInference
    eng = MamdaniInference([[[-1, -1, 1], [-1, 1, 1]]] * 2,
                           [[[0, 0, 1], [0, 1, 1]]], [[0, 0], [1, 1]],
                           [[0], [1]])
    with pytest.raises(ValueError, match="outputs"):
        fuzzy_pid_controller(tables=eng)


@pytest.mark.parametrize("bad,match", [
    ([np.nan, 0, 0, 0, 0], "reference xr must be finite"),
    ([0, 0, 0, np.inf, 0], "pose y must be finite"),
    ([0, 0, 0, 0, np.nan], "pose theta must be finite"),
])
def test_nonfinite_inputs_are_errors(bad, match):
    ctrl = zfl.controller("flpid")
    with pytest.raises(ValueError, match=f"flpid: at t = 0.0 s, {match}"):
        ctrl.output(0.0, ctrl.initial_state, np.array(bad, dtype=float))
    with pytest.raises(ValueError, match=match):
        ctrl.dynamics(0.0, ctrl.initial_state, np.array(bad, dtype=float))


def test_nonfinite_state_and_command_are_errors():
    ctrl = zfl.controller("flpid")
    u = np.array(_pose_inputs(1.0, 0.5))
    with pytest.raises(ValueError, match="state I_omega must be finite"):
        ctrl.output(0.0, np.array([0, np.nan, 0, 0, 1.0]), u)
    # an integral so large that Ki * I overflows: a clear error, no inf out
    with pytest.raises(ValueError, match="non-finite command"):
        ctrl.output(0.0, np.array([1e308, 0, 0, 0, 1.0]), u)


def test_nan_pose_in_a_run_names_the_signal():
    sc = zfl.scenario("circle")
    loop = zfl.closed_loop(zfl.controller("flpid"), zfl.unicycle(dt=sc.h))
    X0 = loop.initial_state(sc.initial_pose)
    X0[5] = np.nan
    U = np.vstack([sc.reference_inputs(), np.zeros((2, len(sc.timepts)))])
    with pytest.raises(ValueError, match="finite"):
        zfl.simulate(loop, sc.timepts, U, X0)
