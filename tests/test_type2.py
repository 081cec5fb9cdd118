"""Interval type-2 Sugeno ("fl2") and its type reducers, against independent truths.

Truths used here, none built from the package's own code:

(a) Vertex enumeration.  y_l (y_r) is the minimum (maximum) of
    sum w c / sum w over the box f_lower <= w <= f_upper; a linear-fractional
    function on a box attains it at a vertex, so for n <= 8 rules the test
    tries all 2**n vertices.  This is the definition, not an algorithm
    (in floats, and in exact rationals for the hypothesis property).
(b) This file's own loop over the switch points k = 0..n of the design
    note's formula (spec section 4.2, "Reference/oracle"), for larger n.
(c) PyIT2FLS's pure-Python ``KM_algorithm`` and ``EKM_algorithm`` (not the
    optional ``typereduction`` C package), one case at a time.  Its KM stops
    when two successive y differ by < 1e-6 (absolute), so it is exact only
    when its last step already had the final switch point; on every input
    here it agrees with (a) to rounding (1e-12 is asserted).  Its EKM is
    *not* a usable oracle: the port from the 1-based MATLAB toolbox
    (t2f_TR_EKM.m) mixes a 0-based switch index with 1-based slices, and it
    is wrong in about half of the random cases with n >= 3 (by up to ~0.7
    for c ~ N(0, 1)); ``test_pyit2fls_ekm_...`` pins that down.
(d) PyIT2FLS ``IT2TSK`` (product t-norm, constant consequents, KM) with the
    same FOUs -- upper ``tri_mf`` = the rule file's triangle with height 1,
    lower ``tri_mf`` = feet moved inward by rho of each side, height h_L --
    and the 153 rules read here from the TOML with tomllib; point by point.
(e) fl2 with a collapsed FOU (rho = 0, h_L = 1) is the type-1 map fl1.
"""

from __future__ import annotations

import math
import tomllib
from itertools import product
from pathlib import Path

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy.type2 import (IntervalType2Inference, TYPE_REDUCERS,
                                      ekm_type_reduction, exhaustive_type_reduction,
                                      km_type_reduction, lower_triangles,
                                      type_reduction)

TOML_PATH = Path(__file__).resolve().parents[1] / "zfl_analysis" / "data" / "paper_table1.toml"
OMEGA_MAX = 6.0            # preset "rad_s"
ATOL = 1e-12
REDUCERS = {"km": km_type_reduction, "ekm": ekm_type_reduction,
            "exhaustive": exhaustive_type_reduction}


# ============================================================ random intervals
def _random_batch(rng, N, n, *, shared_c, ties, zero_lower, zero_upper, scale=1.0):
    """N random firing-interval rows over n rules; every row fires a rule."""
    c = rng.normal(size=(n,) if shared_c else (N, n)) * rng.choice([1.0, 10.0])
    if ties:
        c = np.round(c)                        # many equal consequents
    fu = rng.random((N, n)) * scale
    fl = fu * rng.random((N, n))
    if rng.random() < 0.3:
        fl = fu * rng.choice([0.0, 0.5, 1.0], size=(N, n))   # f_lower = 0 or = f_upper
    if zero_lower:
        fl[rng.random((N, n)) < 0.5] = 0.0
    if zero_upper:
        dead = rng.random((N, n)) < 0.6
        dead[np.arange(N), rng.integers(0, n, N)] = False    # keep one fired rule
        fu[dead] = 0.0
        fl[dead] = 0.0
    return c, fl, fu


def _batches(seed, sizes=(1, 2, 3, 4, 5, 6, 8), rows=60):
    """Yield (c, fl, fu) batches over every combination of the options."""
    rng = np.random.default_rng(seed)
    for n in sizes:
        for shared_c, ties, zero_lower, zero_upper in product((True, False), repeat=4):
            yield _random_batch(rng, rows, n, shared_c=shared_c, ties=ties,
                                zero_lower=zero_lower, zero_upper=zero_upper,
                                scale=rng.choice([1.0, 1e-3]))


def _vertex_truth(c, fl, fu):
    """(y_l, y_r) of one row by enumerating every vertex of the weight box."""
    n = len(c)
    bits = np.array(list(product((0, 1), repeat=n)), dtype=bool)
    W = np.where(bits, fu, fl)
    den = W.sum(axis=1)
    ok = den > 0
    y = (W[ok] @ c) / den[ok]
    return y.min(), y.max()


def _vertex_truth_exact(c, fl, fu):
    """As :func:`_vertex_truth`, in exact rational arithmetic (then rounded)."""
    from fractions import Fraction as Q
    c = [Q(float(x)) for x in c]
    lo, up = [Q(float(x)) for x in fl], [Q(float(x)) for x in fu]
    ys = []
    for bits in product((0, 1), repeat=len(c)):
        w = [u if b else l for b, l, u in zip(bits, lo, up)]
        den = sum(w)
        if den > 0:
            ys.append(sum(a * b for a, b in zip(c, w)) / den)
    return float(min(ys)), float(max(ys))


def _switch_point_truth(c, fl, fu):
    """(y_l, y_r) by this file's own loop over the switch points of spec 4.2."""
    order = sorted(range(len(c)), key=lambda i: c[i])
    c = [float(c[i]) for i in order]
    fl = [float(fl[i]) for i in order]
    fu = [float(fu[i]) for i in order]
    yl, yr = math.inf, -math.inf
    for k in range(len(c) + 1):
        wl = fu[:k] + fl[k:]
        wr = fl[:k] + fu[k:]
        if sum(wl) > 0:
            yl = min(yl, sum(a * b for a, b in zip(c, wl)) / sum(wl))
        if sum(wr) > 0:
            yr = max(yr, sum(a * b for a, b in zip(c, wr)) / sum(wr))
    return yl, yr


def _rows(c, fl, fu):
    C = np.broadcast_to(c, fl.shape)
    return [(C[i], fl[i], fu[i]) for i in range(fl.shape[0])]


def _assert_pair(got, want, what, atol=ATOL):
    gl, gr = (np.asarray(g, dtype=float) for g in got)
    wl, wr = (np.asarray(w, dtype=float) for w in want)
    err = np.maximum(np.abs(gl - wl), np.abs(gr - wr))
    assert np.all(np.isfinite(gl)) and np.all(np.isfinite(gr)), what
    assert err.max() <= atol, (
        f"{what}: max |diff| {err.max():.3e} at row {int(np.argmax(err))}")
    return float(err.max())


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

    @hyp.settings(max_examples=400, deadline=None, derandomize=True)
    @hyp.given(intervals())
    def check(case):
        c, fl, fu = case
        truth = _vertex_truth_exact(c, fl, fu)
        scale = max(1.0, float(np.abs(c).max()))
        for method in TYPE_REDUCERS:
            got = type_reduction(c, fl, fu, method, presorted=False)
            assert abs(got[0] - truth[0]) <= 1e-12 * scale, (method, got, truth)
            assert abs(got[1] - truth[1]) <= 1e-12 * scale, (method, got, truth)
            assert got[0] <= got[1] + 1e-12 * scale

    check()


# ================================================================ PyIT2FLS
@pytest.fixture(scope="module")
def pyit2fls():
    mod = pytest.importorskip("pyit2fls")
    from pyit2fls import pyit2fls as core
    return mod, core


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


# ============================================= the 153-rule base, from the TOML
def _gmir(t):
    return (t[0] + 4.0 * t[1] + t[2]) / 6.0


def _read_table(path=TOML_PATH):
    with open(path, "rb") as fh:
        doc = tomllib.load(fh)
    assert doc["inputs"]["phi_e"]["unit"] == "deg"
    assert doc["outputs"]["omega"]["scale"] == "omega_max"
    spec = doc["rules"]
    assert (spec["rows"], spec["columns"]) == ("phi_e", "D")
    lines = [ln for ln in spec["table"].strip().splitlines() if ln.strip()]
    header = lines[0].split()
    rules = []
    for ln in lines[1:]:
        row, cells = ln.split("|")
        for col, cell in zip(header, cells.split()):
            tv, tw = (p.split(":")[0] for p in cell.split(","))
            rules.append((col, row.strip(), tv, tw))
    tri = lambda d: {k: tuple(map(float, t)) for k, t in d.items()}  # noqa: E731
    return {"D": tri(doc["inputs"]["D"]["terms"]),
            "phi": tri(doc["inputs"]["phi_e"]["terms"]),
            "v": {k: _gmir(t) for k, t in doc["outputs"]["v"]["terms"].items()},
            "omega": {k: _gmir(t) * OMEGA_MAX
                      for k, t in doc["outputs"]["omega"]["terms"].items()},
            "rules": rules}


TABLE = _read_table()
D_CORES = np.array([t[1] for t in TABLE["D"].values()])
P_CORES = np.array([t[1] for t in TABLE["phi"].values()])


def build_it2tsk(core, rho=0.25, h_low=0.5, algorithm="KM_algorithm"):
    """PyIT2FLS IT2TSK with the spec-4.2 FOU around the TOML's triangles."""
    def lower(t):
        a1, a2, a3 = t
        return [a1 + rho * (a2 - a1), a2, a3 - rho * (a3 - a2), h_low]

    def sets(terms, lo, hi):
        dom = np.linspace(lo, hi, 11)
        return {k: core.IT2FS(dom, core.tri_mf, [*t, 1.0], core.tri_mf, lower(t))
                for k, t in terms.items()}

    sd = sets(TABLE["D"], D_CORES[0], D_CORES[-1])
    sp = sets(TABLE["phi"], P_CORES[0], P_CORES[-1])
    fls = core.IT2TSK(core.product_t_norm, core.max_s_norm)
    for name in ("D", "phi"):
        fls.add_input_variable(name)
    for name in ("v", "omega"):
        fls.add_output_variable(name)
    for d, p, tv, tw in TABLE["rules"]:
        fls.add_rule([("D", sd[d]), ("phi", sp[p])],
                     [("v", {"const": TABLE["v"][tv], "D": 0.0, "phi": 0.0}),
                      ("omega", {"const": TABLE["omega"][tw], "D": 0.0, "phi": 0.0})])
    assert len(fls.rules) == 153
    fls.algorithm = getattr(core, algorithm)        # its default is EIASC
    return fls


def _points(seed, n_random=150):
    """(D [m], phi_e [rad]): rule cores, edges, cell centres, FOU kinks, random."""
    rng = np.random.default_rng(seed)
    pts = [(d, p) for p in P_CORES[::2] for d in D_CORES]
    for d in (0.0, 2.5, -0.3, 3.7):
        for p in (-180.0, 180.0, -250.0, 250.0, 0.0):
            pts.append((d, p))
    dm = 0.5 * (D_CORES[1:] + D_CORES[:-1])
    pm = 0.5 * (P_CORES[1:] + P_CORES[:-1])
    pts += [(d, p) for d in dm[::2] for p in pm[::3]]
    # where a lower MF starts or stops (25 % / 75 % into a cell)
    for q in (0.25, 0.75):
        dq = D_CORES[:-1] + q * np.diff(D_CORES)
        pq = P_CORES[:-1] + q * np.diff(P_CORES)
        pts += list(zip(dq, rng.choice(pq, dq.size)))
    pts += list(zip(rng.uniform(-0.2, 2.7, n_random), rng.uniform(-200, 200, n_random)))
    pts += list(zip(rng.uniform(0, 0.3, n_random // 3), rng.uniform(-25, 25, n_random // 3)))
    P = np.array(pts, dtype=float)
    return np.column_stack([P[:, 0], np.radians(P[:, 1])])


def _eval_it2tsk(fls, X):
    """Point by point, on the inputs clipped to the universes (the map's contract)."""
    d = np.clip(X[:, 0], D_CORES[0], D_CORES[-1])
    p = np.clip(np.degrees(X[:, 1]), P_CORES[0], P_CORES[-1])
    out = []
    for di, pi in zip(d, p):
        o = fls.evaluate({"D": float(di), "phi": float(pi)})
        out.append((float(o["v"]), float(o["omega"])))
    return np.array(out)


def _assert_map(Y, R, X, what, atol=ATOL):
    err = np.abs(np.asarray(Y, dtype=float) - R)
    k = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= atol, (
        f"{what}: max |diff| {err.max():.3e} at D={X[k[0], 0]!r}, phi_e="
        f"{np.degrees(X[k[0], 1])!r} deg, output {('v', 'omega')[k[1]]}: "
        f"{Y[k]!r} vs {R[k]!r}")
    return float(err.max())


@pytest.fixture(scope="module")
def points():
    return _points(seed=20200123)


@pytest.mark.parametrize("rho,h_low", [(0.25, 0.5), (0.4, 0.8)])
def test_fl2_equals_pyit2fls_it2tsk(pyit2fls, points, rho, h_low):
    """The whole map, batch and per step, against IT2TSK with KM (1e-12)."""
    _, core = pyit2fls
    R = _eval_it2tsk(build_it2tsk(core, rho, h_low), points)
    for method in TYPE_REDUCERS:
        fmap = zfl.fuzzy_map("fl2", omega_max="rad_s", type_reducer=method,
                             fou_shrink=rho, lower_height=h_low)
        _assert_map(fmap(points), R, points, f"fl2[{method}](X) vs IT2TSK")
        Ys = np.array([fmap.evaluate(d, p) for d, p in points])
        _assert_map(Ys, R, points, f"fl2[{method}].evaluate vs IT2TSK")


def test_fl2_differs_from_fl1_with_the_default_fou(points):
    """Sanity: the FOU matters (else the oracle above would prove little)."""
    d = np.abs(zfl.fuzzy_map("fl2")(points) - zfl.fuzzy_map("fl1")(points))
    assert d.max() > 0.1


def test_lower_triangles_by_hand():
    D = np.array(list(TABLE["D"].values()))
    low = lower_triangles(D, 0.25)
    np.testing.assert_allclose(low[0], [0.0, 0.0, 0.0375], atol=1e-15)       # shoulder
    np.testing.assert_allclose(low[1], [0.0125, 0.05, 0.0875], atol=1e-15)
    np.testing.assert_allclose(low[-1], [1.975, 2.5, 2.5], atol=1e-15)      # shoulder
    np.testing.assert_array_equal(lower_triangles(D, 0.0), D)


# ======================================================== engine internals
@pytest.fixture(scope="module")
def rule_base():
    return zfl.load_rule_base(scales={"omega_max": OMEGA_MAX})


def test_firing_intervals(rule_base):
    eng = IntervalType2Inference(rule_base, fou_shrink=0.25, lower_height=0.5)
    rng = np.random.default_rng(2)
    X = np.column_stack([rng.uniform(0, 2.5, 3000), rng.uniform(-180, 180, 3000)])
    fl, fu = eng.firing_intervals(X)
    assert fl.shape == fu.shape == (3000, 153)
    assert np.all((0 <= fl) & (fl <= fu) & (fu <= 1))
    np.testing.assert_allclose(fu.sum(axis=1), 1.0, atol=1e-12)            # Ruspini
    assert (fu > 0).sum(axis=1).max() <= 4
    assert np.all(fl.sum(axis=1) > 0)          # with rho < 1/2 a lower MF always fires
    # at a rule core: exactly that rule, [h_L^2, 1]
    cores = np.array([[d, p] for p in P_CORES for d in D_CORES])
    fl, fu = eng.firing_intervals(cores)
    np.testing.assert_allclose(fu.max(axis=1), 1.0, atol=0)
    np.testing.assert_allclose(fl.max(axis=1), 0.25, atol=1e-15)
    assert np.all((fu > 0).sum(axis=1) == 1)


@pytest.mark.parametrize("method", TYPE_REDUCERS)
def test_grid_cell_path_equals_dense_path(rule_base, method):
    """The 4-corner batch path and the per-step path equal the dense path."""
    eng = IntervalType2Inference(rule_base, type_reducer=method)
    assert eng.sparse
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(-0.2, 2.7, 5000), rng.uniform(-200, 200, 5000)])
    G = eng.general(X)
    np.testing.assert_allclose(eng(X), G, rtol=0, atol=ATOL)
    np.testing.assert_allclose(eng.general(X, "exhaustive"), G, rtol=0, atol=ATOL)
    S = np.array([eng.evaluate_one(x) for x in X[:1500].tolist()])
    np.testing.assert_allclose(S, G[:1500], rtol=0, atol=ATOL)
    yl, yr = eng.interval(X)
    assert np.all(yl <= yr + 1e-12)


def test_large_fou_gap_where_no_lower_mf_fires(rule_base):
    """rho > 1/2 leaves points where every lower firing is 0: still finite."""
    eng = IntervalType2Inference(rule_base, fou_shrink=0.9, lower_height=0.3)
    X = np.array([[0.075, 7.5], [0.3, -27.5], [1.5, 112.5]])      # cell mid-points
    fl, _ = eng.firing_intervals(X)
    assert np.all(fl.sum(axis=1) == 0)
    for method in TYPE_REDUCERS:
        e = IntervalType2Inference(rule_base, type_reducer=method, fou_shrink=0.9,
                                   lower_height=0.3)
        Y = e(X)
        np.testing.assert_allclose(Y, e.general(X), atol=ATOL, rtol=0)
        np.testing.assert_allclose([e.evaluate_one(x) for x in X.tolist()], Y, atol=ATOL,
                                   rtol=0)
        assert np.all(np.isfinite(Y))


# ===================================================== fl2 -> fl1 (FOU collapse)
@pytest.mark.parametrize("method", TYPE_REDUCERS)
def test_fl2_reduces_to_fl1_when_the_fou_collapses(points, method):
    fl1 = zfl.fuzzy_map("fl1")
    fl2 = zfl.fuzzy_map("fl2", type_reducer=method, fou_shrink=0.0, lower_height=1.0)
    rng = np.random.default_rng(4)
    X = np.vstack([points, np.column_stack([rng.uniform(-0.5, 3, 5000),
                                            rng.uniform(-4, 4, 5000)])])
    _assert_map(fl2(X), fl1(X), X, f"fl2[{method}] collapsed vs fl1")
    Ys = np.array([fl2.evaluate(d, p) for d, p in points])
    _assert_map(Ys, np.array([fl1.evaluate(d, p) for d, p in points]), points,
                f"fl2[{method}].evaluate collapsed vs fl1")


# ===================================================== properties and bounds
def test_fl2_finite_and_in_bounds_for_any_finite_input(rule_base):
    hyp = pytest.importorskip("hypothesis")
    st = pytest.importorskip("hypothesis.strategies")
    maps = {m: zfl.fuzzy_map("fl2", type_reducer=m) for m in TYPE_REDUCERS}
    bounds = maps["km"].bounds
    finite = st.floats(allow_nan=False, allow_infinity=False)

    @hyp.settings(max_examples=300, deadline=None, derandomize=True)
    @hyp.given(finite | st.floats(-1.0, 4.0), finite | st.floats(-4.0, 4.0),
               st.floats(0.0, 0.999), st.floats(1e-3, 1.0),
               st.sampled_from(TYPE_REDUCERS))
    def check(d, phi, rho, h_low, method):
        Y = maps[method](np.array([[d, phi]]))[0]
        y = np.array(maps[method].evaluate(d, phi))
        np.testing.assert_allclose(y, Y, atol=ATOL, rtol=0)
        eng = IntervalType2Inference(rule_base, type_reducer=method, fou_shrink=rho,
                                     lower_height=h_low)
        x = [min(max(d, -1e6), 1e6), min(max(math.degrees(phi), -1e6), 1e6)]
        Z = np.concatenate([eng(np.array([x]))[0], eng.evaluate_one(x)])
        for v in (Y, y, Z[:2], Z[2:]):
            assert np.all(np.isfinite(v))
            assert np.all(v >= bounds[:, 0] - 1e-12) and np.all(v <= bounds[:, 1] + 1e-12)

    check()


# ======================================================= controller and run
def test_controller_and_run():
    ctrl = zfl.controller("fl2", omega_max="rpm")
    assert ctrl.input_labels == ["xr", "yr", "x", "y", "theta"]
    assert ctrl.output_labels == ["v", "omega"]
    assert ctrl.fuzzy_map.params["type_reducer"] == "km"
    assert "fl2" in zfl.available_controllers()
    res = zfl.run("fl2", "circle")
    assert res.info["fou_shrink"] == 0.25 and res.info["lower_height"] == 0.5
    v, w = res.signal("v"), res.signal("omega")
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(w))
    assert v.min() >= 0 and v.max() <= 0.5 and np.abs(w).max() <= OMEGA_MAX
    assert all(np.isfinite(x) for x in res.metrics.values())
    assert res.metrics["IAE_D"] < 5.0          # it tracks the circle (6 rad/s)


# ============================================================== bad inputs
def test_bad_map_inputs():
    fmap = zfl.fuzzy_map("fl2")
    with pytest.raises(ValueError, match="finite"):
        fmap(np.array([[0.3, np.nan]]))
    with pytest.raises(ValueError, match="finite"):
        fmap(np.array([[np.inf, 0.0]]))
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        fmap(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        fmap(np.zeros(2))
    with pytest.raises(ValueError, match="finite"):
        fmap.evaluate(float("nan"), 0.0)
    with pytest.raises(ValueError, match="takes 2 values"):
        fmap.evaluate(0.3)


@pytest.mark.parametrize("kwargs,exc,match", [
    ({"type_reducer": "kmm"}, ValueError, "unknown type reducer 'kmm'.*'km', 'ekm'"),
    ({"type_reducer": None}, ValueError, "unknown type reducer"),
    ({"fou_shrink": 1.0}, ValueError, r"0 <= rho < 1"),
    ({"fou_shrink": -0.1}, ValueError, r"0 <= rho < 1"),
    ({"fou_shrink": float("nan")}, ValueError, r"0 <= rho < 1"),
    ({"fou_shrink": "0.25"}, TypeError, "real number"),
    ({"fou_shrink": True}, TypeError, "real number"),
    ({"lower_height": 0.0}, ValueError, r"0 < h_L <= 1"),
    ({"lower_height": 1.5}, ValueError, r"0 < h_L <= 1"),
    ({"lower_height": float("inf")}, ValueError, r"0 < h_L <= 1"),
])
def test_bad_parameters(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        zfl.fuzzy_map("fl2", **kwargs)


def test_bad_name():
    with pytest.raises(ValueError, match="unknown fuzzy map 'fl3'"):
        zfl.fuzzy_map("fl3")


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


# ======================================================= other rule bases
def test_small_batches_take_the_per_point_path_and_agree(rule_base):
    eng = IntervalType2Inference(rule_base)
    rng = np.random.default_rng(9)
    X = np.column_stack([rng.uniform(-0.1, 2.6, 400), rng.uniform(-185, 185, 400)])
    big = eng(X)
    for n in (1, 3, 15, 16, 17):
        np.testing.assert_allclose(eng(X[:n]), big[:n], rtol=0, atol=ATOL)
    assert eng(np.empty((0, 2))).shape == (0, 2)


def test_non_ruspini_rule_base_dense_path_equals_it2tsk(pyit2fls, rule_base, points):
    """Wider, overlapping MFs: up to 9 rules fire, the dense path is used."""
    from zfl_analysis.fuzzy import LinguisticVariable, RuleBase

    _, core = pyit2fls
    widen = 0.3

    def wide(t):
        a1, a2, a3 = t
        return (a1 - widen * (a2 - a1), a2, a3 + widen * (a3 - a2))

    inputs = tuple(LinguisticVariable(v.name, v.term_names,
                                      [wide(t) for t in v.triangles], unit=v.unit)
                   for v in rule_base.inputs)
    rb = RuleBase(inputs, rule_base.outputs, rule_base.antecedents,
                  rule_base.consequents, rule_base.reliability,
                  rule_base.antecedent_reliability, rule_base.consequent_reliability,
                  source="widened")
    saved = dict(TABLE["D"]), dict(TABLE["phi"])
    try:                                            # the oracle, from the TOML triangles
        TABLE["D"] = {k: wide(t) for k, t in saved[0].items()}
        TABLE["phi"] = {k: wide(t) for k, t in saved[1].items()}
        R = _eval_it2tsk(build_it2tsk(core), points)
    finally:
        TABLE["D"], TABLE["phi"] = saved
    for method in TYPE_REDUCERS:
        fmap = zfl.fuzzy_map("fl2", rule_base=rb, type_reducer=method)
        assert not fmap.engine.sparse
        fl, fu = fmap.engine.firing_intervals(np.column_stack(
            [points[:, 0], np.degrees(points[:, 1])]))
        assert (fu > 0).sum(axis=1).max() > 4
        _assert_map(fmap(points), R, points, f"widened fl2[{method}](X) vs IT2TSK")
        Ys = np.array([fmap.evaluate(d, p) for d, p in points[::4]])
        _assert_map(Ys, R[::4], points[::4], f"widened fl2[{method}].evaluate vs IT2TSK")


def test_fl2_closed_form_near_zero_heading():
    """A hand-derived value of the map, and why fl2 turns harder than fl1.

    At D = 0.6 m (mid-cell between N and F: upper grades 1/2, lower grades
    h_L (1 - 1/2 / (1 - rho)) = h_L / 3 for both D terms) and phi_e = 5 s
    degrees with s < rho (OFF and TVSP fire; TVSP's lower MF is still 0):
    y_l = 0 and y_r = 3 s / ((2 h_L^2 / 3)(1 - s / (1 - rho)) + s)
    (omega_SP = 3 rad/s).  So d omega / d phi_e at 0 is 3x fl1's (102 vs
    34 rad/s per rad), which with h = 0.05 s gives a heading-loop gain of
    5.1 > 2: the circle run chatters in omega (docs/method.md, FL-T2).
    """
    fmap = zfl.fuzzy_map("fl2")
    rho, h = 0.25, 0.5
    for s in (0.02, 0.1, 0.2):
        y_r = 3.0 * s / ((2 * h * h / 3) * (1 - s / (1 - rho)) + s)
        phi = math.radians(5.0 * s)
        assert fmap.evaluate(0.6, phi)[1] == pytest.approx(y_r / 2, abs=1e-14)
        assert fmap(np.array([[0.6, phi]] * 20))[0, 1] == pytest.approx(y_r / 2, abs=1e-14)
    slope2 = fmap.evaluate(0.6, 1e-9)[1] / 1e-9
    slope1 = zfl.fuzzy_map("fl1").evaluate(0.6, 1e-6)[1] / 1e-6
    assert slope1 == pytest.approx(3.0 / math.radians(5.0), rel=1e-9)
    assert slope2 == pytest.approx(9.0 / math.radians(5.0), rel=1e-6)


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
