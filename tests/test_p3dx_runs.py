"""The p3dx experiments' run cache: each distinct run once per invocation.

Oracles: ``zfl.run`` called as the grids' tasks describe them (names,
options, a fresh controller and plant per run) -- the per-run path --
and an executor that records what it was sent.
"""
from concurrent.futures import Executor, Future
from dataclasses import replace

import numpy as np
import pytest

import zfl_analysis as zfl

pytest.importorskip("mujoco")

from zfl_analysis.paper.p3dx_experiments import (  # noqa: E402
    build_p3dx_tasks, reproduce_p3dx, sec_v_options)
from zfl_analysis.paper.p3dx_experiments.runs import (  # noqa: E402
    RunChunk, RunSpec, chunk_specs, run_chunk, run_spec)
from zfl_analysis.paper.p3dx_experiments.tasks import (  # noqa: E402
    pioneer_wheels)
from zfl_analysis.paper.p3dx_experiments.poses import (  # noqa: E402
    start_pose)

pytestmark = pytest.mark.xdist_group("p3dx")


def _metrics(res):
    return {k: float(v) for k, v in res.metrics.items() if "time" not in k}


def test_twins_are_the_same_run_and_nothing_else_is():
    """The specs say which tasks are one run: Sec. V = the h = 1 s physics
    half of the comparison, the sensitivity's defaults = the noise-free
    h = 0.05 s physics runs of its seeds; every other task is its own run.
    Every noise level has every seed (seed k: start pose k)."""
    grids = build_p3dx_tasks(["fl1"], ["line"], 2)
    flat = [t for g in grids.values() for t in g]
    specs = [run_spec(t) for t in flat]
    assert len(flat) == 6 + 24 + 8        # sensitivity: 1 of the 2 seeds
    assert len(set(specs)) == len(flat) - 6 - 1
    assert {(t.noise, t.seed) for t in grids["sec_v"]} == {
        (n, k) for n in ("none", "low", "high") for k in (0, 1)}
    twins = {}
    for t, s in zip(flat, specs):
        twins.setdefault(s, []).append(t)
    pairs = sorted(tuple(sorted((t.grid, t.real_robot, t.variant)
                                for t in ts))
                   for ts in twins.values() if len(ts) > 1)
    assert pairs == [(("comparison", False, 0), ("sensitivity", False, 0))] \
        + [(("comparison", True, 0), ("sec_v", True, 0))] * 6
    # the sensitivity variants are distinct plants
    sens = {run_spec(t) for t in grids["sensitivity"]}
    assert len(sens) == 8


def test_twins_run_the_same_per_run():
    """What makes them twins, checked on the per-run path: the grids'
    original calls give the same bits."""
    c, s = "fl1", "line"
    a = zfl.run(c, s, real_robot=True, plant="p3dx", **sec_v_options(c))
    b = zfl.run(c, s, real_robot=True, plant="p3dx",
                geometry=pioneer_wheels(), **sec_v_options(c))
    assert _metrics(a) == _metrics(b)
    assert np.array_equal(a.response.outputs, b.response.outputs)
    sc = zfl.scenario(s)
    c2 = zfl.run(c, sc, plant=zfl.p3dx_plant(dt=sc.h))
    d = zfl.run(c, s, noise="none", seed=0, plant="p3dx",
                geometry=pioneer_wheels())
    assert _metrics(c2) == _metrics(d)


def test_a_chunk_equals_fresh_runs():
    """A chunk builds the controller once and runs each plant's specs as
    one lock-step batch; every run equals ``zfl.run`` of the names (a
    fresh controller and plant, the seed's start pose) to 1e-9 on these
    well-conditioned h = 1 s loops. NMPC included (its solver record lives
    on the controller)."""
    for c in ("kanayama", "nmpc"):
        specs = [s for s in (run_spec(t) for t in build_p3dx_tasks(
            [c], ["line"], 2)["comparison"]) if s.real_robot]
        specs = specs[:2] + specs[-3:]          # both plants, noisy too
        assert {s.plant for s in specs} == {"unicycle", "p3dx"}
        chunk, = chunk_specs(specs, [True] * len(specs), max_runs=8)
        outs = run_chunk(chunk)
        assert {s.seed for s in specs} == {0, 1}
        for spec, o in zip(specs, outs):
            sc = zfl.scenario(spec.scenario, real_robot=True)
            sc = replace(sc, initial_pose=start_pose(sc.initial_pose,
                                                     spec.seed))
            ref = zfl.run(c, sc, noise=spec.noise, seed=spec.seed,
                          plant=spec.plant, geometry=pioneer_wheels(),
                          **sec_v_options(c))
            want = _metrics(ref)
            assert set(o.metrics) == set(want), spec.label
            for m, v in want.items():
                assert o.metrics[m] == pytest.approx(v, rel=1e-9, abs=1e-12)
            np.testing.assert_allclose(o.result.response.outputs,
                                       ref.response.outputs, rtol=1e-9,
                                       atol=1e-9)
            assert set(o.timings) == ({"solve_time_median_ms",
                                       "solve_time_p99_ms",
                                       "solve_time_max_ms"}
                                      if c == "nmpc" else set())


def test_a_chunk_is_one_controller():
    a = RunSpec("fl1", "line")
    b = RunSpec("fl2", "line")
    with pytest.raises(ValueError, match="share one controller"):
        run_chunk(RunChunk((a, b), (False, False)))
    assert [len(ch.specs) for ch in chunk_specs([a, b, a], [0, 0, 0], 1)] \
        == [1, 1, 1]
    with pytest.raises(ValueError, match="max_runs"):
        chunk_specs([a], [False], 0)


class _Recording(Executor):
    """Runs what it is sent, in this process, and records it."""

    def __init__(self):
        self.sent = []

    def submit(self, fn, *args, **kwargs):
        self.sent.append(args[0])
        fut = Future()
        fut.set_result(fn(*args, **kwargs))
        return fut


def test_each_distinct_run_is_simulated_once(tmp_path):
    """reproduce_p3dx sends every distinct run once: 23 tasks of fl1 on
    the line, 19 runs; the twins' rows are the same numbers."""
    import csv

    ex = _Recording()
    out = reproduce_p3dx(tmp_path, ["fl1"], ["line"], 1, executor=ex,
                         progress=False, max_runs=3)
    sent = [s for chunk in ex.sent for s in chunk.specs]
    assert len(sent) == len(set(sent)) == out["distinct"] == 19
    assert out["runs"] == 23
    assert max(len(ch.specs) for ch in ex.sent) == 3
    with open(tmp_path / "p3dx_metrics.csv", encoding="utf-8") as fh:
        sec_v = {r["metric"]: r["value"] for r in csv.DictReader(fh)
                 if r["noise"] == "none"}
    with open(tmp_path / "p3dx_kinematic_vs_physics.csv",
              encoding="utf-8") as fh:
        comp = {r["metric"]: r["physics"] for r in csv.DictReader(fh)
                if r["noise"] == "none"
                and r["configuration"].startswith("h = 1 s")}
    assert sec_v == comp
    assert "solve_time" not in (tmp_path / "p3dx_metrics.csv").read_text()
