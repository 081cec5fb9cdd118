"""The interval type-2 Sugeno map ("fl2") and its engine, against oracles.

The whole map, batch and per step and with every type reducer, is compared
point by point with PyIT2FLS ``IT2TSK`` (product t-norm, constant
consequents, KM) built with the same FOUs -- upper ``tri_mf`` = the rule
file's triangle with height 1, lower ``tri_mf`` = feet moved inward by rho
of each side, height h_L -- and the 153 rules read here from the TOML with
tomllib, for the shipped (Ruspini) and a widened rule base; with a collapsed
FOU (rho = 0, h_L = 1) fl2 must equal the type-1 map fl1.  Also: lower
triangles and a closed-form value by hand, firing intervals, the grid-cell,
per-step and dense paths against each other, finiteness and bounds for any
finite input (hypothesis), the fl2 controller and a circle run, and bad map
inputs and parameters.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy.type2 import (IntervalType2Inference, TYPE_REDUCERS,
                                      lower_triangles)

from _type2_reference import ATOL
from _type2_reference import pyit2fls_fixture  # noqa: F401  (fixture "pyit2fls")

TOML_PATH = Path(__file__).resolve().parents[1] / "zfl_analysis" / "data" / "paper_table1.toml"
OMEGA_MAX = 6.0            # preset "rad_s"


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
    for d in (0.0, 2.5, 3.7):            # a negative D is an error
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
    pts += list(zip(rng.uniform(0.0, 2.7, n_random), rng.uniform(-200, 200, n_random)))
    pts += list(zip(rng.uniform(0, 0.3, n_random // 3), rng.uniform(-25, 25, n_random // 3)))
    P = np.array(pts, dtype=float)
    return np.column_stack([P[:, 0], np.radians(P[:, 1])])


_REMAINDER = np.frompyfunc(math.remainder, 2, 1)


def _principal(phi):
    """phi (rad) in (-pi, pi] by the exact IEEE remainder: the map wraps
    angles, -pi being +pi (method.md §2)."""
    r = np.asarray(_REMAINDER(phi, 2 * math.pi), dtype=float)
    return np.where(r == -math.pi, math.pi, r)


def _eval_it2tsk(fls, X):
    """Point by point, on the inputs as the map's contract takes them: phi_e
    wrapped, both clipped to the universes."""
    d = np.clip(X[:, 0], D_CORES[0], D_CORES[-1])
    p = np.clip(np.degrees(_principal(X[:, 1])), P_CORES[0], P_CORES[-1])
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
    X = np.vstack([points, np.column_stack([rng.uniform(0.0, 3, 5000),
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
    distance = st.floats(min_value=0.0, allow_nan=False, allow_infinity=False)

    @hyp.settings(max_examples=300, deadline=None, derandomize=True)
    @hyp.given(distance | st.floats(0.0, 4.0), finite | st.floats(-4.0, 4.0),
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
