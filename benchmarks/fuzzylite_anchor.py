"""pyfuzzylite anchor: the 153-rule type-1 TSK engine, vectorised, timed.

Runs inside ``benchmarks/.venv-fuzzylite`` (pyfuzzylite pins numpy<2, so it is
never installed into the project's environment); ``run.py`` creates that venv
on demand and calls this script.  It imports neither zfl_analysis nor anything
outside the standard library, numpy and fuzzylite (plus ``_table1.py`` next to
it), builds the engine from the TOML, and prints one JSON object:

    {"fuzzylite_version", "numpy_version", "python", "n_rules", "build_s",
     "batch": {"n", "number", "times_s": [...]},   # seconds per batch call
     "single": {"number", "times_s": [...]}}       # seconds per point

The batch is read from ``--batch`` (.npy, columns D [m], phi_e [rad]); the
outputs of the last timed batch call are written to ``--out`` (.npy, columns
v, omega) so the caller can compare them with its own map.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _table1  # noqa: E402


def build_engine(table):
    import fuzzylite as fl

    d_lo, d_hi = _table1.universe(table["D"])
    p_lo, p_hi = _table1.universe(table["phi"])
    w = list(table["omega"].values())
    engine = fl.Engine(
        name="paper_table1",
        input_variables=[
            fl.InputVariable(name="D", minimum=d_lo, maximum=d_hi, lock_range=True,
                             terms=[fl.Triangle(k, *t) for k, t in table["D"].items()]),
            fl.InputVariable(name="phi", minimum=p_lo, maximum=p_hi, lock_range=True,
                             terms=[fl.Triangle(k, *t) for k, t in table["phi"].items()]),
        ],
        output_variables=[
            fl.OutputVariable(name="v", minimum=0.0, maximum=0.5, lock_range=False,
                              lock_previous=False, default_value=fl.nan, aggregation=None,
                              defuzzifier=fl.WeightedAverage(type="TakagiSugeno"),
                              terms=[fl.Constant(k, c) for k, c in table["v"].items()]),
            fl.OutputVariable(name="omega", minimum=min(w), maximum=max(w), lock_range=False,
                              lock_previous=False, default_value=fl.nan, aggregation=None,
                              defuzzifier=fl.WeightedAverage(type="TakagiSugeno"),
                              terms=[fl.Constant(k, c) for k, c in table["omega"].items()]),
        ],
        rule_blocks=[
            fl.RuleBlock(
                name="table1", conjunction=fl.AlgebraicProduct(), disjunction=None,
                implication=None, activation=fl.General(),
                rules=[fl.Rule.create(f"if D is {d} and phi is {p} then v is {tv} and omega is {tw}")
                       for d, p, tv, tw in table["rules"]],
            )
        ],
    )
    return engine


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--toml", default=str(_table1.DEFAULT_TOML))
    ap.add_argument("--omega-max", type=float, default=_table1.OMEGA_MAX["rad_s"])
    ap.add_argument("--batch", required=True, help=".npy of (N, 2): D [m], phi_e [rad]")
    ap.add_argument("--out", help=".npy to write the (N, 2) outputs to")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--single-points", type=int, default=50)
    ap.add_argument("--serve", action="store_true",
                    help="after the warm-up, time one batch per 'batch' line read "
                         "from stdin (answering {\"t\": seconds}), until 'done'; "
                         "lets the caller interleave its own timings with ours")
    args = ap.parse_args(argv)

    import fuzzylite as fl

    table = _table1.read_table(args.toml, omega_max=args.omega_max)
    t0 = time.perf_counter()
    engine = build_engine(table)
    build_s = time.perf_counter() - t0
    X = np.load(args.batch)
    deg = 180.0 / np.pi

    def batch():
        engine.input_values = np.column_stack([X[:, 0], X[:, 1] * deg])
        engine.process()
        return engine.output_values

    Y = batch()                                   # warm-up
    if args.serve:
        times = []
        print(json.dumps({"ready": True}), flush=True)
        for line in sys.stdin:
            if line.strip() != "batch":
                break
            t = timeit.Timer(batch).timeit(number=1)
            times.append(t)
            print(json.dumps({"t": t}), flush=True)
    else:
        times = timeit.Timer(batch).repeat(repeat=args.repeat, number=1)
    Y = batch()
    if args.out:
        np.save(args.out, np.asarray(Y, dtype=float))

    pts = [(float(d), float(p) * deg) for d, p in X[: args.single_points]]
    iv_d, iv_p = engine.input_variables
    ov_v, ov_w = engine.output_variables

    def single():
        for d, p in pts:
            iv_d.value = d
            iv_p.value = p
            engine.process()
            np.asarray(ov_v.value).item(), np.asarray(ov_w.value).item()

    single()
    s_times = [t / len(pts) for t in timeit.Timer(single).repeat(repeat=max(3, args.repeat), number=1)]

    print(json.dumps({
        "fuzzylite_version": fl.__version__,
        "numpy_version": np.__version__,
        "python": platform.python_version(),
        "n_rules": table["n_rules"],
        "build_s": build_s,
        "batch": {"n": int(X.shape[0]), "number": 1, "times_s": times},
        "single": {"number": len(pts), "times_s": s_times},
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
