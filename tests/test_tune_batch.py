"""A tuning population as one lock-step batch (issue 13 item 1, speed).

The oracle everywhere is the per-run path: ``zfl.run`` with each
candidate's options builds that candidate's own system (its own warped
rule base, its own engine), which the batch never does. Row i of a
population batch must equal it to 1e-12 (bit for bit, in fact: the same
operations per row, docs/method.md §16), and the population must step as
one lock-step group with one map call per step (not one group per
candidate, which is what made tuning slow).
"""
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import load_rule_base
from zfl_analysis.fuzzy.reshape import core_warp_key, with_warped_cores
from zfl_analysis.maps import fuzzy_map
from zfl_analysis.maps_rows import stacked_map
from zfl_analysis.systems.controllers import controller_spec

SCENARIO = "line"
SEEDS = (0, 5)

# candidates with different core warps (and the other tunables)
POPULATIONS = {
    "fl1": [{"core_warp": {"D": d, "phi_e": g}}
            for d, g in ((1.0, 1.0), (0.6, 1.7), (1.8, 0.55), (1.2, 1.2))],
    "zfl": [{"core_warp": {"D": d, "phi_e": g}, "p": p}
            for d, g, p in ((1.0, 1.0, 4.0), (0.6, 1.7, 2.5),
                            (1.8, 0.55, 4.0), (1.3, 0.9, 7.3))],
    "fl2": [{"core_warp": {"D": d, "phi_e": g}, "fou_shrink": r,
             "lower_height": hl}
            for d, g, r, hl in ((1.0, 1.0, 0.25, 0.5), (0.7, 1.5, 0.0, 1.0),
                                (1.6, 0.6, 0.8, 0.2))],
    "flpid": [{"e_scale_v": a, "de_scale_v": b, "e_scale_omega": c,
               "de_scale_omega": d}
              for a, b, c, d in ((1.0, 1.0, 1.0, 1.0), (0.3, 4.0, 2.0, 0.5),
                                 (6.0, 0.2, 0.5, 12.0))],
    "kanayama": [{"K_x": a, "K_y": b, "K_theta": c}
                 for a, b, c in ((1.0, 10.0, 5.0), (0.2, 60.0, 1.0),
                                 (7.0, 1.0, 30.0))],
    "purepursuit": [{"lookahead_time": t} for t in (0.2, 1.0, 4.0)],
}


def _population_batch(name, cands, scenario=SCENARIO, noise="low"):
    """What tune does: the controller built once, the candidates as
    per-run params (population x seeds rows)."""
    spec = controller_spec(name)
    sc = zfl.scenario(scenario)
    extra = {"scenario": sc, "dt": sc.h} if spec.needs_scenario else {}
    ctrl = spec.build(**extra)
    return zfl.run_batch(ctrl, scenario, noise=noise,
                         seeds=[s for _ in cands for s in SEEDS],
                         params=[c for c in cands for _ in SEEDS])


@pytest.mark.parametrize("name", sorted(POPULATIONS))
def test_population_batch_equals_per_run(name):
    cands = POPULATIONS[name]
    res = _population_batch(name, cands)
    assert len(res._groups) == 1, "a population must be one lock-step group"
    for k, cand in enumerate(cands):
        for j, seed in enumerate(SEEDS):
            i = k * len(SEEDS) + j
            ref = zfl.run(name, SCENARIO, noise="low", seed=seed, **cand)
            got = res[i]
            np.testing.assert_allclose(got.response.outputs,
                                       ref.response.outputs, rtol=0,
                                       atol=1e-12)
            for m in ("IAE_D", "RMSE_D", "max_D", "TV_v", "TV_omega"):
                assert got.metrics[m] == pytest.approx(ref.metrics[m],
                                                       rel=0, abs=1e-12)
    # the candidates really differ (else the test could not fail)
    iae = res.metrics["IAE_D"].to_numpy().reshape(len(cands), len(SEEDS))
    assert len(np.unique(iae[:, 0].round(9))) == len(cands)


@pytest.mark.parametrize("name", ["fl1", "zfl", "fl2"])
def test_population_is_one_map_call(name):
    """Fuzzy populations stack into one vectorised map."""
    cands = POPULATIONS[name]
    ctrl = zfl.controller(name)
    params = [dict(ctrl.params, **c) for c in cands]
    ev = ctrl.batch(len(cands), params)
    assert len(ev.groups) == len(cands) and ev.stacked is not None


def test_population_on_the_circle_with_options():
    """The options path of run_batch (what zfl.run_batch users write)
    groups core warps too, and matches the per-run path on a long run."""
    cands = POPULATIONS["zfl"][1:3]
    res = zfl.run_batch("zfl", "circle", noise="high", seeds=[2, 2],
                        options=cands)
    assert len(res._groups) == 1
    for i, cand in enumerate(cands):
        ref = zfl.run("zfl", "circle", noise="high", seed=2, **cand)
        np.testing.assert_allclose(res[i].response.outputs,
                                   ref.response.outputs, rtol=0, atol=1e-12)


# --------------------------------------------------------- stacked maps
def _observations(rng, n):
    D = np.concatenate([rng.uniform(0, 3, n), [0.0, 0.05, 0.2, 5.0, 0.0]])
    phi = np.concatenate([rng.uniform(-np.pi, np.pi, n),
                          np.deg2rad([0.0, 5.0, -20.0, 180.0, 60.0])])
    return np.column_stack([D, phi])


@pytest.mark.parametrize("name, kwargs", [
    ("fl1", {}), ("zfl", {}), ("zfl", {"interpolation": "kh"}),
    ("fl2", {})])
@pytest.mark.parametrize("n", [40, 6])
def test_stacked_map_rows_equal_each_map(name, kwargs, n):
    """Row i of the stacked map is map i's evaluate, bit for bit, with
    different warps, exponents, FOUs and omega_max (per-row output bounds;
    fl2 stacks only one omega_max). 6 rows: fl2's point-by-point path."""
    rng = np.random.default_rng(7)
    X = _observations(rng, n)
    settings = [({"phi_e": 1.4}, 6.0), (None, 6.0), ({"D": 0.6}, 2.0),
                ({"D": 1.9, "phi_e": 0.5}, 6.0)]
    maps = []
    for i in range(len(X)):
        warp, w = settings[i % len(settings)]
        extra = dict(kwargs)
        if name == "zfl" and i % 3 == 0:
            extra["p"] = 2.5
        if name == "fl2":
            w = 6.0
            extra.update(fou_shrink=(0.0, 0.3, 0.85)[i % 3],
                         lower_height=(1.0, 0.5, 0.15)[i % 3])
        maps.append(fuzzy_map(name, omega_max=w, core_warp=warp, **extra))
    stacked = stacked_map(maps)
    assert stacked is not None
    got = stacked.rows(X)
    want = np.array([maps[i].evaluate(*X[i]) for i in range(len(X))])
    np.testing.assert_array_equal(got, want)


def test_maps_of_other_kinds_or_scales_do_not_stack():
    """Different map kinds, or fl2 maps of different omega_max, keep one
    call per distinct map."""
    assert stacked_map([fuzzy_map("fl1"), fuzzy_map("zfl")]) is None
    assert stacked_map([fuzzy_map("fl2"),
                        fuzzy_map("fl2", omega_max=2.0)]) is None


def test_large_fl2_population_equals_per_run():
    """16 rows and more: fl2's vectorised path with per-row FOU and cores."""
    cands = [{"core_warp": {"D": d, "phi_e": g}, "fou_shrink": r,
              "lower_height": hl}
             for d, g, r, hl in ((1.0, 1.0, 0.25, 0.5), (0.7, 1.5, 0.0, 1.0),
                                 (1.6, 0.6, 0.8, 0.2), (1.2, 0.8, 0.5, 0.6),
                                 (0.5, 2.0, 0.1, 0.9), (1.9, 1.3, 0.6, 0.3),
                                 (0.9, 0.7, 0.4, 0.4), (1.4, 1.1, 0.2, 0.8))]
    res = _population_batch("fl2", cands)
    assert len(res._groups) == 1 and len(res) >= 16
    for k, cand in enumerate(cands):
        for j, seed in enumerate(SEEDS):
            ref = zfl.run("fl2", SCENARIO, noise="low", seed=seed, **cand)
            np.testing.assert_allclose(res[k * len(SEEDS) + j].response.outputs,
                                       ref.response.outputs, rtol=0,
                                       atol=1e-12)


# --------------------------------------------------------- the warp setting
def test_core_warp_setting_is_the_warped_rule_base():
    """A map's core_warp setting gives the map of the warped rule base
    (built by hand), by option, by variant and at run time."""
    rb = load_rule_base(None, scales={"omega_max": 6.0})
    by_hand = fuzzy_map("zfl", rule_base=with_warped_cores(rb, phi_e=1.3,
                                                           D=0.8))
    warp = {"phi_e": 1.3, "D": 0.8}
    X = _observations(np.random.default_rng(1), 30)
    want = by_hand.rows(X)
    for m in (fuzzy_map("zfl", core_warp=warp),
              fuzzy_map("zfl").variant(core_warp=warp),
              fuzzy_map("zfl", core_warp={"D": 2.0}).variant(core_warp=warp)):
        np.testing.assert_array_equal(m.rows(X), want)
        assert m.settings["core_warp"] == core_warp_key(warp)


def test_core_warp_key_and_errors():
    assert core_warp_key({"phi_e": 1.3, "D": 1}) == (("D", 1.0),
                                                     ("phi_e", 1.3))
    assert core_warp_key(None) is None and core_warp_key({}) is None
    with pytest.raises(ValueError, match=r"core_warp\['phi_e'\].*-1"):
        core_warp_key({"phi_e": -1.0})
    with pytest.raises(TypeError, match="core_warp must be a dict"):
        core_warp_key(1.3)
    with pytest.raises(ValueError, match="no input"):
        fuzzy_map("fl1", core_warp={"x": 1.2})
    # a bad warp at run time names the parameter and the run
    with pytest.raises(ValueError, match="run 1: .*core_warp"):
        zfl.run_batch("fl1", "line", options=[{}, {"core_warp": {
            "phi_e": float("nan")}}])


# --------------------------------------------------------- tune itself
def test_tune_objectives_are_per_run_objectives():
    """Every objective tune reports (one batch per scenario and
    generation) is the sum over the scenarios of the seed-mean of
    zfl.run's metric for that candidate; deterministic from `seed`."""
    kw = dict(scenarios=["line", "circle"], budget=40, seeds=(0, 1),
              noise="low", seed=4)
    res = zfl.tune("fl1", **kw)
    again = zfl.tune("fl1", **kw)
    assert res.history.equals(again.history)
    assert res.settings["generations"] >= 1
    rows = res.history.iloc[[0, 3, len(res.history) - 1]]
    for _, row in rows.iterrows():
        opts = {"core_warp": {"D": row["core_warp.D"],
                              "phi_e": row["core_warp.phi_e"]}}
        total = sum(np.mean([zfl.run("fl1", s, noise="low", seed=seed,
                                     **opts).metrics["IAE_D"]
                             for seed in (0, 1)]) for s in kw["scenarios"])
        assert row["objective"] == pytest.approx(total, rel=0, abs=1e-12)
    best = res.history["objective"].idxmin()
    assert res.objective == res.history.loc[best, "objective"]


def test_core_warp_at_run_time_is_cached_and_equals_the_option():
    """zfl.run(params={"core_warp": {...}}) is the option's run, and the
    dict (unhashable) is one cache entry, not a rebuild per step."""
    warp = {"phi_e": 1.3, "D": 0.9}
    ctrl = zfl.controller("fl1")
    cache = ctrl.fuzzy_map.variants._cache
    before = len(cache)
    by_param = zfl.run(ctrl, "line", noise="low", params={"core_warp": warp})
    by_option = zfl.run("fl1", "line", noise="low", core_warp=warp)
    np.testing.assert_array_equal(by_param.response.outputs,
                                  by_option.response.outputs)
    assert len(cache) == before + 1
    assert ctrl.fuzzy_map.variants({"core_warp": dict(warp)}) is \
        ctrl.fuzzy_map.variants({"core_warp": warp})


def test_population_run_info_is_the_per_run_info():
    """res[i].info records candidate i's own map (its warped rule base,
    its p), as zfl.run does."""
    cands = POPULATIONS["zfl"][1:3]
    res = zfl.run_batch("zfl", SCENARIO, options=cands)
    for i, cand in enumerate(cands):
        ref = zfl.run("zfl", SCENARIO, **cand)
        assert res[i].info == ref.info
        assert "cores warped" in res[i].info["rule_base"]
