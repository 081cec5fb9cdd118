"""The ``surface`` and ``describe`` subcommands of ``zfl-analysis``.

::

    zfl-analysis surface --controller zfl [--vs fl1] [--output omega] [--out surface.png]
    zfl-analysis describe --controller zfl --h 1.0 [--D 0.1,0.6] [--delay 0] [--out df.png]

Registered by :func:`zfl_analysis.cli.build_parser`; user errors raise
:class:`~zfl_analysis.cli.common.UserError` (one line on stderr, exit
status 2).
"""
import argparse
import math

import numpy as np

from ..analysis.describing import analyse_heading_loop
from ..analysis.plots import describing_function_figure, surface_figure
from ..analysis.surfaces import control_surface, default_grid, surface_features
from ..fuzzy import RuleBaseError
from ..maps import FUZZY_MAPS, fuzzy_map
from ..systems.controllers import available_controllers
from .common import (UserError, add_map_options, controller_options,
                     diverging_as_user_error, field_units, given_options,
                     print_json, run_error, save_figure)

__all__ = ["add_parsers", "cmd_surface", "cmd_describe"]


def _float_list(text):
    try:
        values = [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite numbers, got {text!r}")
    return values


def _map_options_args(p):
    add_map_options(p, "Z-FL weight exponent (default 4)")


def add_parsers(sub):
    """Add ``surface`` and ``describe`` to the subparsers `sub`."""
    maps = ", ".join(FUZZY_MAPS)
    s = sub.add_parser("surface", help="control surface of a fuzzy "
                       "controller: features report and figure")
    s.add_argument("--controller", default="zfl",
                   help=f"fuzzy map: {maps} (default zfl)")
    s.add_argument("--vs", metavar="NAME",
                   help="second fuzzy map: adds its surface and the difference")
    s.add_argument("--output", default="omega", choices=("omega", "v"),
                   help="map output (default omega)")
    s.add_argument("--phi-max", type=float, default=30.0, metavar="DEG",
                   help="heading-error range of the figure, +-DEG "
                   "(default 30; 180 = the whole universe)")
    s.add_argument("--out", metavar="FILE.png",
                   help="write the figure (3-D view, heat map with contours"
                   "; with --vs also the difference)")
    s.add_argument("--h", type=float, default=0.05, metavar="SECONDS",
                   help="sample time for the period-2 slope test (default 0.05)")
    s.add_argument("--json", action="store_true",
                   help="print the features as one JSON object")
    _map_options_args(s)
    s.set_defaults(command=cmd_surface)

    d = sub.add_parser("describe", help="describing-function limit cycles "
                       "of the heading loop, checked against its simulation")
    d.add_argument("--controller", default="zfl",
                   help=f"fuzzy map: {maps} (default zfl)")
    d.add_argument("--h", type=float, default=0.05, metavar="SECONDS",
                   help="sample time (default 0.05; the paper's robot: 1)")
    d.add_argument("--D", type=_float_list, default=[0.1, 0.6],
                   metavar="M[,M...]",
                   help="distances of the omega(phi_e) slices, m (default "
                   "0.1,0.6: a D core and a mid-cell)")
    d.add_argument("--delay", type=int, default=0, metavar="SAMPLES",
                   help="computation delay (default 0, as zfl-analysis run "
                   "simulates)")
    d.add_argument("--lag", type=float, default=0.0, metavar="SECONDS",
                   help="first-order actuator time constant (default 0: none)")
    d.add_argument("--phi0", type=float, default=0.0, metavar="DEG",
                   help="operating heading error (default 0: a fixed target)")
    d.add_argument("--method", default="sampled",
                   choices=("sampled", "continuous"),
                   help="prediction checked: the sampled describing "
                   "function (default) or the classical one")
    d.add_argument("--out", metavar="FILE.png",
                   help="write the Nyquist / describing-function figure")
    d.add_argument("--json", action="store_true",
                   help="print the results as one JSON object")
    _map_options_args(d)
    d.set_defaults(command=cmd_describe)


def _check_map(name, option="--controller"):
    if name in FUZZY_MAPS:
        return name
    if name in available_controllers():
        raise UserError(f"controller {name!r} has no static fuzzy map of "
                        f"(D, phi_e); {option} takes one of "
                        + ", ".join(repr(m) for m in FUZZY_MAPS))
    raise UserError(f"unknown fuzzy map {name!r} for {option}; choose one of "
                    + ", ".join(repr(m) for m in FUZZY_MAPS))


def _build_map(name, args):
    options = controller_options(args)
    if name != "zfl":
        options.pop("p", None)
    try:
        return fuzzy_map(name, **options)
    except (RuleBaseError, OSError, TypeError, ValueError) as exc:
        raise run_error(exc, args) from None


def cmd_surface(args):
    """``zfl-analysis surface``: features report and figure."""
    _check_map(args.controller)
    if args.vs is not None:
        _check_map(args.vs, "--vs")
    if not (math.isfinite(args.h) and args.h > 0):
        raise UserError(f"--h must be a positive number of seconds, got "
                        f"{args.h!r}")
    if not (math.isfinite(args.phi_max) and 0 < args.phi_max <= 180):
        raise UserError(f"--phi-max must be in (0, 180] degrees, got "
                        f"{args.phi_max!r}")
    fmap = _build_map(args.controller, args)
    other = _build_map(args.vs, args) if args.vs else None
    names = args.controller + (f" and {args.vs}" if args.vs else "")
    with diverging_as_user_error(f"the surface of {names}" + given_options(
            controller_options(args))):
        feats = [surface_features(fmap)] + ([surface_features(other)]
                                            if other else [])
        D, _ = default_grid(fmap)
        lim = math.radians(args.phi_max)
        phi = np.unique(np.concatenate([np.linspace(-lim, lim, 241), [0.0]]))
        s = control_surface(fmap, D, phi, args.output)
        vs = control_surface(other, D, phi, args.output) if other else None
    if args.out:
        save_figure(surface_figure(s, vs=vs), args.out)
    if args.json:
        print_json({
            "controller": args.controller, "vs": args.vs,
            "output": args.output, "figure": args.out,
            "features": [f.as_dict() for f in feats],
            "units": {**field_units("D", "local_gain", "max_slope",
                                    "max_slope_at", "dead_band")}})
        return 0
    for f in feats:
        print(f.summary(h=args.h))
        print()
    print(f"{args.output} surface of {s.name}: [{s.values.min():.4g}, "
          f"{s.values.max():.4g}] {s.unit} on D in [{D[0]:g}, {D[-1]:g}] m, "
          f"phi_e in +-{args.phi_max:g} deg")
    if vs is not None:
        diff = s.values - vs.values
        print(f"difference {s.name} - {vs.name}: [{diff.min():.4g}, "
              f"{diff.max():.4g}] {s.unit}, mean |diff| "
              f"{np.abs(diff).mean():.4g} {s.unit}")
    if args.out:
        print(f"figure: {args.out}")
    return 0


def _cycle_dict(c):
    if c is None:
        return None
    out = {k: getattr(c, k) for k in ("amplitude", "frequency", "period")
           if getattr(c, k, None) is not None}
    for k in ("stability", "source", "peak", "multiplier", "measure",
              "pattern", "kind", "samples", "mean", "sampled_amplitude"):
        if getattr(c, k, None) is not None:
            out[k] = getattr(c, k)
    orbit = getattr(c, "orbit", None)
    if orbit is not None:
        out["exact_orbit"] = {"samples": orbit.samples.tolist(),
                              "amplitude": orbit.amplitude,
                              "peak": orbit.peak,
                              "spectral_radius": orbit.spectral_radius,
                              "stability": orbit.stability}
    return out


def cmd_describe(args):
    """``zfl-analysis describe``: predicted and simulated limit cycles."""
    _check_map(args.controller)
    if not (math.isfinite(args.h) and args.h > 0):
        raise UserError(f"--h must be a positive number of seconds, got "
                        f"{args.h!r}")
    if args.delay < 0:
        raise UserError(f"--delay must be >= 0 samples, got {args.delay}")
    if not (math.isfinite(args.lag) and args.lag >= 0):
        raise UserError(f"--lag must be >= 0 seconds, got {args.lag!r}")
    if any(d < 0 for d in args.D):
        raise UserError(f"--D must be distances >= 0 m, got {args.D}")
    fmap = _build_map(args.controller, args)
    with diverging_as_user_error(
            f"the describing-function analysis of {args.controller}"
            + given_options(controller_options(args))):
        analyses = [analyse_heading_loop(fmap, h=args.h, D=d,
                                         delay=args.delay, lag=args.lag,
                                         phi0=math.radians(args.phi0),
                                         method=args.method)
                    for d in args.D]
    if args.out:
        save_figure(describing_function_figure(analyses), args.out)
    if args.json:
        print_json({
            "controller": args.controller, "h": args.h, "delay": args.delay,
            "lag": args.lag, "phi0_deg": args.phi0, "figure": args.out,
            "method": args.method,
            "cases": [{
                "D": a.nonlinearity.D,
                "predicted": [_cycle_dict(c) for c in a.prediction.cycles],
                "grows": a.prediction.grows,
                "classical": (None if a.classical is None else
                              [_cycle_dict(c) for c in a.classical.cycles]),
                "exact_period_2": (None if a.exact is None else
                                   [_cycle_dict(c) for c in a.exact]),
                "simulated": [_cycle_dict(c) for c in a.attractors],
                "agrees": a.agrees,
                "comparison": [{k: (_cycle_dict(v) if k in ("predicted",
                                                             "simulated")
                                    else v) for k, v in r.items()}
                               for r in a.comparison()]}
                for a in analyses],
            "units": field_units("h", "delay", "lag", "phi0_deg", "D",
                                 "amplitude", "frequency", "period", "peak",
                                 "mean", "sampled_amplitude", "samples",
                                 "exact_orbit.samples", "multiplier",
                                 "spectral_radius")})
        return 0
    for a in analyses:
        print(a.summary())
        print()
    if args.out:
        print(f"figure: {args.out}")
    return 0
