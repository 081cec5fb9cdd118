"""The catalogue of bad inputs: every one a clear error, none silently taken.

Each attack is a call that once was accepted and silently wrong, or failed
with an error that did not say what was wrong (issue "Hardening: every bad
input a clear error"), or that could have. The truth asserted is the
contract of docs/method.md (§2 the maps' input domain, §3 and §5 the
ranges of omega_max and p, §6 the DH block and the loop's range, §10 what
``zfl.run`` refuses before the first step, §14 the NMPC's caps), not what
the code happens to do: an error of the stated type whose message names
the argument, option or signal (and the time, inside a loop). A few
"attacks" are valid inputs that used to come out wrong (a heading of
2 pi + 0.1, a distance of 1e200 m): they must come out right.

``ATTACKS`` is data, so the catalogue can also be run against another
version of the package to count its outcomes (clear error, silent
acceptance, unhelpful crash, hang). No wall time is asserted.
"""
import math
import warnings
from dataclasses import dataclass, replace
from decimal import Decimal

import numpy as np
import pytest

import zfl_analysis as zfl


@dataclass(frozen=True)
class Attack:
    """``call()`` must raise `error` matching `match`, or warn `warns`
    matching `match`, or (neither given) return a value `check` accepts."""
    name: str
    call: object
    error: type = None
    match: str = ""
    warns: type = None
    check: object = None


_MAPS = {}


def fmap(name="zfl"):
    if name not in _MAPS:
        _MAPS[name] = zfl.fuzzy_map(name)
    return _MAPS[name]


def ev(*x, name="zfl"):
    return lambda: fmap(name).evaluate(*x)


def batch(X, name="zfl"):
    return lambda: fmap(name)(X)


@dataclass(frozen=True)
class _Path:
    """A straight reference like the paper's line, with one defect."""
    defect: str = ""

    def position(self, t):
        x, y = 3.15 + 0.3 * t, 3.15 + 0.3 * t
        if self.defect == "nan position":
            x = np.where(np.isclose(t, 0.35), np.nan, x)
        if self.defect == "far":
            x = x + 1e8
        if self.defect == "fast":
            x, y = 3.15 + 1e4 * t, y
        return x, y

    def velocity(self, t):
        vx, vy = np.full_like(t, 0.3), np.full_like(t, 0.3)
        if self.defect == "nan velocity":
            vx = np.where(np.isclose(t, 0.35), np.nan, vx)
        if self.defect == "fast":
            vx = np.full_like(t, 1e4)
        return vx, vy

    def acceleration(self, t):
        ax = np.zeros_like(t)
        if self.defect == "inf acceleration":
            ax = np.where(np.isclose(t, 0.5), np.inf, ax)
        return ax, np.zeros_like(t)


def bad_scenario(defect, pose=(5.25, 4.0, -math.pi)):
    return zfl.Scenario(f"bad_{defect.replace(' ', '_')}", 1.0, 0.05, pose,
                        _Path(defect))


def line_from(pose, T=1.0):
    return replace(zfl.scenario("line", T=T), initial_pose=pose)


def run(*args, **kwargs):
    return lambda: zfl.run(*args, **kwargs)


def build(controller, **options):
    return lambda: zfl.controller(controller, **options)


def controller_output(controller, u, t=0.0, **options):
    def call():
        c = zfl.controller(controller, **options)
        state = getattr(c, "initial_state", np.zeros(c.nstates))
        if controller == "nmpc":
            return c.dynamics(t, state, u)
        return c.output(t, state, u)
    return call


R_ = r"must be a real number"
OBS = [
    # --- FuzzyMap.evaluate: what float() would silently reinterpret
    Attack("evaluate complex D", ev(0.5 + 1j, 0.1), TypeError, rf"observation D {R_}.*complex"),
    Attack("evaluate complex128 phi_e", ev(0.5, np.complex128(0.1 + 0j)), TypeError, rf"observation phi_e {R_}.*complex"),
    Attack("evaluate bool D", ev(True, 0.1), TypeError, rf"observation D {R_}.*bool"),
    Attack("evaluate numpy bool phi_e", ev(0.5, np.bool_(True)), TypeError, rf"observation phi_e {R_}.*bool"),
    Attack("evaluate numeric string", ev("0.5", 0.1), TypeError, rf"observation D {R_}.*string"),
    Attack("evaluate word", ev("a", 0.1), TypeError, rf"observation D {R_}.*string"),
    Attack("evaluate None", ev(None, 0.1), TypeError, rf"observation D {R_}.*None"),
    Attack("evaluate array", ev(np.array([0.5, 0.6]), 0.1), TypeError, r"observation D .*array of shape \(2,\)"),
    Attack("evaluate list", ev([0.5], 0.1), TypeError, rf"observation D {R_}.*list"),
    Attack("evaluate 10**400", ev(10 ** 400, 0.1), ValueError, r"observation D must be finite.*too large"),
    Attack("evaluate -10**400 phi_e", ev(0.5, -10 ** 400), ValueError, r"observation phi_e must be finite.*too large"),
    Attack("evaluate datetime64", ev(np.datetime64("2020-01-01"), 0.1), TypeError, rf"observation D {R_}.*datetime64"),
    Attack("evaluate timedelta64", ev(0.5, np.timedelta64(3, "s")), TypeError, rf"observation phi_e {R_}.*timedelta64"),
    Attack("evaluate masked", ev(np.ma.masked, 0.1), TypeError, r"observation D .*masked"),
    Attack("evaluate masked 0-d", ev(np.ma.masked_array(0.5, mask=True), 0.1), TypeError, r"observation D .*masked"),
    Attack("evaluate Decimal", ev(Decimal("0.5"), 0.1), TypeError, rf"observation D {R_}.*Decimal"),
    Attack("evaluate negative D", ev(-1.0, 0.1), ValueError, r"observation D is a distance and must be >= 0, got -1.0"),
    Attack("evaluate tiny negative D", ev(-1e-300, 0.1), ValueError, r"observation D is a distance and must be >= 0"),
    Attack("evaluate negative D, fl1", ev(-0.5, 0.1, name="fl1"), ValueError, r"observation D is a distance"),
    Attack("evaluate negative D, fl2", ev(-0.5, 0.1, name="fl2"), ValueError, r"observation D is a distance"),
    Attack("evaluate NaN phi_e", ev(0.5, math.nan), ValueError, r"observation phi_e must be finite, got nan"),
    Attack("evaluate inf D", ev(math.inf, 0.1), ValueError, r"observation D must be finite, got inf"),
    Attack("evaluate one value", ev(0.5), ValueError, r"evaluate\(\) takes 2 values \(D, phi_e\), got 1"),
    # --- FuzzyMap(X), the batch path
    Attack("batch complex", batch(np.array([[0.5 + 1j, 0.1]])), TypeError, r"observations \(D, phi_e\) must be numeric, got complex"),
    Attack("batch bool array", batch(np.array([[True, False]])), TypeError, r"observations \(D, phi_e\) must be numeric, got booleans"),
    Attack("batch bool in a list", batch([[True, 0.1]]), TypeError, r"observations \(D, phi_e\) must be numeric, got booleans"),
    Attack("batch numeric strings", batch(np.array([["0.5", "0.1"]])), TypeError, r"observations .* must be numeric, got strings"),
    Attack("batch datetime64", batch(np.array([[1, 2]], dtype="datetime64[D]")), TypeError, r"observations .* datetime64"),
    Attack("batch masked", batch(np.ma.masked_array([[0.5, 0.1]], mask=[[True, False]])), TypeError, r"observations .* masked array"),
    Attack("batch None", batch([[None, 0.1]]), TypeError, r"observations .* must be numeric, got None"),
    Attack("batch 10**400", batch([[10 ** 400, 0.1]]), ValueError, r"observations .* must be finite.*too large"),
    Attack("batch negative D", batch([[0.5, 0.1], [-0.2, 0.3]]), ValueError, r"D is a distance and must be >= 0, got -0.2 at index \(1, 0\)"),
    Attack("batch NaN", batch([[0.5, 0.1], [0.5, math.nan]]), ValueError, r"must be finite, got nan at index \(1, 1\)"),
    Attack("batch shape", batch(np.zeros((4, 3))), ValueError, r"must have shape \(N, 2\), got \(4, 3\)"),
]

def _unscaled_rule_file():
    """Table 1 without ``scale = "omega_max"``: omega consequents in rad/s
    as written (a bound of +-1 rad/s)."""
    import tempfile
    from pathlib import Path
    text = (Path(zfl.__file__).parent / "data" / "paper_table1.toml").read_text()
    assert 'scale = "omega_max"\n' in text
    path = Path(tempfile.mkdtemp()) / "unscaled.toml"
    path.write_text(text.replace('scale = "omega_max"\n', ""))
    return path


BUILD = [
    # --- fuzzy_map options (direct users)
    Attack("map p=200", lambda: zfl.fuzzy_map("zfl", p=200), ValueError, r"weight exponent p must be positive and finite, in \(0, 25\]"),
    Attack("map p=89.6", lambda: zfl.fuzzy_map("zfl", p=89.6), ValueError, r"weight exponent p .* \(0, 25\]"),
    Attack("map p=25.5", lambda: zfl.fuzzy_map("zfl", p=25.5), ValueError, r"weight exponent p .* \(0, 25\]"),
    Attack("map p=True", lambda: zfl.fuzzy_map("zfl", p=True), TypeError, r"weight exponent p must be a real number, got True \(a bool\)"),
    Attack("map p='4'", lambda: zfl.fuzzy_map("zfl", p="4"), ValueError, r"unknown weight exponent preset '4'"),
    Attack("map p=nan", lambda: zfl.fuzzy_map("zfl", p=math.nan), ValueError, r"weight exponent p .* got nan"),
    Attack("map omega_max=1e300", lambda: zfl.fuzzy_map("zfl", omega_max=1e300), ValueError, r"omega_max must be positive and finite, in \(0, 100\] rad/s"),
    Attack("map omega_max=inf", lambda: zfl.fuzzy_map("fl1", omega_max=math.inf), ValueError, r"omega_max .* \(0, 100\] rad/s, got inf"),
    Attack("map omega_max=True", lambda: zfl.fuzzy_map("fl1", omega_max=True), TypeError, r"omega_max must be a real number, got True \(a bool\)"),
    Attack("map omega_max complex", lambda: zfl.fuzzy_map("fl1", omega_max=1 + 0j), TypeError, r"omega_max must be a real number, got \(1\+0j\) \(a complex"),
    Attack("map omega_max preset", lambda: zfl.fuzzy_map("fl1", omega_max="deg_s"), ValueError, r"unknown omega_max preset 'deg_s'"),
    Attack("map fou_shrink=1", lambda: zfl.fuzzy_map("fl2", fou_shrink=1.0), ValueError, r"fou_shrink \(rho\) must satisfy 0 <= rho < 1"),
    Attack("map lower_height=0", lambda: zfl.fuzzy_map("fl2", lower_height=0.0), ValueError, r"lower_height \(h_L\) must satisfy 0 < h_L <= 1"),
    Attack("map fou_shrink string", lambda: zfl.fuzzy_map("fl2", fou_shrink="0.2"), TypeError, r"fou_shrink \(rho\) must be a real number"),
    Attack("map type_reducer", lambda: zfl.fuzzy_map("fl2", type_reducer="kmm"), ValueError, r"unknown type reducer 'kmm'"),
    Attack("map reliability term", lambda: zfl.fuzzy_map("zfl", observation_reliability="X"), ValueError, r"observation reliability 'X'"),
    # --- omega_max that a rule base would report but never apply
    Attack("map omega_max on an unscaled rule file", lambda: zfl.fuzzy_map("fl1", omega_max=3.0, rule_base=_unscaled_rule_file()), ValueError, r"omega_max=3.0 has no effect on rule base .*unscaled\.toml: none of its outputs has scale"),
    Attack("map omega_max unlike a loaded RuleBase's", lambda: zfl.fuzzy_map("zfl", omega_max="rpm", rule_base=zfl.fuzzy_map("zfl").rule_base), ValueError, r"omega_max='rpm' \(0\.6283.* rad/s\) differs from the omega_max = 6\.0 rad/s"),
    Attack("controller omega_max on an unscaled rule file", build("zfl", omega_max="rpm", rule_base=_unscaled_rule_file()), ValueError, r"omega_max='rpm' has no effect"),
    Attack("unscaled rule file reports no omega_max", lambda: zfl.fuzzy_map("fl1", rule_base=_unscaled_rule_file()), check=lambda m: m.params["omega_max"] is None and "omega_max" not in m.settings and m.evaluate(0.5, 0.8) == (0.0, 1.0)),
    # --- controller specs: refused before anything is built
    Attack("run zfl p=200", run("zfl", "circle", p=200), ValueError, r"controller 'zfl': option p must be a number in \(0, 25\].*got 200"),
    Attack("controller omega_max=1e300", build("zfl", omega_max=1e300), ValueError, r"option omega_max must be a number in \(0, 100\]"),
    Attack("controller omega_max=10**400", build("fl1", omega_max=10 ** 400), ValueError, r"option omega_max must be a number in \(0, 100\]"),
    Attack("controller p=True", build("zfl", p=True), TypeError, r"controller 'zfl': option p must be"),
    Attack("controller fou_shrink=1", build("fl2", fou_shrink=1.0), ValueError, r"option fou_shrink must be a number in \[0, 1\)"),
    Attack("controller dt='a'", build("zfl", dt="a"), TypeError, r"option dt must be a number in \[0, inf\] or None"),
    Attack("controller name=5", build("fl1", name=5), TypeError, r"option name must be a string"),
    Attack("controller unknown option", build("fl1", p=2), TypeError, r"'fl1' got unexpected option\(s\) \['p'\]"),
    Attack("kanayama K_x=1e300", build("kanayama", scenario="line", K_x=1e300), ValueError, r"option K_x must be a number in \(0, 1e\+06\]"),
    Attack("kanayama K_y=0", build("kanayama", scenario="line", K_y=0.0), ValueError, r"option K_y must be a number in \(0, 1e\+06\]"),
    Attack("kanayama v_max=1e9", build("kanayama", scenario="line", v_max=1e9), ValueError, r"option v_max must be a number in \(0, 100\]"),
    Attack("purepursuit look-ahead 1e9", build("purepursuit", scenario="line", lookahead_time=1e9), ValueError, r"option lookahead_time must be a number in \(0, 100\]"),
    Attack("flpid e_scale tiny", build("flpid", e_scale_v=1e-300), ValueError, r"option e_scale_v must be a number in \[1e-06, 1e\+06\]"),
    Attack("flpid kd_min tiny", build("flpid", kd_v=(1e-300, 1.0)), ValueError, r"kd_v: kd_min must be >= 1e-06"),
    Attack("flpid kp bool", build("flpid", kp_v=(True, 2.0)), TypeError, r"kp_v\[0\] must be a real number.*bool"),
    Attack("nmpc horizon 10**6", build("nmpc", scenario="line", horizon=10 ** 6), ValueError, r"option horizon must be an integer in \[1, 200\]"),
    Attack("nmpc weight 1e300", build("nmpc", scenario="line", weights={"position": 1e300}), ValueError, r"NMPC weight position must be positive and finite, in \(0, 1e\+06\]"),
    Attack("nmpc weights not a dict", build("nmpc", scenario="line", weights=5), TypeError, r"weights must be a dict of NMPC weights"),
    Attack("nmpc geometry string", build("nmpc", scenario="line", geometry="abc"), TypeError, r"geometry must be a WheelGeometry, got str"),
    Attack("nmpc max_iter 0", build("nmpc", scenario="line", max_iter=0), ValueError, r"option max_iter must be an integer in \[1, 10000\]"),
    Attack("nmpc max_cpu_time -1", build("nmpc", scenario="line", max_cpu_time=-1.0), ValueError, r"option max_cpu_time must be a number in \(0, 3600\]"),
    Attack("nmpc warn share 2", build("nmpc", scenario="line", warn_failure_share=2.0), ValueError, r"option warn_failure_share must be a number in \[0, 1\]"),
    # --- run-time params: the same ranges
    Attack("params p=200", run("zfl", "line", params={"p": 200}), ValueError, r"'p' = 200 is invalid: must be a positive, finite weight exponent, at most 25"),
    Attack("params omega_max=1e300", run("zfl", "line", params={"omega_max": 1e300}), ValueError, r"'omega_max' = 1e\+300 is invalid: .* at most 100"),
    Attack("params p=True", run("zfl", "line", params={"p": True}), TypeError, r"'p' = True is invalid: must be a positive, finite weight exponent"),
    Attack("params K_x=1e300", run("kanayama", "line", params={"K_x": 1e300}), ValueError, r"'K_x' = 1e\+300 is invalid: .* at most 1e\+06"),
    Attack("params unknown key", run("zfl", "line", params={"nope": 1}), ValueError, r"unknown params \['nope'\]"),
    # --- other entry points
    Attack("WheelGeometry bool", lambda: zfl.WheelGeometry(track=True), TypeError, r"WheelGeometry.track must be numeric, got booleans"),
    Attack("noise level bool", lambda: zfl.wheel_noise(np.arange(3.0), True), TypeError, r"noise level must be one of"),
    Attack("scenario T=1e9", lambda: zfl.scenario("line", T=1e9), ValueError, r"scenario 'line': T / h .* more than MAX_SAMPLES"),
    Attack("scenario h=1e-300", lambda: zfl.scenario("line", h=1e-300), ValueError, r"more than MAX_SAMPLES"),
]

POSE = "out of range"
LOOP = [
    # --- the DH distance: right for any finite input
    Attack("tracking_error at 1e200 m", lambda: zfl.tracking_error(0, 0, 1e200, 0, 0), check=lambda r: (float(r[0]), float(r[1])) == (1e200, math.pi)),
    Attack("tracking_error at 1e-170 m", lambda: zfl.tracking_error(0, 1e-170, 0, 0, 0), check=lambda r: float(r[0]) == 1e-170),
    Attack("heading 2 pi + 0.1 wraps", ev(0.6, 2 * math.pi + 0.1), check=lambda r: r == pytest.approx(fmap().evaluate(0.6, 0.1), abs=1e-12)),
    Attack("heading -pi is +pi", ev(0.6, -math.pi), check=lambda r: r == fmap().evaluate(0.6, math.pi)),
    # --- poses: where they enter (the plant's initial state, a controller)
    Attack("run pose 1.3e154", run("zfl", line_from((1.3e154, 0.0, 0.0))), ValueError, rf"initial pose x = 1.3e\+154 m is {POSE}"),
    Attack("run pose y 1e200", run("fl1", line_from((0.0, -1e200, 0.0))), ValueError, rf"initial pose y = -1e\+200 m is {POSE}"),
    Attack("run theta 1e300", run("zfl", line_from((5.25, 4.0, 1e300))), ValueError, rf"initial pose theta = 1e\+300 rad is {POSE}"),
    Attack("run nmpc pose 1.3e154", run("nmpc", line_from((1.3e154, 0.0, 0.0))), ValueError, rf"initial pose x = 1.3e\+154 m is {POSE}"),
    Attack("scenario NaN pose", lambda: line_from((math.nan, 0.0, 0.0)), ValueError, r"scenario 'line' initial_pose must be finite"),
    Attack("zfl input pose x 1e200", controller_output("zfl", [0, 0, 1e200, 0, 0]), ValueError, rf"zfl: at t = 0.0 s, pose x = 1e\+200 m is {POSE}"),
    Attack("fl2 input theta 1e300", controller_output("fl2", [0, 0, 0, 0, 1e300], t=0.5), ValueError, rf"fl2: at t = 0.5 s, pose theta = 1e\+300 rad is {POSE}"),
    Attack("kanayama input pose y", controller_output("kanayama", [5, 3, 0, -1e10, 0], t=1.0, scenario="line"), ValueError, rf"kanayama: at t = 1.0 s, pose y = -10000000000.0 m is {POSE}"),
    Attack("purepursuit input NaN theta", controller_output("purepursuit", [5, 3, 0, 0, math.nan], scenario="line"), ValueError, r"purepursuit: at t = 0.0 s, pose theta must be finite"),
    Attack("flpid input pose x", controller_output("flpid", [0, 0, 9e6, 0, 0], t=0.2), ValueError, rf"flpid: at t = 0.2 s, pose x = 9000000.0 m is {POSE}"),
    Attack("nmpc input pose x", controller_output("nmpc", [3.15, 3.15, 1.3e154, 0, 0], scenario=zfl.scenario("line", T=1.0), horizon=5), ValueError, rf"nmpc: at t = 0.0 s, pose x = 1.3e\+154 m is {POSE}"),
    Attack("DH block theta 1e300", lambda: zfl.tracking_error_system().output(0.0, [], [0, 0, 0, 0, 1e300]), ValueError, rf"tracking_error: at t = 0.0 s, pose theta = 1e\+300 rad is {POSE}"),
    Attack("simulate state far away", lambda: _simulate(x0=1e200), ValueError, rf"at t = 0.0 s, pose x = 1e\+200 m is {POSE}"),
    Attack("simulate reference far away", lambda: _simulate(xr=1e200), ValueError, rf"at t = 0.0 s, reference xr = 1e\+200 m is {POSE}"),
    # --- what zfl.run is given
    Attack("run controller None", run(controller=None), TypeError, r"controller must be a controller name .* got None"),
    Attack("run controller 5", run(controller=5), TypeError, r"controller must be a controller name"),
    Attack("run scenario 5", run("zfl", 5), TypeError, r"scenario must be a scenario name or a zfl_analysis.Scenario, got 5"),
    Attack("run plant 5", run("zfl", "line", plant=5), TypeError, r"plant must be 'unicycle', 'p3dx' or a python-control system, got 5"),
    # --- references, checked on the time grid before the first step
    Attack("kanayama NaN velocity", run("kanayama", bad_scenario("nan velocity")), ValueError, r"scenario 'bad_nan_velocity': reference velocity dxr = nan m/s at t = 0.35 s is not finite"),
    Attack("purepursuit NaN velocity", run("purepursuit", bad_scenario("nan velocity")), ValueError, r"reference velocity dxr = nan m/s at t = 0.35 s"),
    Attack("nmpc NaN velocity", run("nmpc", bad_scenario("nan velocity")), ValueError, r"reference velocity dxr = nan m/s at t = 0.35 s"),
    Attack("kanayama inf acceleration", run("kanayama", bad_scenario("inf acceleration")), ValueError, r"reference acceleration ddxr = inf m/s\^2 at t = 0.5 s"),
    Attack("zfl NaN position", run("zfl", bad_scenario("nan position")), ValueError, r"reference position xr = nan m at t = 0.35 s is not finite"),
    Attack("zfl reference far away", run("zfl", bad_scenario("far")), ValueError, rf"reference position xr = 100000003.15 m at t = 0.0 s is {POSE}"),
    Attack("kanayama reference 1e4 m/s", run("kanayama", bad_scenario("fast")), ValueError, r"reference speed 10000.0+\d* m/s at t = 0.0 s is above SPEED_LIMIT = 100 m/s"),
    # --- references read at run time, outside zfl.run
    Attack("kanayama reads NaN heading", lambda: zfl.controller("kanayama", scenario=bad_scenario("nan velocity")).output(0.35, [], [3.3, 3.3, 3.3, 3.3, 0.8]), ValueError, r"kanayama: scenario reference \(heading, speed, turn rate\) at t = 0.35 s is not finite"),
    Attack("purepursuit reads NaN", lambda: zfl.controller("purepursuit", scenario=bad_scenario("nan position")).output(0.35, [], [3.3, 3.3, 3.0, 3.0, 0.8]), ValueError, r"purepursuit: scenario reference position at t = 0.35 s is not finite"),
    Attack("purepursuit previews NaN", lambda: zfl.controller("purepursuit", scenario=bad_scenario("nan position"), lookahead_time=0.35).output(0.0, [], [3.15, 3.15, 3.0, 3.0, 0.8]), ValueError, r"purepursuit: scenario reference position 0.35 s ahead at t = 0.0 s is not finite"),
    Attack("nmpc previews NaN", lambda: zfl.controller("nmpc", scenario=bad_scenario("nan velocity")), ValueError, r"nmpc: scenario 'bad_nan_velocity' reference heading .* at t = 0.35 s is nan"),
]


def _simulate(x0=5.25, xr=None):
    sc = zfl.scenario("line", T=1.0)
    loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=sc.h))
    U = np.vstack([sc.reference_inputs(), np.zeros((2, sc.H))])
    if xr is not None:
        U[0, 0] = xr
    return zfl.simulate(loop, sc.timepts, U, [x0, 4.0, 0.0])


def _nmpc_fails(scenario, **options):
    """A real CasADi run that fails most solves: its warnings and result."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = zfl.run("nmpc", scenario, **options)
    return [w for w in caught if issubclass(w.category, RuntimeWarning)], res


NMPC = [
    Attack("nmpc FATROP with max_iter 2", lambda: _nmpc_fails(zfl.scenario("line", T=1.0), solver="fatrop", max_iter=2)[0], warns=RuntimeWarning,
           match=r"nmpc: 19 of 20 solves failed \(95.0 % > 5 %\) .* most common status 'Maximum_Iterations_Exceeded' \(19 times\)"),
    Attack("nmpc SQP from an unreachable start", lambda: _nmpc_fails(line_from((1e6, -1e6, 2.0), T=0.5), solver="sqp", max_iter=3)[0], warns=RuntimeWarning,
           match=r"nmpc: \d+ of 10 solves failed .* most common status '(Maximum_Iterations_Exceeded|Maximum_CpuTime_Exceeded|Search_Direction_Becomes_Too_Small)'"),
]

ATTACKS = OBS + BUILD + LOOP + NMPC


def outcome(attack):
    """``(kind, detail)``: kind is "clear error", "handled" (a valid input
    that comes out right), "silent acceptance" or "unhelpful crash"."""
    try:
        value = attack.call()
    except Exception as exc:                                # noqa: BLE001
        import re
        if attack.error is not None and isinstance(exc, attack.error) \
                and re.search(attack.match, str(exc)):
            return "clear error", ""
        return "unhelpful crash", f"{type(exc).__name__}: {exc}"
    if attack.warns is not None:
        import re
        ok = any(re.search(attack.match, str(w.message)) for w in value)
        return ("clear error" if ok else "silent acceptance",
                "" if ok else f"warnings: {[str(w.message) for w in value]}")
    if attack.check is not None:
        return (("handled", "") if attack.check(value)
                else ("silent acceptance", f"returned {value!r}"))
    return "silent acceptance", f"returned {value!r}"[:200]


@pytest.mark.parametrize("attack", ATTACKS, ids=[a.name for a in ATTACKS])
def test_attack_gets_a_clear_answer(attack):
    kind, detail = outcome(attack)
    assert kind in ("clear error", "handled"), f"{attack.name}: {kind}: {detail}"
    if attack.error is not None:
        with pytest.raises(attack.error, match=attack.match):
            attack.call()


def test_names_are_unique():
    names = [a.name for a in ATTACKS]
    assert len(names) == len(set(names))


def test_nmpc_failure_statistics_name_every_step():
    """The per-step reasons of a failing run, in readable names (FATROP's
    bare return codes are mapped), and its numbers in the metrics."""
    caught, res = _nmpc_fails(zfl.scenario("line", T=1.0), solver="fatrop",
                              max_iter=2)
    assert len(caught) == 1
    status, failed = (res.statistics["solver_status"],
                      res.statistics["solver_failed"])
    assert len(status) == len(failed) == res.scenario.H
    assert status[0] == "Solve_Succeeded"           # the IPOPT cold start
    assert set(status[1:]) == {"Maximum_Iterations_Exceeded"}
    assert not any(s.isdigit() for s in status)
    assert failed[:-1] == (False,) + (True,) * (res.scenario.H - 2)
    assert res.statistics["solver_failure_statuses"] == {
        "Maximum_Iterations_Exceeded": res.scenario.H - 2}
    assert res.metrics["solver_failures"] == res.scenario.H - 2
    assert res.metrics["solver_failure_share"] == pytest.approx(
        (res.scenario.H - 2) / (res.scenario.H - 1))
    assert all(isinstance(v, (int, float)) for v in res.metrics.values())


def test_a_valid_nmpc_run_does_not_warn():
    caught, res = _nmpc_fails(zfl.scenario("circle", T=2.0), solver="fatrop")
    assert caught == [] and res.metrics["solver_failures"] == 0
    assert set(res.statistics["solver_status"]) == {"Solve_Succeeded"}
