"""Interval type-2 ("fl2") benchmark: our map against PyIT2FLS IT2TSK with KM.

    python benchmarks/bench_type2.py [--quick] [--json]

Measures, in one process and one run:

* single evaluation -- ``fmap.evaluate(D, phi_e)`` of ``fl2`` (KM, EKM and
  the exhaustive reducer), against PyIT2FLS ``IT2TSK`` (product t-norm,
  ``KM_algorithm``, the pure-Python one) on the same 153-rule base and FOU,
  built here from the TOML with the standard library (``_table1.py``), one
  point per call;
* batch throughput -- ``fmap(X)`` on N = 1e5 random observations.  PyIT2FLS
  has no batch path (an array input silently mixes the points), so its batch
  figure is its per-point time on a sample of points times N, i.e. the cost
  of the point loop; it is labelled so.

Records use the schema of ``benchmarks/run.py`` (``name, group, median_us,
min_us, ..., baseline, ratio, target, met``) so that ``run.py`` can append
``measure()["results"]`` to its own.  Ratios are baseline median / our
median.  Targets: >= 20x faster single evaluation, >= 100x batch.  The
outputs of both sides are compared on the timed points (``checks``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _table1  # noqa: E402
from _common import finish, result, script_main, time_per_call, unavailable  # noqa: E402

SCHEMA = "zfl-bench-type2/1"
RHO, H_LOW = 0.25, 0.5
TARGET_SINGLE = {"min_ratio": 20.0}
TARGET_BATCH = {"min_ratio": 100.0}


# ------------------------------------------------------------------ records
def _record(name, group, med, mn, times, *, items=1, unit="calls", baseline=None,
            target=None, info=None):
    return result(name, group, median=med, minimum=mn, times=times,
                  per_call_items=items, unit=unit, baseline=baseline,
                  target=target, info=info)


# ---------------------------------------------------------------- anchors
def random_observations(n, seed):
    """(n, 2) observations (D [m], phi_e [rad]), as in benchmarks/run.py."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0.0, 2.6, n), rng.uniform(-np.pi, np.pi, n)])


def build_it2tsk(table, rho=RHO, h_low=H_LOW):
    """PyIT2FLS IT2TSK: upper = the TOML triangle, lower = feet moved in by rho, height h_L."""
    from pyit2fls import pyit2fls as it2

    def lower(t):
        a1, a2, a3 = t
        return [a1 + rho * (a2 - a1), a2, a3 - rho * (a3 - a2), h_low]

    def sets(terms):
        lo, hi = _table1.universe(terms)
        dom = np.linspace(lo, hi, 11)
        return {k: it2.IT2FS(dom, it2.tri_mf, [*t, 1.0], it2.tri_mf, lower(t))
                for k, t in terms.items()}

    sd, sp = sets(table["D"]), sets(table["phi"])
    fls = it2.IT2TSK(it2.product_t_norm, it2.max_s_norm)
    for name in ("D", "phi"):
        fls.add_input_variable(name)
    for name in ("v", "omega"):
        fls.add_output_variable(name)
    for d, p, tv, tw in table["rules"]:
        fls.add_rule([("D", sd[d]), ("phi", sp[p])],
                     [("v", {"const": table["v"][tv], "D": 0.0, "phi": 0.0}),
                      ("omega", {"const": table["omega"][tw], "D": 0.0, "phi": 0.0})])
    fls.algorithm = it2.KM_algorithm          # IT2TSK's default is EIASC
    return fls


def _anchor_inputs(table, X):
    d_lo, d_hi = _table1.universe(table["D"])
    p_lo, p_hi = _table1.universe(table["phi"])
    return [{"D": min(max(float(d), d_lo), d_hi),
             "phi": min(max(math.degrees(float(p)), p_lo), p_hi)} for d, p in X]


# ----------------------------------------------------------------- measure
def measure(quick=False):
    """Time fl2 against PyIT2FLS IT2TSK (KM) on the same rules; return a dict.

    Keys: ``schema``, ``quick``, ``results`` (run.py's record schema),
    ``checks`` (max |fl2 - IT2TSK| on the timed points), ``info``.
    """
    repeat = 3 if quick else 7
    min_time = 0.01 if quick else 0.2
    warmup = 0.005 if quick else 0.1
    n_points = 16 if quick else 64                 # points cycled in single-eval loops
    n_anchor = 20 if quick else 150                # PyIT2FLS points per repeat
    n_batch = 10_000 if quick else 100_000

    import zfl_analysis as zfl

    table = _table1.read_table()
    maps = {m: zfl.fuzzy_map("fl2", type_reducer=m, fou_shrink=RHO, lower_height=H_LOW)
            for m in ("km", "ekm", "exhaustive")}
    results, checks, info = [], {}, {"rho": RHO, "h_L": H_LOW, "n_rules": table["n_rules"]}

    # -- PyIT2FLS, one point at a time
    base = "pyit2fls IT2TSK (KM), 1 point"
    base_batch = f"pyit2fls IT2TSK (KM), N={n_batch:.0e} (point loop)"
    Xa = random_observations(n_anchor, seed=3)
    try:
        import pyit2fls  # noqa: F401
        from importlib import metadata

        info["pyit2fls_version"] = metadata.version("pyit2fls")
        fls = build_it2tsk(table)
        dicts = _anchor_inputs(table, Xa)
        ev = fls.evaluate

        def loop_b():
            for dd in dicts:
                ev(dd)

        med, mn, ts = time_per_call(loop_b, repeat=max(3, repeat - 2), min_time=0.0, warmup=0.0,
                            divisor=len(dicts))
        results.append(_record(base, "single", med, mn, ts,
                               info={"points_per_repeat": len(dicts)}))
        results.append(_record(base_batch, "batch", med * n_batch, mn * n_batch,
                               [t * n_batch for t in ts], items=n_batch, unit="obs",
                               info={"scaled_from_points": len(dicts)}))
        ref = np.array([[o["v"], o["omega"]] for o in map(ev, dicts)])
        ours = np.asarray(maps["km"](Xa))
        ours_s = np.array([maps["km"].evaluate(d, p) for d, p in Xa])
        checks["fl2_vs_pyit2fls_it2tsk_max_abs_diff"] = float(max(
            np.abs(ours - ref).max(), np.abs(ours_s - ref).max()))
    except Exception as exc:  # noqa: BLE001 -- report, never crash
        reason = f"{type(exc).__name__}: {exc}"
        results.append(unavailable(base, "single", reason))
        results.append(unavailable(base_batch, "batch", reason, unit="obs"))

    # -- fl2, single evaluation
    pts = [(float(d), float(p)) for d, p in random_observations(n_points, seed=1)]
    for m, fmap in maps.items():
        ev = fmap.evaluate

        def loop(ev=ev):
            for d, p in pts:
                ev(d, p)

        med, mn, ts = time_per_call(loop, repeat=repeat, min_time=min_time, warmup=warmup,
                            divisor=len(pts))
        results.append(_record(f"fl2[{m}].evaluate(D, phi_e)", "single", med, mn, ts,
                               baseline=base, target=TARGET_SINGLE if m == "km" else None))
    fmap = maps["km"]
    Xs = [np.array([[d, p]]) for d, p in pts]

    def loop1():
        for x in Xs:
            fmap(x)

    med, mn, ts = time_per_call(loop1, repeat=repeat, min_time=min_time, warmup=warmup,
                        divisor=len(Xs))
    results.append(_record("fl2[km](X), N=1", "single", med, mn, ts, baseline=base))

    # -- fl2, batch
    X = random_observations(n_batch, seed=2)
    for m, fmap in maps.items():
        med, mn, ts = time_per_call(lambda fmap=fmap: fmap(X), repeat=repeat, min_time=0.0,
                            warmup=0.0)
        results.append(_record(f"fl2[{m}](X), N={n_batch:.0e}", "batch", med, mn, ts,
                               items=n_batch, unit="obs", baseline=base_batch,
                               target=TARGET_BATCH if m == "km" else None))
    Y = {m: np.asarray(f(X)) for m, f in maps.items()}
    checks["fl2_km_vs_ekm_vs_exhaustive_max_abs_diff"] = float(max(
        np.abs(Y["km"] - Y["ekm"]).max(), np.abs(Y["km"] - Y["exhaustive"]).max()))
    return {"schema": SCHEMA, "quick": quick, "results": finish(results), "checks": checks,
            "info": info}


def format_table(report):
    rows = [("name", "median us", "min us", "throughput", "vs baseline", "target", "met?")]
    for r in report["results"]:
        if not r["available"]:
            rows.append((r["name"], "n/a", "", "", "", "", r.get("reason", "")))
            continue
        rows.append((r["name"], f"{r['median_us']:,.1f}", f"{r['min_us']:,.1f}",
                     f"{r['throughput_per_s']:.3g} {r['throughput_unit']}",
                     "-" if r["ratio"] is None else f"{r['ratio']:.3g}x",
                     r["target_text"] or "",
                     {True: "yes", False: "NO", None: ""}[r["met"]]))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) if j == 0 else c.rjust(w)
                       for j, (c, w) in enumerate(zip(row, widths))) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    notes = [f"  check {k}: {v:.3g}" for k, v in report["checks"].items()]
    return "\n".join([f"fl2 (interval type-2) bench ({'quick' if report['quick'] else 'full'});"
                      " ratio = baseline median / our median", ""] + lines + [""] + notes)


def main(argv=None):
    return script_main(argv, __doc__, measure, format_table)


if __name__ == "__main__":
    sys.exit(main())
