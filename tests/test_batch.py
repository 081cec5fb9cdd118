"""The lock-step batch simulator against the per-run path (the oracle).

Every run of ``zfl.run_batch`` must equal ``zfl.run`` with the same seed,
noise, initial pose and options to 1e-12 (docs/method.md, "Lock-step
batch simulation"); the building blocks' vectorised paths must equal
their scalar versions bit for bit where the same operations are done.
"""
import dataclasses
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.metrics import tracking_metrics, tracking_metrics_rows
from zfl_analysis.noise import wheel_noise_rows
from zfl_analysis.systems.batch import RowwiseBatch, batch_evaluator
from zfl_analysis.systems.protocols import HasBatch

ATOL = 1e-12
LOCKSTEP = ("zfl", "fl1", "fl2", "flpid", "kanayama", "purepursuit")
NOISES = ["none", "low", "high"]


def _short(name, T=6.0, **kw):
    sc = zfl.scenario(name, **kw)
    return dataclasses.replace(sc, T=min(T, sc.T))


def assert_run_equal(batch_run, ref):
    """A batch's RunResult equals zfl.run's (response, metrics, info)."""
    a, b = batch_run.response, ref.response
    assert a.output_labels == b.output_labels
    assert a.state_labels == b.state_labels
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.inputs, b.inputs)
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=0, atol=ATOL)
    np.testing.assert_allclose(a.states, b.states, rtol=0, atol=ATOL)
    assert a.params == b.params
    assert batch_run.metrics.keys() == ref.metrics.keys()
    for k, v in ref.metrics.items():
        if not k.endswith("_ms"):               # NMPC wall-clock timings
            assert batch_run.metrics[k] == pytest.approx(v, rel=0, abs=ATOL)
    assert (batch_run.controller, batch_run.seed, batch_run.noise) == (
        ref.controller, ref.seed, ref.noise)
    assert batch_run.info == ref.info


# ------------------------------------------------------- the per-run oracle
@pytest.mark.parametrize("scenario", zfl.SCENARIOS)
@pytest.mark.parametrize("name", LOCKSTEP)
def test_every_run_equals_zfl_run(name, scenario):
    sc = _short(scenario)
    seeds = [3, 4, 5]
    res = zfl.run_batch(name, sc, seeds=seeds, noise=NOISES)
    assert len(res) == 3
    for i, (seed, noise) in enumerate(zip(seeds, NOISES)):
        assert_run_equal(res[i], zfl.run(name, sc, noise=noise, seed=seed))


def test_a_full_length_high_noise_batch_equals_zfl_run():
    # the loop's whole length, where a few-ulp difference would have grown
    res = zfl.run_batch("zfl", "circle", seeds=[0, 11], noise="high")
    for i, seed in enumerate([0, 11]):
        assert_run_equal(res[i], zfl.run("zfl", "circle", noise="high",
                                         seed=seed))


@pytest.mark.xdist_group("batch_fallback")
def test_nmpc_lockstep_equals_zfl_run():
    sc = _short("line", T=1.5)
    res = zfl.run_batch("nmpc", sc, seeds=[0, 1], noise=["low", "high"])
    for i, noise in enumerate(["low", "high"]):
        ref = zfl.run("nmpc", sc, noise=noise, seed=i)
        assert_run_equal(res[i], ref)
        assert res[i].statistics["solver_status"] == \
            ref.statistics["solver_status"]


@pytest.mark.xdist_group("batch_fallback")
def test_p3dx_plant_lockstep_equals_zfl_run():
    pytest.importorskip("mujoco")
    sc = _short("circle", T=1.0)
    res = zfl.run_batch("zfl", sc, seeds=[0, 1], noise="high", plant="p3dx")
    for i in range(2):
        assert_run_equal(res[i], zfl.run("zfl", sc, noise="high", seed=i,
                                         plant="p3dx"))


def test_real_robot_configuration():
    sc = zfl.scenario("circle", real_robot=True)          # h = 1 s
    assert sc.h == 1.0
    for name, opts in (("zfl", {"omega_max": "rpm"}),
                       ("kanayama", {"omega_max": "rpm", "K_x": 0.5,
                                     "K_y": 4.0, "K_theta": 4.0})):
        res = zfl.run_batch(name, sc, seeds=[1, 2], noise="high",
                            options=opts)
        for i, seed in enumerate([1, 2]):
            assert_run_equal(res[i], zfl.run(name, sc, noise="high",
                                             seed=seed, **opts))


# ------------------------------------------------------------ parameter sets
@pytest.mark.parametrize("name,options", [
    ("zfl", [{"omega_max": 1.0}, {"omega_max": 2.5}, {"omega_max": "rpm"},
             {}]),
    ("zfl", [{"p": 1}, {"p": 2}, {"p": 4, "omega_max": 3.0}, {"p": 7.5}]),
    ("kanayama", [{"K_x": 1.0}, {"K_y": 10.0, "omega_max": 2.0},
                  {"K_theta": 3.0}, {"v_min": -0.5}]),
    ("purepursuit", [{"lookahead_time": 0.3}, {"lookahead_time": 1.0},
                     {"v_max": 0.3}, {}]),
    ("flpid", [{"kp_omega": (1.0, 3.0)}, {"e_scale_v": 2.0}, {}, {}]),
    ("fl2", [{"type_reducer": "km"}, {"fou_shrink": 0.3}, {}, {}]),
])
def test_mixed_option_lists_equal_the_per_run_runs(name, options):
    sc = _short("lemniscate")
    res = zfl.run_batch(name, sc, seeds=[0, 1, 2, 3], noise="low",
                        options=options)
    # run-time-parameter differences do not split the lock-step group
    assert len(res._groups) == 1
    for i, opts in enumerate(options):
        assert_run_equal(res[i], zfl.run(name, sc, noise="low", seed=i,
                                         **opts))


def test_options_that_build_different_systems_are_grouped():
    # composed=True builds an interconnect (no batch(): the row fallback)
    sc = _short("circle", T=3.0)
    options = [{}, {"composed": True}, {"omega_max": 2.0}]
    res = zfl.run_batch("zfl", sc, seeds=[0, 1, 2], noise="high",
                        options=options)
    assert len(res._groups) == 2
    for i, opts in enumerate(options):
        assert_run_equal(res[i], zfl.run("zfl", sc, noise="high", seed=i,
                                         **opts))


def test_per_run_params_and_initial_poses():
    sc = _short("circle")
    poses = np.array([[5.25, 4.0, -math.pi], [4.0, 3.0, 0.5],
                      [6.0, 5.0, 2.0]])
    params = [{"wheel_speed_limit": 8.0}, None, {"omega_max": 1.5}]
    res = zfl.run_batch("zfl", sc, seeds=7, noise="high",
                        initial_poses=poses, params=params)
    for i in range(3):
        sc_i = dataclasses.replace(sc, initial_pose=tuple(poses[i]))
        assert_run_equal(res[i], zfl.run("zfl", sc_i, noise="high", seed=7,
                                         params=params[i]))
    assert list(res.metrics[["x0", "y0", "theta0"]].iloc[1]) == [4.0, 3.0,
                                                                 0.5]


# ------------------------------------------------------------- the result
def test_batch_result_table_iteration_and_arrays():
    sc = _short("line")
    res = zfl.run_batch("fl1", sc, seeds=range(4), noise="low",
                        options=[{"omega_max": w} for w in (1, 2, 3, 4)])
    assert len(res) == 4 and len(list(res)) == 4
    table = res.metrics
    assert list(table.index) == [0, 1, 2, 3]
    assert list(table["seed"]) == [0, 1, 2, 3]
    assert list(table["omega_max"]) == [1, 2, 3, 4]
    assert set(zfl.metrics.PAPER_METRICS) <= set(table.columns)
    assert res.outputs.shape == (4, 9, len(sc.timepts))
    np.testing.assert_array_equal(res.signal("x")[2], res[2].signal("x"))
    np.testing.assert_array_equal(res[-1].response.outputs,
                                  res[3].response.outputs)
    for i, run in enumerate(res):
        assert isinstance(run, zfl.RunResult)
        assert table.loc[i, "IAE_D"] == run.metrics["IAE_D"]
    with pytest.raises(IndexError, match="run 4 out of range"):
        res[4]


def test_keep_metrics_keeps_the_same_metrics_and_no_trajectories():
    sc = _short("circle")
    full = zfl.run_batch("zfl", sc, seeds=range(3), noise="high")
    lean = zfl.run_batch("zfl", sc, seeds=range(3), noise="high",
                         keep="metrics")
    assert lean.outputs is None
    assert lean.metrics.equals(full.metrics)
    with pytest.raises(ValueError, match="keep='metrics'"):
        lean[0]


# ------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("kwargs,error,match", [
    (dict(seeds=[1, 2, 3], noise=["low", "high"]), ValueError,
     "seeds has 3, noise has 2"),
    (dict(seeds=[]), ValueError, "seeds is empty"),
    (dict(seeds=[0, -1]), ValueError, "run 1: seed must be non-negative"),
    (dict(seeds="0"), TypeError, "seeds must be"),
    (dict(noise=["low", "loud"]), ValueError, "run 1: .*noise level"),
    (dict(options={"omega_mx": 1.0}), TypeError, "run 0: .*omega_mx"),
    (dict(seeds=[0, 1], options=[{}, {"omega_max": -1.0}]), ValueError,
     "run 1: .*omega_max"),
    (dict(params={"wheel_limit": 2}), ValueError,
     "run 0: unknown params \\['wheel_limit'\\]"),
    (dict(initial_poses=[[0, 0, 0], [np.nan, 0, 0]]), ValueError,
     "run 1: initial pose .* finite"),
    (dict(initial_poses=[[0, 0, 0], [1e9, 0, 0]]), ValueError,
     "run 1: initial pose x = 1000000000.0 m is out of range"),
    (dict(initial_poses=[[0, 0]]), ValueError, "shape \\(3,\\) or \\(N, 3\\)"),
    (dict(options=[{}, 3]), TypeError, "options\\[1\\] must be a dict"),
    (dict(keep="some"), ValueError, "keep"),
])
def test_bad_inputs_give_clear_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        zfl.run_batch("zfl", _short("line", T=1.0), **kwargs)


@pytest.mark.parametrize("name", ["zfl", "kanayama", "purepursuit", "flpid"])
def test_a_non_finite_input_names_the_run_block_time_and_signal(name):
    ctrl = zfl.controller(name, **({"scenario": "circle"} if name in (
        "kanayama", "purepursuit", "flpid") else {}))
    ev = ctrl.batch(3, [dict(ctrl.params)] * 3)
    U = np.tile([1.0, 1.0, 0.0, 0.0, 0.0], (3, 1))
    U[2, 4] = np.nan
    X = np.zeros((3, ctrl.nstates))
    with pytest.raises(ValueError, match=f"run 2: {name}: at t = 0.5 s, "
                       "pose theta must be finite, got nan"):
        ev.output(0.5, X, U)


def test_a_non_finite_plant_signal_names_the_run():
    plant = zfl.unicycle(dt=0.05)
    ev = plant.batch(2, [dict(plant.params)] * 2)
    U = np.zeros((2, 4))
    U[1, 2] = np.inf
    with pytest.raises(ValueError, match="run 1: unicycle: input dwr must be"
                       " finite at t = 0.1 s"):
        ev.dynamics(0.1, np.zeros((2, 3)), U)


# --------------------------------------------------- the vectorised pieces
def test_blocks_offer_the_batch_protocol():
    for name in LOCKSTEP:
        ctrl = zfl.controller(name, **({"scenario": "circle"} if name in (
            "kanayama", "purepursuit", "flpid") else {}))
        assert isinstance(ctrl, HasBatch), name
    assert isinstance(zfl.unicycle(dt=0.05), HasBatch)
    # NMPC and the MuJoCo plant have their own lock-step evaluators
    nmpc = zfl.controller("nmpc", scenario=_short("line", T=1.0))
    assert isinstance(nmpc, HasBatch)
    assert not isinstance(batch_evaluator(nmpc, 2, [{}, {}]), RowwiseBatch)
    # a system without batch() (an interconnect) gets the row fallback
    composed = zfl.controller("zfl", composed=True)
    assert not isinstance(composed, HasBatch)
    assert isinstance(batch_evaluator(composed, 2, [{}, {}]), RowwiseBatch)


@pytest.mark.parametrize("name", ["zfl", "fl1", "fl2"])
def test_map_rows_are_bit_identical_to_evaluate(name):
    rng = np.random.default_rng(5)
    X = np.column_stack([rng.uniform(0, 4, 2000),
                         rng.uniform(-math.pi, math.pi, 2000)])
    X[:5] = [[0, 0], [0, math.pi], [1e-12, 1.0], [10, -3], [0.3, 0.0]]
    fmap = zfl.fuzzy_map(name)
    one = np.array([fmap.evaluate(*x) for x in X.tolist()])
    np.testing.assert_array_equal(fmap.rows(X), one)


def test_dh_and_step_vectorised_equal_their_scalar_versions():
    from zfl_analysis.systems.tracking_error import _error
    from zfl_analysis.systems.unicycle import _step
    rng = np.random.default_rng(6)
    P = rng.uniform(-20, 20, (3000, 5))
    D, phi = zfl.tracking_error(*P.T)
    ref = np.array([_error(*p) for p in P.tolist()])
    np.testing.assert_array_equal(np.column_stack([D, phi]), ref)
    S = zfl.systems.unicycle_step(*P.T, 0.05)
    ref = np.array([_step(*p, 0.05) for p in P.tolist()])
    np.testing.assert_array_equal(np.column_stack(S), ref)


def test_plant_batch_equals_the_per_run_update_with_the_clip():
    plant = zfl.unicycle(dt=0.1)
    rng = np.random.default_rng(7)
    X = rng.uniform(-3, 3, (500, 3))
    U = np.column_stack([rng.uniform(-2, 2, 500), rng.uniform(-9, 9, 500),
                         rng.normal(size=500), rng.normal(size=500)])
    params = [dict(plant.params, wheel_speed_limit=w)
              for w in rng.choice([4.0, 12.0, None], 500)]
    got = plant.batch(500, params).dynamics(0.0, X, U)
    ref = np.array([plant.dynamics(0.0, X[i], U[i], params[i])
                    for i in range(500)])
    np.testing.assert_array_equal(got, ref)


def test_metrics_and_noise_rows_are_bit_identical():
    t = np.arange(301) * 0.05
    rng = np.random.default_rng(8)
    S = [rng.normal(size=(50, 301)) for _ in range(6)]
    rows = tracking_metrics_rows(t, *S)
    for i in range(50):
        ref = tracking_metrics(t, *(s[i] for s in S[:4]), v=S[4][i],
                               omega=S[5][i])
        assert {k: rows[k][i] for k in ref} == ref
    levels, seeds = ["none", "low", "high", 0.3], [0, 5, 5, 9]
    noise = wheel_noise_rows(t, levels, seeds)
    for i, (level, seed) in enumerate(zip(levels, seeds)):
        np.testing.assert_array_equal(noise[i],
                                      zfl.wheel_noise(t, level, seed=seed))


# ------------------------------------------------- the grid runner's entry
def test_run_tasks_batched_equals_run_task():
    from zfl_analysis.paper.reproduce.batch_runner import (batch_key,
                                                           run_tasks_batched)
    from zfl_analysis.paper.reproduce.grid import build_tasks
    from zfl_analysis.paper.reproduce.runner import run_task
    tasks = [t for t in build_tasks(["zfl", "kanayama"], ["line"], 2)]
    groups = {}
    for task in tasks:
        groups.setdefault(batch_key(task), []).append(task)
    assert len(groups) == 2
    for group in groups.values():
        for got, task in zip(run_tasks_batched(group), group):
            ref = run_task(task)
            assert got.task is task
            assert got.metrics.keys() == ref.metrics.keys()
            assert got.statistics == ref.statistics
            for k, v in ref.metrics.items():
                assert got.metrics[k] == pytest.approx(v, rel=0, abs=ATOL), k


def test_lockstep_dh_equals_the_scalar_dh_on_and_near_the_target():
    from zfl_analysis.systems.tracking_error import _error, _error_rows
    rng = np.random.default_rng(9)
    P = rng.uniform(-5, 5, (500, 5))
    P[:3, 2:4] = P[:3, :2]                    # on the target: D = 0
    P[3, 2] = P[3, 0] + 1e-150                # squares underflow
    P[4, 2:4] = P[4, :2] + 1e-10              # below D_MIN
    P[5] = [1.0, 0.0, 2.0, 0.0, 0.0]          # target exactly behind
    D, phi = _error_rows(*(P[:, j].copy() for j in range(5)))
    ref = np.array([_error(*p) for p in P.tolist()])
    np.testing.assert_array_equal(np.column_stack([D, phi]), ref)
    D, phi = _error_rows(*(P[3:5, j].copy() for j in range(5)))
    np.testing.assert_array_equal(np.column_stack([D, phi]), ref[3:5])
