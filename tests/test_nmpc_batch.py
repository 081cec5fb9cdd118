"""NMPC in lock-step: ``NMPCController.batch(n, params)`` (issue 12).

The oracle is the per-run path: every row of a batch must equal
``zfl.run("nmpc", ...)`` of the same loop (same scenario, noise, seed,
initial pose and params) to 1e-12 -- here bit for bit, since the batch
runs the per-run step on the same inputs. Real CasADi solvers; short
scenarios and horizons keep the file fast.

Until the batch simulator (``zfl.run_batch``) lands, :func:`lockstep`
drives the batch object the way it will: one bus per step, plant ->
controller (the monitor does not feed the NMPC), the plant being
``zfl.unicycle`` rows stepped by its per-run ``output`` / ``dynamics``
(the plant is not under test; the controller block is).
"""
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.noise import wheel_noise
from zfl_analysis.simulation import closed_loop, simulate
from zfl_analysis.systems.controllers.nmpc_batch import NMPCBatch


# The solves' CPU- and wall-time caps make a run depend on the machine's
# load (a solve that overruns on a busy machine fails and falls back); the
# caps are not under test here, so they are lifted: every outcome is then
# a function of the inputs alone, in the batch and per run.
NO_TIME_CAP = {"max_cpu_time": 3600.0, "max_wall_time": 3600.0}


@pytest.fixture(scope="module")
def short():
    return zfl.scenario("circle", T=2)


def lockstep(ctrl, sc, loops, threads=1):
    """Run len(loops) closed loops in lock-step with ``ctrl.batch``.

    `loops`: dicts with optional ``noise``, ``seed``, ``pose`` and
    ``params`` (the run's overrides). Returns (batch object, controller
    states (n, nx, T), loop outputs x, y, theta, v, omega (n, 5, T)).
    """
    plant = zfl.unicycle(dt=sc.h)
    loop = closed_loop(ctrl, plant)
    n, t = len(loops), sc.timepts
    shared = [dict(loop.system.params, **lp.get("params", {}))
              for lp in loops]
    b = ctrl.batch(n, [dict(ctrl.params, **p) for p in shared],
                   threads=threads)
    plant_params = [dict(plant.params, **p) for p in shared]
    ref = sc.reference_inputs()                                # (2, T)
    dist = np.stack([wheel_noise(t, lp.get("noise", "none"),
                                 seed=lp.get("seed", 0)) for lp in loops])
    x0 = [loop.initial_state(lp.get("pose", sc.initial_pose))
          for lp in loops]
    Xc = np.stack([x[:ctrl.nstates] for x in x0])
    Xp = np.stack([x[ctrl.nstates:ctrl.nstates + plant.nstates]
                   for x in x0])
    states = np.empty((n, ctrl.nstates, len(t)))
    outputs = np.empty((n, 5, len(t)))
    for k, tk in enumerate(t):
        pose = np.stack([plant.output(tk, Xp[i], np.zeros(plant.ninputs),
                                      plant_params[i]) for i in range(n)])
        Uc = np.column_stack([np.tile(ref[:, k], (n, 1)), pose])
        cmd = b.output(tk, Xc, Uc)
        states[:, :, k] = Xc
        outputs[:, :, k] = np.column_stack([pose, cmd])
        Up = np.column_stack([cmd, dist[:, :, k]])
        Xp = np.stack([plant.dynamics(tk, Xp[i], Up[i], plant_params[i])
                       for i in range(n)])
        Xc = b.dynamics(tk, Xc, Uc)
    return b, states, outputs


def per_run(ctrl_options, sc, lp):
    """The oracle: loop `lp` alone, by ``zfl.run`` (or, for another initial
    pose, which ``zfl.run`` does not take, by the per-run ``simulate`` it
    calls). Returns (controller, result with .response, .statistics)."""
    ctrl = zfl.controller("nmpc", scenario=sc, **ctrl_options)
    noise, seed = lp.get("noise", "none"), lp.get("seed", 0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if "pose" not in lp:
            return ctrl, zfl.run(ctrl, sc, noise, seed,
                                 params=lp.get("params"))
        loop = closed_loop(ctrl, zfl.unicycle(dt=sc.h))
        U = np.vstack([sc.reference_inputs(),
                       wheel_noise(sc.timepts, noise, seed=seed)])
        resp = simulate(loop, sc.timepts, U, loop.initial_state(lp["pose"]),
                        params=lp.get("params"))
        return ctrl, SimpleNamespace(response=resp,
                                     statistics=ctrl.run_statistics(resp))


def _assert_rows_equal(ctrl, b, states, outputs, runs):
    for i, (_, res) in enumerate(runs):
        r = res.response
        np.testing.assert_allclose(states[i], r.states[:ctrl.nstates],
                                   rtol=0, atol=1e-12)
        labels = list(r.output_labels)
        want = np.stack([r.outputs[labels.index(s)]
                         for s in ("x", "y", "theta", "v", "omega")])
        np.testing.assert_allclose(outputs[i], want, rtol=0, atol=1e-12)


def _comparable(stats):
    """Everything but the wall-clock solve times (which no two runs
    share): failures, share, per-step statuses."""
    return {k: v for k, v in stats.items() if not k.startswith("solve_time")}


LOOPS = [{"noise": "none"}, {"noise": "high", "seed": 1},
         {"noise": "low", "seed": 2}, {"noise": "high", "seed": 3},
         {"noise": "high", "seed": 4, "params": {"v_max": 0.3}}]


@pytest.mark.parametrize("solver", ["ipopt", "fatrop", "sqp-rti"])
def test_every_row_equals_its_per_run_run(short, solver):
    opts = {"solver": solver, "horizon": 8, **NO_TIME_CAP}
    ctrl = zfl.controller("nmpc", scenario=short, **opts)
    b, states, outputs = lockstep(ctrl, short, LOOPS)
    runs = [per_run(opts, short, lp) for lp in LOOPS]
    _assert_rows_equal(ctrl, b, states, outputs, runs)
    assert np.array_equal(states, np.stack([r.response.states[:ctrl.nstates]
                                            for _, r in runs]))
    for i, (_, res) in enumerate(runs):
        got = b.run_statistics(i, res.response)
        assert _comparable(got) == _comparable(res.statistics)
        assert all(np.isfinite(got[k]) and got[k] > 0 for k in got
                   if k.startswith("solve_time"))
    # the per-loop bounds were honoured (v_max = 0.3 in loop 4)
    assert outputs[4, 3].max() <= 0.3 < outputs[3, 3].max()


def test_threads_give_the_same_rows(short):
    opts = {"solver": "ipopt", "horizon": 8, **NO_TIME_CAP}
    ctrl = zfl.controller("nmpc", scenario=short, **opts)
    _, s1, o1 = lockstep(ctrl, short, LOOPS)
    b2, s2, o2 = lockstep(ctrl, short, LOOPS, threads=2)
    assert b2.threads == 2
    assert np.array_equal(s1, s2) and np.array_equal(o1, o2)


def test_a_failing_loop_does_not_disturb_the_others(short):
    """Loop 1 starts 20 m off the circle, backwards: under a 12-iteration
    cap (deterministic, unlike a time cap) one of its FATROP solves fails
    and it falls back on its previous plan; the other loops' solves all
    succeed. Every row is still its own per-run run, statuses included."""
    opts = {"solver": "fatrop", "horizon": 8, "max_iter": 12, **NO_TIME_CAP}
    loops = [{"noise": "high", "seed": 0}, {"pose": (20.0, 5.0, -1.0)},
             {"noise": "low", "seed": 1}, {}]
    ctrl = zfl.controller("nmpc", scenario=short, **opts)
    b, states, outputs = lockstep(ctrl, short, loops)
    runs = [per_run(opts, short, lp) for lp in loops]
    _assert_rows_equal(ctrl, b, states, outputs, runs)
    stats = [b.run_statistics(i, r.response) for i, (_, r) in enumerate(runs)]
    assert [s["solver_failures"] for s in stats] == [0, 1, 0, 0]
    assert stats[1]["solver_failure_statuses"] == {
        "Maximum_Iterations_Exceeded": 1}
    for got, (_, res) in zip(stats, runs):
        assert _comparable(got) == _comparable(res.statistics)
    assert np.isfinite(outputs).all()


def test_a_loop_over_the_failure_share_warns_naming_it(short):
    opts = {"solver": "ipopt", "horizon": 8, "max_iter": 3, **NO_TIME_CAP}
    ctrl = zfl.controller("nmpc", scenario=short, **opts)
    b, states, outputs = lockstep(ctrl, short, [{}, {"noise": "high"}])
    _, res = per_run(opts, short, {"noise": "high"})
    with pytest.warns(RuntimeWarning, match=r"nmpc \(loop 1\): \d+ of 40 "
                                            r"solves failed"):
        got = b.run_statistics(1, res.response)
    assert _comparable(got) == _comparable(res.statistics)


def test_batch_of_one_is_the_per_run_controller(short):
    opts = {"solver": "sqp-rti", "horizon": 8, **NO_TIME_CAP}
    ctrl = zfl.controller("nmpc", scenario=short, **opts)
    b, states, outputs = lockstep(ctrl, short, [{"noise": "high"}])
    runs = [per_run(opts, short, {"noise": "high"})]
    _assert_rows_equal(ctrl, b, states, outputs, runs)


@pytest.fixture(scope="module")
def ctrl(short):
    return zfl.controller("nmpc", scenario=short, horizon=4)


@pytest.mark.parametrize("n,params,exc,match", [
    (0, [], ValueError, r"n \(the number of loops\) must be >= 1, got 0"),
    (2.0, [{}, {}], TypeError, r"positive integer, got 2.0"),
    (True, [{}], TypeError, r"positive integer, got True"),
    (2, [{}], ValueError, r"params has 1 entries for n = 2"),
    (1, {"v_max": 0.3}, TypeError, r"sequence of n = 1 dicts"),
    (2, [{}, 0.3], TypeError, r"params\[1\] must be a dict"),
    (2, [{}, {"v_max": -1.0}], ValueError, r"params\[1\].*v_max"),
    (1, [{"omega_max": float("nan")}], ValueError,
     r"params\[0\].*omega_max"),
])
def test_bad_n_or_params_are_refused(ctrl, n, params, exc, match):
    with pytest.raises(exc, match=match):
        ctrl.batch(n, params)


def test_bad_threads_and_shapes_are_refused(ctrl, short):
    with pytest.raises(ValueError, match=r"threads must be an integer in"):
        ctrl.batch(2, [{}, {}], threads=0)
    b = ctrl.batch(2, [{}, {}])
    assert isinstance(b, NMPCBatch)
    X = np.tile(ctrl.initial_state, (2, 1))
    U = np.array([[*short.reference(0.0), 0.0, -1.0, 0.0]] * 2)
    with pytest.raises(ValueError, match=r"states X must have shape"):
        b.output(0.0, X[:1], U)
    with pytest.raises(ValueError, match=r"inputs U must have shape"):
        b.dynamics(0.0, X, U[:, :4])
    with pytest.raises(IndexError, match=r"loop index must be an integer"):
        b.run_statistics(2, None)


def test_bad_inputs_name_the_loop(ctrl, short):
    b = ctrl.batch(3, [{}] * 3)
    X = np.tile(ctrl.initial_state, (3, 1))
    U = np.array([[*short.reference(0.0), 0.0, -1.0, 0.0]] * 3)
    bad = U.copy()
    bad[2, 4] = np.nan
    with pytest.raises(ValueError, match=r"nmpc \(loop 2\).*theta"):
        b.dynamics(0.0, X, bad)
    wrong = U.copy()
    wrong[1, 0] += 1.0                      # not the previewed reference
    with pytest.raises(ValueError, match=r"\(loop 1\).*differs from "
                                         r"scenario"):
        b.dynamics(0.0, X, wrong)
    with pytest.raises(ValueError, match=r"not a sample time"):
        b.dynamics(0.01, X, U)
    Xbad = X.copy()
    Xbad[1, 0] = np.inf
    with pytest.raises(FloatingPointError, match=r"\(loop 1\): held"):
        b.output(0.0, Xbad, U)
    # nothing was solved or recorded by the refused calls
    assert all(len(r) == 0 for r in b.records)


@pytest.mark.parametrize("dynamics", ["exact", "rk4"])
@pytest.mark.parametrize("h", [0.05, 1.0])
def test_float_model_of_the_shift_is_the_casadi_model(dynamics, h):
    """The warm-start shift propagates the last state with a float twin of
    the NLP's model; the oracle is CasADi's own evaluation of that model
    (the prediction the NLP makes), bit for bit, on random states and
    controls (small and large turns, the |h omega / 2| = 0.25 branch
    point, omega = 0)."""
    from zfl_analysis.systems.controllers.nmpc_problem import (_model,
                                                               _model_float)
    rng = np.random.default_rng(12)
    n = 4000
    S = np.column_stack([rng.normal(0, 10, (n, 3)), rng.uniform(-1, 1, (n, 2))])
    S[:50, 2] = rng.normal(0, 1e4, 50)
    U = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-12, 12, n)])
    U[:400, 1] = rng.normal(0, 1e-3, 400)
    U[400:420, 1] = 0.0
    U[420:440, 1] = 0.5 / h
    want = np.asarray(_model(h, dynamics).map(n)(S.T, U.T)).T
    f = _model_float(h, dynamics)
    got = np.array([f(*s[:3], *u) for s, u in zip(S.tolist(), U.tolist())])
    assert np.array_equal(got, want)
