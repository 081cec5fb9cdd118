"""Nonlinear MPC (CasADi): real solvers, no mocks of the optimisation.

Short scenarios (the circle truncated to 5 s, horizons below 20 where the
point is not tracking quality) keep the file fast; the tracking comparison
runs the full circle.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import zfl_analysis as zfl
from zfl_analysis.simulation import closed_loop, simulate
from zfl_analysis.systems.controllers.nmpc import NMPC_SOLVERS
from zfl_analysis.systems.unicycle import unicycle_step, wrap_angle

HALF_TRACK, RIM = 0.5 * 0.39, 0.10 * 12.0      # default WheelGeometry


@pytest.fixture(scope="module")
def short_circle():
    return zfl.scenario("circle", T=5)


def _commands(res):
    return res.signal("v"), res.signal("omega")


@pytest.mark.parametrize("solver,omega_max,w_max", [
    *[(s, "rad_s", 6.0) for s in NMPC_SOLVERS],
    ("fatrop", "rpm", 0.2 * math.pi)])
def test_constraints_hold_at_every_step(short_circle, solver, omega_max,
                                        w_max):
    res = zfl.run("nmpc", short_circle, noise="high", seed=3, solver=solver,
                  omega_max=omega_max)
    v, omega = _commands(res)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(omega))
    assert v.min() >= 0.0 and v.max() <= 0.5
    assert np.abs(omega).max() <= w_max
    # wheel limits: |v +- omega L/2| <= r_w * 12 rad/s (rounding only)
    assert np.all(v + np.abs(omega) * HALF_TRACK <= RIM * (1 + 1e-12))
    assert v.max() > 0.3                    # it does drive
    assert res.metrics["solver_failures"] == 0


def test_sqp_rti_max_iterations_status_is_not_a_failure(short_circle):
    ctrl = zfl.controller("nmpc", scenario=short_circle, solver="sqp-rti")
    res = zfl.run(ctrl, short_circle)
    log = ctrl.solve_log(res.response)
    assert "Maximum_Iterations_Exceeded" in log["status"]
    assert res.metrics["solver_failures"] == 0


def test_beats_kanayama_on_the_noise_free_circle():
    if "kanayama" not in zfl.available_controllers():
        pytest.skip("Kanayama tracker not registered (classic.py missing)")
    nmpc = zfl.run("nmpc", "circle").metrics["IAE_D"]
    kanayama = zfl.run("kanayama", "circle").metrics["IAE_D"]
    assert nmpc < 0.9 * kanayama, (nmpc, kanayama)


class _FailingSolver:
    """Delegates to a real CasADi solver but fails its `at`-th call."""

    def __init__(self, solver, at, how):
        self.solver, self.at, self.how, self.calls = solver, at, how, 0

    def call(self, args):
        self.calls += 1
        out = self.solver.call(args)
        self.failed = self.calls - 1 == self.at
        if self.failed and self.how == "exception":
            raise RuntimeError("Error in Function::call for 'nmpc' (forced)")
        return out

    def stats(self):
        if self.failed and self.how == "status":
            return {"success": False, "return_status": "Forced_Failure"}
        return self.solver.stats()


def _with_failure(scenario, at, how, solver="fatrop"):
    ctrl = zfl.controller("nmpc", scenario=scenario, solver=solver)
    pb = ctrl.problem
    warm, cold = pb._solvers
    # call 0 is the cold start (IPOPT); warm calls count from 1
    if at == 0:
        pb.cold_solver = _FailingSolver(cold, 0, how)
    else:
        pb._solvers = (_FailingSolver(warm, at - 1, how), cold)
    return ctrl


@pytest.mark.parametrize("how", ["exception", "status"])
def test_recovers_from_a_failed_solve(short_circle, how):
    k = 30
    ctrl = _with_failure(short_circle, k, how)
    res = zfl.run(ctrl, short_circle)
    ref = zfl.run("nmpc", short_circle, solver="fatrop")
    assert res.metrics["solver_failures"] == 1
    assert len(res.response.time) == short_circle.H
    X = res.response.states
    # the command applied after the failure is the previous plan's next one
    # (warm start w: stage 0 is (x, y, theta, v_prev, omega_prev), then u_0)
    assert X[0, k + 1] == X[4 + 5, k] and X[1, k + 1] == X[4 + 6, k]
    assert X[2, k] == 0 and X[2, k + 1] == 1
    np.testing.assert_array_equal(res.response.outputs[:, :k + 1],
                                  ref.response.outputs[:, :k + 1])
    assert res.metrics["IAE_D"] == pytest.approx(ref.metrics["IAE_D"],
                                                 rel=0.02)


def test_failed_cold_start_stands_still_and_retries(short_circle):
    ctrl = _with_failure(short_circle, 0, "status")
    res = zfl.run(ctrl, short_circle)
    X = res.response.states
    v, _ = _commands(res)
    assert res.metrics["solver_failures"] == 1
    assert v[0] == v[1] == 0.0 and v[2] > 0.0
    assert X[3, 1] == 0.0 and X[3, 2] == 1.0      # warm_started


@pytest.mark.parametrize("solver", NMPC_SOLVERS)
def test_fused_equals_interconnect(short_circle, solver):
    kw = dict(noise="high", seed=5, solver=solver, horizon=10)
    a = zfl.run("nmpc", short_circle, method="fused", **kw)
    b = zfl.run("nmpc", short_circle, method="interconnect", **kw)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.response.states, b.response.states,
                               rtol=0, atol=1e-12)
    assert a.metrics["solver_failures"] == b.metrics["solver_failures"]
    for res in (a, b):   # every sample solved once and recorded once
        ms = [c for c in res.metrics if c.startswith("solve_time")]
        assert all(res.metrics[m] > 0 for m in ms)


def test_interconnect_records_each_step_once(short_circle):
    ctrl = zfl.controller("nmpc", scenario=short_circle, solver="sqp-rti",
                          horizon=8)
    res = zfl.run(ctrl, short_circle, method="interconnect")
    log = ctrl.solve_log(res.response)
    assert np.all(np.isfinite(log["solve_ms"]))
    assert len(ctrl._records) == short_circle.H    # no provisional solves


def test_same_inputs_identical_run(short_circle):
    ctrl = zfl.controller("nmpc", scenario=short_circle, solver="ipopt")
    loop = closed_loop(ctrl, zfl.unicycle(dt=short_circle.h))
    U = np.vstack([short_circle.reference_inputs(),
                   zfl.wheel_noise(short_circle.timepts, "low", seed=1)])
    X0 = loop.initial_state(short_circle.initial_pose)
    first = simulate(loop, short_circle.timepts, U, X0)
    again = simulate(loop, short_circle.timepts, U,
                     loop.initial_state(short_circle.initial_pose))
    fresh = zfl.run("nmpc", short_circle, noise="low", seed=1)
    np.testing.assert_array_equal(first.states, again.states)
    np.testing.assert_array_equal(first.outputs, again.outputs)
    np.testing.assert_array_equal(first.outputs, fresh.response.outputs)
    np.testing.assert_array_equal(ctrl.initial_state, 0.0)


def test_run_statistics_keys_and_values(short_circle):
    res = zfl.run("nmpc", short_circle, solver="fatrop")
    m = res.metrics
    assert m["solver_failures"] == 0
    assert 0 < m["solve_time_median_ms"] <= m["solve_time_p99_ms"] \
        <= m["solve_time_max_ms"]


def test_prestarted_controller_moves_in_the_first_sample(short_circle):
    ctrl = zfl.controller("nmpc", scenario=short_circle, solver="fatrop")
    loop = closed_loop(ctrl, zfl.unicycle(dt=short_circle.h))
    pose = np.array(short_circle.initial_pose)
    U = np.vstack([short_circle.reference_inputs(),
                   np.zeros((2, short_circle.H))])
    X0 = np.concatenate([ctrl.initial_state_at(pose), pose])
    out = dict(zip(loop.system.output_labels,
                   simulate(loop, short_circle.timepts, U, X0).outputs))
    late = zfl.run("nmpc", short_circle, solver="fatrop")
    assert out["v"][0] > 0 and late.signal("v")[0] == 0
    m = zfl.tracking_metrics(short_circle.timepts, out["x"], out["y"],
                             out["xr_out"], out["yr_out"])
    assert m["IAE_D"] < late.metrics["IAE_D"]


def test_reference_is_held_beyond_T():
    sc = zfl.scenario("line")                       # T = 7 s
    ctrl = zfl.controller("nmpc", scenario=sc, solver="fatrop")
    loop = closed_loop(ctrl, zfl.unicycle(dt=sc.h))
    t = np.arange(2 * sc.H - 1) * sc.h              # 14 s
    ref = np.vstack(sc.reference(np.minimum(t, sc.T)))
    U = np.vstack([ref, np.zeros((2, t.size))])
    res = simulate(loop, t, U, loop.initial_state(sc.initial_pose))
    out = dict(zip(res.output_labels, res.outputs))
    assert out["D"][-1] < 0.02 and out["v"][-1] < 0.05


@pytest.mark.parametrize("dynamics", ["exact", "rk4"])
def test_prediction_models(short_circle, dynamics):
    ctrl = zfl.controller("nmpc", scenario=short_circle, solver="sqp-rti",
                          dynamics=dynamics, horizon=10)
    rng = np.random.default_rng(0)
    for _ in range(20):
        x, y, th = rng.uniform(-5, 5, 3)
        v, w = rng.uniform(0, 0.5), rng.uniform(-6, 6)
        pred = ctrl.problem.predict([x, y, th, 0.0, 0.0], [v, w])
        exact = unicycle_step(x, y, th, v, w, short_circle.h)
        tol = 1e-12 if dynamics == "exact" else 1e-5
        np.testing.assert_allclose(pred[:2], exact[:2], rtol=0, atol=tol)
        assert abs(wrap_angle(pred[2] - exact[2])) <= tol
        np.testing.assert_array_equal(pred[3:], [v, w])
    fuzzy = zfl.run("fl1", short_circle).metrics["IAE_D"]
    assert zfl.run(ctrl, short_circle).metrics["IAE_D"] < 0.8 * fuzzy


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pose=st.tuples(st.floats(-20, 20), st.floats(-20, 20),
                      st.floats(-math.pi, math.pi)),
       held=st.tuples(st.floats(0, 0.5), st.floats(-6, 6)),
       junk=st.floats(-1e3, 1e3), warm=st.booleans(),
       k=st.integers(0, 150))
def test_any_finite_state_gives_a_bounded_command(nmpc_h5, pose, held, junk,
                                                  warm, k):
    # even from a garbage warm start the step never raises and the command
    # leaves inside the bounds
    ctrl, sc = nmpc_h5
    state = ctrl.initial_state
    state[0:2] = held
    state[3] = 1.0 if warm else 0.0
    state[4:] = junk * np.cos(np.arange(state.size - 4))
    xr, yr = sc.reference(min(k * sc.h, sc.T))
    nxt = ctrl.dynamics(k * sc.h, state, [xr, yr, *pose])
    assert np.all(np.isfinite(nxt))
    v, w = nxt[0], nxt[1]
    assert 0 <= v <= 0.5 and abs(w) <= 6.0
    assert v + abs(w) * HALF_TRACK <= RIM * (1 + 1e-12)
    assert nxt[2] in (0.0, 1.0)


@pytest.fixture(scope="module")
def nmpc_h5():
    sc = zfl.scenario("circle", T=5)
    return zfl.controller("nmpc", scenario=sc, solver="sqp-rti",
                          horizon=5), sc


@pytest.mark.parametrize("signal,index", [("pose x", 2), ("pose y", 3),
                                          ("pose theta", 4),
                                          ("reference xr", 0)])
def test_nan_input_names_the_signal(nmpc_h5, signal, index):
    ctrl, sc = nmpc_h5
    u = [*sc.reference(0.0), *sc.initial_pose]
    u[index] = math.nan
    with pytest.raises(ValueError, match=f"nmpc: at t = 0.0 s, {signal}"):
        ctrl.dynamics(0.0, ctrl.initial_state, u)


def test_bad_state_or_time_is_an_error(nmpc_h5):
    ctrl, sc = nmpc_h5
    u = [*sc.reference(0.0), *sc.initial_pose]
    state = ctrl.initial_state
    state[7] = math.inf
    with pytest.raises(ValueError, match="state at t = 0.0 s is not finite"):
        ctrl.dynamics(0.0, state, u)
    with pytest.raises(ValueError, match="not a sample time"):
        ctrl.dynamics(0.012, ctrl.initial_state, u)


def test_reference_mismatch_is_an_error(nmpc_h5):
    ctrl, _ = nmpc_h5
    with pytest.raises(ValueError, match="differs from scenario 'circle'"):
        zfl.run(ctrl, "line")


@pytest.mark.parametrize("options,error,match", [
    ({"solver": "acados"}, ValueError, r"solver must be .*'ipopt'.*got 'acados'"),
    ({"horizon": 0}, ValueError, r"horizon must be an integer in \[1, 200\]"),
    ({"horizon": -3}, ValueError, r"horizon must be an integer in \[1, 200\]"),
    ({"horizon": 2.5}, ValueError, r"horizon must be an integer in \[1, 200\], got 2.5"),
    ({"horizon": True}, TypeError, "horizon must be an integer"),
    ({"dynamics": "euler"}, ValueError, r"dynamics must be one of 'exact', 'rk4'"),
    ({"weights": {"speed": 1.0}}, ValueError, "unknown NMPC weight"),
    ({"weights": {"heading": -1.0}}, ValueError, "must be non-negative"),
    ({"weights": {"position": 0.0}}, ValueError, "must be positive"),
    ({"v_max": math.nan}, ValueError, r"v_max must be a number in \(0, 100\], got nan"),
    ({"omega_max": "rps"}, ValueError, r"omega_max must be .* or one of 'rad_s', 'rpm', got 'rps'"),
    ({"dt": 0.1}, ValueError, "differs from the scenario's sample time"),
])
def test_bad_options(short_circle, options, error, match):
    with pytest.raises(error, match=match):
        zfl.controller("nmpc", scenario=short_circle, **options)


def test_needs_a_scenario():
    with pytest.raises(TypeError, match="nmpc needs the reference"):
        zfl.controller("nmpc")


def test_horizon_one_runs():
    sc = zfl.scenario("line", T=2)
    res = zfl.run("nmpc", sc, horizon=1, solver="ipopt")
    assert res.metrics["solver_failures"] == 0
    assert np.all(np.isfinite(res.signal("v")))


def test_benchmark_measure_smoke():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import bench_nmpc

    report = bench_nmpc.measure(quick=True, solvers=("sqp-rti",),
                                lockstep=False)
    (rec,), (d,) = report["results"], report["nmpc"]
    assert rec["name"] == "nmpc sqp-rti solve" and rec["median_us"] > 0
    assert d["solve_ms"]["n"] == zfl.scenario("circle", T=5).H - 1
    # the real-time margin is a wall-time ratio: reported, never asserted
    # against a bound (it falls below 1 on a loaded machine)
    assert math.isfinite(d["margin_p99_x"]) and d["margin_p99_x"] > 0
    assert d["solver_failures"] == 0
    assert "sqp-rti" in bench_nmpc.format_table(report)


def test_benchmark_lockstep_smoke():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import bench_nmpc

    per, lock = bench_nmpc.measure_lockstep(solver="sqp-rti", sizes=(2,),
                                            T=0.5, quick=True)
    assert per["name"] == "nmpc sqp-rti per-run x2"
    assert lock["baseline"] == per["name"] and lock["ratio"] > 0
    # the lock-step rows were the per-run runs (serial and two threads)
    assert lock["info"]["equal_to_per_run"] is True


# --- solver caps and statuses (real CasADi solvers; no wall time asserted) --

def test_status_names_are_readable():
    """FATROP's bare return codes (0 / 1 / -1 as strings) become names; a
    stop by the time callback is named by its clock."""
    from zfl_analysis.systems.controllers.nmpc_limits import status_name
    assert status_name("fatrop", {"return_status": "0"}, 300) == \
        "Solve_Succeeded"
    assert status_name("fatrop", {"return_status": "1", "iter_count": 301},
                       300) == "Maximum_Iterations_Exceeded"
    assert status_name("fatrop", {"return_status": "1", "iter_count": 12},
                       300) == "Line_Search_Failed"
    assert status_name("fatrop", {"return_status": "-1"}, 300) == \
        "FATROP_Exception"
    assert status_name("ipopt", {"return_status": "Solve_Succeeded"}, 200) \
        == "Solve_Succeeded"
    assert status_name("sqp", {"return_status": "User_Requested_Stop"}, 100,
                       "Maximum_CpuTime_Exceeded") == "Maximum_CpuTime_Exceeded"


@pytest.mark.parametrize("solver,cold", [("ipopt", True), ("ipopt", False),
                                         ("sqp", False)])
@pytest.mark.parametrize("clock", ["cpu", "wall"])
def test_a_solve_stops_at_its_time_cap(solver, cold, clock):
    sc = zfl.scenario("line", T=0.5)
    cap = {f"max_{clock}_time": 1e-9}           # below any real solve
    ctrl = zfl.controller("nmpc", scenario=sc, solver=solver, horizon=5,
                          **cap)
    pb = ctrl.problem
    pose, rest = np.array(sc.initial_pose), np.zeros(2)
    j = np.minimum(np.arange(2, 2 + pb.N), len(ctrl._window) - 1)
    res = pb.solve(pb.parameters(pose, rest, ctrl._window[j]),
                   pb.cold_guess(pose, rest), cold=cold)
    assert not res.ok
    assert res.status == ("Maximum_CpuTime_Exceeded" if clock == "cpu"
                          else "Maximum_WallTime_Exceeded")


def test_default_caps_and_their_options():
    sc = zfl.scenario("line", T=1.0)
    ctrl = zfl.controller("nmpc", scenario=sc, solver="fatrop")
    assert ctrl.options["max_iter"] == 300            # FATROP's tuned cap
    assert ctrl.options["max_iter_cold"] == 200       # IPOPT's, cold start
    # backstops, not the period: a cap that binds makes results depend on
    # the machine's load (method.md §14)
    assert ctrl.options["max_cpu_time"] == 10 * sc.h
    assert ctrl.options["max_wall_time"] == 30.0
    assert ctrl.options["warn_failure_share"] == 0.05
    with pytest.raises(ValueError, match="'sqp-rti' takes one SQP iteration"):
        zfl.controller("nmpc", scenario=sc, solver="sqp-rti", max_iter=5)
