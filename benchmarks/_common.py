"""Timing and record helpers shared by the benchmark modules.

Every benchmark reports records of one schema (``result``); ratios against a
named baseline measured in the same run and target verdicts are filled in
by ``finish``.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import time
import timeit


def time_per_call(fn, *, repeat, min_time, warmup, divisor=1, warm=True):
    """Per-call seconds of ``fn`` over ``repeat`` repeats: (median, min, list).

    Warm-up for ``warmup`` seconds first (unless ``warm`` is false: the
    caller already ran it), then the inner-loop count is raised until one
    repeat lasts ``min_time`` (one call per repeat when ``min_time`` is 0);
    ``divisor`` divides out a loop inside ``fn``.  Like timeit, the garbage
    collector is off while timing.
    """
    if warm:
        t_end = time.perf_counter() + warmup
        fn()
        while time.perf_counter() < t_end:
            fn()
    timer = timeit.Timer(fn)
    number = 1
    while min_time > 0:
        t = timer.timeit(number)
        if t >= min_time or number >= 1 << 20:
            break
        number *= 2 if t <= 0 else max(2, min(10, int(math.ceil(min_time / t))))
    times = [t / number / divisor for t in timer.repeat(repeat=repeat, number=number)]
    return statistics.median(times), min(times), times


def result(name, group, *, median=None, minimum=None, times=None, per_call_items=1,
           unit="calls", baseline=None, target=None, available=True, reason=None, info=None):
    r = {
        "name": name,
        "group": group,
        "available": available,
        "median_us": None if median is None else median * 1e6,
        "min_us": None if minimum is None else minimum * 1e6,
        "times_us": None if times is None else [t * 1e6 for t in times],
        "throughput_per_s": None if not median else per_call_items / median,
        "throughput_unit": f"{unit}/s",
        "baseline": baseline,
        "ratio": None,           # baseline median / our median
        "target": target,        # dict: max_us, min_ratio, min_throughput (any subset)
        "target_text": None,
        "met": None,
    }
    if reason:
        r["reason"] = reason
    if info:
        r["info"] = info
    return r


def unavailable(name, group, reason, **kw):
    return result(name, group, available=False, reason=reason, **kw)


def _target_text(t):
    if not t:
        return ""
    parts = []
    if "max_us" in t:
        parts.append(f"<= {t['max_us']:g} us")
    if "min_throughput" in t:
        parts.append(f">= {t['min_throughput']:.0e}/s")
    if "min_ratio" in t:
        parts.append(f">= {t['min_ratio']:g}x")
    return ", ".join(parts)


def finish(results):
    """Fill ratios against the named baselines and judge the targets."""
    by_name = {r["name"]: r for r in results}
    for r in results:
        b = by_name.get(r["baseline"]) if r["baseline"] else None
        if r["available"] and b is not None and b["available"] and b["median_us"]:
            r["ratio"] = b["median_us"] / r["median_us"]
            if r.get("paired") and len(b["times_us"]) == len(r["times_us"]):
                # repeats taken in turn with the baseline's: the median of
                # the per-pair ratios cancels the machine's drift
                r["ratio"] = statistics.median(
                    bt / t for bt, t in zip(b["times_us"], r["times_us"]))
        t = r["target"]
        r["target_text"] = _target_text(t)
        if not t or not r["available"]:
            continue
        checks = []
        if "max_us" in t:
            checks.append(r["median_us"] <= t["max_us"])
        if "min_throughput" in t:
            checks.append(r["throughput_per_s"] >= t["min_throughput"])
        if "min_ratio" in t:
            checks.append(None if r["ratio"] is None else r["ratio"] >= t["min_ratio"])
        if False in checks:
            r["met"] = False
        elif None in checks:
            r["met"] = None          # a baseline it needs is unavailable
        else:
            r["met"] = True
    return results


def script_main(argv, doc, measure, format_table, **measure_kwargs):
    """``main()`` of a benchmark script: ``--quick``, ``--json``, the table.

    Parameters
    ----------
    argv : list of str or None
    doc : str
        The script's module docstring (its first line is the description).
    measure : callable
        ``measure(quick=..., **measure_kwargs) -> report``.
    format_table : callable
        ``format_table(report) -> str``.
    """
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="small sizes, few repeats")
    ap.add_argument("--json", action="store_true",
                    help="print JSON instead of the table")
    args = ap.parse_args(argv)
    report = measure(quick=args.quick, **measure_kwargs)
    print(json.dumps(report, indent=2) if args.json else format_table(report))
    return 0


def run_as_script(measure):
    """``python benchmarks/bench_X.py [--quick] [--json]``: run `measure`,
    finish its records, print them as JSON or one line each."""
    import json
    import sys
    rep = measure(quick="--quick" in sys.argv)
    finish(rep["results"])
    if "--json" in sys.argv:
        print(json.dumps(rep, indent=2, default=str))
    else:
        for r in rep["results"]:
            ratio = f", ratio {r['ratio']:.1f}x" if r.get("ratio") else ""
            print(f"{r['name']}: {r['median_us'] / 1e6:.2f} s wall{ratio}; "
                  f"{r['info']}")
