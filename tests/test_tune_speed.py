"""The population batches of pure pursuit and FL-PID (issue 13, speed).

Their speed-ups must not move a bit, so the oracles are the scalar paths
the per-run simulation takes: ``Scenario.reference(float(t))`` for the
vectorised look-ahead preview, ``MamdaniInference.evaluate_one`` row by
row for the vectorised exact centroid, and ``zfl.run`` of each candidate
for a whole population batch (on the B-spline, whose reference sum is
where a vector call can round differently).
"""
from dataclasses import replace

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import MamdaniInference, mamdani
from zfl_analysis.scenarios import Scenario
from zfl_analysis.systems.controllers import controller_spec


@pytest.mark.parametrize("name", ["line", "circle", "lemniscate",
                                  "bspline1", "bspline2"])
def test_reference_each_is_the_scalar_call(name):
    """Element i of reference_each is reference(t_i) bit for bit, inside
    the run, at its ends and beyond them (a B-spline held there)."""
    sc = zfl.scenario(name)
    rng = np.random.default_rng(3)
    t = np.concatenate([rng.uniform(-2.0, sc.T + 8.0, 300),
                        [0.0, sc.T, sc.T + 0.05, 7.3 + 0.35]])
    x, y = sc.reference_each(t)
    want = np.array([[float(v) for v in sc.reference(float(s))]
                     for s in t])
    np.testing.assert_array_equal(np.column_stack([x, y]), want)


def test_reference_each_of_a_user_path():
    """A path without position_each: one scalar call per time."""
    class Wave:
        def position(self, t):
            return np.asarray(t) * 0.1, np.sin(np.asarray(t))

    sc = Scenario("wave", T=1.0, h=0.5, initial_pose=(0, 0, 0), path=Wave())
    x, y = sc.reference_each([0.0, 0.25, 2.0])
    np.testing.assert_array_equal(x, [0.0, 0.025, 0.2])
    assert y[2] == float(np.sin(2.0))
    with pytest.raises(ValueError, match="t"):
        sc.reference_each([0.0, float("nan")])


def _observations(engine, n, rng):
    """Random points, every pair of antecedent vertices (where grades are
    0 or 1 and levels tie), and points on a coarse lattice."""
    v = np.unique(np.concatenate([t.ravel() for t in engine.input_tri]))
    lattice = np.array(np.meshgrid(v, v)).reshape(2, -1).T
    X = rng.uniform(-1.0, 1.0, (n, 2))
    return np.concatenate([X, lattice, np.round(X * 6) / 6])


def test_evaluate_rows_is_evaluate_one_flpid():
    """FL-PID's gain scheduler: every row bit for bit evaluate_one."""
    engine = controller_spec("flpid").build().engine
    X = _observations(engine, 400, np.random.default_rng(1))
    want = np.array([engine.evaluate_one(x) for x in X.tolist()])
    np.testing.assert_array_equal(engine.evaluate_rows(X), want)


def test_evaluate_rows_is_evaluate_one_overlapping_terms():
    """An engine whose output terms overlap three deep, with shoulders,
    a degenerate (vertical) side, a term reaching outside the universe and
    repeated rules: side-side crossings and levels at every height."""
    ins = [[(-1, -1, 0), (-1, 0, 1), (0, 1, 1), (-0.5, 0.2, 0.9)]] * 2
    outs = [[(0, 0, 2), (0.5, 1.5, 3), (1, 2, 2), (1.8, 3, 4.5),
             (2.5, 4, 4)]]
    rng = np.random.default_rng(5)
    ante = [[i, j] for i in range(4) for j in range(4)] + [[1, 1], [3, 0]]
    cons = rng.integers(0, 5, (len(ante), 1)).tolist()
    engine = MamdaniInference(ins, outs, ante, cons, universes=[(0.0, 4.0)])
    X = _observations(engine, 600, rng)
    want = np.array([engine.evaluate_one(x) for x in X.tolist()])
    got = engine.evaluate_rows(X)
    np.testing.assert_array_equal(got, want)
    # the plain batch path agrees to rounding only (and is not used)
    np.testing.assert_allclose(engine(X), want, rtol=0, atol=1e-12)


def test_evaluate_rows_names_the_empty_observation():
    engine = MamdaniInference([[(0, 0.5, 1)]], [[(0, 0.5, 1)]], [[0]], [[0]])
    with pytest.raises(ValueError, match="no rule fires.*x1.*2.0"):
        engine.evaluate_rows(np.array([[0.5], [2.0]]))


POPULATIONS = {
    "purepursuit": [{"lookahead_time": t} for t in (0.3, 1.0, 2.5, 1.0)],
    "flpid": [{"e_scale_v": a, "de_scale_v": b, "e_scale_omega": c,
               "de_scale_omega": d}
              for a, b, c, d in ((1.0, 1.0, 1.0, 1.0), (0.3, 4.0, 2.0, 0.5),
                                 (6.0, 0.2, 0.5, 12.0), (2.0, 2.0, 0.7, 3.0),
                                 (0.6, 0.4, 3.0, 1.5))],
}
# five FL-PID loops: 10 scheduler observations a step, the array path of
# evaluate_rows (fewer go row by row)
assert 2 * len(POPULATIONS["flpid"]) >= mamdani._ROWS_MIN


@pytest.mark.parametrize("name", sorted(POPULATIONS))
def test_population_batch_is_per_run_on_the_bspline(name):
    """Row i of a population batch equals zfl.run of candidate i, bit for
    bit, on the first 8 s of B-spline 1 (the line is
    tests/test_tune_batch.py's), with the look-ahead points tabled and
    not."""
    cands = POPULATIONS[name]
    sc = replace(zfl.scenario("bspline1"), T=8.0)
    spec = controller_spec(name)
    # built on the first 4 s: pure pursuit's preview table covers those
    # steps, the per-step path the rest
    half = replace(sc, T=4.0)
    extra = {"scenario": half, "dt": sc.h} if spec.needs_scenario else {}
    res = zfl.run_batch(spec.build(**extra), sc, noise="low",
                        seeds=[4] * len(cands), params=cands)
    assert len(res._groups) == 1
    iae = []
    for i, cand in enumerate(cands):
        ref = zfl.run(name, sc, noise="low", seed=4, **cand)
        np.testing.assert_array_equal(res[i].response.outputs,
                                      ref.response.outputs)
        iae.append(ref.metrics["IAE_D"])
    # the candidates differ (else the test could not fail)
    assert len(set(np.round(iae, 9))) == len({str(c) for c in cands})


def test_start_poses_of_a_path_are_one_batch_with_per_run_objectives():
    """tune runs the start-pose draws of one path as one lock-step batch:
    every per-scenario objective it records is still zfl.run's metric of
    that candidate from that pose, with two seeds (the seed-mean) and a
    second path between the poses (the groups keep the columns' order)."""
    from zfl_analysis.tuning.tune import _pose_groups

    line = replace(zfl.scenario("line"), T=4.0)
    circle = replace(zfl.scenario("circle"), T=4.0)
    scens = [replace(line, initial_pose=(3.0, 3.4, -2.5)),
             replace(circle, initial_pose=(5.2, 3.0, 1.0)),
             replace(line, initial_pose=(3.3, 2.9, -3.0))]
    assert _pose_groups(scens) == [[0, 2], [1]]
    res = zfl.tune("purepursuit", scenarios=scens, budget=60, seeds=(0, 3),
                   noise="low", seed=2)
    hist = res.history
    cols = [c for c in hist.columns if isinstance(c, type(line))]
    assert cols == scens
    for i in (0, 7, len(hist) - 1):
        opts = {"lookahead_time": hist["lookahead_time"].iloc[i]}
        want = [np.mean([zfl.run("purepursuit", sc, noise="low", seed=s,
                                 **opts).metrics["IAE_D"] for s in (0, 3)])
                for sc in scens]
        np.testing.assert_array_equal(hist[cols].iloc[i].to_numpy(float),
                                      want)
    assert len(set(hist[cols[0]].round(9))) > 3    # candidates differ
