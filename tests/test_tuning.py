"""Moved cores, the rule-file writer and equal-budget tuning (issue 13.1).

Oracles: the warp worked by hand; the rule-file *loader* (independent
code) for the writer; ``zfl.run`` (the per-run path) for every objective
the tuner reports; SciPy's own differential evolution for determinism.
"""
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import load_rule_base
from zfl_analysis.fuzzy.reshape import (warped_cores, with_cores,
                                        with_warped_cores)
from zfl_analysis.fuzzy.rulefile_writer import rule_base_toml, write_rule_base
from zfl_analysis.fuzzy.rules import RuleBaseError
from zfl_analysis.tuning import ParameterSpace, plan

pytestmark = pytest.mark.xdist_group("tuning")


@pytest.fixture(scope="module")
def table1():
    return load_rule_base(scales={"omega_max": 6.0})


# ------------------------------------------------------------ the warp
def test_warp_by_hand():
    # [0, 2]: 0.5 -> 2 (0.25)^2 = 0.125; 1 -> 2 (0.5)^2 = 0.5
    np.testing.assert_allclose(warped_cores([0.0, 0.5, 1.0, 2.0], 2.0),
                               [0.0, 0.125, 0.5, 2.0], rtol=0, atol=1e-15)
    # symmetric [-8, 8], gamma 1/3: 1 -> 8 (1/8)^(1/3) = 4
    np.testing.assert_allclose(
        warped_cores([-8.0, -1.0, 0.0, 1.0, 8.0], 1 / 3),
        [-8.0, -4.0, 0.0, 4.0, 8.0], rtol=1e-15, atol=0)


@pytest.mark.parametrize("gamma", [0.5, 0.8, 1.0, 1.3, 2.0])
def test_warp_keeps_order_ends_and_symmetry(table1, gamma):
    for var in table1.inputs:
        c = warped_cores(var.cores, gamma)
        assert np.all(np.diff(c) > 0)
        assert (c[0], c[-1]) == (var.cores[0], var.cores[-1])
    phi = warped_cores(table1.inputs[1].cores, gamma)
    np.testing.assert_array_equal(phi, -phi[::-1])


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_warp_refuses_bad_exponents(bad):
    with pytest.raises(ValueError, match="gamma"):
        warped_cores([0.0, 1.0, 2.0], bad)


def test_with_cores_builds_a_ruspini_partition(table1):
    new = np.array([0.0, 0.1, 0.15, 0.3, 0.5, 0.9, 1.4, 2.0, 2.5])
    rb = with_cores(table1, D=new)
    tri = rb.inputs[0].triangles
    # term k: (c[k-1], c[k], c[k+1]); shoulders at the ends
    np.testing.assert_array_equal(tri[0], [0.0, 0.0, 0.1])
    np.testing.assert_array_equal(tri[4], [0.3, 0.5, 0.9])
    np.testing.assert_array_equal(tri[-1], [2.0, 2.5, 2.5])
    assert rb.inputs[0].is_ruspini()
    np.testing.assert_array_equal(rb.inputs[1].triangles,
                                  table1.inputs[1].triangles)
    np.testing.assert_array_equal(rb.consequents, table1.consequents)


@pytest.mark.parametrize("cores, match", [
    ({"X": [0, 1]}, "no input"),
    ({"D": [0.0, 1.0]}, "needs 9"),
    ({"D": [0.0, 0.1, 0.1, 0.3, 0.5, 0.9, 1.4, 2.0, 2.5]}, "strictly"),
])
def test_with_cores_refuses(table1, cores, match):
    with pytest.raises(RuleBaseError, match=match):
        with_cores(table1, **cores)


# ------------------------------------------------------- the writer
def _same(a, b):
    for x, y in zip(a.inputs, b.inputs):
        assert x.name == y.name and x.term_names == y.term_names
        assert x.unit == y.unit and x.reliability == y.reliability
        np.testing.assert_array_equal(x.triangles, y.triangles)
    for x, y in zip(a.outputs, b.outputs):
        assert (x.name, x.term_names, x.scale_name) == (
            y.name, y.term_names, y.scale_name)
        np.testing.assert_allclose(x.triangles, y.triangles, rtol=1e-15,
                                   atol=1e-15)
        np.testing.assert_allclose(x.bound, y.bound, rtol=1e-15)
    order_a = np.lexsort(np.asarray(a.antecedents).T)
    order_b = np.lexsort(np.asarray(b.antecedents).T)
    np.testing.assert_array_equal(np.asarray(a.antecedents)[order_a],
                                  np.asarray(b.antecedents)[order_b])
    np.testing.assert_array_equal(np.asarray(a.consequents)[order_a],
                                  np.asarray(b.consequents)[order_b])
    assert (np.asarray(a.consequent_reliability)[order_a]
            == np.asarray(b.consequent_reliability)[order_b]).all()
    assert {k: list(v) for k, v in a.reliability.items()} == \
        {k: list(v) for k, v in b.reliability.items()}


@pytest.mark.parametrize("variant", ["table1", "warped", "reliability"])
def test_written_rule_files_load_back_equal(table1, tmp_path, variant):
    rb = {"table1": table1,
          "warped": with_warped_cores(table1, D=0.7, phi_e=1.4),
          "reliability": table1.with_reliability(
              consequent={0: "S", 76: ["A", "S"]})}[variant]
    path = write_rule_base(rb, tmp_path / "rb.toml", header="made by a test")
    back = load_rule_base(path, scales={"omega_max": 6.0})
    _same(rb, back)
    assert path.read_text(encoding="utf-8").startswith("# made by a test")


def test_writer_refuses_what_the_format_cannot_say(table1):
    mixed = table1.with_reliability(antecedent={3: ["S", "U"]})
    with pytest.raises(RuleBaseError, match="antecedent reliabilities"):
        rule_base_toml(mixed)


# ------------------------------------------------- the controllers
def test_core_warp_one_is_the_shipped_controller():
    a = zfl.run("zfl", "circle").metrics["IAE_D"]
    b = zfl.run("zfl", "circle",
                core_warp={"D": 1.0, "phi_e": 1.0}).metrics["IAE_D"]
    assert b == pytest.approx(a, rel=1e-12)


def test_core_warp_errors_name_the_input():
    with pytest.raises(RuleBaseError, match="no input"):
        zfl.controller("fl1", core_warp={"theta": 1.2})
    with pytest.raises(TypeError, match="core_warp must be a dict"):
        zfl.controller("fl1", core_warp=1.2)


def test_a_warped_file_is_the_warped_controller(tmp_path, table1):
    path = write_rule_base(with_warped_cores(table1, phi_e=0.8),
                           tmp_path / "w.toml")
    a = zfl.run("fl1", "circle", rule_base=str(path)).metrics["IAE_D"]
    b = zfl.run("fl1", "circle", core_warp={"phi_e": 0.8}).metrics["IAE_D"]
    assert a == pytest.approx(b, rel=1e-12)


# ------------------------------------------------------- the tuner
def test_plan_fits_the_budget():
    for budget, per, dim in [(2000, 4, 3), (2000, 8, 4), (40, 1, 1),
                             (100, 3, 2)]:
        pop, gens = plan(budget, per, dim)
        assert pop >= 5 and gens >= 1
        assert pop * (gens + 1) * per <= budget
    with pytest.raises(ValueError, match="budget 20 runs"):
        plan(20, 4, 2)


def test_space_maps_the_unit_cube_to_the_declared_bounds():
    space = ParameterSpace.of("kanayama")
    lo = space.values(np.zeros(space.dim))
    hi = space.values(np.ones(space.dim))
    assert list(lo) == [t.low for t in space.tunables]
    assert list(hi) == [t.high for t in space.tunables]
    mid = space.values(np.full(space.dim, 0.5))   # log scale: geometric
    assert mid[0] == pytest.approx(math.sqrt(0.1 * 10.0))
    np.testing.assert_allclose(space.unit(mid), 0.5)
    assert space.options([1, 2, 3]) == {"K_x": 1.0, "K_y": 2.0,
                                        "K_theta": 3.0}
    warp = ParameterSpace.of("fl1").options([0.9, 1.1])
    assert warp == {"core_warp": {"D": 0.9, "phi_e": 1.1}}


@pytest.fixture(scope="module")
def tuned():
    return zfl.tune("purepursuit", scenarios=["line", "circle"], budget=40,
                    seeds=(0, 1), noise="low")


def test_tune_spends_the_budget_and_no_more(tuned):
    per = 2 * 2
    assert tuned.runs <= 40
    assert tuned.runs == len(tuned.history) * per
    pop, gens = plan(40, per, 1)
    assert len(tuned.history) == pop * (gens + 1)


def test_tune_objectives_are_the_per_run_metrics(tuned):
    """The default candidate and the best one, recomputed by zfl.run."""
    def objective(opts):
        return sum(np.mean([zfl.run("purepursuit", s, noise="low", seed=k,
                                    **opts).metrics["IAE_D"]
                            for k in (0, 1)]) for s in ("line", "circle"))
    assert tuned.default_options == {"lookahead_time": 0.5}
    assert tuned.default_objective == pytest.approx(
        objective(tuned.default_options), rel=1e-12)
    assert tuned.objective == pytest.approx(objective(tuned.options),
                                            rel=1e-12)
    assert tuned.objective == tuned.history["objective"].min()
    assert 0.1 <= tuned.options["lookahead_time"] <= 5.0


def test_tune_is_deterministic_from_its_seed(tuned):
    again = zfl.tune("purepursuit", scenarios=["line", "circle"], budget=40,
                     seeds=(0, 1), noise="low")
    np.testing.assert_array_equal(again.history["lookahead_time"],
                                  tuned.history["lookahead_time"])
    other = zfl.tune("purepursuit", scenarios=["line", "circle"], budget=40,
                     seeds=(0, 1), noise="low", seed=1)
    assert not np.array_equal(other.history["lookahead_time"],
                              tuned.history["lookahead_time"])


def test_tune_errors():
    with pytest.raises(ValueError, match="budget"):
        zfl.tune("purepursuit", scenarios=["line"], budget=3)
    with pytest.raises(KeyError, match="objective 'IAE_Q'"):
        zfl.tune("purepursuit", scenarios=["line"], budget=10,
                 objective="IAE_Q")


def test_tuned_fuzzy_rule_base_is_a_file_a_user_can_load(tmp_path):
    res = zfl.tune("fl1", scenarios=["line"], budget=10)
    path = res.write_rule_base(tmp_path / "tuned.toml")
    a = zfl.run("fl1", "line", noise="low", seed=0,
                rule_base=str(path)).metrics["IAE_D"]
    assert a == pytest.approx(res.objective, rel=1e-12)


def test_tune_command_writes_what_it_says(tmp_path, capsys):
    import json
    from zfl_analysis.cli import main
    out = tmp_path / "t"
    assert main(["tune", "--controller", "fl1", "--scenarios", "line",
                 "--budget", "10", "--out", str(out)]) == 0
    best = json.loads((out / "best.json").read_text(encoding="utf-8"))
    assert best["runs"] == 10 and set(best["options"]) == {"core_warp"}
    assert (out / "history.csv").read_text().count("\n") == 11
    rb = load_rule_base(out / "rule_base.toml", scales={"omega_max": 6.0})
    assert rb.n_rules == 153
    assert main(["tune", "--controller", "fl1", "--scenarios", "line",
                 "--budget", "3", "--out", str(out)]) == 2
    assert "budget 3 runs" in capsys.readouterr().err
