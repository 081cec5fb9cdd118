"""python-control ``params``: every system shows its settings and honours a
call's override, in both simulators.

The truths are independent of the params machinery: a run with
``params={"omega_max": 1.0}`` must give the very numbers of a controller
*built* with ``omega_max=1.0`` (the factory path), must differ from the
default run, and its commands must respect the overridden bound; the
documented defaults are literal values; the fused simulator must equal
python-control's own ``input_output_response``.
"""
import math
import re
from pathlib import Path

import control as ct
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.signals import LOOP_INPUTS, LOOP_OUTPUTS, REFERENCE_OUTPUT
from zfl_analysis.systems.controllers import needs_scenario
from zfl_analysis.systems.controllers.fuzzy_pid import fuzzy_pid_controller

RPM = 6.0 * 2.0 * math.pi / 60.0


@pytest.fixture(scope="module")
def sc():
    # the circle's start-up turn saturates |omega| at 6 rad/s
    return zfl.scenario("circle", T=8)


def _controller(name, sc, **options):
    extra = {"scenario": sc, "dt": sc.h} if needs_scenario(name) else {}
    return zfl.controller(name, **extra, **options)


def _loop(ctrl, sc, **plant):
    return zfl.closed_loop(ctrl, zfl.unicycle(dt=sc.h, **plant))


def _inputs(sc, noise="low", seed=5):
    return np.vstack([sc.reference_inputs(),
                      zfl.wheel_noise(sc.timepts, noise, seed=seed)])


def _signal(resp, name):
    return resp.outputs[resp.output_labels.index(name)]


# --- a call's params change the commands ------------------------------------

@pytest.mark.parametrize("name", ["zfl", "fl1", "fl2", "kanayama",
                                  "purepursuit"])
def test_omega_max_override_equals_a_controller_built_with_it(sc, name):
    U = _inputs(sc)
    loop = _loop(_controller(name, sc), sc)
    X0 = loop.initial_state(sc.initial_pose)
    over = ct.input_output_response(loop.system, sc.timepts, U, X0,
                                    params={"omega_max": 1.0})
    built_loop = _loop(_controller(name, sc, omega_max=1.0), sc)
    built = ct.input_output_response(built_loop.system, sc.timepts, U, X0)
    default = ct.input_output_response(loop.system, sc.timepts, U, X0)
    np.testing.assert_array_equal(over.outputs, built.outputs)
    np.testing.assert_array_equal(over.states, built.states)
    assert np.abs(_signal(over, "omega")).max() <= 1.0
    assert np.abs(_signal(default, "omega")).max() > 1.5
    assert np.abs(over.outputs - default.outputs).max() > 0.1
    assert over.params == {"omega_max": 1.0}
    # the override lasts for that call only
    again = ct.input_output_response(loop.system, sc.timepts, U, X0)
    np.testing.assert_array_equal(again.outputs, default.outputs)


@pytest.mark.parametrize("name, params, options", [
    ("zfl", {"p": 1.0}, {"p": 1.0}),
    ("zfl", {"p": "kh-stabilised"}, {"p": 2.0}),
    ("zfl", {"omega_max": "rpm"}, {"omega_max": RPM}),
    ("fl2", {"fou_shrink": 0.0, "lower_height": 1.0},
     {"fou_shrink": 0.0, "lower_height": 1.0}),
    ("kanayama", {"K_y": 9.0, "K_theta": 6.0}, {"K_y": 9.0, "K_theta": 6.0}),
    ("kanayama", {"v_max": 0.3}, {"v_max": 0.3}),
    ("purepursuit", {"lookahead_time": 1.5}, {"lookahead_time": 1.5}),
    ("purepursuit", {"v_max": 0.2}, {"v_max": 0.2}),
])
def test_other_params_equal_the_built_option_in_both_simulators(
        sc, name, params, options):
    U = _inputs(sc, "high", seed=2)
    loop = _loop(_controller(name, sc), sc)
    X0 = loop.initial_state(sc.initial_pose)
    fused = zfl.simulate(loop, sc.timepts, U, X0, params=params)
    inter = zfl.simulate(loop, sc.timepts, U, X0, params=params,
                         method="interconnect")
    built_loop = _loop(_controller(name, sc, **options), sc)
    built = zfl.simulate(built_loop, sc.timepts, U, X0)
    default = zfl.simulate(loop, sc.timepts, U, X0)
    np.testing.assert_allclose(fused.outputs, inter.outputs, rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(fused.states, inter.states, rtol=0,
                               atol=1e-12)
    np.testing.assert_array_equal(fused.outputs, built.outputs)
    assert not np.array_equal(fused.outputs, default.outputs)
    assert fused.params == params == inter.params


def test_run_passes_params_to_both_simulators(sc):
    a = zfl.run("zfl", sc, noise="high", seed=1, params={"omega_max": 2.0})
    b = zfl.run("zfl", sc, noise="high", seed=1, params={"omega_max": 2.0},
                method="interconnect")
    c = zfl.run("zfl", sc, noise="high", seed=1, omega_max=2.0)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a.response.outputs, c.response.outputs)
    assert a.metrics == c.metrics
    assert a.info["omega_max"] == 2.0
    assert np.abs(a.signal("omega")).max() <= 2.0


def test_fl_pid_gains_are_params(sc):
    U = _inputs(sc)
    pid = fuzzy_pid_controller(dt=sc.h)
    loop = _loop(pid, sc)
    X0 = loop.initial_state(sc.initial_pose)
    new = {"kp_omega": (1.0, 3.0), "e_scale_v": 2.0}
    fused = zfl.simulate(loop, sc.timepts, U, X0, params=new)
    inter = zfl.simulate(loop, sc.timepts, U, X0, params=new,
                         method="interconnect")
    built = zfl.simulate(_loop(fuzzy_pid_controller(
        dt=sc.h, kp_omega=(1.0, 3.0), e_scale_v=2.0), sc),
        sc.timepts, U, X0)
    np.testing.assert_allclose(fused.outputs, inter.outputs, rtol=0,
                               atol=1e-12)
    np.testing.assert_array_equal(fused.outputs, built.outputs)
    assert not np.array_equal(
        fused.outputs, zfl.simulate(loop, sc.timepts, U, X0).outputs)
    assert pid.params["kp_v"] == (0.5, 1.5)     # documented default
    assert pid.gains(0.5, -0.2, "omega", params={"kp_omega": (1.0, 3.0)}) \
        == fuzzy_pid_controller(kp_omega=(1.0, 3.0)).gains(0.5, -0.2, "omega")


def test_nmpc_bounds_are_params():
    sc = zfl.scenario("circle", T=3)
    ctrl = zfl.controller("nmpc", scenario=sc, solver="fatrop")
    assert ctrl.params == {"v_max": 0.5, "omega_max": 6.0}
    assert ctrl.options["horizon"] == 20 and ctrl.options["solver"] == "fatrop"
    a = zfl.run(ctrl, sc, params={"omega_max": 0.5, "v_max": 0.3})
    b = zfl.run("nmpc", sc, solver="fatrop", omega_max=0.5, v_max=0.3)
    np.testing.assert_array_equal(a.signal("omega"), b.signal("omega"))
    np.testing.assert_array_equal(a.signal("v"), b.signal("v"))
    assert np.abs(a.signal("omega")).max() <= 0.5
    assert a.signal("v").max() <= 0.3
    assert "NMPC(horizon=20" in str(ctrl) and "omega_max=6.0" in str(ctrl)


def test_plant_wheel_limit_is_a_param(sc):
    U = _inputs(sc)
    loop = _loop(zfl.controller("kanayama", scenario=sc, dt=sc.h), sc)
    X0 = loop.initial_state(sc.initial_pose)
    over = zfl.simulate(loop, sc.timepts, U, X0,
                        params={"wheel_speed_limit": 4.0})
    built = zfl.simulate(_loop(zfl.controller("kanayama", scenario=sc,
                                              dt=sc.h), sc,
                               geometry=zfl.WheelGeometry(
                                   wheel_speed_limit=4.0)),
                         sc.timepts, U, X0)
    np.testing.assert_array_equal(over.outputs, built.outputs)
    inter = zfl.simulate(loop, sc.timepts, U, X0, method="interconnect",
                         params={"wheel_speed_limit": 4.0})
    np.testing.assert_allclose(over.outputs, inter.outputs, rtol=0,
                               atol=1e-12)


def test_composed_controller_honours_params(sc):
    comp = zfl.fuzzy_controller("zfl", composed=True)
    assert isinstance(comp, ct.InterconnectedSystem)
    assert comp.params["p"] == 4.0
    a = zfl.run(comp, sc, params={"p": 2.0}, method="interconnect")
    b = zfl.run(comp, sc, params={"p": 2.0})
    c = zfl.run("zfl", sc, p=2.0)
    np.testing.assert_allclose(a.response.outputs, b.response.outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.response.outputs, c.response.outputs)


# --- params show the settings ------------------------------------------------

def test_classic_controller_params_are_its_settings():
    # the bug: ClassicController set self.params and nlsys reset it to {}
    kan = zfl.controller("kanayama", scenario="circle")
    assert kan.params == {"K_x": 2.0, "K_y": 25.0, "K_theta": 10.0,
                          "v_min": 0.0, "v_max": 0.5, "omega_max": 6.0}
    assert str(kan).endswith(
        "Law: KanayamaController(K_x=2.0, K_y=25.0, K_theta=10.0, "
        "v_min=0.0, v_max=0.5, omega_max=6.0)")
    pp = zfl.controller("purepursuit", scenario="circle", omega_max="rpm",
                        lookahead_time=0.75)
    assert pp.params == {"lookahead_time": 0.75, "v_max": 0.5,
                         "omega_max": pytest.approx(RPM, abs=1e-15)}
    assert "Law: PurePursuitController(lookahead_time=0.75" in str(pp)
    # the loop carries every block's params
    loop = zfl.closed_loop(kan, zfl.unicycle())
    assert loop.system.params == {**kan.params, "track": 0.39,
                                  "wheel_radius": 0.10,
                                  "wheel_speed_limit": 12.0}


@pytest.mark.parametrize("name, expected", [
    ("zfl", {"omega_max": 6.0, "p": 4.0, "observation_reliability": "U",
             "core_warp": None}),
    ("fl1", {"omega_max": 6.0, "core_warp": None}),
    ("fl2", {"omega_max": 6.0, "type_reducer": "km", "fou_shrink": 0.25,
             "lower_height": 0.5, "core_warp": None}),
])
def test_fuzzy_controller_params_are_its_map_settings(name, expected):
    assert zfl.controller(name).params == expected
    assert zfl.controller(name, omega_max="rpm").params["omega_max"] == \
        pytest.approx(RPM, abs=1e-15)


def test_changed_system_params_are_honoured():
    # a system's params are its current settings: changing them changes
    # the commands, as python-control's own systems do
    u = [5.0, 3.15, 4.0, 3.0, 0.0]
    kan = zfl.controller("kanayama", scenario="circle")
    slow = zfl.controller("kanayama", scenario="circle", omega_max=0.5)
    assert abs(kan.output(1.0, [], u)[1]) > 0.5
    kan.params["omega_max"] = 0.5
    np.testing.assert_array_equal(kan.output(1.0, [], u),
                                  slow.output(1.0, [], u))
    assert kan.omega_max == 0.5


def test_reverse_by_params():
    # reference 0.2 m behind a robot heading south on the circle at t = 0
    # (reference (5, 3.15), heading north, 0.3 m/s): v = -0.3 - K_x 0.2
    # = -0.7 m/s, clipped to v_min
    u = [5.0, 3.15, 5.0, 2.95, -math.pi / 2]
    kan = zfl.controller("kanayama", scenario="circle")
    assert kan.output(0.0, [], u)[0] == 0.0
    assert kan.output(0.0, [], u, params={"v_min": -0.5})[0] == -0.5
    assert kan.output(0.0, [], u, params={"v_min": -0.5, "K_x": 1.0})[0] \
        == pytest.approx(-0.5)
    assert kan.output(0.0, [], u, params={"v_min": -0.6, "v_max": 0.6,
                                          "K_x": 1.0})[0] == \
        pytest.approx(-0.5, abs=1e-12)


def test_outputs_are_pure_whatever_the_call_order():
    ctrl = zfl.controller("zfl")
    u = [1.0, 0.5, 0.0, 0.0, 2.5]
    first = ctrl.output(0.0, [], u)
    for params in ({"omega_max": 1.0}, {"p": 1.0}, {"omega_max": 1.0}, {}):
        ctrl.output(0.0, [], u, params=params)
    np.testing.assert_array_equal(ctrl.output(0.0, [], u), first)
    a = ctrl.output(0.0, [], u, params={"omega_max": 1.0})
    np.testing.assert_array_equal(
        a, zfl.controller("zfl", omega_max=1.0).output(0.0, [], u))


def test_an_override_builds_its_map_once_not_per_step(sc, monkeypatch):
    # ~6 output calls per step through the interconnect: the engine for the
    # overridden value must be built once and reused, never per call
    import zfl_analysis.maps as maps
    built = []

    class Counting(maps.ZFLInference):
        def __init__(self, *args, **kwargs):
            built.append(kwargs.get("p"))
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(maps, "ZFLInference", Counting)
    loop = _loop(zfl.controller("zfl"), sc)
    assert built == [4.0]
    U = _inputs(sc, "none")
    X0 = loop.initial_state(sc.initial_pose)
    for method in ("interconnect", "fused", "interconnect"):
        zfl.simulate(loop, sc.timepts, U, X0, method=method,
                     params={"p": 2.0})
    assert built == [4.0, 2.0]


# --- bad params --------------------------------------------------------------

@pytest.mark.parametrize("name, params, error, match", [
    ("zfl", {"omega_max": -1.0}, ValueError,
     r"'omega_max' = -1.0 is invalid: must be a positive, finite .* rad/s"),
    ("zfl", {"omega_max": "deg"}, ValueError, r"'omega_max'.*'rad_s'"),
    ("zfl", {"p": 0}, ValueError, r"'p' = 0 is invalid: must be a positive"),
    ("zfl", {"observation_reliability": "X"}, ValueError,
     r"'observation_reliability'.*one of 'S', 'U', 'A'"),
    ("fl2", {"fou_shrink": 1.0}, ValueError, r"'fou_shrink'.*0 <= rho < 1"),
    ("kanayama", {"K_x": "fast"}, TypeError,
     r"'K_x' = 'fast' is invalid: must be a positive, finite gain in 1/s"),
    ("kanayama", {"v_min": 0.3}, ValueError, r"v_min must be in \[-v_max, 0\]"),
    ("purepursuit", {"lookahead_time": math.nan}, ValueError,
     r"'lookahead_time' = nan is invalid: .* in s"),
    ("kanayama", {"wheel_speed_limit": -3.0}, ValueError,
     r"'wheel_speed_limit'.*rad/s"),
])
def test_a_bad_run_time_param_is_named_with_its_range(sc, name, params,
                                                       error, match):
    loop = _loop(_controller(name, sc), sc)
    U = _inputs(sc, "none")
    X0 = loop.initial_state(sc.initial_pose)
    for method in ("fused", "interconnect"):
        with pytest.raises(error, match=match):
            zfl.simulate(loop, sc.timepts, U, X0, method=method,
                         params=params)


def test_unknown_param_key_is_refused(sc):
    loop = _loop(zfl.controller("zfl"), sc)
    U = _inputs(sc, "none")
    with pytest.raises(ValueError, match=r"unknown params \['omega_mx'\].*"
                                         r"'omega_max'"):
        zfl.simulate(loop, sc.timepts, U, loop.initial_state(sc.initial_pose),
                     params={"omega_mx": 1.0})
    with pytest.raises(TypeError, match="params must be a dict"):
        zfl.simulate(loop, sc.timepts, U, loop.initial_state(sc.initial_pose),
                     params=[("omega_max", 1.0)])


def test_controller_and_plant_may_not_share_a_params_key():
    plant = zfl.unicycle()
    clash = ct.nlsys(plant.updfcn, None, inputs=plant.input_labels,
                     outputs=plant.output_labels, states=plant.state_labels,
                     dt=plant.dt, name="plant", params={"omega_max": 9.0})
    with pytest.raises(ValueError, match=r"share the params key\(s\) "
                                         r"\['omega_max'\].*flat namespace"):
        zfl.closed_loop(zfl.controller("zfl"), clash)


# --- signal names and the map-name entry point ------------------------------

def test_loop_signal_names_are_unique_and_the_reference_is_recorded():
    assert not set(LOOP_INPUTS) & set(LOOP_OUTPUTS)
    assert len(set(LOOP_OUTPUTS)) == len(LOOP_OUTPUTS)
    res = zfl.run("fl1", "line", noise="low", seed=3)
    r = res.response
    labels = r.input_labels + r.output_labels + r.state_labels
    assert len(labels) == len(set(labels))
    for rec, ref in zip(REFERENCE_OUTPUT, ("xr", "yr")):
        np.testing.assert_array_equal(res.signal(rec),
                                      r.inputs[r.input_labels.index(ref)])


def test_to_pandas_keeps_every_signal():
    # python-control merges same-named columns silently: every signal of
    # the loop must come out as its own column
    pytest.importorskip("pandas")
    r = zfl.run("fl1", "line").response
    df = r.to_pandas()
    labels = r.input_labels + r.output_labels + r.state_labels
    assert list(df.columns) == ["time"] + labels
    assert {"xr", "yr", "xr_out", "yr_out"} <= set(df.columns)


@pytest.mark.parametrize("composed", [False, True])
def test_fuzzy_controller_accepts_a_map_name(composed):
    u = [1.0, 0.5, 0.0, 0.0, 2.5]
    by_name = zfl.fuzzy_controller("zfl", composed=composed)
    by_map = zfl.fuzzy_controller(zfl.fuzzy_map("zfl"), composed=composed)
    assert by_name.name == "zfl"
    np.testing.assert_array_equal(by_name.output(0.0, [], u),
                                  by_map.output(0.0, [], u))
    rpm = zfl.fuzzy_controller("fl1", omega_max="rpm", composed=composed)
    np.testing.assert_array_equal(
        rpm.output(0.0, [], u),
        zfl.controller("fl1", omega_max="rpm").output(0.0, [], u))
    with pytest.raises(TypeError, match="need a map name"):
        zfl.fuzzy_controller(zfl.fuzzy_map("zfl"), p=2)
    with pytest.raises(ValueError, match="fuzzy map"):
        zfl.fuzzy_controller("zzz")


def test_map_variant_of_a_loaded_rule_base():
    rb = zfl.load_rule_base(scales={"omega_max": 6.0})
    assert rb.scales == {"omega_max": 6.0}
    fmap = zfl.fuzzy_map("zfl", rule_base=rb)
    assert fmap.settings["omega_max"] == 6.0
    assert fmap.variant() is fmap
    one = fmap.variant(omega_max=1.0)
    fresh = zfl.fuzzy_map("zfl", omega_max=1.0)
    X = np.array([[0.3, 1.0], [2.0, -0.4], [0.05, 0.02]])
    np.testing.assert_allclose(one(X), fresh(X), rtol=1e-14, atol=1e-15)
    assert one.bounds[1].tolist() == [-1.0, 1.0]
    # a rule base loaded at another scale keeps it, and says so
    slow = zfl.fuzzy_map("fl1", rule_base=zfl.load_rule_base(
        scales={"omega_max": 0.5}))
    assert slow.params["omega_max"] == slow.settings["omega_max"] == 0.5
    with pytest.raises(ValueError, match="no setting"):
        fmap.variant(fou_shrink=0.1)


def test_fused_simulator_uses_only_public_python_control():
    # the fused path must not reach into python-control's internals, whose
    # names may change in any release (pyproject has no upper bound)
    private = re.compile(r"\._(out|rhs|update_params|current_params|"
                         r"compute_static_io)\b|\b(connect_map|input_map|"
                         r"output_map)\b")
    src = Path(zfl.__file__).parent
    hits = [f"{p.relative_to(src)}:{i}" for p in src.rglob("*.py")
            for i, line in enumerate(p.read_text().splitlines(), 1)
            if private.search(line)]
    assert hits == []
