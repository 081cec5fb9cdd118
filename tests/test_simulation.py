"""The closed loop: interconnect vs fused simulator, and analytic checks."""
import math

import control as ct
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.simulation import LOOP_INPUTS, LOOP_OUTPUTS


def _inputs(sc, noise, seed):
    return np.vstack([sc.reference_inputs(),
                      zfl.wheel_noise(sc.timepts, noise, seed=seed)])


@pytest.mark.parametrize("scenario", zfl.SCENARIOS)
@pytest.mark.parametrize("name,noise", [("zfl", "high"), ("fl1", "low"),
                                        ("zfl", "none")])
def test_fused_equals_interconnect(scenario, name, noise):
    sc = zfl.scenario(scenario)
    loop = zfl.closed_loop(zfl.controller(name), zfl.unicycle(dt=sc.h))
    U = _inputs(sc, noise, seed=7)
    X0 = loop.initial_state(sc.initial_pose)
    ref = ct.input_output_response(loop.system, sc.timepts, U, X0)
    fused = zfl.simulate(loop, sc.timepts, U, X0, method="fused")
    assert fused.output_labels == ref.output_labels
    assert fused.state_labels == ref.state_labels
    np.testing.assert_allclose(fused.time, ref.time, rtol=0, atol=0)
    np.testing.assert_allclose(fused.outputs, ref.outputs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fused.states, ref.states, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(fused.inputs, ref.inputs)


def test_real_robot_configuration_fused_equals_interconnect():
    sc = zfl.scenario("circle", real_robot=True)
    a = zfl.run("zfl", sc, noise="high", seed=1, method="fused")
    b = zfl.run("zfl", sc, noise="high", seed=1, method="interconnect")
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    assert a.response.time[1] == 1.0


def _constant_controller(v, omega):
    return ct.nlsys(None, lambda t, x, u, p: [v, omega],
                    inputs=zfl.signals.CONTROLLER_INPUTS,
                    outputs=zfl.signals.COMMAND, name="constant", dt=None)


@pytest.mark.parametrize("method", ["fused", "interconnect"])
def test_constant_command_traces_the_exact_circle(method):
    # v, omega held: the robot moves on a circle of radius v/omega about
    # the centre to its left, whatever the step (exact discretisation).
    v, omega, h = 0.3, 0.7, 0.05
    x0, y0, th0 = 1.0, -2.0, 0.4
    loop = zfl.closed_loop(_constant_controller(v, omega), zfl.unicycle(dt=h))
    t = np.arange(301) * h
    U = np.zeros((4, t.size))
    resp = zfl.simulate(loop, t, U, loop.initial_state((x0, y0, th0)),
                        method=method)
    out = dict(zip(resp.output_labels, resp.outputs))
    R = v / omega
    cx, cy = x0 - R * math.sin(th0), y0 + R * math.cos(th0)
    np.testing.assert_allclose(out["x"], cx + R * np.sin(th0 + omega * t),
                               atol=1e-12)
    np.testing.assert_allclose(out["y"], cy - R * np.cos(th0 + omega * t),
                               atol=1e-12)
    wrapped = np.angle(np.exp(1j * (th0 + omega * t)))
    np.testing.assert_allclose(np.cos(out["theta"]), np.cos(wrapped), atol=1e-12)
    np.testing.assert_allclose(np.sin(out["theta"]), np.sin(wrapped), atol=1e-12)
    # the monitor computes D from the recorded reference (zero here)
    np.testing.assert_allclose(out["D"], np.hypot(out["x"], out["y"]),
                               atol=1e-12)


def test_loop_signals_and_structure():
    loop = zfl.closed_loop(zfl.controller("zfl"), zfl.unicycle(dt=0.05))
    assert loop.system.input_labels == list(LOOP_INPUTS)
    assert loop.system.output_labels == list(LOOP_OUTPUTS)
    assert loop.system.dt == 0.05
    assert loop.system.nstates == 3
    text = str(loop.system)          # inspectable: prints the wiring
    assert "unicycle.v <- zfl.v" in text


def test_composed_controller_matches_fused_controller():
    sc = zfl.scenario("lemniscate")
    composed = zfl.controller("zfl", composed=True)
    assert isinstance(composed, ct.InterconnectedSystem)
    a = zfl.run(composed, sc, method="interconnect")
    b = zfl.run("zfl", sc)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)


def test_noise_reaches_the_plant_inputs():
    res = zfl.run("fl1", "line", noise="high", seed=11)
    sc = res.scenario
    expected = zfl.wheel_noise(sc.timepts, "high", seed=11)
    labels = res.response.input_labels
    np.testing.assert_array_equal(res.response.inputs[labels.index("dwr")],
                                  expected[0])
    np.testing.assert_array_equal(res.response.inputs[labels.index("dwl")],
                                  expected[1])


def test_same_seed_same_run_different_seed_different_run():
    a = zfl.run("zfl", "circle", noise="high", seed=3)
    b = zfl.run("zfl", "circle", noise="high", seed=3)
    c = zfl.run("zfl", "circle", noise="high", seed=4)
    np.testing.assert_array_equal(a.response.outputs, b.response.outputs)
    assert a.metrics == b.metrics
    assert not np.array_equal(a.response.outputs, c.response.outputs)


def test_metrics_come_from_the_response():
    res = zfl.run("zfl", "bspline2", noise="low", seed=2)
    r = res.response
    s = {k: r.outputs[i] for i, k in enumerate(r.output_labels)}
    D = np.hypot(s["xr_out"] - s["x"], s["yr_out"] - s["y"])
    np.testing.assert_allclose(s["D"], D, atol=1e-15)
    assert res.metrics["max_D"] == pytest.approx(D.max(), abs=1e-15)
    # trapezoid by hand
    iae = np.sum((D[1:] + D[:-1]) / 2 * np.diff(r.time))
    assert res.metrics["IAE_D"] == pytest.approx(iae, rel=1e-12)


def test_commands_respect_bounds_in_closed_loop():
    for name in ("zfl", "fl1"):
        for omega_max in ("rad_s", "rpm"):
            res = zfl.run(name, "bspline1", noise="high", seed=5,
                          omega_max=omega_max)
            w = zfl.OMEGA_MAX_PRESETS[omega_max]
            v, om = res.signal("v"), res.signal("omega")
            assert np.all(np.isfinite(v)) and np.all(np.isfinite(om))
            assert v.min() >= 0 and v.max() <= 0.5
            assert np.abs(om).max() <= w


def test_omega_max_rpm_bound_limits_tracking():
    # docs/method.md: under 6 rpm the steady speed on the circle is below
    # the reference speed, so every fuzzy controller lags far behind.
    fast = zfl.run("fl1", "circle").metrics["IAE_D"]
    slow = zfl.run("fl1", "circle", omega_max="rpm").metrics["IAE_D"]
    assert slow > 4 * fast


@pytest.mark.parametrize("bad,match", [
    (dict(controller="nope"), "controller"),
    (dict(scenario="square"), "scenario"),
    (dict(noise="loud"), "noise"),
    (dict(method="euler"), "simulation method"),
])
def test_run_rejects_bad_choices(bad, match):
    kwargs = dict(controller="zfl", scenario="circle")
    kwargs.update(bad)
    with pytest.raises(ValueError, match=match):
        zfl.run(**kwargs)


def test_simulate_rejects_bad_arrays():
    sc = zfl.scenario("line")
    loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=sc.h))
    U = _inputs(sc, "none", 0)
    X0 = loop.initial_state(sc.initial_pose)
    with pytest.raises(ValueError, match="shape"):
        zfl.simulate(loop, sc.timepts, U[:3], X0)
    with pytest.raises(ValueError, match="finite"):
        U2 = U.copy()
        U2[0, 5] = np.nan
        zfl.simulate(loop, sc.timepts, U2, X0)
    with pytest.raises(ValueError, match="dt"):
        zfl.simulate(loop, sc.timepts * 2, U, X0)
    with pytest.raises(ValueError, match="initial pose"):
        loop.initial_state((0.0, np.inf, 0.0))


def test_controller_names_the_non_finite_signal():
    ctrl = zfl.controller("zfl")
    with pytest.raises(ValueError, match="theta"):
        ctrl.output(0.0, [], [1.0, 1.0, 0.0, 0.0, np.nan])
    with pytest.raises(ValueError, match="xr"):
        ctrl.output(0.0, [], [np.inf, 1.0, 0.0, 0.0, 0.0])


def test_plant_with_wrong_dt_is_refused():
    with pytest.raises(ValueError, match="dt"):
        zfl.run("zfl", "circle", plant=zfl.unicycle(dt=0.1))


def test_closed_loop_refuses_wrong_signals():
    bad = ct.nlsys(None, lambda t, x, u, p: [0.0, 0.0], inputs=["a", "b"],
                   outputs=["v", "omega"], name="bad", dt=None)
    with pytest.raises(ValueError, match="xr"):
        zfl.closed_loop(bad, zfl.unicycle(dt=0.05))
