"""``zfl-analysis run``: simulate one run and print its metrics."""
from ..experiment import run as run_experiment
from ..figures import tracking_figure
from ..fuzzy import FisError, RuleBaseError
from ..noise import NOISE_LEVELS
from ..scenarios import available_scenarios
from ..systems.adapters import fis_controller
from ..systems.controllers import available_controllers
from .common import (UserError, add_map_options, check_controller,
                     check_scenario, controller_options,
                     diverging_as_user_error, field_units, format_metrics,
                     given_options, metric_units, print_json, run_error,
                     save_figure)

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """Add ``run`` to the subparsers `sub`."""
    r = sub.add_parser("run", help="simulate one run and print its metrics")
    r.add_argument("--controller", default="zfl",
                   help="controller name: " + ", ".join(available_controllers())
                   + " (default zfl)")
    r.add_argument("--fis", metavar="FILE.fis",
                   help="run the controller of a MATLAB .fis file instead "
                   "(inputs D [m], phi_e [deg or rad]; outputs v, omega)")
    r.add_argument("--scenario", default="circle",
                   help="scenario: " + ", ".join(available_scenarios())
                   + " (default circle)")
    r.add_argument("--noise", default="none", choices=tuple(NOISE_LEVELS),
                   help="wheel-speed noise level (default none)")
    r.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    add_map_options(r, "Z-FL weight exponent (controller default 4)")
    r.add_argument("--real-robot", action="store_true",
                   help="real-robot settings: h = 1 s, initial heading 0")
    r.add_argument("--method", default="fused", choices=("fused", "interconnect"),
                   help="simulator (default fused)")
    r.add_argument("--plot", metavar="FILE.png",
                   help="write the tracking figure of the run to this file")
    r.add_argument("--json", action="store_true",
                   help="print one JSON object instead of a table")
    r.set_defaults(command=command)


def _fis(args):
    """The controller of ``--fis``, or a UserError naming the file."""
    if any(v is not None for v in (args.omega_max, args.p, args.rule_base)):
        raise UserError("--omega-max, --p and --rule-base are options of the "
                        "built-in controllers, not of --fis")
    try:
        return fis_controller(args.fis)
    except FisError as exc:
        raise UserError(f"bad .fis file: {exc}") from None
    except OSError as exc:
        raise UserError(f"cannot read .fis file {args.fis!r}: "
                        f"{exc.strerror or exc}") from None
    except ValueError as exc:
        raise UserError(str(exc)) from None


def command(args):
    """Run it; returns the exit status."""
    if args.fis is not None:
        controller = _fis(args)
        args.controller = args.fis
    else:
        check_controller(args.controller)
        controller = args.controller
    sc = check_scenario(args.scenario, args.real_robot)
    options = controller_options(args)
    with diverging_as_user_error(
            f"run {args.controller} {sc.name} noise {args.noise} seed "
            f"{args.seed}{given_options(options)}"):
        try:
            res = run_experiment(controller, sc.name, noise=args.noise,
                                 seed=args.seed, real_robot=args.real_robot,
                                 method=args.method, **options)
        except (RuleBaseError, OSError, TypeError, ValueError) as exc:
            # A bad option value or rule file (the library names it); the
            # controller is built inside run(), which knows the scenario.
            raise run_error(exc, args) from None
    return _report(args, sc, options, res)


def _report(args, sc, options, res):
    """Print the metrics of `res` (and write its figure); the exit status."""
    if args.plot:
        save_figure(tracking_figure([res]), args.plot)
    if args.json:
        print_json({
            "controller": args.controller, "scenario": sc.name,
            "noise": args.noise, "seed": args.seed,
            "options": {**options, "real_robot": args.real_robot,
                        "method": args.method},
            "info": res.info, "metrics": res.metrics,
            "units": {**field_units("h", "T", *(
                ["omega_max"] if "omega_max" in res.info else [])),
                **metric_units(res.metrics)}})
    else:
        robot = ", real-robot settings" if sc.real_robot else ""
        print(format_metrics(res.metrics, header=(
            f"{args.controller} on {sc.name}, noise {args.noise}, seed "
            f"{args.seed} (h = {sc.h:g} s, T = {sc.T:g} s{robot}, "
            f"{args.method})")))
        if args.plot:
            print(f"figure: {args.plot}")
    return 0
