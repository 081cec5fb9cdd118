"""Controller and scenario specs: declared once, validated, read everywhere, and
sent with a grid task to workers that never saw the registration.

The toy controller and the toy scenario below are registered from this
test module only; the truth a grid run is held against is the same loop
run in this process with the system object itself (``zfl.run(system,
...)``), which does not go through the registry at all.
"""
from concurrent.futures import ProcessPoolExecutor
import math
import multiprocessing
from pathlib import Path

import control as ct
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.paper import catalog, reproduce as rp
from zfl_analysis.scenarios import LineReference, ScenarioSpec
from zfl_analysis.systems.controllers import (ControllerSpec, Option, Tunable,
                                              controller_spec)

README = Path(__file__).resolve().parents[1] / "README.md"


# ------------------------------------------------------------- a toy pair
def toy_controller(*, gain=0.8, name="toy"):
    """Drive towards the reference: v = min(0.5, gain D), omega = 2 phi_e."""
    def outfcn(t, x, u, params):
        xr, yr, px, py, th = u
        D = math.hypot(xr - px, yr - py)
        phi = math.atan2(yr - py, xr - px) - th
        phi = math.atan2(math.sin(phi), math.cos(phi))
        return [min(0.5, gain * D), 2.0 * phi]
    return ct.nlsys(None, outfcn, inputs=["xr", "yr", "x", "y", "theta"],
                    outputs=["v", "omega"], name=name, dt=None)


def toy_path(T):
    return LineReference(start=(1.0, 1.0), rate=(0.1, 0.05))


TOY = ControllerSpec("toy_tracker", toy_controller, "Toy",
                     "proportional pursuit (a test's own)",
                     options=(Option("gain", "speed gain, 1/s", kind="float",
                                     low=0.0, open_low=True),
                              Option("name", "system name", kind="str")),
                     tunable=(Tunable("gain", 0.1, 5.0, "log"),))
TOY_SCENARIO = ScenarioSpec("toyline", "Toy line", toy_path, 12.0, (0.5, 1.5))


@pytest.fixture
def toys():
    """Register the toys for one test (and leave the registries as found)."""
    from zfl_analysis import scenarios
    from zfl_analysis.systems import controllers
    zfl.register_controller(TOY)
    zfl.register_scenario(TOY_SCENARIO)
    yield
    controllers._SPECS.pop(TOY.name, None)
    scenarios._SPECS.pop(TOY_SCENARIO.name, None)


def _toy_tasks():
    return rp.build_tasks([TOY.name, "fl1"], [TOY_SCENARIO.name, "line"], 2)


def _direct(task):
    """The task's run without the registry: the system object itself."""
    sc = zfl.scenario(TOY_SCENARIO.name) if task.scenario == "toyline" \
        else zfl.scenario(task.scenario)
    system = (toy_controller() if task.controller == TOY.name
              else zfl.controller(task.controller))
    return zfl.run(system, sc, noise=task.noise, seed=task.seed)


def _assert_grid_matches_direct(results, tasks):
    assert [r.task for r in results] == tasks
    for r in results:
        direct = _direct(r.task)
        for key, value in direct.metrics.items():
            assert r.metrics[key] == value, (r.task.label, key)


# ------------------------------------------------------------------ tests
def test_toy_registered_from_a_test_module_runs_everywhere_by_name(toys):
    assert "toy_tracker" in zfl.available_controllers()
    assert catalog.is_extra("toy_tracker")
    assert catalog.marked_name("toy_tracker") == "Toy†"
    assert catalog.tracking_figure_number("toyline") is None
    assert rp.tracking_stem("toyline") == "tracking_toyline"
    res = zfl.run("toy_tracker", "toyline")
    # on the straight line, once the heading has locked on, v = gain D must
    # equal the reference speed: the steady lag is |rate| / gain
    assert res.signal("D")[-1] == pytest.approx(math.hypot(0.1, 0.05) / 0.8,
                                                rel=0.02)


@pytest.mark.heavy
def test_toy_grid_on_a_spawned_process_pool(toys):
    # "spawn": the workers start from a fresh interpreter, so they know the
    # toys only from the specs the tasks carry
    tasks = _toy_tasks()
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=ctx) as ex:
        results = rp.run_grid(tasks, executor=ex)
    _assert_grid_matches_direct(results, tasks)


@pytest.mark.xdist_group("dask_local_cluster")      # conftest.DASK_CLUSTER
def test_toy_grid_on_a_dask_local_cluster(toys, dask_client):
    tasks = _toy_tasks()
    results = rp.run_grid(tasks, executor=dask_client.get_executor())
    _assert_grid_matches_direct(results, tasks)


def test_options_are_validated_in_one_place():
    with pytest.raises(TypeError, match=r"'fl1' got unexpected option\(s\) "
                                        r"\['p'\].*omega_max"):
        zfl.controller("fl1", p=2)
    with pytest.raises(ValueError, match=r"omega_max must be a number in "
                                         r"\(0, 100\] or one of 'rad_s', "
                                         r"'rpm', got -1"):
        zfl.controller("zfl", omega_max=-1.0)
    with pytest.raises(ValueError, match=r"horizon must be an integer in "
                                         r"\[1, 200\], got 2.5"):
        zfl.controller("nmpc", scenario="line", horizon=2.5)
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        zfl.controller("nope")


def test_spec_declarations_are_checked():
    with pytest.raises(ValueError, match="preset for unknown configuration"):
        ControllerSpec("x", toy_controller, "X", options=(),
                       presets={"moon": {}})
    with pytest.raises(TypeError, match="unexpected option"):
        ControllerSpec("x", toy_controller, "X", options=(),
                       presets={"sim": {"gain": 1.0}})
    with pytest.raises(ValueError, match="not one of its options"):
        ControllerSpec("x", toy_controller, "X", options=(),
                       tunable=(Tunable("gain", 0.1, 1.0),))
    with pytest.raises(ValueError, match="log scale needs low > 0"):
        Tunable("gain", 0.0, 1.0, "log")
    with pytest.raises(ValueError, match="group"):
        ControllerSpec("x", toy_controller, "X", group="best")
    for bad in (0, 18, 4.0, True, "4"):
        with pytest.raises(ValueError, match=r"controller 'x': table_digits "
                                             r"must be an integer in \[1, 17\]"):
            ControllerSpec("x", toy_controller, "X", table_digits=bad)


def test_grid_nmpc_is_fatrop_and_zfl_nmpc_keeps_ipopt():
    # docs/method.md §14: every experiment grid solves with FATROP
    # (declared in the spec's presets), published at 4 digits; the
    # controller's own default stays IPOPT, the reference
    assert rp.config_options("sim", "nmpc") == {"solver": "fatrop"}
    assert rp.config_options("omega_rpm", "nmpc") == {
        "solver": "fatrop", "omega_max": "rpm"}
    assert rp.config_options("real_robot", "nmpc")["solver"] == "fatrop"
    from zfl_analysis.paper.p3dx_experiments.settings import (
        sec_iv_options, sec_v_options)
    assert sec_iv_options("nmpc") == {"solver": "fatrop"}
    assert sec_v_options("nmpc")["solver"] == "fatrop"
    sc = zfl.scenario("circle", T=1)
    assert zfl.controller("nmpc", scenario=sc).options["solver"] == "ipopt"
    assert controller_spec("nmpc").table_digits == 4
    assert {controller_spec(c).table_digits for c in catalog.default_controllers()
            if c != "nmpc"} == {6}
    assert catalog.table_digits("zfl") == 6
    assert catalog.table_digits("zfl", "nmpc") == 4
    assert catalog.table_digits("not_registered") == 6


def test_every_spec_builds_with_its_presets_and_tunable_bounds():
    for spec in zfl.systems.controllers.controller_specs():
        context = ({"scenario": zfl.scenario("circle", real_robot=True),
                    "dt": 1.0} if spec.needs_scenario else {})
        if spec.name == "flpid":
            context.pop("scenario")
        sys_ = spec.build(**context, **spec.preset("real_robot"))
        assert sys_.input_labels == ["xr", "yr", "x", "y", "theta"]
        assert sys_.output_labels == ["v", "omega"]
        for t in spec.tunable:
            if "." in t.name:
                continue                       # an entry of a dict option
            for value in (t.low, t.high):
                spec.build(**context, **{t.name: value})


def test_sec_v_presets_are_the_documented_ones():
    # docs/method.md §3 (6 rpm wherever a yaw bound is taken) and §11
    # (Kanayama at h = 1 s: K_x = 0.5, K_y = 4, K_theta = 4)
    assert rp.config_options("real_robot", "kanayama") == {
        "omega_max": "rpm", "K_x": 0.5, "K_y": 4.0, "K_theta": 4.0,
        "real_robot": True}
    for c in ("zfl", "fl1", "fl2", "purepursuit"):
        assert rp.config_options("real_robot", c) == {
            "omega_max": "rpm", "real_robot": True}
    assert rp.config_options("real_robot", "nmpc") == {
        "omega_max": "rpm", "solver": "fatrop", "real_robot": True}
    assert rp.config_options("real_robot", "flpid") == {"real_robot": True}
    assert rp.config_options("sim", "kanayama") == {}
    assert [t.controller for t in rp.build_tasks(
        ["zfl", "flpid", "kanayama"], ["line"], 1, "omega_rpm")] == [
        "zfl", "kanayama"]


def test_names_come_from_the_specs():
    assert catalog.paper_controllers() == ("zfl", "fl1", "fl2", "flpid")
    assert [catalog.display_name(c) for c in catalog.paper_controllers()] == [
        "Z-FL", "FL", "FL-Type 2", "FL-PID"]         # the paper's names
    assert catalog.paper_scenarios() == zfl.SCENARIOS == (
        "line", "circle", "lemniscate", "bspline1", "bspline2")
    assert [catalog.tracking_figure_number(s) for s in zfl.SCENARIOS] == [
        8, 9, 10, 11, 12]                            # the paper's Figs. 8-12
    assert controller_spec("kanayama").marked_label == "Kanayama†"


def test_readme_controller_table_is_the_registry():
    assert catalog.controller_table() in README.read_text(encoding="utf-8")
