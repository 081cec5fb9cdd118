"""Mamdani engine (zfl_analysis/fuzzy/mamdani.py) against independent truths.

Truths used, none of them the engine's own code:

- the aggregate membership and rule firing re-written here in plain
  Python (`_tri`, `_aggregate`, `_levels`) and integrated on a dense grid;
- scikit-fuzzy's control API (Mamdani, min AND, min implication, max
  aggregation, centroid) on the same membership functions and rules;
- centroids worked by hand (closed forms in the comments);
- the rule tables of zfl-method.md section 4.3, typed in again below.
"""
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from zfl_analysis.fuzzy import RuleBaseError
from zfl_analysis.fuzzy import MamdaniInference, load_mamdani

TABLES = (Path(__file__).resolve().parents[1] / "zfl_analysis" / "data"
          / "zhao_fgs_pid.toml")
TERMS = ["NB", "NM", "NS", "ZO", "PS", "PM", "PB"]

# zfl-method.md section 4.3, step 4, typed from the design note.
SPEC_KP = """B B B B B B B
S B B B B B S
S S B B B S S
S S S B S S S
S S B B B S S
S B B B B B S
B B B B B B B"""
SPEC_KD = """S S S S S S S
B B S S S B B
B B B S B B B
B B B B B B B
B B B S B B B
B B S S S B B
S S S S S S S"""
SPEC_ALPHA = """2 2 2 2 2 2 2
3 3 2 2 2 3 3
4 3 3 2 3 3 4
5 4 3 3 3 4 5
4 3 3 2 3 3 4
3 3 2 2 2 3 3
2 2 2 2 2 2 2"""


def _spec(text):
    return [row.split() for row in text.splitlines()]


# ------------------------------------------------------------ independent
def _tri(y, a1, a2, a3):
    """Triangle membership, shoulders flat on their side, 0 off [a1, a3]."""
    if y < a1 or y > a3:
        return 0.0
    if y < a2:
        return (y - a1) / (a2 - a1)
    if y > a2:
        return (a3 - y) / (a3 - a2)
    return 1.0


def _aggregate(y, levels, tris):
    """max_t min(c_t, mu_t(y)) on an array y, written without the engine."""
    y = np.asarray(y, dtype=float)
    mu = np.zeros_like(y)
    for c, (a1, a2, a3) in zip(levels, tris):
        if c <= 0:
            continue
        up = np.ones_like(y) if a2 == a1 else (y - a1) / (a2 - a1)
        down = np.ones_like(y) if a3 == a2 else (a3 - y) / (a3 - a2)
        m = np.where((y >= a1) & (y <= a3), np.minimum(up, down), 0.0)
        mu = np.maximum(mu, np.minimum(c, np.clip(m, 0, 1)))
    return mu


def _dense_centroid(levels, tris, lo, hi, n=2_000_001):
    """Trapezoidal rule on n points plus each vertex and its neighbouring
    floats, so a shoulder's jump costs one ulp of width, not one step."""
    v = np.asarray(tris, dtype=float).ravel()
    y = np.concatenate([np.linspace(lo, hi, n), v, np.nextafter(v, -np.inf),
                        np.nextafter(v, np.inf)])
    y = np.unique(y[(y >= lo) & (y <= hi)])
    mu = _aggregate(y, levels, tris)
    dy = np.diff(y)
    area = np.sum(dy * (mu[1:] + mu[:-1]) / 2)
    moment = np.sum(dy * (y[1:] * mu[1:] + y[:-1] * mu[:-1]) / 2)
    return float(moment / area)


def _levels(x, inputs, rules, n_out_terms):
    """Clip level per output term: max over rules of min of grades."""
    levels = [[0.0] * n for n in n_out_terms]
    for ante, cons in rules:
        w = min(_tri(xj, *inputs[j][a]) for j, (xj, a) in
                enumerate(zip(x, ante)))
        for o, t in enumerate(cons):
            levels[o][t] = max(levels[o][t], w)
    return levels


def _random_triangles(rng, n, lo, hi):
    v = np.sort(rng.uniform(lo, hi, size=(n, 3)), axis=1)
    # some shoulders and some degenerate-free triangles
    for k in range(n):
        r = rng.random()
        if r < 0.2:
            v[k, 0] = v[k, 1]
        elif r < 0.4:
            v[k, 2] = v[k, 1]
    return v


# ----------------------------------------------------------------- tests
def test_table_file_matches_the_design_note():
    eng = load_mamdani(TABLES)
    assert eng.input_names == ("e", "de")
    assert eng.output_names == ("Kp_prime", "Kd_prime", "alpha")
    assert eng.input_terms == (tuple(TERMS), tuple(TERMS))
    for name, spec in (("Kp_prime", SPEC_KP), ("Kd_prime", SPEC_KD),
                       ("alpha", SPEC_ALPHA)):
        o = eng.output_names.index(name)
        got = [[eng.output_terms[o][t] for t in row]
               for row in eng.tables[name]]
        assert got == _spec(spec), name
    # MFs of steps 3 and 5
    cores = np.arange(-3, 4) / 3
    for tri in eng.input_tri:
        np.testing.assert_allclose(tri[:, 1], cores, atol=0)
        np.testing.assert_allclose(tri[1:, 0], cores[:-1], atol=0)
        np.testing.assert_allclose(tri[:-1, 2], cores[1:], atol=0)
    kp, kd, alpha = eng.output_triangles
    np.testing.assert_array_equal(kp, [[0, 0, 1], [0, 1, 1]])
    np.testing.assert_array_equal(kd, [[0, 0, 1], [0, 1, 1]])
    np.testing.assert_array_equal(alpha, [[2, 2, 3], [2, 3, 4], [3, 4, 5],
                                          [4, 5, 5]])
    assert eng.universes == ((0.0, 1.0), (0.0, 1.0), (2.0, 5.0))


@pytest.mark.parametrize("seed", range(6))
def test_exact_centroid_equals_dense_integration_random_firings(seed):
    rng = np.random.default_rng(seed)
    T = rng.integers(2, 6)
    tris = _random_triangles(rng, T, -2.0, 3.0)
    lo, hi = float(tris[:, 0].min()), float(tris[:, 2].max())
    eng = MamdaniInference([[[-1, -1, 1], [-1, 1, 1]]], [tris],
                           [[0]] * T, np.arange(T)[:, None])
    for _ in range(4):
        levels = rng.uniform(0, 1, T) * (rng.random(T) < 0.8)
        if not levels.any():
            levels[0] = 0.3
        want = _dense_centroid(levels, tris.tolist(), lo, hi)
        got = eng.centroid(levels[None], 0)[0]
        assert got == pytest.approx(want, abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_whole_engine_equals_independent_inference(seed):
    # random two-input, two-output rule base: firing, clip levels and the
    # centroid all re-done here
    rng = np.random.default_rng(100 + seed)
    inputs = [_random_triangles(rng, 4, -1, 1), _random_triangles(rng, 3, 0, 2)]
    outputs = [_random_triangles(rng, 3, 0, 1), _random_triangles(rng, 4, 5, 9)]
    ante = np.array([(i, j) for i in range(4) for j in range(3)])
    cons = np.stack([rng.integers(0, 3, len(ante)),
                     rng.integers(0, 4, len(ante))], axis=1)
    eng = MamdaniInference(inputs, outputs, ante, cons)
    rules = list(zip(ante.tolist(), cons.tolist()))
    X = np.column_stack([rng.uniform(-1, 1, 60), rng.uniform(0, 2, 60)])
    checked = 0
    for x in X:
        levels = _levels(x, [t.tolist() for t in inputs], rules, [3, 4])
        if not all(any(c > 0 for c in lv) for lv in levels):
            with pytest.raises(ValueError, match="no rule fires"):
                eng(x[None])
            continue
        got = eng(x[None])[0]
        for o, tris in enumerate(outputs):
            lo, hi = tris[:, 0].min(), tris[:, 2].max()
            want = _dense_centroid(levels[o], tris.tolist(), lo, hi,
                                   n=400_001)
            assert got[o] == pytest.approx(want, abs=2e-8)
        np.testing.assert_allclose(eng.evaluate_one(x.tolist()), got,
                                   rtol=0, atol=1e-13)
        checked += 1
    assert checked >= 10


def test_shoulder_inside_the_universe_is_a_jump():
    # (0, 0, 1) on [-1, 1] at level 1: mu = 1 - y on [0, 1], 0 below 0:
    # centroid int y(1-y) / int (1-y) = (1/6) / (1/2) = 1/3
    eng = MamdaniInference([[[0, 0, 1]]], [[[0, 0, 1]]], [[0]], [[0]],
                           universes=[(-1, 1)])
    assert eng.centroid([[1.0]])[0] == pytest.approx(1 / 3, abs=1e-15)
    assert eng.evaluate_one([0.0])[0] == pytest.approx(1 / 3, abs=1e-15)


def _big(c):
    # Big = (0, 1, 1) clipped at c: area c - c^2/2, moment c^3/3 + c(1-c^2)/2
    return (F(1, 2) - c * c / 6) / (1 - c / 2)


def _piecewise_centroid(pieces):
    """Centroid of a function given as [(p, q, a, b)] meaning a + b y on [p, q]."""
    area = sum(a * (q - p) + b * (q * q - p * p) / 2 for p, q, a, b in pieces)
    moment = sum(a * (q * q - p * p) / 2 + b * (q ** 3 - p ** 3) / 3
                 for p, q, a, b in pieces)
    return moment / area


# (e_hat, de_hat) -> (K'p, K'd, alpha) worked by hand from the tables
HAND = {
    # one rule (ZO, ZO) at grade 1: Big, Big, '3' = (2, 3, 4)
    (0.0, 0.0): (F(2, 3), F(2, 3), F(3)),
    # ZO 0.5 / PS 0.5 on e, ZO on de: rules (ZO,ZO) and (PS,ZO) at 0.5.
    # K'p: B, B -> Big at 0.5 = 11/18; K'd: B, S -> symmetric = 1/2;
    # alpha: '3', '2' -> 0.5 on [2, 3.5], 4 - y on [3.5, 4] = 121/42
    (1 / 6, 0.0): (_big(F(1, 2)), F(1, 2),
                   _piecewise_centroid([(F(2), F(7, 2), F(1, 2), 0),
                                        (F(7, 2), F(4), F(4), F(-1))])),
    # PS 0.5 / PM 0.5, ZO: (PS,ZO) and (PM,ZO): K'p B, B; K'd S, S;
    # alpha '2', '2' -> 0.5 on [2, 2.5], 3 - y on [2.5, 3] = 43/18
    (0.5, 0.0): (_big(F(1, 2)), 1 - _big(F(1, 2)), F(43, 18)),
    # ZO 0.7 / PS 0.3, ZO: K'p B at .7 (both rules B); K'd B .7 + S .3:
    # 0.3 on [0, .3], y on [.3, .7], .7 on [.7, 1]; alpha '3' .7 + '2' .3:
    # .3 on [2, 2.3], y - 2 on [2.3, 2.7], .7 on [2.7, 3.3], 4 - y on [3.3, 4]
    (0.1, 0.0): (_big(F(7, 10)),
                 _piecewise_centroid([(F(0), F(3, 10), F(3, 10), 0),
                                      (F(3, 10), F(7, 10), 0, F(1)),
                                      (F(7, 10), F(1), F(7, 10), 0)]),
                 _piecewise_centroid([(F(2), F(23, 10), F(3, 10), 0),
                                      (F(23, 10), F(27, 10), F(-2), F(1)),
                                      (F(27, 10), F(33, 10), F(7, 10), 0),
                                      (F(33, 10), F(4), F(4), F(-1))])),
    # cores: one rule at grade 1, output = centroid of the whole term:
    # Small 1/3, Big 2/3, '2' 7/3, '3' 3, '4' 4, '5' 14/3
    (1.0, 1.0): (F(2, 3), F(1, 3), F(7, 3)),            # (PB, PB): B S 2
    (0.0, -1.0): (F(1, 3), F(2, 3), F(14, 3)),          # (ZO, NB): S B 5
    (-2 / 3, 1 / 3): (F(2, 3), F(1, 3), F(7, 3)),       # (NM, PS): B S 2
    (-1 / 3, -2 / 3): (F(1, 3), F(2, 3), F(3)),         # (NS, NM): S B 3
}


@pytest.mark.parametrize("point", list(HAND))
def test_hand_worked_gains(point):
    eng = load_mamdani(TABLES)
    want = [float(v) for v in HAND[point]]
    np.testing.assert_allclose(eng.evaluate_one(point), want, rtol=1e-12)
    np.testing.assert_allclose(eng(np.array([point]))[0], want, rtol=1e-12)


def test_hand_values_sanity():
    assert _big(F(1, 2)) == F(11, 18)
    assert HAND[(1 / 6, 0.0)][2] == F(121, 42)
    assert float(HAND[(0.1, 0.0)][1]) == pytest.approx(223 / 375)
    assert float(HAND[(0.1, 0.0)][2]) == pytest.approx(2.8245 / 0.955)


@pytest.mark.filterwarnings("ignore::DeprecationWarning:skfuzzy.*")
@pytest.mark.heavy
def test_against_scikit_fuzzy():
    fuzz = pytest.importorskip("skfuzzy")
    ctrl = pytest.importorskip("skfuzzy.control")
    eng = load_mamdani(TABLES)
    U = np.linspace(-1, 1, 601)                  # holds every core k/3
    e, de = ctrl.Antecedent(U, "e"), ctrl.Antecedent(U, "de")
    cores = np.arange(-3, 4) / 3
    for var in (e, de):
        for k, t in enumerate(TERMS):
            var[t] = fuzz.trimf(U, [cores[max(k - 1, 0)], cores[k],
                                    cores[min(k + 1, 6)]])
    Y, A = np.linspace(0, 1, 20001), np.linspace(2, 5, 30001)
    kp, kd = ctrl.Consequent(Y, "kp"), ctrl.Consequent(Y, "kd")
    al = ctrl.Consequent(A, "al")
    for c in (kp, kd):
        c["S"], c["B"] = fuzz.trimf(Y, [0, 0, 1]), fuzz.trimf(Y, [0, 1, 1])
    for name, tri in zip("2345", ([2, 2, 3], [2, 3, 4], [3, 4, 5], [4, 5, 5])):
        al[name] = fuzz.trimf(A, tri)
    KP, KD, AL = _spec(SPEC_KP), _spec(SPEC_KD), _spec(SPEC_ALPHA)
    rules = [ctrl.Rule(e[ti] & de[tj], (kp[KP[i][j]], kd[KD[i][j]],
                                        al[AL[i][j]]))
             for i, ti in enumerate(TERMS) for j, tj in enumerate(TERMS)]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    X = np.random.default_rng(5).uniform(-1, 1, (12, 2))
    X = np.vstack([X, [[0.1, 0.0], [0.5, -0.25], [-0.9, 0.95]]])
    ours = eng(X)
    for x, got in zip(X, ours):
        sim.input["e"], sim.input["de"] = x
        sim.compute()
        ref = [sim.output["kp"], sim.output["kd"], sim.output["al"]]
        # skfuzzy samples the aggregate on its grid: error O(grid^2)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-7)


def test_grid_centroid_is_the_discrete_formula():
    eng = load_mamdani(TABLES, defuzzification="grid")
    exact = load_mamdani(TABLES)
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (50, 2))
    got = eng(X)
    for x, g in zip(X, got):
        lv = exact.levels(x[None])
        for o, (n, (lo, hi)) in enumerate(zip((201, 201, 301),
                                              exact.universes)):
            y = np.linspace(lo, hi, n)
            mu = _aggregate(y, lv[o][0], exact.output_triangles[o].tolist())
            assert g[o] == pytest.approx(np.sum(y * mu) / np.sum(mu),
                                         abs=1e-12)
        np.testing.assert_allclose(eng.evaluate_one(x.tolist()), g,
                                   rtol=0, atol=1e-12)
    # the grid and exact centroids differ by O(grid step)
    assert np.abs(got - exact(X)).max() < 0.02


def test_single_and_batch_paths_agree():
    eng = load_mamdani(TABLES)
    X = np.random.default_rng(9).uniform(-1, 1, (3000, 2))
    X[:40] = np.round(X[:40] * 3) / 3             # exactly on cores
    batch = eng(X)
    one = np.array([eng.evaluate_one(x) for x in X.tolist()])
    np.testing.assert_allclose(one, batch, rtol=0, atol=1e-13)
    assert batch.shape == (3000, 3)
    assert eng(np.empty((0, 2))).shape == (0, 3)
    # outputs stay inside their universes' term cores
    assert batch[:, :2].min() >= 1 / 3 - 1e-12
    assert batch[:, :2].max() <= 2 / 3 + 1e-12
    assert batch[:, 2].min() >= 7 / 3 - 1e-12
    assert batch[:, 2].max() <= 14 / 3 + 1e-12


def test_firing_and_levels():
    eng = load_mamdani(TABLES)
    w = eng.firing([[0.1, 0.0]])
    assert w.shape == (1, 49)
    fired = {(TERMS[i], TERMS[j]): w[0, 7 * i + j]
             for i in range(7) for j in range(7) if w[0, 7 * i + j] > 0}
    assert fired.keys() == {("ZO", "ZO"), ("PS", "ZO")}
    assert fired[("ZO", "ZO")] == pytest.approx(0.7)
    lv = eng.levels([[0.1, 0.0]])
    np.testing.assert_allclose(lv[0], [[0.0, 0.7]])       # S, B
    np.testing.assert_allclose(lv[1], [[0.3, 0.7]])
    np.testing.assert_allclose(lv[2], [[0.3, 0.7, 0, 0]])
    assert eng.levels_one([0.1, 0.0]) == [list(v[0]) for v in lv]
    mu = eng.aggregate(lv[1][0], [0.0, 0.5, 1.0], output="Kd_prime")
    np.testing.assert_allclose(mu, [0.3, 0.5, 0.7])


@pytest.mark.parametrize("kwargs,match", [
    (dict(defuzzification="mom"), "defuzzification"),
    (dict(antecedents=[[0], [3]]), "out of range"),
    (dict(consequents=[[0], [2]]), "out of range"),
    (dict(antecedents=[[0.0], [1.0]]), "integer"),
    (dict(universes=[(1, 0)]), "lo < hi"),
    (dict(inputs=[[[0, 2, 1], [0, 1, 2]]]), "a1 <= a2 <= a3"),
    (dict(outputs=[[[0, 1, np.nan]]]), "finite"),
    (dict(grid_points=1), "grid_points"),
])
def test_bad_construction(kwargs, match):
    args = dict(inputs=[[[0, 0, 1], [0, 1, 1]]], outputs=[[[0, 0, 1], [0, 1, 1]]],
                antecedents=[[0], [1]], consequents=[[0], [1]])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        MamdaniInference(args.pop("inputs"), args.pop("outputs"),
                         args.pop("antecedents"), args.pop("consequents"),
                         **args)


def test_bad_observations():
    eng = load_mamdani(TABLES)
    with pytest.raises(ValueError, match="must be finite"):
        eng([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="'de' must be finite"):
        eng.evaluate_one([0.0, np.inf])
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        eng([0.0, 0.0])
    # outside every term (the controller clips to [-1, 1] first)
    with pytest.raises(ValueError, match="no rule fires"):
        eng([[1.5, 0.0]])
    with pytest.raises(ValueError, match="no rule fires"):
        eng.evaluate_one([0.0, -1.01])


def _edit(tmp_path, old, new):
    text = TABLES.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "edited.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize("old,new,match", [
    ("NM: S B B B B B S", "NM: S B B B B B", r"row NM needs 7 entries"),
    ("NM: S B B B B B S", "NX: S B B B B B S", r"row 2 must start with 'NM:'"),
    ("ZO: S S S B S S S", "ZO: S S S X S S S", r"column ZO: unknown term 'X'"),
    ("PB: 2 2 2 2 2 2 2\n", "", r"tables.alpha: expected 7 rows"),
    ("S = [0.0, 0.0, 1.0]         # Small\nB", "S = [0.0, 1.0, 0.5]\nB",
     r"a1 <= a2 <= a3"),
    ('universe = [2.0, 5.0]', 'universe = [5.0, 2.0]', "lo < hi"),
    # unknown keys are errors naming the closest known one (was: "missing
    # [tables]" / "inputs.de: needs a [..terms] table")
    ("[tables]", "[tablez]",
     r"line \d+: unknown table \[tablez\] \(did you mean 'tables'\?\)"),
    ("alpha = \"\"\"", "beta = \"\"\"", r"missing \['alpha'\]"),
    ("[inputs.de.terms]", "[inputs.de.termz]",
     r"unknown table \[inputs.de.termz\] \(did you mean 'terms'\?\)"),
    ("[meta]", "[meta", "not valid TOML"),
])
def test_bad_table_files(tmp_path, old, new, match):
    path = _edit(tmp_path, old, new)
    with pytest.raises(RuleBaseError, match=match) as info:
        load_mamdani(path)
    assert "edited.toml" in str(info.value)


def test_missing_table_file(tmp_path):
    with pytest.raises(RuleBaseError, match="cannot read"):
        load_mamdani(tmp_path / "nope.toml")


def test_edited_table_changes_the_output(tmp_path):
    # ZO/ZO of K'p from B to S: at (0, 0) K'p becomes Small's centroid 1/3
    path = _edit(tmp_path, "ZO: S S S B S S S", "ZO: S S S S S S S")
    eng = load_mamdani(path)
    assert eng.evaluate_one([0.0, 0.0])[0] == pytest.approx(1 / 3)
    assert eng.source == str(path)
