"""Other libraries' fuzzy systems as tracking controllers (zfl.from_*).

Oracles: each library's own evaluation at the inputs a run visited (the
commands of ``zfl.run`` must be the library's outputs there, clipped to
the bounds), and for simpful's product-AND Sugeno system on Table 1 the
package's FL, which is the same inference: the whole run equals FL's.
"""
import sys

import numpy as np
import pytest

import zfl_analysis as zfl

SCENARIO = dict(name="circle", T=1.0)


@pytest.fixture(scope="module")
def table1():
    return zfl.fuzzy_map("fl1").rule_base


def _signal(response, name):
    return response.outputs[response.output_labels.index(name)]


def _simpful_table1(sf, rb):
    fs = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False,
                        verbose=False)
    for var in rb.inputs:
        lo, hi = var.universe
        fs.add_linguistic_variable(var.name, sf.LinguisticVariable(
            [sf.FuzzySet(function=sf.Triangular_MF(*map(float, tri)), term=t)
             for t, tri in zip(var.term_names, var.triangles)],
            universe_of_discourse=[lo, hi]))
    for var in rb.outputs:
        for t, tri in zip(var.term_names, var.triangles):
            fs.set_crisp_output_value(f"{var.name}_{t}",
                                      float((tri[0] + 4 * tri[1] + tri[2]) / 6))
    D, P = rb.inputs
    rules = []
    for (a, b), cons in zip(rb.antecedents, rb.consequents):
        for var, c in zip(rb.outputs, cons):
            rules.append(f"IF (D IS {D.term_names[a]}) AND (phi_e IS "
                         f"{P.term_names[b]}) THEN ({var.name} IS "
                         f"{var.name}_{var.term_names[c]})")
    fs.add_rules(rules, verbose=False)
    return fs


def test_simpful_table1_tracks_as_fl(table1):
    sf = pytest.importorskip("simpful")
    fs = _simpful_table1(sf, table1)
    bounds = {o.name: o.bound for o in table1.outputs}
    ctrl = zfl.from_simpful(fs, units={"phi_e": "deg"}, bounds=bounds)
    sc = zfl.scenario(**SCENARIO)
    got = zfl.run(ctrl, sc).response
    np.testing.assert_allclose(got.outputs, zfl.run("fl1", sc).response.outputs,
                               rtol=0, atol=1e-9)
    # the commands are simpful's own outputs at the visited inputs
    D, phi = _signal(got, "D"), np.degrees(_signal(got, "phi_e"))
    for k in range(0, len(D), 5):
        fs.set_variable("D", min(D[k], 2.5), verbose=False)
        fs.set_variable("phi_e", phi[k], verbose=False)
        out = fs.Sugeno_inference(["v", "omega"])
        for name in ("v", "omega"):
            lo, hi = bounds[name]
            assert _signal(got, name)[k] == pytest.approx(
                min(max(out[name], lo), hi), abs=1e-12)


def _skfuzzy_table1_coarse(rb):
    """Table 1 on 4 x 7 of its terms (each term's feet at the neighbouring
    kept cores), its consequents as they are: scikit-fuzzy's graph
    evaluation costs about 0.1 s a point at 28 rules (2 s at 153)."""
    fuzz = pytest.importorskip("skfuzzy")
    control = pytest.importorskip("skfuzzy.control")
    keep = (("OFF", "VN", "F", "TVF"),
            ("TVLN", "LN", "VSN", "OFF", "VSP", "LP", "TVLP"))
    ants = []
    for var, names in zip(rb.inputs, keep):
        cores = np.array([var.cores[var.term_index(t)] for t in names])
        tri = np.column_stack([np.r_[cores[0], cores[:-1]], cores,
                               np.r_[cores[1:], cores[-1]]])
        lo, hi = var.universe
        ant = control.Antecedent(np.unique(np.r_[np.linspace(lo, hi, 201),
                                                 tri.ravel()]), var.name)
        for t, row in zip(names, tri):
            ant[t] = fuzz.trimf(ant.universe, row)
        ants.append(ant)
    cons = []
    for var in rb.outputs:
        tri = var.triangles
        con = control.Consequent(np.linspace(tri.min(), tri.max(), 201),
                                 var.name)
        for t, row in zip(var.term_names, tri):
            con[t] = fuzz.trimf(con.universe, row)
        cons.append(con)
    rules = []
    for (a, b), (cv, cw) in zip(rb.antecedents, rb.consequents):
        ta, tb = rb.inputs[0].term_names[a], rb.inputs[1].term_names[b]
        if ta in keep[0] and tb in keep[1]:
            rules.append(control.Rule(
                ants[0][ta] & ants[1][tb],
                (cons[0][rb.outputs[0].term_names[cv]],
                 cons[1][rb.outputs[1].term_names[cw]])))
    return control, control.ControlSystem(rules)


def test_skfuzzy_controller_commands_are_skfuzzys(table1):
    control, system = _skfuzzy_table1_coarse(table1)
    bounds = {o.name: o.bound for o in table1.outputs}
    ctrl = zfl.from_skfuzzy(system, units={"phi_e": "deg"}, bounds=bounds)
    sc = zfl.scenario("circle", T=0.5)
    res = zfl.run(ctrl, sc)
    got = res.response
    # a coarser table of the same rules: tracks about as FL does
    assert res.metrics["IAE_D"] < zfl.run("fl1", sc).metrics["IAE_D"] * 1.5
    sim = control.ControlSystemSimulation(system, cache=False)
    D, phi = _signal(got, "D"), np.degrees(_signal(got, "phi_e"))
    for k in range(0, len(D), 7):
        sim.input["D"], sim.input["phi_e"] = D[k], phi[k]
        sim.compute()
        for name in ("v", "omega"):
            lo, hi = bounds[name]
            assert _signal(got, name)[k] == pytest.approx(
                min(max(sim.output[name], lo), hi), abs=1e-12)


def test_missing_library_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "simpful", None)
    with pytest.raises(ImportError, match="from_simpful needs the optional "
                                          "package 'simpful'"):
        zfl.from_simpful(object(), bounds={"v": (0, 1), "omega": (-1, 1)})
    monkeypatch.setitem(sys.modules, "fuzzylite", None)
    with pytest.raises(ImportError, match="'pyfuzzylite'"):
        zfl.from_fuzzylite(object())


def test_adapter_arguments_are_checked(table1):
    sf = pytest.importorskip("simpful")
    fs = sf.FuzzySystem(show_banner=False, verbose=False)
    with pytest.raises(ValueError, match=r"give bounds= for \['omega'\]"):
        zfl.from_simpful(fs, bounds={"v": (0, 0.5)})
    with pytest.raises(ValueError, match=r"missing \['phi_e'\]"):
        zfl.from_simpful(fs, inputs={"D": "dist"},
                         bounds={"v": (0, 0.5), "omega": (-6, 6)})
    with pytest.raises(ValueError, match="units for unknown signal"):
        zfl.from_simpful(fs, units={"theta": "deg"},
                         bounds={"v": (0, 0.5), "omega": (-6, 6)})
