"""MATLAB .fis files: round trips of this package's tables, MATLAB's own
example files against values computed independently, and the errors.

Oracles: the package's own engines for the round trips (the FIS written
from them, read back and evaluated by the FIS engine, equals them to
1e-12); MATLAB's documented ``evalfis`` outputs for ``tipper.fis``; for
``tank.fis``, ``tippersg.fis`` and ``tipper1.fis`` the inference written
out by hand with scikit-fuzzy's membership functions.
"""
from pathlib import Path

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import (FisError, FisInference, load_mamdani,
                                parse_fis, read_fis, to_fis, write_fis)
from zfl_analysis.fuzzy.fis_write import format_fis
from zfl_analysis.systems.controllers.fuzzy_pid import (
    default_fuzzy_pid_tables_path)

DATA = Path(__file__).parent / "data" / "fis"


@pytest.fixture(scope="module")
def grid():
    """(D, phi_e) in signal units: inside and beyond the universe, both
    angle edges."""
    D, P = np.meshgrid(np.linspace(0.0, 3.0, 31),
                       np.linspace(-np.pi, np.pi, 37))
    return np.column_stack([D.ravel(), P.ravel()])


@pytest.fixture(scope="module")
def fl1_fis(tmp_path_factory):
    path = tmp_path_factory.mktemp("fis") / "fl1.fis"
    write_fis(zfl.fuzzy_map("fl1"), path)
    return path


def test_table1_as_fl1_round_trip(fl1_fis, grid):
    ref = zfl.fuzzy_map("fl1")
    fmap = zfl.FuzzyMap.from_fis(fl1_fis)
    assert fmap.input_names == ("D", "phi_e")
    assert [v.unit for v in fmap.rule_base.inputs] == ["m", "deg"]
    np.testing.assert_allclose(fmap(grid), ref(grid), rtol=0, atol=1e-12)
    for x in grid[::97]:
        np.testing.assert_allclose(fmap.evaluate(*x), ref.evaluate(*x),
                                   rtol=0, atol=1e-12)
    # text -> FIS -> text is the identity (numbers written exactly), also
    # through a map read from the file
    text = fl1_fis.read_text()
    assert format_fis(parse_fis(text)) == text
    assert format_fis(to_fis(fmap)) == text


def test_table1_rpm_round_trip(tmp_path, grid):
    ref = zfl.fuzzy_map("fl1", omega_max="rpm")
    write_fis(ref, tmp_path / "rpm.fis")
    fmap = zfl.FuzzyMap.from_fis(tmp_path / "rpm.fis")
    np.testing.assert_allclose(fmap(grid), ref(grid), rtol=0, atol=1e-12)
    assert fmap.bounds[1].tolist() == [-0.6 * np.pi / 3, 0.6 * np.pi / 3]


def test_flpid_tables_round_trip(tmp_path):
    points = [201, 201, 301]           # the tables' grid_points per output
    engine = load_mamdani(default_fuzzy_pid_tables_path(),
                          defuzzification="grid")
    write_fis(engine, tmp_path / "pid.fis")
    fis = read_fis(tmp_path / "pid.fis")
    assert fis.type == "mamdani" and fis.n_rules == 49
    E, DE = np.meshgrid(np.linspace(-1, 1, 23), np.linspace(-1, 1, 19))
    X = np.column_stack([E.ravel(), DE.ravel()])
    np.testing.assert_allclose(FisInference(fis, points=points)(X),
                               engine(X), rtol=0, atol=1e-12)


def test_type2_and_zfl_are_refused(tmp_path):
    for name in ("fl2", "zfl"):
        with pytest.raises(FisError, match="no MATLAB .fis form"):
            write_fis(zfl.fuzzy_map(name), tmp_path / f"{name}.fis")


def test_tipper_equals_matlab_evalfis():
    # MATLAB's evalfis documentation: readfis("tipper") at these inputs
    fis = read_fis(DATA / "tipper.fis")
    out = FisInference(fis)(np.array([[2.0, 1.0], [4.0, 5.0], [7.0, 8.0],
                                      [1.0, 2.0]]))
    np.testing.assert_allclose(out[:, 0], [7.0169, 14.4585, 20.3414, 5.5586],
                               rtol=0, atol=5e-5)


def _centroid(y, mu):
    return float((y * mu).sum() / mu.sum())


def test_tank_against_hand_inference():
    fuzz = pytest.importorskip("skfuzzy")
    fis = read_fis(DATA / "tank.fis")
    X = np.array([[0.5, 0.05], [-0.3, 0.02], [0.0, 0.0], [0.9, -0.08]])
    out = FisInference(fis)(X)[:, 0]
    y = np.linspace(-1, 1, 101)
    valve = [fuzz.trimf(y, p) for p in ([-1, -0.9, -0.8], [-0.6, -0.5, -0.4],
                                        [-0.1, 0, 0.1], [0.2, 0.3, 0.4],
                                        [0.8, 0.9, 1])]
    for (level, rate), got in zip(X, out):
        high, okay, low = (fuzz.gaussmf(np.array([level]), c, 0.3)[0]
                           for c in (-1, 0, 1))
        neg, none, pos = (fuzz.gaussmf(np.array([rate]), c, 0.03)[0]
                          for c in (-0.1, 0, 0.1))
        # prod AND, prod implication, max aggregation
        rules = [(okay, 2), (low, 4), (high, 0), (okay * pos, 1),
                 (okay * neg, 3)]
        mu = np.max([w * valve[k] for w, k in rules], axis=0)
        assert got == pytest.approx(_centroid(y, mu), abs=1e-12)


def test_tippersg_and_tipper1_against_hand_inference():
    fuzz = pytest.importorskip("skfuzzy")
    sg = FisInference(read_fis(DATA / "tippersg.fis"))
    for s, f in ((2.0, 1.0), (4.0, 5.0), (7.0, 8.0), (9.5, 0.5)):
        poor, avg, good = (fuzz.gaussmf(np.array([s]), c, 1.5)[0]
                           for c in (0, 5, 10))
        rancid = fuzz.trapmf(np.array([f]), [-5, 0, 1, 3])[0]
        delicious = fuzz.trapmf(np.array([f]), [7, 9, 10, 15])[0]
        w = np.array([max(poor, rancid), avg, max(good, delicious)])
        want = (w @ [5, 15, 25]) / w.sum()
        assert sg.evaluate_one([s, f])[0] == pytest.approx(want, abs=1e-12)
    t1 = FisInference(read_fis(DATA / "tipper1.fis"))
    y = np.linspace(0, 30, 101)
    tips = [fuzz.trimf(y, p) for p in ([0, 5, 10], [10, 15, 20], [20, 25, 30])]
    for s in (0.0, 2.0, 5.0, 8.3):
        w = [fuzz.gaussmf(np.array([s]), c, 1.5)[0] for c in (0, 5, 10)]
        mu = np.max([np.minimum(wk, t) for wk, t in zip(w, tips)], axis=0)
        assert t1.evaluate_one([s])[0] == pytest.approx(_centroid(y, mu),
                                                        abs=1e-12)


def test_fis_controller_tracks_as_fl1(fl1_fis):
    sc = zfl.scenario("circle", T=1.0)
    ctrl = zfl.fis_controller(fl1_fis)
    got = zfl.run(ctrl, sc).response
    want = zfl.run("fl1", sc).response
    np.testing.assert_allclose(got.outputs, want.outputs, rtol=0, atol=1e-9)
    batch = zfl.run_batch(ctrl, sc, seeds=[1, 2], noise="high")
    single = zfl.run(ctrl, sc, noise="high", seed=2).response
    np.testing.assert_allclose(batch[1].response.outputs, single.outputs,
                               rtol=0, atol=1e-12)


def test_fis_controller_needs_tracking_signals():
    with pytest.raises(ValueError, match=r"inputs are \('D', 'phi_e'\)"):
        zfl.fis_controller(DATA / "tipper.fis")
    with pytest.raises(ValueError, match=r"outputs are \('v', 'omega'\)"):
        zfl.fis_controller(DATA / "tippersg.fis", rename={
            "service": "D", "food": "phi_e", "tip": "v"})


_GOOD = (DATA / "tippersg.fis").read_text().splitlines()


def _broken(line_no, new):
    lines = list(_GOOD)
    lines[line_no - 1] = new
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("line_no, new, message", [
    (6, "NumOutputs=1x", "NumOutputs: '1x' is not a number"),
    (5, "NumInputs=1e300", "NumInputs: expected an integer in [1, 64]"),
    (8, "Colour='red'", "unknown key 'Colour'"),
    (8, "AndMethod='einstein'", "AndMethod='einstein' is not supported"),
    (12, "DefuzzMethod='bisector'", "DefuzzMethod='bisector' is not supported"),
    (4, "Type='sugenotype2'", "interval type-2"),
    (18, "MF1='poor':'pimf',[1 2 3 4]", "'pimf' is not supported"),
    (18, "MF1='poor':'gaussmf',[1.5]", "gaussmf takes 2 parameters"),
    (18, "MF1='poor' gaussmf [1.5 0]", "malformed membership function"),
    (26, "MF1='rancid':'trapmf',[3 0 1 3]", "needs a <= b <= c <= d"),
    (16, "Range=[10 0]", "Range must be [low high]"),
    (35, "MF3='generous':'linear',[0 5]", "linear takes 3 parameters"),
    (38, "4 1, 1 (1) : 2", "has MFs 1..3, got 4"),
    (38, "1 1, 1 (1) : 3", "connective must be 1 (AND) or 2 (OR)"),
    (38, "1 1 1 (1) : 2", "malformed rule"),
    (38, "1 1, 1 (1.5) : 2", "weight must be in [0, 1]"),
])
def test_errors_name_file_and_line(line_no, new, message):
    assert _GOOD[line_no - 1].strip(), "the test edits a non-empty line"
    with pytest.raises(FisError) as err:
        parse_fis(_broken(line_no, new), "my.fis")
    text = str(err.value)
    assert text.startswith(f"my.fis, line {line_no}: "), text
    assert message in text


def test_count_mismatches_are_errors():
    text = "\n".join(_GOOD).replace("NumRules=3", "NumRules=4")
    with pytest.raises(FisError, match=r"my.fis, line 37: NumRules=4 but "
                                       r"\[Rules\] lists 3"):
        parse_fis(text, "my.fis")
    text = "\n".join(_GOOD).replace("NumMFs=2", "NumMFs=3")
    with pytest.raises(FisError, match=r"line 22: \[Input2\] declares "
                                       "NumMFs=3 but lists 2"):
        parse_fis(text, "my.fis")


def test_no_rule_fires_is_an_error(tmp_path):
    fis = to_fis(zfl.fuzzy_map("fl1").rule_base)
    one = parse_fis(format_fis(fis).replace("Range=[0 2.5]", "Range=[0 9]"))
    with pytest.raises(FloatingPointError, match="no rule fires output 'v'"):
        FisInference(one)(np.array([[5.0, 0.0]]))


def test_units_and_renames(fl1_fis, tmp_path):
    rad = fl1_fis.read_text().replace("Range=[-180 180]",
                                      "Range=[-3.1415 3.1415]")
    (tmp_path / "rad.fis").write_text(rad)
    assert [v.unit for v in zfl.FuzzyMap.from_fis(
        tmp_path / "rad.fis").rule_base.inputs] == ["m", "rad"]
    with pytest.raises(ValueError, match=r"units \{'phi_e': 'furlong'\}"):
        zfl.FuzzyMap.from_fis(fl1_fis, units={"phi_e": "furlong"})
    with pytest.raises(FisError, match=r"rename unknown variable\(s\) \['x'\]"):
        zfl.FuzzyMap.from_fis(fl1_fis, rename={"x": "D"})
    fmap = zfl.FuzzyMap.from_fis(DATA / "tippersg.fis", rename={"food": "f"})
    assert fmap.input_names == ("service", "f")


def test_any_mutated_file_is_a_fis_or_a_fis_error():
    """tippersg.fis with a few lines replaced, deleted or duplicated: a FIS
    that builds an engine, or a FisError naming the file, never another
    exception."""
    hypothesis = pytest.importorskip("hypothesis")
    st = hypothesis.strategies
    spare = _GOOD + ["[Input01]", "[Input3]", "NumMFs=1e9", "NumRules=2",
                     "MF1='a':'trimf',[1 0 2]", "1 1, 1 () : 1", "[Rules]",
                     "Range=[0 nan]", "Name=", "=", "0 0, 1 (1) : 1",
                     "MF4='x':'gaussmf',[1 2]", "-1 1, 1 (1) : 1"]
    edit = st.tuples(st.integers(0, len(_GOOD) - 1),
                     st.sampled_from(("replace", "delete", "duplicate")),
                     st.sampled_from(spare))

    @hypothesis.settings(max_examples=80, deadline=None, database=None,
                         derandomize=True)
    @hypothesis.given(st.lists(edit, min_size=1, max_size=3))
    def check(edits):
        lines = list(_GOOD)
        for i, kind, new in edits:
            i = min(i, len(lines) - 1)
            if kind == "replace":
                lines[i] = new
            elif kind == "delete":
                del lines[i]
            else:
                lines.insert(i, lines[i])
        try:
            fis = parse_fis("\n".join(lines), "m.fis")
        except FisError as exc:
            assert str(exc).startswith("m.fis"), str(exc)
        else:
            FisInference(fis)(np.array([[5.0, 5.0]]))
    check()


def test_control_surface_of_a_fis_map(fl1_fis):
    from zfl_analysis.analysis.surfaces.grid import default_grid
    fmap = zfl.FuzzyMap.from_fis(fl1_fis)
    D, phi = default_grid(fmap, 9, 19)         # the cores merged in
    for got, want in zip((D, phi), default_grid(zfl.fuzzy_map("fl1"), 9, 19)):
        np.testing.assert_array_equal(got, want)
    got = zfl.analysis.control_surface(fmap, D=D, phi_e=phi, output="omega")
    want = zfl.analysis.control_surface("fl1", D=D, phi_e=phi, output="omega")
    np.testing.assert_array_equal(got.D, want.D)
    np.testing.assert_array_equal(got.phi_e, want.phi_e)
    np.testing.assert_allclose(got.values, want.values, rtol=0, atol=1e-12)


def test_cli_run_fis(fl1_fis, capsys):
    import json
    from zfl_analysis import cli

    def call(*argv):
        status = cli.main([str(a) for a in argv])
        return status, capsys.readouterr()

    status, out = call("run", "--fis", fl1_fis, "--scenario", "line", "--json")
    assert status == 0
    got = json.loads(out.out)
    assert got["controller"] == str(fl1_fis)
    want = zfl.run("fl1", "line").metrics
    assert got["metrics"] == pytest.approx(want, rel=1e-9, abs=1e-12)
    status, out = call("run", "--fis", DATA / "tipper.fis")
    assert status != 0 and "inputs are ('D', 'phi_e')" in out.err
    status, out = call("run", "--fis", DATA / "missing.fis")
    assert status != 0 and "cannot read .fis file" in out.err
