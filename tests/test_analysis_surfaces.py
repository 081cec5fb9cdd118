"""Control surfaces and their features (zfl_analysis.analysis.surfaces)."""
import math

import numpy as np
import pytest
from matplotlib.figure import Figure

import zfl_analysis as zfl
from zfl_analysis import analysis as an

FL1_SLOPE = 3.0 / math.radians(5.0)        # SP = 0.5 * 6 rad/s over 5 deg


def test_surface_is_one_batch_call_and_matches_point_evaluation(monkeypatch):
    fmap = zfl.fuzzy_map("zfl")
    calls = []
    original = type(fmap)._batch        # under __call__ and on_universe

    def counting(self, X, wrap):
        calls.append(len(X))
        return original(self, X, wrap)

    monkeypatch.setattr(type(fmap), "_batch", counting)
    D = np.array([0.0, 0.07, 0.4, 1.3])
    phi = np.radians([-40.0, -3.0, 0.0, 2.5, 17.0])
    s = an.control_surface(fmap, D=D, phi_e=phi, output="omega")
    assert calls == [D.size * phi.size]           # one vectorised call
    assert s.values.shape == (D.size, phi.size)
    for i, d in enumerate(D):
        for j, p in enumerate(phi):
            assert s.values[i, j] == pytest.approx(fmap.evaluate(d, p)[1],
                                                   abs=1e-12)
    v = an.control_surface(fmap, D=D, phi_e=phi, output="v")
    assert v.unit == "m/s" and s.unit == "rad/s"


def test_default_grid_contains_the_cores():
    s = an.control_surface("fl1")
    for c in (0.0, 0.05, 0.1, 0.2, 2.5):
        assert np.isclose(s.D, c).any()
    for c in (-180, -5, 0, 5, 135):
        assert np.isclose(s.phi_e_deg, c).any()
    assert s.at(0.6, 0.0) == pytest.approx(0.0, abs=1e-12)


def test_difference_and_grid_checks():
    D, phi = np.linspace(0, 2.5, 7), np.radians(np.linspace(-30, 30, 13))
    a = an.control_surface("zfl", D=D, phi_e=phi)
    b = an.control_surface("fl1", D=D, phi_e=phi)
    d = an.surface_difference(a, b)
    assert d.kind == "difference"
    np.testing.assert_allclose(d.values, a.values - b.values)
    with pytest.raises(ValueError, match="grid"):
        an.surface_difference(a, an.control_surface("fl1", D=D[:-1],
                                                    phi_e=phi))
    with pytest.raises(ValueError, match="subtract"):
        an.surface_difference(a, an.control_surface("fl1", D=D, phi_e=phi,
                                                    output="v"))
    with pytest.raises(ValueError, match="increasing"):
        an.control_surface("zfl", D=[0.2, 0.1])
    with pytest.raises(ValueError, match="unknown fuzzy map"):
        an.control_surface("nmpc")


def test_select_rules_by_term():
    rb = zfl.fuzzy_map("zfl").rule_base
    assert len(an.select_rules(rb, phi_e="OFF")) == 9
    assert len(an.select_rules(rb, D="F")) == 17
    (i,) = an.select_rules(rb, phi_e="OFF", D="F")
    assert "phi_e=OFF" in rb.labels[i] and "D=F" in rb.labels[i]
    with pytest.raises(ValueError, match="unknown input"):
        an.select_rules(rb, theta="OFF")


def test_reliability_all_A_scales_zfl_by_gmir_ratio():
    # P(R*) is the weight average of the consequent reliabilities' GMIR:
    # every rule A instead of U scales both outputs by P(A) / P(U) exactly.
    rb = zfl.fuzzy_map("zfl").rule_base
    D, phi = np.linspace(0, 2.5, 6), np.radians(np.linspace(-20, 20, 9))
    eff = an.reliability_effect(consequent={i: "A" for i in
                                            range(rb.n_rules)},
                                output="omega", D=D, phi_e=phi)
    p_a, p_u = (0.9 + 4 + 1) / 6, (0.7 + 4 * 0.85 + 1) / 6
    np.testing.assert_allclose(eff.modified.values,
                               eff.base.values * p_a / p_u, atol=1e-12)
    np.testing.assert_allclose(eff.difference.values,
                               eff.modified.values - eff.base.values)


def test_reliability_of_off_row_changes_speed_locally():
    rb = zfl.fuzzy_map("zfl").rule_base
    off = an.select_rules(rb, phi_e="OFF")
    D, phi = np.array([0.6, 0.8]), np.radians([0.0, 45.0])
    up = an.reliability_effect({i: "A" for i in off}, output="v", D=D,
                               phi_e=phi)
    down = an.reliability_effect({i: "S" for i in off}, output="v", D=D,
                                 phi_e=phi)
    assert up.difference.values[:, 0].min() > 0.04       # faster on track
    assert down.difference.values[:, 0].max() < -0.1     # slower
    # at a core (exact match) the speed is P(R) * F exactly
    assert up.modified.at(0.8, 0.0) == pytest.approx(0.5 * 5.9 / 6)
    assert down.modified.at(0.8, 0.0) == pytest.approx(0.25)
    assert np.all(np.abs(up.difference.values[:, 1]) < 1e-6)  # far away
    assert len(up.labels) == 9
    with pytest.raises(ValueError, match="at least one"):
        an.reliability_effect()
    with pytest.raises(ValueError, match="out of range"):
        an.reliability_effect({999: "S"})


def test_local_gain_fl1_constant_and_zfl_terraced():
    D, g = an.local_gain("fl1")
    np.testing.assert_allclose(g, FL1_SLOPE, rtol=1e-6)
    D, g = an.local_gain("zfl")
    cores = np.isin(np.round(D, 9), [0, 0.05, 0.1, 0.2, 0.4, 0.8, 1.2, 1.8,
                                     2.5])
    assert np.all(np.abs(g[cores]) < 1e-6)                 # terraces
    assert np.all(g[~cores] > 1.0) and np.all(g[~cores] < FL1_SLOPE)


def test_max_slope_and_period_two_threshold():
    _, s, at = an.max_slope("fl1", D=[0.1, 0.6])
    np.testing.assert_allclose(s, FL1_SLOPE, rtol=1e-6)
    assert s.max() < 2 / 0.05                              # no chatter
    _, s, at = an.max_slope("zfl", D=[0.1, 0.15])
    assert s[0] > 100 and 50 < s[1] < 60                   # steep mid-cell
    assert np.all(s > 2 / 0.05)
    np.testing.assert_allclose(np.degrees(at), 2.5, atol=0.1)


def test_dead_band():
    _, db = an.dead_band("fl1", D=[0.1])
    # 1 % of 6 rad/s over the slope: 0.06 / 34.4 rad = 0.1 deg
    assert math.degrees(db[0]) == pytest.approx(0.1, abs=0.02)
    _, db = an.dead_band("zfl", D=[0.1, 0.15])
    assert math.degrees(db[0]) > 1.2 and math.degrees(db[1]) < 0.6


def test_terraces():
    for row in an.terraces("fl1", "phi_e", at=0.1):
        assert row["min_rel_slope"] == pytest.approx(1.0, abs=1e-6)
        assert row["max_rel_slope"] == pytest.approx(1.0, abs=1e-6)
        assert row["terrace_fraction"] == 0.0
    rows = an.terraces("zfl", "phi_e", at=0.1)
    assert [round(math.degrees(r["lo"])) for r in rows] == [-20, -5, 0, 10]
    for r in rows:
        assert r["min_rel_slope"] < 0.01 and r["max_rel_slope"] > 3
        assert r["terrace_fraction"] > 0.3
    v_rows = an.terraces("zfl", "D", at=0.0)
    assert [r["hi"] for r in v_rows] == [0.05, 0.1]


def test_monotonicity_violations():
    for m in an.monotonicity_violations("fl1"):
        assert m["count"] == 0 and m["where"] is None
    res = {(m["output"], m["axis"]): m for m in
           an.monotonicity_violations("zfl")}
    v_D = res["v", "D"]
    assert v_D["count"] > 0 and v_D["max"] > 0.01
    D_w, phi_w = v_D["where"]
    # the dip between two distance cores that both command F
    assert 0.1 < D_w < 0.2 and abs(math.degrees(phi_w)) < 5
    assert res["omega", "D"]["count"] == 0
    with pytest.raises(TypeError, match="map"):
        an.monotonicity_violations(an.control_surface("zfl"))


def test_surface_features_summary():
    f = an.surface_features("zfl")
    text = f.summary(h=0.05)
    assert "period-2 chatter possible" in text
    assert "terraces" in text and "monotonicity" in text
    assert "no period-2 orbit" in an.surface_features("fl1").summary(h=0.05)
    d = f.as_dict()
    assert len(d["D"]) == len(d["local_gain"]) == 17


def _labels(fig):
    out = []
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "get_zlabel"):
            out.append(ax.get_zlabel())
    return out


def test_plots_take_ax_and_label_units():
    s = an.control_surface("zfl", D=np.linspace(0, 2.5, 11),
                           phi_e=np.radians(np.linspace(-30, 30, 31)))
    fig = Figure()
    ax = fig.add_subplot()
    assert an.plot_surface_heatmap(s, ax=ax) is fig
    assert ax.get_xlabel().endswith("(deg)") and ax.get_ylabel().endswith("(m)")
    fig3 = an.plot_surface_3d(s)
    assert any("(rad/s)" in lab for lab in _labels(fig3))
    both = an.surface_figure(s, vs=an.control_surface("fl1", D=s.D,
                                                      phi_e=s.phi_e))
    heat = [a for a in both.axes if a.get_label() != "<colorbar>"]
    assert len(heat) >= 4
    assert isinstance(an.plot_slices(["zfl", "fl1"]), Figure)
    eff = an.reliability_effect({0: "S"}, D=s.D, phi_e=s.phi_e)
    assert isinstance(an.reliability_figure(eff), Figure)
