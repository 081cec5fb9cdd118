"""Every physics cell is a distribution: the committed summary against fresh seeds.

Oracles, none of them the code under test:

- **fresh seeds** (the main test): a slice of the grid is re-run on the
  real MuJoCo plant with start poses the committed run never used (seeds
  ``FRESH``, drawn from the same box by the same generator). The summary
  is a property of the distribution, not of the bits, when the fresh
  sample's mean agrees with the committed cell's: **Welch's two-sample
  criterion** -- ``|m_f - m_c| <= t(1 - alpha / 2, nu) * sqrt(s_f^2 / n_f
  + s_c^2 / n_c)`` with the Welch-Satterthwaite ``nu``, ``alpha`` = 0.01
  per cell, Bonferroni-divided over the slice's cells -- which accounts
  for both samples' spread (the committed ``sd`` and ``n`` from
  ``p3dx_summary.csv``, the fresh sample's own). The same criterion must
  reject a sample of another distribution (the kinematic plant's fresh
  runs against the physics cell), so it can fail;
- **scipy.stats** recomputes every committed interval from the committed
  per-run table ``p3dx_runs.csv`` (pandas grouping, ``stats.t.interval``),
  and every per-seed sum over the references;
- **the box**: every committed start pose, and 2,000 fresh draws, lie in
  ``POSE_BOX``; seed 0 is the paper's pose; a run starts where its seed
  says (the unicycle's first sample).
"""
import csv
from dataclasses import replace
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import zfl_analysis as zfl
from zfl_analysis.paper.catalog import table_digits
from zfl_analysis.paper.p3dx_experiments import P3dxTask
from zfl_analysis.paper.p3dx_experiments.poses import pose_offset, start_pose
from zfl_analysis.paper.p3dx_experiments.runs import (chunk_specs, run_chunk,
                                                      run_spec)
from zfl_analysis.paper.p3dx_experiments.settings import (CONFIGURATIONS,
                                                          DEFAULT_SEEDS,
                                                          POSE_BOX)
from zfl_analysis.paper.p3dx_experiments.summary import (seed_sums,
                                                         summary_rows,
                                                         zfl_verdicts)

FIGURES = Path(__file__).resolve().parent.parent / "paper_figures"
#: Seeds the committed files never use (they use 0 .. DEFAULT_SEEDS - 1).
FRESH = tuple(range(1001, 1007))
#: Family-wise level of the fresh-seed check (Bonferroni over its cells).
ALPHA = 0.01
SMALL, BIG = CONFIGURATIONS[0][0], CONFIGURATIONS[1][0]
#: The slice re-run: (configuration, scenario, controller, noise). The
#: h = 0.05 s noise-free bspline1 cells are the ones another build moved
#: by 40 % as single runs (issue 13, item 10).
SLICE = ((SMALL, "bspline1", "fl2", "none"),
         (SMALL, "bspline1", "zfl", "none"),
         (SMALL, "bspline1", "fl1", "none"),
         (BIG, "circle", "zfl", "low"))

pytestmark = pytest.mark.xdist_group("p3dx")


def _read(name):
    with open(FIGURES / name, encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def welch_agrees(fresh, mean_c, sd_c, n_c, alpha):
    """Whether a fresh sample's mean agrees with a committed cell's
    (Welch's two-sided criterion at level `alpha`)."""
    fresh = np.asarray(fresh, dtype=float)
    n_f, m_f, s_f = fresh.size, fresh.mean(), fresh.std(ddof=1)
    va, vb = s_f ** 2 / n_f, sd_c ** 2 / n_c
    se = math.sqrt(va + vb)
    if se == 0:
        return m_f == mean_c
    nu = (va + vb) ** 2 / (va ** 2 / (n_f - 1) + vb ** 2 / (n_c - 1))
    return abs(m_f - mean_c) <= stats.t.ppf(1 - alpha / 2, nu) * se


def test_welch_criterion_on_known_samples():
    """The criterion itself: same distribution agrees, a shift of 10 sd
    does not; a committed cell with no spread needs an exact match."""
    rng = np.random.default_rng(3)
    a = rng.normal(5.0, 1.0, 8)
    assert welch_agrees(rng.normal(5.0, 1.0, 6), a.mean(), a.std(ddof=1), 8,
                        0.01)
    assert not welch_agrees(rng.normal(15.0, 1.0, 6), a.mean(),
                            a.std(ddof=1), 8, 0.01)
    assert welch_agrees([2.0, 2.0], 2.0, 0.0, 8, 0.01)
    assert not welch_agrees([2.0, 2.0], 2.1, 0.0, 8, 0.01)


@pytest.fixture(scope="module")
def committed():
    """``{(configuration, plant, scenario, controller, noise, metric):
    summary row}`` of the committed ``p3dx_summary.csv``."""
    return {(r["configuration"], r["plant"], r["scenario"], r["controller"],
             r["noise"], r["metric"]): r for r in _read("p3dx_summary.csv")}


@pytest.fixture(scope="module")
def fresh():
    """The slice on fresh seeds, both plants, through the grid's own
    chunks (real MuJoCo): ``{(cell, plant): [IAE_D per fresh seed]}``."""
    out = {}
    for config, scenario, controller, noise in SLICE:
        real_robot = config == BIG
        specs = [run_spec(P3dxTask("comparison", controller, scenario, noise,
                                   seed, real_robot, plant))
                 for plant in ("p3dx", "unicycle") for seed in FRESH]
        for chunk in chunk_specs(specs, [False] * len(specs)):
            for spec, o in zip(chunk.specs, run_chunk(chunk)):
                out.setdefault(((config, scenario, controller, noise),
                                spec.plant), []).append(o.metrics["IAE_D"])
    return out


def test_fresh_seeds_reproduce_the_committed_physics_summary(committed,
                                                             fresh):
    """The committed mean IAE_D of each physics cell of the slice is
    reproduced by seeds it never saw, within both samples' spread."""
    alpha = ALPHA / len(SLICE)
    for cell in SLICE:
        config, scenario, controller, noise = cell
        row = committed[config, "p3dx", scenario, controller, noise, "IAE_D"]
        assert int(row["n"]) == DEFAULT_SEEDS
        sample = fresh[cell, "p3dx"]
        assert len(sample) == len(FRESH)
        assert welch_agrees(sample, float(row["mean"]), float(row["sd"]),
                            int(row["n"]), alpha), (
            f"{cell}: fresh mean {np.mean(sample):.4g} (sd "
            f"{np.std(sample, ddof=1):.3g}, n {len(sample)}) against the "
            f"committed {row['mean']} (sd {row['sd']}, n {row['n']}, CI "
            f"[{row['ci_low']}, {row['ci_high']}])")


def test_the_criterion_rejects_another_distribution(committed, fresh):
    """Power: the kinematic plant's fresh runs of the h = 0.05 s cells are
    not the physics plant's distribution, and the criterion says so (in
    at least two of the three cells)."""
    alpha = ALPHA / len(SLICE)
    rejected = 0
    for cell in SLICE[:3]:
        config, scenario, controller, noise = cell
        row = committed[config, "p3dx", scenario, controller, noise, "IAE_D"]
        rejected += not welch_agrees(fresh[cell, "unicycle"],
                                     float(row["mean"]), float(row["sd"]),
                                     int(row["n"]), alpha)
    assert rejected >= 2


def test_committed_intervals_recomputed_with_scipy(committed):
    """Every committed cell (per reference and summed over them) from the
    committed per-run table, by pandas and scipy.stats.t.interval."""
    import pandas as pd

    runs = pd.read_csv(FIGURES / "p3dx_runs.csv")
    keys = ["configuration", "plant", "scenario", "controller", "noise",
            "metric"]
    iae = runs[runs.metric == "IAE_D"]
    sums = (iae.groupby(["configuration", "plant", "controller", "noise",
                         "seed"], sort=False)
            .agg(value=("value", "sum"), k=("scenario", "nunique"))
            .reset_index())
    assert (sums.k == 5).all()
    sums["scenario"], sums["metric"] = "sum", "IAE_D"
    both = pd.concat([runs, sums[runs.columns]], ignore_index=True)
    seen = 0
    for key, g in both.groupby(keys, sort=False):
        row = committed[tuple(key)]
        v = g.value.to_numpy(dtype=float)
        n = v.size
        assert int(row["n"]) == n == DEFAULT_SEEDS
        assert sorted(g.seed) == list(range(DEFAULT_SEEDS))
        mean, sd = v.mean(), v.std(ddof=1)
        if sd > 0:
            lo, hi = stats.t.interval(0.95, n - 1, loc=mean,
                                      scale=sd / math.sqrt(n))
        else:
            lo = hi = mean
        # written at the controller's declared digits (NMPC 4, else 6)
        rel = 0.51 * 10.0 ** (1 - table_digits(key[3]))
        for name, want in (("mean", mean), ("sd", sd), ("ci_low", lo),
                           ("ci_high", hi)):
            assert float(row[name]) == pytest.approx(
                want, rel=rel, abs=1e-9 * max(1.0, abs(mean))), (key, name)
        seen += 1
    assert seen == len(committed)


def test_committed_start_poses_lie_in_the_box():
    rows = _read("p3dx_start_poses.csv")
    assert [int(r["seed"]) for r in rows] == list(range(DEFAULT_SEEDS))
    box = np.asarray(POSE_BOX)
    offsets = np.array([[float(r[k]) for k in ("dx", "dy", "dtheta")]
                        for r in rows])
    assert np.all(offsets[0] == 0)                # seed 0: the paper's pose
    assert np.all(np.abs(offsets) <= box)
    np.testing.assert_allclose(offsets, [pose_offset(k) for k in
                                         range(DEFAULT_SEEDS)], rtol=1e-5)
    assert len({tuple(o) for o in offsets}) == DEFAULT_SEEDS
    # 2,000 fresh draws fill the box (uniform: each half within 10 %)
    draws = np.array([pose_offset(k) for k in range(1, 2001)]) / box
    assert np.all(np.abs(draws) <= 1)
    assert np.all(draws.max(axis=0) > 0.99) and np.all(
        draws.min(axis=0) < -0.99)
    assert np.all(np.abs((draws > 0).mean(axis=0) - 0.5) < 0.05)
    with pytest.raises(ValueError, match="seed"):
        pose_offset(-1)


def test_a_run_starts_at_its_seeds_pose():
    """The unicycle's first sample is the start pose: the paper's plus the
    seed's offset."""
    specs = [run_spec(P3dxTask("comparison", "fl1", "line", "none", k, True,
                               "unicycle", keep=True)) for k in (0, 3)]
    chunk, = chunk_specs(specs, [True, True])
    sc = zfl.scenario("line", real_robot=True)
    for spec, o in zip(specs, run_chunk(chunk)):
        want = start_pose(sc.initial_pose, spec.seed)
        x, y, th = (o.result.signal(s)[0] for s in ("x", "y", "theta"))
        np.testing.assert_allclose((x, y, th), want, rtol=0, atol=1e-12)
    assert want != sc.initial_pose


def test_summary_and_verdicts_on_a_hand_made_table():
    """summary_rows against scipy, seed_sums by hand, and the rule: 8
    paired seeds where Z-FL is 20 % lower everywhere is established (p =
    2/256, one rival), a 3 % difference is not."""
    rng = np.random.default_rng(0)
    base = rng.uniform(1.0, 2.0, 8)
    rows = []
    for c, factor in (("zfl", 0.8), ("fl1", 1.0), ("fl2", 0.8 * 1.03)):
        for s in ("line", "circle"):
            for k, b in enumerate(base):
                rows.append({"configuration": "c", "plant": "p3dx",
                             "scenario": s, "controller": c, "noise": "none",
                             "seed": k, "metric": "IAE_D",
                             "value": b * factor})
    cell = summary_rows(rows)[0]
    lo, hi = stats.t.interval(0.95, 7, loc=np.mean(0.8 * base),
                              scale=stats.sem(0.8 * base))
    assert cell["n"] == 8
    assert cell["ci_low"] == pytest.approx(lo) and cell["ci_high"] == \
        pytest.approx(hi)
    sums = seed_sums(rows, ("line", "circle"))
    assert {r["controller"] for r in sums} == {"zfl", "fl1", "fl2"}
    assert [r["value"] for r in sums if r["controller"] == "fl1"] == \
        pytest.approx(2 * base)
    got = zfl_verdicts(rows + sums, ["zfl", "fl1"])
    assert got["sum", "none", "IAE_D", "fl1"][0] == -1
    got = zfl_verdicts(rows + sums, ["zfl", "fl2"])
    assert got["sum", "none", "IAE_D", "fl2"][0] == 0     # 3 %: no
