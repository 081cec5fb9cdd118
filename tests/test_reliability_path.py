"""Z-FL's reliability path (issue 14 item 3): R* by measurement age.

Oracles: the fixed-reliability controllers ("A" for age 0, "U" for age 1,
"S" from age 2 on) bit for bit, per step, in a closed loop and in the
lock-step batch; the reliability distance d_i(R*) of eq. 14 worked by
hand from the triangles (docs/method.md §5 items 3-4); the hand
implementation of the whole of §5 (tests/_zfl_reference.py) for one
observation with R* = A.
"""
import dataclasses
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy.sparse import fill_gaps, sparsify

from _zfl_reference import TRI_A, W6, hand_zfl, rb_fixture  # noqa: F401

BY_AGE = ("A", "U", "S")


@pytest.fixture(scope="module")
def controllers():
    return {"age": zfl.controller("zfl", reliability_by_age=BY_AGE),
            **{r: zfl.controller("zfl", observation_reliability=r)
               for r in BY_AGE}}


@pytest.fixture(scope="module")
def inputs():
    rng = np.random.default_rng(14)
    U = np.column_stack([rng.uniform(-2, 2, (40, 4)),
                         rng.uniform(-3.1, 3.1, 40)])
    U[:4, :2] = U[:4, 2:4]                       # D = 0: at the cores
    return U


def test_age_selects_the_fixed_controllers_bit_for_bit(controllers, inputs):
    ctrl = controllers["age"]
    assert ctrl.input_labels[-1] == "meas_age"
    for age, fixed in ((0, "A"), (1, "U"), (2, "S"), (3, "S"), (50, "S")):
        for u in inputs:
            got = ctrl.output(0.0, None, np.append(u, float(age)))
            want = controllers[fixed].output(0.0, None, u)
            assert np.array_equal(got, want), (age, u)


def test_reliability_distance_by_hand(rb):
    # Table 1's antecedents are all U = (0.7, 0.85, 1): alpha-cut
    # [0.7 + 0.15 a, 1 - 0.15 a] on level a. A = (0.9, 1, 1):
    # [0.9 + 0.1 a, 1], ends differing by 0.2 - 0.05 a and 0.15 a;
    # S = (0.2, 0.5, 0.8): [0.2 + 0.3 a, 0.8 - 0.3 a], by 0.5 - 0.15 a and
    # 0.2 + 0.15 a. Half their sum, averaged over a = 0, 0.1, ..., 1 (mean
    # a = 1/2): 0.125 (A), 0.35 (S) per input; the two inputs combined
    # Euclidean (sqrt 2).
    want = {"A": math.sqrt(2) * 0.5 * (0.2 + 0.1 / 2),
            "U": 0.0, "S": math.sqrt(2) * 0.5 * 0.7}
    engine = zfl.fuzzy_map("zfl", rule_base=rb).engine
    for term, d in want.items():
        dist, zero = engine.reliability_distances[term]
        assert dist.shape == (153,) and zero == (d == 0)
        np.testing.assert_allclose(dist, d, rtol=1e-13, atol=1e-15)


def test_one_step_with_A_by_the_hand_implementation(rb):
    fmap = zfl.fuzzy_map("zfl", rule_base=rb)           # R* = U by default
    for D, phi in ((0.4, 0.0), (0.73, 0.31), (1.9, -2.2)):
        got = fmap.evaluate(D, phi, reliability="A")
        want = hand_zfl(D, math.degrees(phi), 4, obs_rel=TRI_A)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
        assert got == zfl.fuzzy_map(
            "zfl", rule_base=rb, observation_reliability="A").evaluate(D, phi)


def test_closed_loop_and_batch(controllers):
    sc = dataclasses.replace(zfl.scenario("circle"), T=2.0)
    fixed = zfl.run("zfl", sc, noise="low", seed=2,
                    observation_reliability="A")
    by_age = zfl.run("zfl", sc, noise="low", seed=2,
                     reliability_by_age=BY_AGE)      # meas_age held at 0
    assert np.array_equal(fixed.response.outputs, by_age.response.outputs)
    inter = zfl.run("zfl", sc, noise="low", seed=2, method="interconnect",
                    reliability_by_age=BY_AGE)
    np.testing.assert_allclose(inter.response.outputs,
                               fixed.response.outputs, rtol=0, atol=1e-12)
    batch = zfl.run_batch("zfl", sc, seeds=[1, 2], noise="low",
                          options={"reliability_by_age": BY_AGE})
    assert np.array_equal(batch[1].response.outputs,
                          by_age.response.outputs)


def test_batch_rows_follow_each_age(controllers, inputs):
    # the lock-step evaluator, driven directly with per-row ages
    ctrl = controllers["age"]
    ages = np.array([0, 1, 2, 7] * 10, dtype=float)
    U = np.column_stack([inputs, ages])
    got = ctrl.batch(len(U), [ctrl.params] * len(U)).output(0.0, None, U)
    for u, row in zip(U, got):
        fixed = BY_AGE[min(int(u[5]), 2)]
        assert np.array_equal(row, controllers[fixed].output(0.0, None, u[:5]))


def test_filled_rules_are_less_reliable_and_pay_for_it(rb):
    # a filled cell's consequent reliability is S (P = 0.5 < 0.85): at its
    # core, Z-FL's output is the filled consequent times P(S)
    sparse = sparsify(rb, keep=0.5, seed=3)
    filled = fill_gaps(sparse)
    # a filled cell inside the phi_e universe (its -180 deg core wraps)
    i = int(np.flatnonzero((filled.consequent_reliability[:, 1] == "S")
                           & (filled.antecedents[:, 1] > 0))[0])
    b, a = filled.antecedents[i]
    D, phi = rb.inputs[0].cores[b], math.radians(rb.inputs[1].cores[a])
    fmap = zfl.fuzzy_map("zfl", rule_base=sparse, gaps="fill")
    v, w = fmap.evaluate(D, phi)
    assert w == pytest.approx(filled.consequent_values()[i, 1] * 0.5)


def test_bad_ages_and_options_are_refused(controllers, inputs):
    ctrl = controllers["age"]
    for age in (-1.0, 0.5, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"at t = 0.3 s, input meas_age "
                                             r"must be a whole number"):
            ctrl.output(0.3, None, np.append(inputs[0], age))
    batch = ctrl.batch(2, [ctrl.params] * 2)
    with pytest.raises(ValueError, match="run 1: .*meas_age"):
        batch.output(0.0, None, np.column_stack([inputs[:2], [0.0, -2.0]]))
    with pytest.raises(ValueError, match="known: S, U, A"):
        zfl.controller("zfl", reliability_by_age=("A", "Q"))
    with pytest.raises(ValueError, match="Z-FL option"):
        zfl.fuzzy_controller("fl1", reliability_by_age=BY_AGE)
    with pytest.raises(ValueError, match="composed=False"):
        zfl.controller("zfl", composed=True, reliability_by_age=BY_AGE)
