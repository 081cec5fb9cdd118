"""The lock-step batch of the MuJoCo plant against the per-run plant.

Oracle: whole closed-loop runs of ``zfl.run(..., plant="p3dx")`` (the
per-run plant inside the fused simulator). Each run's plant inputs (the
controller's ``v, omega`` and the noise ``dwr, dwl``) are replayed through
``plant.batch(n, params)``; every row must reproduce that run's recorded
plant states and poses to 1e-12 (they are equal bit for bit: the batch
does the same MuJoCo calls on its own ``MjData`` per loop). The runs differ
in controller, reference, noise, the run-time ``wheel_speed_limit`` and
the control period (5 and 100 physics steps per period), so a row that
read another row's data, params or substeps would fail.
"""
import numpy as np
import pytest

pytest.importorskip("mujoco")

import zfl_analysis as zfl  # noqa: E402
from zfl_analysis.signals import PLANT_INPUTS  # noqa: E402
from zfl_analysis.systems.p3dx import P3DXPlant, p3dx_plant  # noqa: E402

TOL = 1e-12


def _recorded(res, nstates):
    """The plant's inputs (T, 4), states (T, nstates) and poses (T, 3)."""
    r = res.response
    sig = dict(zip(r.output_labels, r.outputs))
    sig.update(zip(r.input_labels, r.inputs))
    U = np.stack([sig[s] for s in PLANT_INPUTS], axis=1)
    labels = r.state_labels
    first = labels.index(f"{res.info['plant']}_time")
    X = r.states[first:first + nstates].T
    Y = np.stack([sig[s] for s in ("x", "y", "theta")], axis=1)
    return U, X, Y


def _replay(plant, runs, params):
    """Drive one batch with the runs' recorded inputs; max |difference|."""
    n = len(runs)
    rec = [_recorded(res, plant.nstates) for res in runs]
    T = rec[0][0].shape[0]
    b = plant.batch(n, params)
    X = np.stack([x[0] for _, x, _ in rec])
    worst = 0.0
    for k in range(T):
        U = np.stack([u[k] for u, _, _ in rec])
        Y = b.output(k * plant.dt, X, U)
        worst = max(worst, np.abs(Y - np.stack([y[k] for _, _, y in rec]))
                    .max(), np.abs(X - np.stack([x[k] for _, x, _ in rec]))
                    .max())
        if k + 1 < T:
            X = b.dynamics(k * plant.dt, X, U)
    return worst


@pytest.fixture(scope="module")
def plant():
    return p3dx_plant(dt=0.05)


@pytest.fixture(scope="module")
def runs_50ms():
    """Recorded per-run runs at h = 0.05 s on the line (141 steps)."""
    return {
        "zfl none": zfl.run("zfl", "line", plant="p3dx"),
        "kanayama high 1": zfl.run("kanayama", "line", noise="high", seed=1,
                                   plant="p3dx"),
        "fl1 low 2": zfl.run("fl1", "line", noise="low", seed=2,
                             plant="p3dx"),
        "zfl high 3, clip 3 rad/s": zfl.run(
            "zfl", "line", noise="high", seed=3, plant="p3dx",
            params={"wheel_speed_limit": 3.0}),
    }


def test_plant_is_an_nlsys_with_batch(plant):
    assert isinstance(plant, P3DXPlant)
    assert isinstance(plant, zfl.systems.p3dx.ct.NonlinearIOSystem)
    assert callable(plant.batch)


def test_rows_equal_the_per_run_plant(plant, runs_50ms):
    runs = list(runs_50ms.values())
    params = [plant.params] * 3 + [{**plant.params, "wheel_speed_limit": 3.0}]
    assert _replay(plant, runs, params) <= TOL
    # the clip is honoured per loop: the clipped run really differs
    clipped, free = runs_50ms["zfl high 3, clip 3 rad/s"], zfl.run(
        "zfl", "line", noise="high", seed=3, plant="p3dx")
    assert np.abs(clipped.signal("x") - free.signal("x")).max() > 1e-3


def test_loops_are_independent_of_their_order_and_count(plant, runs_50ms):
    runs = list(runs_50ms.values())[:3]
    # reversed, a loop repeated, a batch of one
    assert _replay(plant, runs[::-1] + [runs[0]], [plant.params] * 4) <= TOL
    assert _replay(plant, runs[1:2], [{}]) <= TOL


def test_threads_do_not_change_a_bit(plant, runs_50ms):
    runs = list(runs_50ms.values())[:3]
    threaded = p3dx_plant(dt=0.05, batch_threads=2)
    assert threaded.batch(3, [{}] * 3).threads == 2
    assert _replay(threaded, runs, [{}] * 3) <= TOL
    assert plant.batch(3, [{}] * 3, threads=3).threads == 3
    assert plant.batch(1, [{}], threads=4).threads == 1   # <= n
    with pytest.raises(ValueError, match="threads must be a positive"):
        plant.batch(2, [{}, {}], threads=0)
    with pytest.raises(ValueError, match="batch_threads must be a positive"):
        p3dx_plant(batch_threads=1.5)


def test_rows_equal_the_per_run_plant_at_h_1s():
    """The real-robot configuration: 100 physics steps per period."""
    slow = p3dx_plant(dt=1.0)
    assert slow.physics.substeps == 100
    runs = [zfl.run("zfl", "circle", real_robot=True, plant="p3dx",
                    noise=noise, seed=4, omega_max="rpm")
            for noise in ("none", "high")]
    assert _replay(slow, runs, [slow.params] * 2) <= TOL


def test_a_batch_of_ten_from_distinct_starts(plant):
    """Open-loop commands from ten poses: each row = its own per-run run."""
    import control as ct
    rng = np.random.default_rng(5)
    n, T = 10, 40
    poses = rng.uniform([-1, -1, -np.pi], [1, 1, np.pi], (n, 3))
    U = np.zeros((n, 4, T))
    U[:, 0] = rng.uniform(-0.3, 0.6, (n, T))
    U[:, 1] = rng.uniform(-2, 2, (n, T))
    U[:, 2:] = rng.normal(0, 0.5, (n, 2, T))
    t = np.arange(T) * plant.dt
    b = plant.batch(n, [plant.params] * n)
    X = np.array([plant.state_from_pose(p) for p in poses])
    ref = [ct.input_output_response(plant, t, U[i], X[i]) for i in range(n)]
    for k in range(T - 1):
        X = b.dynamics(t[k], X, U[:, :, k])
        want = np.array([r.states[:, k + 1] for r in ref])
        assert np.abs(X - want).max() <= TOL, k
    Y = b.output(t[-1], X, U[:, :, -1])
    assert np.abs(Y - np.array([r.outputs[:, -1] for r in ref])).max() <= TOL


# --- errors ------------------------------------------------------------------

@pytest.mark.parametrize("n", [0, -1, 2.5, True, "3", None])
def test_bad_n_is_refused(plant, n):
    with pytest.raises(ValueError, match=r"p3dx\.batch: n must be a positive "
                                         "integer"):
        plant.batch(n, [])


def test_bad_params_are_refused_naming_the_loop(plant):
    with pytest.raises(TypeError, match="sequence of 2 dicts"):
        plant.batch(2, plant.params)
    with pytest.raises(ValueError, match="params has 1 entries for n = 2"):
        plant.batch(2, [plant.params])
    with pytest.raises(TypeError, match=r"params\[1\] must be a dict"):
        plant.batch(2, [plant.params, 3.0])
    with pytest.raises(ValueError, match=r"params\[1\] \(loop 1\).*"
                                         "wheel_speed_limit"):
        plant.batch(2, [plant.params, {"wheel_speed_limit": -1.0}])


def test_bad_arrays_are_refused_naming_loop_signal_and_time(plant):
    b = plant.batch(2, [{}, {}])
    X = np.array([plant.state_from_pose((0, 0, 0))] * 2)
    U = np.zeros((2, 4))
    with pytest.raises(ValueError, match=r"X must have shape \(2, 60\)"):
        b.dynamics(0.0, X[:1], U)
    with pytest.raises(ValueError, match=r"U must have shape \(2, 4\)"):
        b.dynamics(0.0, X, U[:, :2])
    with pytest.raises(ValueError, match=r"X must have shape"):
        b.output(0.0, X[0], U)
    U[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"p3dx \(loop 1 of a batch of 2\): "
                                         r"input dwl must be finite at "
                                         r"t = 0\.25 s"):
        b.dynamics(0.25, X, U)
    U[1, 3] = 0.0
    X[0, plant.state_labels.index("qvel_left")] = np.inf
    with pytest.raises(ValueError, match=r"loop 0 of a batch of 2\): state "
                                         r"qvel_left must be finite"):
        b.dynamics(0.0, X, U)


def test_divergence_names_the_loop(plant, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)           # where MuJoCo would log warnings
    X = np.array([plant.state_from_pose((0, 0, 0))] * 3)
    X[1, plant.state_labels.index("qvel_root_vx")] = 1e300
    for threads in (1, 3):
        b = plant.batch(3, [{}] * 3, threads=threads)
        with pytest.raises(ValueError, match=r"loop 1 of a batch of 3\): "
                                             "the physics diverged"):
            b.dynamics(0.0, X, np.zeros((3, 4)))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
