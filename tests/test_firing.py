"""Rule activations (``FuzzyMap.firing``, ``zfl.fuzzy.rule_firing``).

Oracles, none of them the code under test:

- the engines' own outputs: the output recomputed here from the
  activations and the consequents (Z-FL: ``(w . P(B)) (w . P(R))``;
  Sugeno: ``f . c / sum f``; type 2: the switch-point formula of
  ``_type2_reference``; Mamdani: the exact centroid of the clipped
  consequents, integrated piece by piece here) equals what the map or the
  engine returns, to 1e-12;
- Table 1 as the method spec states it (``_rulefiles``): the rule names
  and their consequent terms;
- one observation worked by hand for Sugeno (two rules firing).
"""
import math
from itertools import combinations, product

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import load_mamdani, rule_firing
from zfl_analysis.systems.controllers.fuzzy_pid import (
    default_fuzzy_pid_tables_path)

from _rulefiles import D_TERMS, PHI_TERMS, spec_cell
from _type2_reference import _switch_point_truth

ATOL = 1e-12


@pytest.fixture(scope="module")
def maps():
    return {name: zfl.fuzzy_map(name) for name in ("zfl", "fl1", "fl2")}


@pytest.fixture(scope="module")
def observations():
    """Random (D, phi_e) in signal units, plus cores, edges and outside."""
    rng = np.random.default_rng(15)
    X = np.column_stack([rng.uniform(0, 3.0, 40),
                         rng.uniform(-math.pi, math.pi, 40)])
    exact = [[0.2, 0.0], [0.0, math.radians(-135.0)], [2.5, math.pi],
             [4.0, 0.3], [0.3, math.radians(12.0)]]
    return np.vstack([X, exact])


def _recomputed(f):
    """A Sugeno/type-1 output from activations and crisp consequents."""
    return (f.values @ f.consequents) / f.values.sum(axis=-1, keepdims=True)


def test_zfl_weights_sum_to_one_and_give_the_output(maps, observations):
    for fmap in (maps["zfl"], zfl.fuzzy_map("zfl", interpolation="kh")):
        f = fmap.firing(observations)
        assert f.kind == "weights" and f.normalised
        assert f.values.shape == (len(observations), 153)
        assert np.all(f.values >= 0)
        np.testing.assert_allclose(f.values.sum(axis=1), 1.0, atol=ATOL)
        y = (f.values @ f.consequents) * (f.values @ f.consequent_reliability)
        y = np.clip(y, fmap.bounds[:, 0], fmap.bounds[:, 1])
        np.testing.assert_allclose(y, fmap(observations), rtol=0, atol=ATOL)
    # an observation on a rule's cores: that rule alone (exact match)
    f = maps["zfl"].firing([0.2, 0.0])
    assert f.values[f.rule_index(("VN", "OFF"))] == 1.0
    assert np.count_nonzero(f.values) == 1


def test_sugeno_strengths_give_the_output(maps, observations):
    fmap = maps["fl1"]
    f = fmap.firing(observations)
    assert f.kind == "strengths" and not f.normalised
    assert np.all((f.values >= 0) & (f.values <= 1))
    # Ruspini partitions: the product strengths sum to 1 anyway, and at
    # most the 4 rules of one table cell fire
    np.testing.assert_allclose(f.values.sum(axis=1), 1.0, atol=ATOL)
    assert np.count_nonzero(f.values, axis=1).max() <= 4
    np.testing.assert_allclose(_recomputed(f), fmap(observations), rtol=0,
                               atol=ATOL)


def test_sugeno_hand_worked_observation(maps):
    """D = 0.2 m (the core of VN: mu_VN = 1, no other D term), phi_e = -2
    deg: mu_TVSN = (0 - (-2)) / 5 = 0.4, mu_OFF = (-2 + 5) / 5 = 0.6. Two
    rules fire: (VN, TVSN) -> (O, SN) at 0.4 and (VN, OFF) -> (F, O) at 0.6:
    v = 0.6 * 0.5 = 0.3 m/s, omega = 0.4 * (-0.5 * 6) = -1.2 rad/s."""
    fmap = maps["fl1"]
    x = [0.2, math.radians(-2.0)]
    f = fmap.firing(x)
    assert f.values.shape == (153,)
    fired = {f.rules[i]: f.values[i] for i in np.flatnonzero(f.values)}
    assert fired.keys() == {("VN", "TVSN"), ("VN", "OFF")}
    assert fired[("VN", "TVSN")] == pytest.approx(0.4, abs=ATOL)
    assert fired[("VN", "OFF")] == pytest.approx(0.6, abs=ATOL)
    assert f.consequent_terms[f.rule_index(("VN", "OFF"))] == ("F", "O")
    np.testing.assert_allclose(fmap.evaluate(*x), (0.3, -1.2), atol=ATOL)


def test_type2_intervals_give_the_output(maps, observations):
    fmap = maps["fl2"]
    f = fmap.firing(observations)
    assert f.kind == "intervals"
    assert np.all((0 <= f.lower) & (f.lower <= f.upper) & (f.upper <= 1))
    np.testing.assert_array_equal(f.values, f.upper)
    want = np.empty((len(observations), 2))
    for i in range(len(observations)):
        for o in range(2):
            yl, yr = _switch_point_truth(f.consequents[:, o], f.lower[i],
                                         f.upper[i])
            want[i, o] = 0.5 * (yl + yr)
    np.testing.assert_allclose(want, fmap(observations), rtol=0, atol=ATOL)
    # the collapsed FOU is the type-1 map: intervals equal the strengths
    flat = zfl.fuzzy_map("fl2", fou_shrink=0.0, lower_height=1.0)
    g = flat.firing(observations)
    np.testing.assert_allclose(g.lower, g.upper, atol=ATOL)
    np.testing.assert_allclose(g.upper, maps["fl1"].firing(observations)
                               .values, atol=ATOL)


def _exact_centroid(levels, tris, lo, hi):
    """Centroid of max_t min(c_t, mu_t(y)) on [lo, hi], integrated exactly:
    every pairwise crossing of the lines the aggregate is made of (the
    triangles' sides and the clip levels) is a breakpoint, so the aggregate
    is linear between consecutive ones; each piece's line is read off at
    two interior points (a shoulder's jump sits on a breakpoint)."""
    lines = []                                  # mu = a + b y
    for (a1, a2, a3), c in zip(tris, levels):
        if a2 > a1:
            lines.append((-a1 / (a2 - a1), 1 / (a2 - a1)))
        if a3 > a2:
            lines.append((a3 / (a3 - a2), -1 / (a3 - a2)))
        lines.append((c, 0.0))
    points = {lo, hi} | {float(v) for v in np.ravel(tris)}
    for (a, b), (c, d) in combinations(lines, 2):
        if b != d:
            points.add((c - a) / (b - d))
    ys = sorted(p for p in points if lo <= p <= hi)

    def mu(y):
        out = 0.0
        for (a1, a2, a3), c in zip(tris, levels):
            if a1 <= y <= a3:
                up = 1.0 if a2 == a1 else (y - a1) / (a2 - a1)
                down = 1.0 if a3 == a2 else (a3 - y) / (a3 - a2)
                out = max(out, min(c, up, down))
        return out

    area = moment = 0.0
    for p, q in zip(ys[:-1], ys[1:]):
        y1, y2 = p + (q - p) / 4, p + 3 * (q - p) / 4
        m1, m2 = mu(y1), mu(y2)
        b = (m2 - m1) / (y2 - y1)
        a = m1 - b * y1
        area += a * (q - p) + b * (q * q - p * p) / 2
        moment += a * (q * q - p * p) / 2 + b * (q ** 3 - p ** 3) / 3
    return moment / area


def test_mamdani_strengths_give_the_output():
    eng = load_mamdani(default_fuzzy_pid_tables_path())
    rng = np.random.default_rng(4)
    X = np.vstack([rng.uniform(-1, 1, (12, 2)), [[0.0, 0.0], [1.0, -1.0]]])
    f = rule_firing(eng, X)
    assert f.engine == "mamdani" and f.kind == "strengths"
    assert f.consequents is None and len(f.rules) == 49
    assert f.rules[0] == (eng.input_terms[0][eng.antecedents[0, 0]],
                          eng.input_terms[1][eng.antecedents[0, 1]])
    got = eng(X)
    for i in range(len(X)):
        for o, tris in enumerate(eng.output_triangles):
            terms = eng.output_terms[o]
            levels = [max([f.values[i, r] for r in range(f.n_rules)
                           if f.consequent_terms[r][o] == t], default=0.0)
                      for t in terms]
            lo, hi = eng.universes[o]
            want = _exact_centroid(levels, tris.tolist(), lo, hi)
            assert abs(want - got[i, o]) <= ATOL * max(1.0, abs(want))


def test_rule_names_are_table_1(maps):
    for fmap in maps.values():
        f = fmap.firing([0.5, 0.1])
        assert f.input_names == ("D", "phi_e")
        assert set(f.rules) == set(product(D_TERMS, PHI_TERMS))
        assert f.terms == (tuple(D_TERMS), tuple(PHI_TERMS))
        for rule, cons in zip(f.rules, f.consequent_terms):
            d, phi = rule
            assert cons == spec_cell(phi, d), rule
        grid = f.grid()
        assert grid.shape == (9, 17) and not np.isnan(grid).any()
        assert grid[D_TERMS.index("VN"), PHI_TERMS.index("SP")] == \
            f.values[f.rule_index(("VN", "SP"))]
        frame = f.to_frame()
        assert frame.columns.names == ["D", "phi_e"] or \
            list(frame.columns.names)[-2:] == ["D", "phi_e"]


def test_firing_takes_signal_units_and_refuses_bad_input(maps):
    fmap = maps["fl1"]
    # phi_e in rad, wrapped: 2 pi + x is x
    a = fmap.firing([0.3, 0.2]).values
    np.testing.assert_allclose(a, fmap.firing([0.3, 0.2 + 2 * math.pi])
                               .values, rtol=0, atol=ATOL)
    with pytest.raises(ValueError, match="distance"):
        fmap.firing([-0.1, 0.0])
    with pytest.raises(ValueError, match="finite"):
        fmap.firing([[0.1, np.nan]])
    with pytest.raises(KeyError, match="no rule"):
        fmap.firing([0.1, 0.0]).rule_index(("VN", "XX"))
    with pytest.raises(TypeError, match="engine"):
        rule_firing(object(), [[0.0, 0.0]])


# ------------------------------------------------------------ over a run
@pytest.fixture(scope="module")
def runs():
    """Short runs (the line: 141 samples) with and without the record."""
    return {name: zfl.run(name, "line", noise="high", seed=2,
                          record_firing=True) for name in ("zfl", "fl1",
                                                           "fl2")}


def test_recording_does_not_change_the_run(runs):
    plain = zfl.run("zfl", "line", noise="high", seed=2)
    assert plain.firing is None
    np.testing.assert_array_equal(plain.response.outputs,
                                  runs["zfl"].response.outputs)
    assert plain.metrics == runs["zfl"].metrics


def test_recorded_activations_give_the_recorded_commands(runs):
    for name, res in runs.items():
        f = res.firing
        T = len(res.response.time)
        assert f.values.shape == (T, 153)
        np.testing.assert_array_equal(f.time, res.response.time)
        cmd = np.column_stack([res.signal("v"), res.signal("omega")])
        if name == "zfl":
            y = (f.values @ f.consequents) * (f.values
                                              @ f.consequent_reliability)
        elif name == "fl1":
            y = _recomputed(f)
        else:       # type 2: checked against the switch points above;
            # here: the map's own output at the recorded (D, phi_e)
            X = np.column_stack([res.signal("D"), res.signal("phi_e")])
            y = zfl.fuzzy_map("fl2")(X)
        bounds = zfl.fuzzy_map(name).bounds
        np.testing.assert_allclose(np.clip(y, bounds[:, 0], bounds[:, 1]),
                                   cmd, rtol=0, atol=ATOL, err_msg=name)


def test_run_params_select_the_map_and_batch_matches_runs():
    options = [{"p": 2.0}, {"p": 4.0}]
    batch = zfl.run_batch("zfl", "line", seeds=[1, 2], noise="high",
                          options=options, record_firing=True)
    assert len(batch.firing) == 2
    for i, opts in enumerate(options):
        one = zfl.run("zfl", "line", noise="high", seed=i + 1,
                      record_firing=True, **opts)
        np.testing.assert_allclose(batch[i].firing.values, one.firing.values,
                                   rtol=0, atol=ATOL)
        X = np.column_stack([one.signal("D"), one.signal("phi_e")])
        np.testing.assert_allclose(
            one.firing.values, zfl.fuzzy_map("zfl", **opts).firing(X).values,
            rtol=0, atol=0)
    # a run-time param (not a build option) selects the map too
    viap = zfl.run("zfl", "line", noise="high", seed=1, params={"p": 2.0},
                   record_firing=True)
    np.testing.assert_allclose(viap.firing.values, batch[0].firing.values,
                               rtol=0, atol=ATOL)
    table = zfl.analysis.firing_table(batch)
    assert table.index.names == ["run", "t"]
    assert table.shape == (2 * len(batch.time), 153)
    plain = zfl.run_batch("zfl", "line", seeds=[1, 2], noise="high",
                          options=options)
    assert plain.firing is None and plain[0].firing is None
    np.testing.assert_array_equal(plain.outputs, batch.outputs)


def test_record_firing_refuses_controllers_without_rules():
    with pytest.raises(ValueError, match="record_firing needs"):
        zfl.run("kanayama", "line", record_firing=True)
    with pytest.raises(ValueError, match="record_firing needs"):
        zfl.run_batch("kanayama", "line", record_firing=True)
    with pytest.raises(TypeError, match="record_firing"):
        zfl.run("zfl", "line", record_firing="yes")
    with pytest.raises(ValueError, match="record_firing=True"):
        zfl.analysis.firing_table(zfl.run("fl1", "line"))


def test_flpid_records_its_schedulers_at_the_normalised_errors():
    """The loops' normalised errors worked from the module docstring's
    formulas on the recorded D, phi_e: e_v = D cos(phi_e), E_v = 1 m,
    Edot_v = 1 m/s; e_omega = phi_e, its change wrapped, E = pi rad,
    Edot = 2 rad/s; de_0 = 0; e_hat = clip(e / E), de_hat = clip(de /
    (Edot h))."""
    res = zfl.run("flpid", "line", noise="high", seed=2, record_firing=True)
    h = res.scenario.h
    D, phi = res.signal("D"), res.signal("phi_e")
    engine = load_mamdani(default_fuzzy_pid_tables_path())
    for loop, e, E, Edot, wrap in (("v", D * np.cos(phi), 1.0, 1.0, False),
                                   ("omega", phi, math.pi, 2.0, True)):
        de = np.concatenate([[0.0], np.diff(e)])
        if wrap:
            de = (de + math.pi) % (2 * math.pi) - math.pi
        X = np.column_stack([np.clip(e / E, -1, 1),
                             np.clip(de / (Edot * h), -1, 1)])
        f = res.firing[loop]
        assert f.values.shape == (len(D), 49) and f.engine == "mamdani"
        np.testing.assert_allclose(f.values, rule_firing(engine, X).values,
                                   rtol=0, atol=ATOL, err_msg=loop)
    batch = zfl.run_batch("flpid", "line", seeds=[2], noise="high",
                          record_firing=True)
    np.testing.assert_array_equal(batch[0].firing["omega"].values,
                                  res.firing["omega"].values)
    table = zfl.analysis.firing_table(res)
    assert table.columns.names == ["loop", "e", "de"]
    grid = zfl.analysis.activation_grid(res, "share", loop="omega")
    assert np.nansum(grid.values) == pytest.approx(1.0, abs=ATOL)
    with pytest.raises(ValueError, match="loop="):
        zfl.analysis.activation_grid(res)


def test_firing_table_is_time_by_rule(runs):
    res = runs["fl2"]
    table = zfl.analysis.firing_table(res)
    assert table.index.name == "t"
    np.testing.assert_array_equal(table.index.to_numpy(), res.response.time)
    assert table.columns.names == ["bound", "D", "phi_e"]
    np.testing.assert_array_equal(table["upper"]["VN"]["SP"].to_numpy(),
                                  res.firing.upper[:, res.firing.rule_index(
                                      ("VN", "SP"))])
    t1 = zfl.analysis.firing_table(runs["zfl"])
    np.testing.assert_allclose(t1.sum(axis=1), 1.0, atol=ATOL)


def test_activation_grid_and_heatmap(runs):
    res = runs["zfl"]
    v = res.firing.values
    g = zfl.analysis.activation_grid(res, "mean")
    a, b = D_TERMS.index("VVN"), PHI_TERMS.index("OFF")
    assert g.values[a, b] == pytest.approx(
        v[:, res.firing.rule_index(("VVN", "OFF"))].mean(), abs=ATOL)
    share = zfl.analysis.activation_grid(res, "share")
    assert np.nansum(share.values) == pytest.approx(1.0, abs=ATOL)
    top = np.bincount(v.argmax(axis=1), minlength=153).argmax()
    d, phi = res.firing.rules[top]
    assert np.nanargmax(share.values) == \
        D_TERMS.index(d) * 17 + PHI_TERMS.index(phi)
    fig = zfl.analysis.plot_firing_heatmap(g, annotate=False)
    image = fig.axes[0].images[0].get_array()
    np.testing.assert_array_equal(np.ma.filled(image, np.nan), g.values)
    with pytest.raises(ValueError, match="statistic"):
        zfl.analysis.activation_grid(res, "median")


def test_ruleview(maps):
    from matplotlib.figure import Figure
    x = [0.2, math.radians(-2.0)]
    view = zfl.analysis.rule_view(maps["fl1"], x, top=6)
    # two rules fire (the hand-worked observation): only they are shown
    assert [view.firing.rules[i] for i in view.rules] == [("VN", "OFF"),
                                                          ("VN", "TVSN")]
    np.testing.assert_allclose(view.grades, [[1.0, 0.6], [1.0, 0.4]],
                               atol=ATOL)
    np.testing.assert_allclose(view.observation_rb, [0.2, -2.0], atol=ATOL)
    np.testing.assert_allclose(view.output, (0.3, -1.2), atol=ATOL)
    fig = Figure()
    assert zfl.analysis.ruleview_figure(None, view=view, fig=fig) is fig
    assert len(fig.axes) == 3 * 4
    view = zfl.analysis.rule_view(maps["zfl"], [0.3, 0.4], top=5)
    assert len(view.rules) == 5
    assert list(view.rules) == list(np.argsort(-view.firing.values,
                                               kind="stable")[:5])
    y = maps["zfl"].evaluate(0.3, 0.4)
    assert view.output == pytest.approx(y, abs=0)
    with pytest.raises(ValueError, match="top"):
        zfl.analysis.rule_view(maps["zfl"], [0.3, 0.4], top=0)


def test_chunked_batches_equal_one_call(maps, monkeypatch):
    import zfl_analysis.fuzzy.firing as firing_module
    rng = np.random.default_rng(7)
    X = np.column_stack([rng.uniform(0, 3, 50), rng.uniform(-3, 3, 50)])
    whole = {n: m.firing(X) for n, m in maps.items()}
    monkeypatch.setattr(firing_module, "CHUNK", 16)
    for name, fmap in maps.items():
        f = fmap.firing(X)
        np.testing.assert_array_equal(f.values, whole[name].values)
        if f.kind == "intervals":
            np.testing.assert_array_equal(f.lower, whole[name].lower)
            assert f.values is f.upper
