"""Sparse rule bases (issue 14 item 2): drawing, filling, files, engines.

Oracles: a hand-built 3 x 3 table with one cell removed, whose Z-FL
output is the weighted average of the remaining rules worked by hand
(translated triangles of unit spread: the alpha-cut distance between two
is the shift), the Kóczy–Hirota variant likewise on the flanking rules
that exist, a gap-filling rule computed by hand from its neighbours; the
complete base with keep = 1 bit-identical to the original; the per-run
path as the oracle of the lock-step batch path.
"""
import dataclasses
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import (LinguisticVariable,
                                OutputVariable, RuleBase, RuleBaseError,
                                SugenoInference, ZFLInference, load_rule_base)
from zfl_analysis.fuzzy.rulefile_writer import rule_base_toml
from zfl_analysis.fuzzy.sparse import (fill_gaps, is_complete, missing_cells,
                                       sparsify)
from zfl_analysis.maps import fuzzy_map
from zfl_analysis.maps_rows import stacked_map

P_U = 0.85                       # GMIR of U = (0.7, 0.85, 1.0)
P_S = 0.5                        # GMIR of S = (0.2, 0.5, 0.8)
REL = {"S": [0.2, 0.5, 0.8], "U": [0.7, 0.85, 1.0], "A": [0.9, 1.0, 1.0]}
#: consequent term (value = index) of cell (k0, k1) of the hand table
VALUES = np.array([[0, 3, 1],
                   [2, 4, 4],
                   [1, 0, 2]])


def _var(name):
    # unit spreads everywhere (the outer feet beyond the universe [0, 2]):
    # in index coordinates every term is the unit triangle translated
    return LinguisticVariable(name, ("L", "M", "H"),
                              [[-1, 0, 1], [0, 1, 2], [1, 2, 3]])


def hand_base(drop=((1, 1),)):
    """The 3 x 3 table of VALUES without the cells `drop`."""
    out = OutputVariable("v", tuple("abcde"),
                         [[k - 0.5, k, k + 0.5] for k in range(5)], (0, 4))
    cells = [(k0, k1) for k1 in range(3) for k0 in range(3)
             if (k0, k1) not in drop]
    n = len(cells)
    return RuleBase((_var("x"), _var("y")), (out,), np.array(cells),
                    np.array([[VALUES[c]] for c in cells]), REL,
                    np.full((n, 2), "U", dtype=object),
                    np.full((n, 1), "U", dtype=object), source="<hand>")


def hand_average(obs, cells, p):
    """P(B*) P(R*) by hand: weights |obs - cell|**-p over `cells`."""
    w = [math.dist(obs, c) ** -p for c in cells]
    return sum(wi * VALUES[c] for wi, c in zip(w, cells)) / sum(w) * P_U


@pytest.fixture(scope="module")
def table1():
    return load_rule_base(scales={"omega_max": 6.0})


# ------------------------------------------------------------- Z-FL by hand
def test_zfl_averages_the_rules_that_exist_by_hand():
    rb = hand_base()
    present = [tuple(c) for c in rb.antecedents]
    engine = ZFLInference(rb, p=4)
    for obs in [(1.0, 1.0), (0.5, 1.0), (1.3, 0.4)]:
        want = hand_average(obs, present, 4)
        assert engine.evaluate_one(list(obs))[0] == pytest.approx(want,
                                                                  rel=1e-12)
        assert engine(np.array([obs]))[0, 0] == pytest.approx(want, rel=1e-12)
    # at the absent cell's core: edges weigh 1, corners 1/4
    edges, corners = [(0, 1), (2, 1), (1, 0), (1, 2)], [(0, 0), (0, 2),
                                                        (2, 0), (2, 2)]
    by_hand = (sum(VALUES[c] for c in edges)
               + sum(VALUES[c] for c in corners) / 4) / 5 * P_U
    assert engine.evaluate_one([1.0, 1.0])[0] == pytest.approx(by_hand)


def test_kh_uses_the_flanking_rules_that_exist_by_hand():
    rb = hand_base()
    engine = ZFLInference(rb, p=1, rules="flanking")
    # (1, 1) lies in the last cell [1, 2]^2: of its corners (1, 1) is absent
    want = ((VALUES[1, 2] + VALUES[2, 1] + VALUES[2, 2] / math.sqrt(2))
            / (2 + 1 / math.sqrt(2)) * P_U)
    assert engine.evaluate_one([1.0, 1.0])[0] == pytest.approx(want)
    assert engine(np.array([[1.0, 1.0]]))[0, 0] == pytest.approx(want)


def test_kh_with_no_flanking_rule_averages_every_rule_by_hand():
    drop = ((0, 0), (1, 0), (0, 1), (1, 1))       # the whole cell [0, 1]^2
    rb = hand_base(drop)
    present = [tuple(c) for c in rb.antecedents]
    engine = ZFLInference(rb, p=1, rules="flanking")
    want = hand_average((0.5, 0.5), present, 1)
    assert engine.evaluate_one([0.5, 0.5])[0] == pytest.approx(want)
    assert engine.weights(np.array([[0.5, 0.5]])).sum() == pytest.approx(1)


# ------------------------------------------------------------- filling
def test_fill_gaps_by_hand():
    rb = fill_gaps(hand_base())
    assert rb.n_rules == 9 and is_complete(rb)
    i = [tuple(c) for c in rb.antecedents].index((1, 1))
    # neighbours 3 (0,1), 0 (2,1), 2 (1,0), 4 (1,2): mean 2.25 -> term 2
    assert rb.consequents[i, 0] == 2
    assert rb.consequent_reliability[i, 0] == "S"   # the least reliable
    assert "filled from 4 neighbours" in rb.labels[i]
    # the others unchanged
    for j, c in enumerate(map(tuple, rb.antecedents)):
        if c != (1, 1):
            assert rb.consequents[j, 0] == VALUES[c]
            assert rb.consequent_reliability[j, 0] == "U"


def test_fill_gaps_two_passes_by_hand():
    rb = fill_gaps(hand_base(((0, 0), (0, 1), (1, 0))), reliability="A")
    got = {tuple(c): int(k) for c, k in zip(rb.antecedents, rb.consequents[:, 0])}
    # pass 1: (0,1) from (0,2)=1 and (1,1)=4 -> 2.5 -> term 2 (first of 2, 3);
    # (1,0) from (2,0)=1 and (1,1)=4 -> term 2; pass 2: (0,0) from both -> 2
    assert got[0, 1] == 2 and got[1, 0] == 2 and got[0, 0] == 2
    assert set(rb.consequent_reliability[:, 0]) == {"A", "U"}


def test_sugeno_on_a_filled_gap_is_the_filled_rule():
    engine = SugenoInference(fill_gaps(hand_base()))   # product-sum form
    assert engine.evaluate_one([1.0, 1.0])[0] == 2.0      # the filled term
    # half-way to (2, 1) (value 0): grades 1/2 and 1/2 of rules 2 and 0
    assert engine(np.array([[1.5, 1.0]]))[0, 0] == pytest.approx(1.0)


def test_fl_maps_fill_and_zfl_interpolates(table1):
    sparse = sparsify(table1, keep=0.25, seed=4)
    filled = fill_gaps(sparse)
    X = np.array([[0.4, 0.0], [1.0, -0.3], [0.05, 2.0], [2.5, math.pi]])
    for name in ("fl1", "fl2"):
        assert np.array_equal(fuzzy_map(name, rule_base=sparse)(X),
                              fuzzy_map(name, rule_base=filled)(X))
        with pytest.raises(ValueError, match="gaps='fill'"):
            fuzzy_map(name, rule_base=sparse, gaps="interpolate")
    zmap = fuzzy_map("zfl", rule_base=sparse)
    assert zmap.engine.rule_base.n_rules == sparse.n_rules
    assert np.array_equal(fuzzy_map("zfl", rule_base=sparse, gaps="fill")(X),
                          fuzzy_map("zfl", rule_base=filled)(X))
    with pytest.raises(ValueError, match="gaps"):
        fuzzy_map("zfl", rule_base=sparse, gaps="nearest")


# ------------------------------------------------------------- sparsify
def test_keep_one_is_bit_identical(table1):
    full = sparsify(table1, keep=1.0, seed=9)
    for field in ("antecedents", "consequents", "antecedent_reliability",
                  "consequent_reliability"):
        assert np.array_equal(getattr(full, field), getattr(table1, field))
    assert full.labels == table1.labels
    X = np.column_stack([np.linspace(0, 2.6, 41), np.linspace(-3.1, 3.1, 41)])
    for name, kw in (("zfl", {}), ("zfl", {"interpolation": "kh"}),
                     ("fl1", {}), ("fl2", {})):
        a = fuzzy_map(name, rule_base=full, **kw)
        b = fuzzy_map(name, rule_base=table1, **kw)
        assert np.array_equal(a(X), b(X)) and np.array_equal(a.rows(X),
                                                             b.rows(X))


def test_patterns_and_seeds(table1):
    a = sparsify(table1, keep=0.5, seed=3)
    assert np.array_equal(a.antecedents, sparsify(table1, 0.5, seed=3).antecedents)
    assert not np.array_equal(a.antecedents,
                              sparsify(table1, 0.5, seed=4).antecedents)
    assert a.n_rules == round(0.5 * 153)
    rows = sparsify(table1, keep=0.25, seed=1, pattern="rows")
    kept = set(rows.antecedents[:, 1].tolist())
    assert len(kept) == 4 and rows.n_rules == 4 * 9           # whole rows
    cols = sparsify(table1, keep=0.5, seed=1, pattern="columns")
    assert cols.n_rules == 4 * 17                           # round(4.5) = 4
    board = sparsify(table1, keep=0.5, seed=1, pattern="checkerboard")
    assert np.all(board.antecedents.sum(axis=1) % 2 == 1)
    assert len(missing_cells(board)) == 153 - board.n_rules
    with pytest.raises(ValueError, match="checkerboard"):
        sparsify(table1, keep=0.3, pattern="checkerboard")
    with pytest.raises(ValueError, match="keep"):
        sparsify(table1, keep=0.0)
    with pytest.raises(ValueError, match="pattern"):
        sparsify(table1, pattern="diagonal")


@pytest.mark.parametrize("pattern", ["random", "rows", "columns",
                                     "checkerboard"])
def test_every_engine_finite_on_sparse_bases(table1, pattern):
    D = np.concatenate([[0.0, 0.05, 0.4, 2.5, 3.0], np.linspace(0, 2.7, 13)])
    phi = np.concatenate([[-math.pi + 1e-9, 0.0, math.pi],
                          np.linspace(-3.1, 3.1, 11)])
    X = np.array([(d, f) for d in D for f in phi])
    keep = 0.5 if pattern == "checkerboard" else 0.1
    rb = sparsify(table1, keep=keep, seed=2, pattern=pattern)
    for name, kw in (("zfl", {}), ("zfl", {"interpolation": "kh"}),
                     ("fl1", {}), ("fl2", {})):
        m = fuzzy_map(name, rule_base=rb, **kw)
        Y = m(X)
        assert np.isfinite(Y).all()
        assert ((Y >= m._lo) & (Y <= m._hi)).all()
        np.testing.assert_allclose(m.rows(X), Y, rtol=1e-12, atol=1e-12)
        assert np.array_equal(m.rows(X[:20]),
                              np.array([m.evaluate(*x) for x in X[:20]]))


# ------------------------------------------------------------- rule files
def test_sparse_rule_file_round_trip(table1, tmp_path):
    rb = fill_gaps(sparsify(table1, keep=0.5, seed=5, pattern="checkerboard"))
    rb = sparsify(rb, keep=0.6, seed=6)           # sparse, with S cells
    path = tmp_path / "sparse.toml"
    text = rule_base_toml(rb)
    assert 'missing = "allow"' in text
    path.write_text(text)
    back = load_rule_base(path, scales={"omega_max": 6.0})

    def cells(b):
        return sorted((tuple(a), tuple(c), tuple(r)) for a, c, r in zip(
            b.antecedents.tolist(), b.consequents.tolist(),
            b.consequent_reliability.tolist()))
    assert cells(back) == cells(rb)
    assert rule_base_toml(back) == text


def test_missing_cell_needs_allow(table1, tmp_path):
    text = rule_base_toml(sparsify(table1, keep=0.9, seed=0))
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if "|" in line and " - " in
              line + " ")
    path = tmp_path / "strict.toml"
    path.write_text(text.replace('missing = "allow"\n', ""))
    with pytest.raises(RuleBaseError,
                       match=rf"strict.toml, line {at}: rule \(phi_e=\w+, "
                             r"D=\w+\): cell '-' marks a missing rule"):
        load_rule_base(path, scales={"omega_max": 6.0})
    path.write_text(text.replace('missing = "allow"', 'missing = "yes"'))
    with pytest.raises(RuleBaseError, match="missing = 'yes' must be one of"):
        load_rule_base(path, scales={"omega_max": 6.0})


# ------------------------------------------------------------- batch path
def test_stacked_and_batch_paths_on_sparse_bases(table1):
    sparse = [sparsify(table1, keep=k, seed=s) for k in (0.5, 0.25)
              for s in (0, 1)]
    X = np.array([[0.3, 0.2], [1.2, -1.0], [0.0, 3.0], [2.0, -0.01]])
    # fl1's filled bases stack (one vectorised call), equal row by row
    maps = [fuzzy_map("fl1", rule_base=rb, core_warp={"phi_e": w})
            for rb, w in zip(sparse, (0.8, 1.0, 1.2, 1.5))]
    stacked = stacked_map(maps)
    assert stacked is not None
    got = stacked.rows(X)
    for i, m in enumerate(maps):
        assert np.array_equal(got[i], m.rows(X[i:i + 1])[0])
    # Z-FL over absent rules does not stack: the group path
    assert stacked_map([fuzzy_map("zfl", rule_base=rb) for rb in sparse]) \
        is None
    sc = dataclasses.replace(zfl.scenario("circle"), T=2.0)
    for name in ("zfl", "fl1"):
        opts = [{"rule_base": rb} for rb in sparse]
        batch = zfl.run_batch(name, sc, seeds=1, noise="low", options=opts)
        for i, o in enumerate(opts):
            one = zfl.run(name, sc, noise="low", seed=1, **o)
            assert np.array_equal(one.response.outputs,
                                  batch[i].response.outputs)
            assert np.isfinite(one.response.outputs).all()


# ------------------------------------------------------------- FL-PID tables
def _zhao_with(tmp_path, old, new, allow=True):
    from zfl_analysis.systems.controllers.fuzzy_pid import (
        default_fuzzy_pid_tables_path)
    text = default_fuzzy_pid_tables_path().read_text()
    assert text.count(old) == 1
    text = text.replace(old, new)
    if allow:
        text = text.replace("[meta]", 'missing = "allow"\n\n[meta]', 1)
    path = tmp_path / "zhao_sparse.toml"
    path.write_text(text)
    return path


def test_fl_pid_table_gap_filled_by_hand(tmp_path):
    from zfl_analysis.fuzzy import load_mamdani
    # alpha, row NS, column NB (a 4): neighbours 3 (NM), 5 (ZO), 3 (NS, NM);
    # values (GMIR) 3, (4 + 4*5 + 5)/6 = 4.833, 3: mean 3.611 -> term "4"
    path = _zhao_with(tmp_path, "NS: 4 3 3 2 3 3 4", "NS: - 3 3 2 3 3 4")
    engine = load_mamdani(path)
    assert engine.filled["alpha"].tolist() == [[2, 0]]
    assert engine.output_terms[2][engine.tables["alpha"][2, 0]] == "4"
    # the filled table is the shipped one: FL-PID's run is bit-identical
    sc = dataclasses.replace(zfl.scenario("circle"), T=2.0)
    got = zfl.run("flpid", sc, noise="low", seed=1, tables=path)
    want = zfl.run("flpid", sc, noise="low", seed=1)
    assert np.array_equal(got.response.outputs, want.response.outputs)
    strict = _zhao_with(tmp_path, "NS: 4 3 3 2 3 3 4", "NS: - 3 3 2 3 3 4",
                        allow=False)
    line = next(i for i, s in enumerate(strict.read_text().splitlines(), 1)
                if s.startswith("NS: -"))
    with pytest.raises(RuleBaseError, match=rf"line {line}: tables.alpha: "
                                            r"row NS, column NB: '-' marks"):
        load_mamdani(strict)
