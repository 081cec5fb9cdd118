"""Interval type reduction (KM, EKM, exhaustive) against independent truths.

The three reducers of ``zfl_analysis.fuzzy.type2``, batch and per step,
are checked against vertex enumeration of the weight box (floats and exact
rationals, n <= 8), against a plain loop over the switch points of spec
section 4.2 (n up to 153), and against PyIT2FLS's pure-Python
``KM_algorithm`` one case at a time (its KM stops when two successive y
differ by < 1e-6, yet agrees with the vertex truth to 1e-12 on every input
here; its rows with zero lower firing everywhere give NaN and are checked
against the vertex truth instead).  PyIT2FLS's ``EKM_algorithm`` is *not* a
usable oracle: the port from the 1-based MATLAB toolbox (t2f_TR_EKM.m)
mixes a 0-based switch index with 1-based slices and is wrong in about half
of the random cases with n >= 3, which two tests pin down.  Also: ties,
degenerate and single-rule intervals, weights over hundreds of decades
(pinned rounding cases), and bad reducer inputs.  The truths live in
``tests/_type2_reference.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from zfl_analysis.fuzzy.type2 import (TYPE_REDUCERS, ekm_type_reduction,
                                      exhaustive_type_reduction,
                                      km_type_reduction, type_reduction)

from _type2_reference import (ATOL, _assert_pair, _batches, _random_batch, _rows,
                              _switch_point_truth, _vertex_truth,
                              _vertex_truth_exact)
from _type2_reference import pyit2fls_fixture  # noqa: F401  (fixture "pyit2fls")

REDUCERS = {"km": km_type_reduction, "ekm": ekm_type_reduction,
            "exhaustive": exhaustive_type_reduction}


# ===================================================== reducers vs the truth
@pytest.mark.parametrize("method", TYPE_REDUCERS)
def test_reducers_equal_vertex_enumeration(method):
    """Thousands of random rows (n <= 8): ties, zero lower / upper firing,
    shared or per-row consequents, unsorted input sorted by presorted=False."""
    fn = REDUCERS[method]
    worst, count = 0.0, 0
    for c, fl, fu in _batches(seed=11):
        got = fn(c, fl, fu, presorted=False)
        truth = np.array([_vertex_truth(*r) for r in _rows(c, fl, fu)])
        worst = max(worst, _assert_pair(got, truth.T, f"{method} vs vertices"))
        count += fl.shape[0]
        # presorted input gives the same answer
        if c.ndim == 1:
            o = np.argsort(c, kind="stable")
            again = fn(c[o], fl[:, o], fu[:, o])
            _assert_pair(again, got, f"{method} presorted vs sorted internally")
    assert count >= 6000


@pytest.mark.parametrize("n", [13, 40, 153])
def test_reducers_equal_switch_point_loop_large_n(n):
    rng = np.random.default_rng(n)
    for zero_upper in (False, True):
        c, fl, fu = _random_batch(rng, 40, n, shared_c=False, ties=n == 40,
                                  zero_lower=True, zero_upper=zero_upper)
        truth = np.array([_switch_point_truth(*r) for r in _rows(c, fl, fu)]).T
        for method, fn in REDUCERS.items():
            _assert_pair(fn(c, fl, fu, presorted=False), truth, f"{method}, n={n}")


def test_km_terminates_on_the_switch_index_within_n_iterations():
    rng = np.random.default_rng(5)
    for n in (2, 5, 20, 153):
        c, fl, fu = _random_batch(rng, 500, n, shared_c=True, ties=False,
                                  zero_lower=False, zero_upper=n > 20)
        c = np.sort(c)
        yl, yr, il, ir = km_type_reduction(c, fl, fu, return_iterations=True)
        assert il.min() >= 1 and ir.min() >= 1
        assert il.max() <= n + 1 and ir.max() <= n + 1
        _assert_pair((yl, yr), exhaustive_type_reduction(c, fl, fu), f"km, n={n}")


def test_weights_beyond_308_decades_of_the_row_count_as_zero():
    # the documented contract, and the case Hypothesis found: with
    # f_lower = 0 the exact y_l would put all weight on the 5e-324 rule
    c, fl, fu = [-2.0, -3.0], [0.0, 0.0], [1.0, 5e-324]
    for method in TYPE_REDUCERS:
        assert type_reduction(c, fl, fu, method, presorted=False) == (
            -2.0, -2.0)
    # a row of tiny weights is scale-free: nothing is lost
    for method in TYPE_REDUCERS:
        yl, yr = type_reduction(c, fl, [1e-300, 5e-310], method,
                                presorted=False)
        assert (yl, yr) == (-3.0, -2.0)


def test_single_row_and_degenerate_cases():
    # one rule: the interval collapses to its consequent
    assert km_type_reduction([2.5], [0.0], [0.3]) == (2.5, 2.5)
    assert ekm_type_reduction([2.5], [0.1], [0.3]) == (2.5, 2.5)
    # equal bounds: type-1 weighted mean
    c, f = np.array([-1.0, 0.0, 3.0]), np.array([0.2, 0.5, 0.3])
    for fn in REDUCERS.values():
        yl, yr = fn(c, f, f)
        assert yl == pytest.approx(0.7, abs=1e-15) and yr == pytest.approx(0.7, abs=1e-15)
    # zero lower firing everywhere: y_l, y_r are the extreme fired consequents
    for fn in REDUCERS.values():
        yl, yr = fn(c, np.zeros(3), np.array([0.0, 0.4, 0.7]))
        assert (yl, yr) == (pytest.approx(0.0, abs=1e-15), pytest.approx(3.0, abs=1e-15))
    # all consequents equal (ties everywhere)
    for fn in REDUCERS.values():
        yl, yr = fn(np.full(4, 0.3), np.array([0, .1, 0, .2]), np.array([.5, .1, .2, .9]))
        assert abs(yl - 0.3) < 1e-15 and abs(yr - 0.3) < 1e-15


@pytest.mark.heavy
def test_reducers_property():
    hyp = pytest.importorskip("hypothesis")
    st = pytest.importorskip("hypothesis.strategies")

    @st.composite
    def intervals(draw):
        n = draw(st.integers(1, 7))
        c = draw(st.lists(st.sampled_from([-2.0, -0.5, 0.0, 0.5, 1.0, 3.0])
                          | st.floats(-1e3, 1e3), min_size=n, max_size=n))
        fu = draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
        frac = draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
        hyp.assume(max(fu) > 0)
        fu = np.array(fu)
        return np.array(c), fu * np.array(frac), fu

    def documented_flush(fl, fu):
        # the reducers' contract (type_reduction module docstring): a
        # weight below 2.2e-308 of its row's largest counts as 0 (it can
        # only matter where weights span over 308 decades)
        _, e = np.frexp(fu.max())
        floor = np.ldexp(np.finfo(float).tiny, int(e))
        return np.where(fl < floor, 0.0, fl), np.where(fu < floor, 0.0, fu)

    @hyp.settings(max_examples=400, deadline=None, derandomize=True)
    @hyp.given(intervals())
    def check(case):
        c, fl, fu = case
        truth = _vertex_truth_exact(c, *documented_flush(fl, fu))
        scale = max(1.0, float(np.abs(c).max()))
        for method in TYPE_REDUCERS:
            got = type_reduction(c, fl, fu, method, presorted=False)
            assert abs(got[0] - truth[0]) <= 1e-12 * scale, (method, got, truth)
            assert abs(got[1] - truth[1]) <= 1e-12 * scale, (method, got, truth)
            assert got[0] <= got[1] + 1e-12 * scale

    check()


# ================================================================ PyIT2FLS
def test_km_equals_pyit2fls_km(pyit2fls):
    """PyIT2FLS KM_algorithm, one case at a time, on the same random inputs.

    PyIT2FLS returns NaN for some rows, all of them rows whose lower firing
    is zero for every rule: its y_r pass always gives the first rule (in c
    order) f_lower, and its ``trim`` drops zero-firing rules only at the ends
    of the *rule* order, so a non-firing rule can be first in c order of the
    y_l pass; either way the denominator is 0.  Those rows are checked
    against the vertex truth instead.
    """
    _, core = pyit2fls
    worst, count, nan_rows = 0.0, 0, 0
    for c, fl, fu in _batches(seed=23, sizes=(1, 2, 3, 4, 6, 9, 20), rows=30):
        ours = np.array(km_type_reduction(c, fl, fu, presorted=False)).T
        ekm = np.array(ekm_type_reduction(c, fl, fu, presorted=False)).T
        for (ci, li, ui), y, ye in zip(_rows(c, fl, fu), ours, ekm):
            ref = np.array(core.KM_algorithm(np.column_stack([ci, ci, li, ui])))
            count += 1
            if not np.all(np.isfinite(ref)):
                nan_rows += 1
                assert li.sum() == 0, (ci, li, ui, ref)
                ref = np.array(_vertex_truth(ci, li, ui) if len(ci) <= 9
                               else _switch_point_truth(ci, li, ui))
            err = max(np.abs(y - ref).max(), np.abs(ye - ref).max())
            assert err <= ATOL, (ci, li, ui, y, ye, ref)
            worst = max(worst, err)
    assert count >= 2500 and nan_rows < 0.2 * count


def test_reducers_weights_spanning_many_decades():
    """Firing strengths from 1e-20 to 1: no cancellation in the sums."""
    rng = np.random.default_rng(8)
    for n in (2, 3, 4, 6):
        c = rng.normal(size=(300, n))
        fu = 10.0 ** rng.uniform(-20, 0, (300, n))
        fl = fu * rng.choice([0.0, 1e-18, 0.5, 1.0], size=(300, n))
        truth = np.array([_vertex_truth(*r) for r in _rows(c, fl, fu)]).T
        for method, fn in REDUCERS.items():
            _assert_pair(fn(c, fl, fu, presorted=False), truth,
                         f"{method}, n={n}, multi-scale", atol=1e-12)


def test_pyit2fls_ekm_agrees_where_valid_and_is_wrong_elsewhere(pyit2fls):
    """PyIT2FLS's EKM_algorithm (pure Python) as an oracle for our EKM.

    It agrees with our EKM for n <= 2 rules.  For n >= 3 it is wrong in a
    large fraction of cases; in every such case our EKM equals the vertex
    truth and PyIT2FLS's own KM, so the disagreement is PyIT2FLS's: its
    port of t2f_TR_EKM.m takes the 0-based index i of c_i <= y <= c_(i+1)
    as the 1-based switch point and sums the update over [min+1, max)
    instead of [min, max).  (Like its KM, it also returns NaN when a
    denominator is 0, e.g. one rule with f_lower = 0.)
    """
    _, core = pyit2fls
    rng = np.random.default_rng(31)
    wrong = total = 0
    for n in (1, 2, 3, 4, 5, 7):
        # strictly positive lower firing: PyIT2FLS's zero-denominator NaNs
        # (as in its KM) are kept out, so only the index defect shows
        c = rng.normal(size=(150, n))
        fu = rng.uniform(0.01, 1.0, (150, n))
        fl = fu * rng.uniform(0.05, 1.0, (150, n))
        ours = np.array(ekm_type_reduction(c, fl, fu, presorted=False)).T
        for (ci, li, ui), y in zip(_rows(c, fl, fu), ours):
            ref = core.EKM_algorithm(np.column_stack([ci, ci, li, ui]))
            err = max(abs(ref[0] - y[0]), abs(ref[1] - y[1]))
            total += 1
            if n <= 2:
                assert err <= ATOL, (n, ref, y)
            elif not err <= ATOL:
                wrong += 1
                truth = _vertex_truth(ci, li, ui)
                km = core.KM_algorithm(np.column_stack([ci, ci, li, ui]))
                assert max(abs(y[0] - truth[0]), abs(y[1] - truth[1])) <= ATOL
                assert max(abs(km[0] - truth[0]), abs(km[1] - truth[1])) <= ATOL
    # the upstream defect is real (if this fails, PyIT2FLS was fixed: make
    # it a plain oracle)
    assert wrong > 0.2 * total, (wrong, total)


def test_pyit2fls_ekm_pinned_counterexample(pyit2fls):
    """One small case: PyIT2FLS EKM returns a y_l below the true minimum."""
    _, core = pyit2fls
    c = np.array([0.0, 1.0, 2.0, 3.0])
    fl = np.array([0.1, 0.1, 0.1, 0.1])
    fu = np.array([1.0, 1.0, 1.0, 1.0])
    truth = _vertex_truth(c, fl, fu)
    ours = ekm_type_reduction(c, fl, fu)
    assert ours == pytest.approx(truth, abs=1e-15)
    assert km_type_reduction(c, fl, fu) == pytest.approx(truth, abs=1e-15)
    theirs = core.EKM_algorithm(np.column_stack([c, c, fl, fu]))
    assert core.KM_algorithm(np.column_stack([c, c, fl, fu])) == pytest.approx(truth, abs=1e-12)
    assert abs(theirs[0] - truth[0]) > 1e-3 or abs(theirs[1] - truth[1]) > 1e-3


# ============================================================== bad inputs
@pytest.mark.parametrize("args,match", [
    (([1.0, 0.0], [0.1, 0.1], [0.2, 0.2]), "sorted ascending"),
    (([0.0, 1.0], [0.3, 0.1], [0.2, 0.2]), "0 <= f_lower <= f_upper"),
    (([0.0, 1.0], [-0.1, 0.1], [0.2, 0.2]), "0 <= f_lower <= f_upper"),
    (([0.0, 1.0], [0.0, 0.0], [0.0, 0.0]), "no rule with a positive upper"),
    (([0.0, np.nan], [0.1, 0.1], [0.2, 0.2]), "c must be finite"),
    (([0.0, 1.0], [0.1, 0.1], [0.2, np.inf]), "f_upper must be finite"),
    (([0.0, 1.0, 2.0], [0.1, 0.1], [0.2, 0.2]), "c must have shape"),
    (([0.0, 1.0], [0.1, 0.1], [0.2, 0.2, 0.3]), "same shape"),
    (([], [], []), "n >= 1"),
])
def test_bad_reducer_inputs(args, match):
    for fn in REDUCERS.values():
        with pytest.raises(ValueError, match=match):
            fn(*(np.asarray(a, dtype=float) for a in args))
    with pytest.raises(ValueError, match="unknown type reducer"):
        type_reduction([0.0], [0.1], [0.2], "wm")


# ================================== rounding: ties, weights over many decades
def test_rounding_plateaus_at_tied_consequents():
    """Weights spanning hundreds of decades plus tied consequents.

    y(k) can round onto a consequent value for several k in a row (found by
    hypothesis: c = (0.5, -2, 0.5), f_upper = (1, 1e-267, 0), f_lower = 0,
    where y_l = -2 exactly but every KM step from the mid-point start
    rounds to 0.5).  Checked against exact rational vertex enumeration.
    """
    c, fl, fu = [0.5, -2.0, 0.5], [0.0, 0.0, 0.0], [1.0, 1.08574051e-267, 0.0]
    for method, fn in REDUCERS.items():
        assert fn(c, fl, fu, presorted=False) == (-2.0, 0.5), method
    eng_one = {m: _one for m, _one in (("km", "_km_py"), ("ekm", "_ekm_py"),
                                       ("exhaustive", "_exhaustive_py"))}
    from zfl_analysis.fuzzy import type2
    for m, name in eng_one.items():                 # the per-step reducers
        assert getattr(type2, name)([-2.0, 0.5], [0.0, 0.0], [1.08574051e-267, 1.0]) \
            == (-2.0, 0.5), m
    rng = np.random.default_rng(12)
    for n in (2, 3, 4, 5):
        c = rng.choice([-2.0, 0.0, 0.5, 1.0], size=(200, n))
        fu = 10.0 ** rng.uniform(-300, 0, (200, n))
        fu[rng.random((200, n)) < 0.3] = 0.0
        fu[np.arange(200), rng.integers(0, n, 200)] = 1.0
        fl = fu * rng.choice([0.0, 1e-250, 0.5, 1.0], size=(200, n))
        truth = np.array([_vertex_truth_exact(*r) for r in _rows(c, fl, fu)]).T
        for method, fn in REDUCERS.items():
            _assert_pair(fn(c, fl, fu, presorted=False), truth,
                         f"{method}, n={n}, ties + 300 decades", atol=1e-12)


def test_per_step_reducers_equal_vertex_enumeration():
    """The plain-Python reducers of the per-step path (sorted, f_upper > 0)."""
    from zfl_analysis.fuzzy import type2
    fns = {"km": type2._km_py, "ekm": type2._ekm_py, "exhaustive": type2._exhaustive_py}
    count = 0
    for c, fl, fu in _batches(seed=17, sizes=(1, 2, 3, 4, 5, 6), rows=25):
        for ci, li, ui in _rows(c, fl, fu):
            keep = ui > 0
            o = np.argsort(ci[keep], kind="stable")
            args = [a[keep][o].tolist() for a in (ci, li, ui)]
            truth = _vertex_truth(ci, li, ui)
            for m, fn in fns.items():
                got = fn(*args)
                assert abs(got[0] - truth[0]) <= ATOL and abs(got[1] - truth[1]) <= ATOL, (
                    m, args, got, truth)
            count += 1
    assert count >= 2000


#: Cases where a naive floating-point KM / EKM stops on the wrong side of a
#: consequent that y rounds onto (found while building this engine, by
#: hypothesis and by the multi-decade test): exact truth by rationals.
PINNED = [
    ([0.5, -2.0, 0.5], [0.0, 0.0, 0.0], [1.0, 1.08574051e-267, 0.0]),
    ([-0.25, 0.5, -1.634800186221058e-170, -2.0], [0.0, 1e-300, 0.0, 0.0],
     [1e-300, 1e-300, 0.625, 0.0]),
    ([-2.0, -2.0, -0.5], [0.0, 0.0, 5e-281], [5e-301, 5e-201, 0.5]),
    ([1.28401586, -0.52905439, -0.98346918], [0.0, 2.36594994e-19, 1.81579219e-19],
     [1.78599530e-12, 2.36594994e-01, 1.81579219e-19]),
]


@pytest.mark.parametrize("case", PINNED)
def test_pinned_rounding_cases(case):
    from zfl_analysis.fuzzy import type2
    c, fl, fu = (np.array(a) for a in case)
    truth = _vertex_truth_exact(c, fl, fu)
    scale = float(np.abs(c).max())
    for method, fn in REDUCERS.items():
        got = fn(c, fl, fu, presorted=False)
        assert abs(got[0] - truth[0]) <= 1e-12 * scale, (method, got, truth)
        assert abs(got[1] - truth[1]) <= 1e-12 * scale, (method, got, truth)
    keep = fu > 0
    o = np.argsort(c[keep], kind="stable")
    args = [a[keep][o].tolist() for a in (c, fl, fu)]
    for fn in (type2._km_py, type2._ekm_py, type2._exhaustive_py):
        got = fn(*args)
        assert abs(got[0] - truth[0]) <= 1e-12 * scale, (fn.__name__, got, truth)
        assert abs(got[1] - truth[1]) <= 1e-12 * scale, (fn.__name__, got, truth)
