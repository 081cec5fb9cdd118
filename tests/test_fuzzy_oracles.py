"""The type-1 map ("fl1") against three independent oracles.

Every oracle here is built from ``zfl_analysis/data/paper_table1.toml`` read
with :mod:`tomllib` by this file alone -- none of the package's loader or
inference code is used to build them:

(a) PyIT2FLS ``T1TSK`` (type-1 TSK, product t-norm, constant consequents),
    evaluated point by point: its ``evaluate`` takes arrays without complaint
    but then sums the firing strengths over *all* points, so an array call
    silently returns wrong numbers.
(b) simpful, Sugeno inference with ``AND_PRODUCT`` and crisp consequents.
(c) bilinear interpolation of the Table 1 consequent grid in index
    coordinates (term cores at the integers), written below.  With Ruspini
    partitions and the product t-norm, zero-order Sugeno *is* this map
    (docs: method spec section 4.1).

Consequent constants are the GMIR (a1 + 4 a2 + a3) / 6 of the consequent
triangles; omega triangles are in units of omega_max (preset "rad_s" = 6 rad/s,
"rpm" = 6 rpm).  Inputs outside the universes are clipped before they reach
an oracle, which is the map's contract.

Also here, for Z-FL ("zfl"): an independent reference implementation of the
method spec sections 3.1-3.6 (written from the text, loops and all, not from
the package), and from section 3.9: at every rule core the output equals P(U)
times the Table 1 consequent (the exact-match property), and outputs stay
inside the bounds.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import zfl_analysis

TOML_PATH = Path(__file__).resolve().parents[1] / "zfl_analysis" / "data" / "paper_table1.toml"
OMEGA_MAX = {"rad_s": 6.0, "rpm": 6.0 * 2.0 * math.pi / 60.0}
ATOL = 1e-12


# --------------------------------------------------------------- the table
def _gmir(tri):
    a1, a2, a3 = tri
    return (a1 + 4.0 * a2 + a3) / 6.0


def _read_table(path=TOML_PATH):
    """Return a dict describing the rule base, read from the TOML alone."""
    with open(path, "rb") as fh:
        doc = tomllib.load(fh)
    d_terms = doc["inputs"]["D"]["terms"]            # insertion order = ascending cores
    p_terms = doc["inputs"]["phi_e"]["terms"]
    assert doc["inputs"]["phi_e"]["unit"] == "deg"
    v_terms = doc["outputs"]["v"]["terms"]
    w_terms = doc["outputs"]["omega"]["terms"]
    assert doc["outputs"]["omega"].get("scale") == "omega_max"
    rules = doc["rules"]
    assert rules["rows"] == "phi_e" and rules["columns"] == "D"
    lines = [ln for ln in rules["table"].strip().splitlines() if ln.strip()]
    header = lines[0].split()
    assert header == list(d_terms), header
    grid = {}
    for ln in lines[1:]:
        row, cells = ln.split("|")
        row = row.strip()
        cells = cells.split()
        assert len(cells) == len(header), ln
        for col, cell in zip(header, cells):
            v_cell, w_cell = cell.split(",")
            grid[(row, col)] = (v_cell.split(":")[0], w_cell.split(":")[0])
    assert {r for r, _ in grid} == set(p_terms)
    return {
        "D": {k: tuple(map(float, t)) for k, t in d_terms.items()},
        "phi": {k: tuple(map(float, t)) for k, t in p_terms.items()},
        "v": {k: tuple(map(float, t)) for k, t in v_terms.items()},
        "w": {k: tuple(map(float, t)) for k, t in w_terms.items()},
        "grid": grid,                                 # (phi term, D term) -> (v term, w term)
        "P_U": _gmir(doc["reliability"][rules["consequent_reliability"]]),
    }


TABLE = _read_table()
D_NAMES = list(TABLE["D"])
P_NAMES = list(TABLE["phi"])
D_CORES = np.array([TABLE["D"][k][1] for k in D_NAMES])
P_CORES = np.array([TABLE["phi"][k][1] for k in P_NAMES])          # degrees
D_LO, D_HI = TABLE["D"][D_NAMES[0]][0], TABLE["D"][D_NAMES[-1]][2]
P_LO, P_HI = TABLE["phi"][P_NAMES[0]][0], TABLE["phi"][P_NAMES[-1]][2]


def _consequents(preset):
    """Crisp consequents (v, omega) per rule, and the (17, 9, 2) grid of them."""
    wmax = OMEGA_MAX[preset]
    cv = {k: _gmir(t) for k, t in TABLE["v"].items()}
    cw = {k: _gmir(t) * wmax for k, t in TABLE["w"].items()}
    G = np.empty((len(P_NAMES), len(D_NAMES), 2))
    for i, p in enumerate(P_NAMES):
        for j, d in enumerate(D_NAMES):
            tv, tw = TABLE["grid"][(p, d)]
            G[i, j] = cv[tv], cw[tw]
    return cv, cw, G


# ------------------------------------------------------------- test points
def _points(n_random, seed):
    """(D [m], phi_e [deg]) test points: cores, edges, cell centres, random."""
    rng = np.random.default_rng(seed)
    pts = []
    # every rule core (153)
    pts += [(d, p) for p in P_CORES for d in D_CORES]
    # universe edges and just outside (D clipped, phi_e wrapped by the map;
    # a negative D is an error, method.md §2)
    for d in (D_LO, D_HI, 3.7, D_LO + 1e-9, D_HI - 1e-9):
        for p in (P_LO, P_HI, -250.0, 250.0, 0.0, P_LO + 1e-9, P_HI - 1e-9):
            pts.append((d, p))
    # cell centres
    dm = 0.5 * (D_CORES[1:] + D_CORES[:-1])
    pm = 0.5 * (P_CORES[1:] + P_CORES[:-1])
    pts += [(d, p) for d in dm[::2] for p in pm[::3]]
    # random, a little beyond the universes on every side (D >= 0)
    d = rng.uniform(D_LO, D_HI + 0.2, n_random)
    p = rng.uniform(P_LO - 20.0, P_HI + 20.0, n_random)
    pts += list(zip(d, p))
    # random near zero heading, where the rules are dense
    d = rng.uniform(0.0, 0.3, n_random // 4)
    p = rng.uniform(-25.0, 25.0, n_random // 4)
    pts += list(zip(d, p))
    P = np.array(pts, dtype=float)
    return P


def _to_map_input(P_deg):
    """(D, phi_deg) -> (D, phi_rad), the map's units."""
    return np.column_stack([P_deg[:, 0], np.radians(P_deg[:, 1])])


_REMAINDER = np.frompyfunc(math.remainder, 2, 1)


def _principal(phi):
    """phi (rad) in (-pi, pi], by the exact IEEE remainder (method.md §2:
    the map wraps angles; -pi is +pi, as the DH block gives it)."""
    r = np.asarray(_REMAINDER(phi, 2 * math.pi), dtype=float)
    return np.where(r == -math.pi, math.pi, r)


def _oracle_input(X, wrap=True):
    """What an oracle sees for a map input: phi wrapped (unless the rule
    base is looked at on its universe) and back in degrees, both clipped
    to the universes."""
    d = np.clip(X[:, 0], D_LO, D_HI)
    phi = _principal(X[:, 1]) if wrap else X[:, 1]
    p = np.clip(np.degrees(phi), P_LO, P_HI)
    return d, p


# ------------------------------------------------------------------ oracles
def bilinear(X, preset="rad_s"):
    """Bilinear interpolation of the consequent grid in index coordinates."""
    _, _, G = _consequents(preset)
    d, p = _oracle_input(np.asarray(X, dtype=float))
    ud = np.interp(d, D_CORES, np.arange(D_CORES.size, dtype=float))
    up = np.interp(p, P_CORES, np.arange(P_CORES.size, dtype=float))
    j = np.minimum(np.floor(ud).astype(int), D_CORES.size - 2)
    i = np.minimum(np.floor(up).astype(int), P_CORES.size - 2)
    s = (ud - j)[:, None]
    t = (up - i)[:, None]
    return ((1 - t) * (1 - s) * G[i, j] + (1 - t) * s * G[i, j + 1]
            + t * (1 - s) * G[i + 1, j] + t * s * G[i + 1, j + 1])


def _fmap_both(fmap, X):
    """The map through both entry points: batch call and the scalar fast path."""
    Y = np.asarray(fmap(X), dtype=float)
    Ys = np.array([fmap.evaluate(float(d), float(p)) for d, p in X], dtype=float)
    return Y, Ys


def _assert_close(Y, R, X, what):
    assert Y.shape == R.shape, (Y.shape, R.shape)
    err = np.abs(Y - R)
    k = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= ATOL, (
        f"{what}: max |diff| {err.max():.3e} at D={X[k[0], 0]!r} m, "
        f"phi_e={X[k[0], 1]!r} rad ({np.degrees(X[k[0], 1])!r} deg), "
        f"output {('v', 'omega')[k[1]]}: map {Y[k]!r} vs oracle {R[k]!r}")


# ----------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def fl1():
    return zfl_analysis.fuzzy_map("fl1")


@pytest.fixture(scope="module")
def zfl():
    return zfl_analysis.fuzzy_map("zfl")


@pytest.fixture(scope="module")
def points():
    return _to_map_input(_points(n_random=300, seed=20200123))


def build_pyit2fls(pyit2fls):
    """PyIT2FLS T1TSK with the same MFs and 153 rules, constant consequents."""
    cv, cw, _ = _consequents("rad_s")
    dom_d = np.linspace(D_LO, D_HI, 11)
    dom_p = np.linspace(P_LO, P_HI, 11)
    sets_d = {k: pyit2fls.T1FS(dom_d, pyit2fls.tri_mf, [*t, 1.0]) for k, t in TABLE["D"].items()}
    sets_p = {k: pyit2fls.T1FS(dom_p, pyit2fls.tri_mf, [*t, 1.0]) for k, t in TABLE["phi"].items()}
    fls = pyit2fls.T1TSK()
    fls.add_input_variable("D")
    fls.add_input_variable("phi")
    fls.add_output_variable("v")
    fls.add_output_variable("omega")
    for (p, d), (tv, tw) in TABLE["grid"].items():
        fls.add_rule([("D", sets_d[d]), ("phi", sets_p[p])],
                     [("v", lambda c=cv[tv]: c), ("omega", lambda c=cw[tw]: c)])
    assert len(fls.rules) == 153
    return fls


def build_simpful(sf):
    """simpful Sugeno system, same MFs, product AND, crisp consequents."""
    cv, cw, _ = _consequents("rad_s")
    fs = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    fs.add_linguistic_variable("D", sf.LinguisticVariable(
        [sf.TriangleFuzzySet(*t, term=k) for k, t in TABLE["D"].items()],
        concept="distance", universe_of_discourse=[D_LO, D_HI]))
    fs.add_linguistic_variable("PHI", sf.LinguisticVariable(
        [sf.TriangleFuzzySet(*t, term=k) for k, t in TABLE["phi"].items()],
        concept="heading error", universe_of_discourse=[P_LO, P_HI]))
    # simpful keeps crisp output values in one namespace for all outputs
    # (v's "O" would overwrite omega's "O"), hence the prefixes.
    for k, c in cv.items():
        fs.set_crisp_output_value(f"v_{k}", c, verbose=False)
    for k, c in cw.items():
        fs.set_crisp_output_value(f"w_{k}", c, verbose=False)
    rules = []
    for (p, d), (tv, tw) in TABLE["grid"].items():
        rules.append(f"IF (D IS {d}) AND (PHI IS {p}) THEN (v IS v_{tv})")
        rules.append(f"IF (D IS {d}) AND (PHI IS {p}) THEN (omega IS w_{tw})")
    fs.add_rules(rules, verbose=False)
    return fs


def eval_pyit2fls(fls, d, p):
    """One T1TSK call per point (array inputs give wrong answers silently)."""
    out = []
    for di, pi in zip(d, p):
        o = fls.evaluate({"D": float(di), "phi": float(pi)}, ())
        out.append((float(o["v"]), float(o["omega"])))
    return np.array(out)


def eval_simpful(fs, d, p):
    out = []
    for di, pi in zip(d, p):
        fs.set_variable("D", float(di), verbose=False)
        fs.set_variable("PHI", float(pi), verbose=False)
        o = fs.Sugeno_inference(["v", "omega"], ignore_warnings=True)
        out.append((float(o["v"]), float(o["omega"])))
    return np.array(out)


@pytest.fixture(scope="module")
def pyit2fls_model():
    return build_pyit2fls(pytest.importorskip("pyit2fls"))


@pytest.fixture(scope="module")
def simpful_model():
    return build_simpful(pytest.importorskip("simpful"))


# -------------------------------------------------------------------- tests
def test_table_read_independently():
    """Sanity of this file's own reading of Table 1 (spec section 1.2)."""
    _, _, G = _consequents("rad_s")
    assert G.shape == (17, 9, 2)
    off = P_NAMES.index("OFF")
    np.testing.assert_allclose(G[off, :, 0], [0, .25, .5, .5, .5, .5, .5, .5, .5], atol=1e-15)
    assert np.all(G[np.arange(17) != off, :, 0] == 0.0)
    np.testing.assert_allclose(G[:, :, 1], -G[::-1, :, 1], atol=1e-15)   # antisymmetric in phi_e
    assert np.all(G[:, :, 1] == G[:, :1, 1])                            # omega independent of D


def test_fl1_equals_bilinear_interpolation(fl1, points):
    rng = np.random.default_rng(7)
    X = np.vstack([points, _to_map_input(np.column_stack([
        rng.uniform(0.0, 3.0, 20000), rng.uniform(-200.0, 200.0, 20000)]))])
    Y = np.asarray(fl1(X), dtype=float)
    _assert_close(Y, bilinear(X), X, "fl1(X) vs bilinear")
    Ys = np.array([fl1.evaluate(float(d), float(p)) for d, p in points], dtype=float)
    _assert_close(Ys, bilinear(points), points, "fl1.evaluate vs bilinear")


def test_fl1_rpm_preset_equals_bilinear_interpolation(points):
    fmap = zfl_analysis.fuzzy_map("fl1", omega_max="rpm")
    _assert_close(np.asarray(fmap(points), dtype=float), bilinear(points, "rpm"),
                  points, "fl1 (rpm) vs bilinear")


def test_fl1_equals_pyit2fls_t1tsk(fl1, pyit2fls_model, points):
    R = eval_pyit2fls(pyit2fls_model, *_oracle_input(points))
    Y, Ys = _fmap_both(fl1, points)
    _assert_close(Y, R, points, "fl1(X) vs PyIT2FLS T1TSK")
    _assert_close(Ys, R, points, "fl1.evaluate vs PyIT2FLS T1TSK")


@pytest.mark.heavy
def test_fl1_equals_simpful_sugeno(fl1, simpful_model, points):
    # simpful costs ~8 ms a point (the second, slow oracle: PyIT2FLS above
    # checks every point): cores, edges and every tenth other point
    n_fixed = 153 + 42
    X = np.vstack([points[:n_fixed], points[n_fixed::10]])
    R = eval_simpful(simpful_model, *_oracle_input(X))
    Y, Ys = _fmap_both(fl1, X)
    _assert_close(Y, R, X, "fl1(X) vs simpful Sugeno")
    _assert_close(Ys, R, X, "fl1.evaluate vs simpful Sugeno")


def test_fl1_property_bilinear(fl1):
    hyp = pytest.importorskip("hypothesis")
    st = pytest.importorskip("hypothesis.strategies")

    @hyp.settings(max_examples=300, deadline=None, derandomize=True)
    @hyp.given(st.floats(0.0, 4.0, allow_nan=False), st.floats(-4.0, 4.0, allow_nan=False))
    def check(d, phi):
        X = np.array([[d, phi]])
        R = bilinear(X)
        _assert_close(np.asarray(fl1(X), dtype=float), R, X, "fl1(X) vs bilinear")
        _assert_close(np.asarray(fl1.evaluate(d, phi), dtype=float)[None, :], R, X,
                      "fl1.evaluate vs bilinear")

    check()


# ---------------------------------------------- Z-FL, spec section 3.9 (1, 5)
def test_zfl_exact_match_at_every_rule_core(zfl):
    _, _, G = _consequents("rad_s")
    X = _to_map_input(np.array([(d, p) for p in P_CORES for d in D_CORES]))
    R = TABLE["P_U"] * G.reshape(-1, 2)
    # radians -> degrees may move a core by an ulp: far inside the exact-match
    # tolerance, and Z-FL's map is flat at its cores (p > 1). On its
    # universe the -180 deg cores are their own rules; as a signal -pi is
    # +pi (wrapped), so the +180 deg rules answer there
    _assert_close(np.asarray(zfl.on_universe(X), dtype=float), R, X,
                  "zfl on its universe at cores vs P(U) * Table 1")
    behind = X[:, 1] == -math.pi
    R_signal = R.copy()
    R_signal[behind] = R[X[:, 1] == math.pi]
    Y, Ys = _fmap_both(zfl, X)
    _assert_close(Y, R_signal, X, "zfl(X) at cores vs P(U) * Table 1")
    _assert_close(Ys, R_signal, X, "zfl.evaluate at cores vs P(U) * Table 1")


def test_zfl_outputs_inside_bounds(zfl, points):
    Y = np.asarray(zfl(points), dtype=float)
    assert np.all(np.isfinite(Y))
    assert np.all((Y[:, 0] >= 0.0) & (Y[:, 0] <= 0.5))
    assert np.all(np.abs(Y[:, 1]) <= OMEGA_MAX["rad_s"])


# ----------------------------------- Z-FL reference, spec sections 3.1-3.6
ALPHAS = np.linspace(0.0, 1.0, 11)
EPS_EXACT = 1e-12


def _index_coord(x, cores):
    """Section 3.1: piecewise-linear map putting term cores on the integers."""
    n = cores.size
    k = int(np.clip(np.searchsorted(cores, x, side="right") - 1, 0, n - 2))
    s = (x - cores[k]) / (cores[k + 1] - cores[k])
    return k, s


def _spreads(n):
    """Left/right spreads of each term in index coordinates (shoulders: 0 outside)."""
    left = np.ones(n)
    right = np.ones(n)
    left[0] = 0.0
    right[-1] = 0.0
    return left, right


def _cut_distance(a, b):
    """Section 3.3: mean over alpha of the mean lower/upper alpha-cut distance."""
    La = a[0] + ALPHAS * (a[1] - a[0])
    Ua = a[2] - ALPHAS * (a[2] - a[1])
    Lb = b[0] + ALPHAS * (b[1] - b[0])
    Ub = b[2] - ALPHAS * (b[2] - b[1])
    return float(np.mean(0.5 * (np.abs(La - Lb) + np.abs(Ua - Ub))))


def _input_distances(x, cores):
    """Distances from the observation A* (section 3.2) to every term of one input."""
    n = cores.size
    left, right = _spreads(n)
    k, s = _index_coord(x, cores)
    u = k + s
    lo = (1 - s) * left[k] + s * left[k + 1]
    hi = (1 - s) * right[k] + s * right[k + 1]
    obs = (u - lo, u, u + hi)
    return np.array([_cut_distance(obs, (i - left[i], i, i + right[i])) for i in range(n)])


def zfl_reference(X, p=4, preset="rad_s", wrap=True):
    """Z-FL map of sections 3.1-3.6 with R* = U and all reliabilities U."""
    _, _, G = _consequents(preset)
    d, ph = _oracle_input(np.asarray(X, dtype=float), wrap)
    out = np.empty((d.size, 2))
    for n_ in range(d.size):
        dD = _input_distances(d[n_], D_CORES)          # (9,)
        dP = _input_distances(ph[n_], P_CORES)         # (17,)
        delta = np.sqrt(dP[:, None] ** 2 + dD[None, :] ** 2)   # (17, 9); d(R*) = 0
        if delta.min() <= EPS_EXACT:
            f = (delta <= EPS_EXACT).astype(float)
        else:
            f = delta ** (-float(p))
        f /= f.sum()
        y = TABLE["P_U"] * np.tensordot(f, G, axes=([0, 1], [0, 1]))
        out[n_] = np.clip(y, [0.0, -OMEGA_MAX[preset]], [0.5, OMEGA_MAX[preset]])
    return out


@pytest.mark.parametrize("p", [4, 2, 1])
def test_zfl_equals_reference_implementation(p, points):
    fmap = zfl_analysis.fuzzy_map("zfl", p=p)
    R = zfl_reference(points, p=p)
    Y, Ys = _fmap_both(fmap, points)
    _assert_close(Y, R, points, f"zfl(X) (p={p}) vs reference")
    _assert_close(Ys, R, points, f"zfl.evaluate (p={p}) vs reference")


def test_zfl_reference_self_checks():
    """The reference reproduces section 3.9 (1) and (2) on its own."""
    _, _, G = _consequents("rad_s")
    X = _to_map_input(np.array([(d, p) for p in P_CORES for d in D_CORES]))
    np.testing.assert_allclose(zfl_reference(X, wrap=False),
                               TABLE["P_U"] * G.reshape(-1, 2), atol=1e-12)
    # interior cell, interior term: distance = |u - k|
    x = 0.5 * (P_CORES[6] + P_CORES[7])
    dist = _input_distances(x, P_CORES)
    for k in range(2, 15):
        assert abs(dist[k] - abs(6.5 - k)) < 1e-12
