"""Perturbations of the loop (zfl.perturbations) against independent oracles.

Oracles: the per-run path for the lock-step batch (to 1e-12); the
interconnect for the fused simulator; a hand-stepped loop for the delay;
the controller's own fuzzy map on a hand-computed DH of the biased pose
for the bias; the plant's own wheel clip for the speed limit; eq. 2 by
hand for a stuck wheel; the Gilbert chain's stationary share and mean
burst length for the dropouts; the unperturbed run for p = 0. Every
scenario is cut to a few seconds.
"""
import dataclasses
import math

import control as ct
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis import perturbations as zp
from zfl_analysis.metrics import (LOST_TRACK_D, PAPER_METRICS,
                                  tracking_failure_rows)

ATOL = 1e-12


def _short(name="circle", T=3.0):
    return dataclasses.replace(zfl.scenario(name), T=T)


#: One of each kind, strong enough to matter in 3 s.
KINDS = {
    "noise": zp.MeasurementNoise(sigma=(0.05, 0.05, 0.2), bias=(0.1, 0, 0)),
    "dropout": zp.Dropout(p=0.5),
    "bursts": zp.Dropout(p=0.6, mean_burst=5.0, start=0.5),
    "delay": zp.Delay(k=3),
    "gain": zp.WheelGain(wheel="left", gain=0.4),
    "stuck": zp.WheelStuck(wheel="right", start=1.0, stop=2.0),
    "limit": zp.WheelSpeedLimit(limit=4.0),
}


# -- declarations -----------------------------------------------------------

@pytest.mark.parametrize("make, text", [
    (lambda: zp.Dropout(p=1.5), "Dropout.p = 1.5"),
    (lambda: zp.Dropout(p=0.9, mean_burst=2), "L/(L+1)"),
    (lambda: zp.Dropout(p=0.1, mean_burst=0.5), "Dropout.mean_burst = 0.5"),
    (lambda: zp.Dropout(p=0.1, start=3, stop=2), "start < stop"),
    (lambda: zp.Delay(k=0), "Delay.k = 0"),
    (lambda: zp.Delay(k=1.5), "Delay.k must be an integer"),
    (lambda: zp.MeasurementNoise(sigma=(0.1, -1, 0)), "sigma[y] = -1.0"),
    (lambda: zp.MeasurementNoise(bias=(0, math.nan, 0)), "bias[y]"),
    (lambda: zp.MeasurementNoise(sigma=(0.1, 0.1)), "three numbers"),
    (lambda: zp.WheelGain(wheel="front"), "WheelGain.wheel"),
    (lambda: zp.WheelGain(gain=1.2), "WheelGain.gain = 1.2"),
    (lambda: zp.WheelSpeedLimit(limit=0), "WheelSpeedLimit.limit = 0.0"),
    (lambda: zp.WheelStuck(start=-1), "WheelStuck.start = -1.0"),
])
def test_declarations_refuse_bad_values_naming_them(make, text):
    with pytest.raises((TypeError, ValueError), match=text.replace(
            "[", r"\[").replace("]", r"\]").replace("(", r"\(").replace(
            ")", r"\)").replace("+", r"\+")):
        make()


def test_perturbations_argument_is_checked():
    with pytest.raises(TypeError, match=r"perturbations\[1\] must be"):
        zfl.run("kanayama", _short(T=0.2), perturbations=[zp.Delay(k=1), "x"])
    with pytest.raises(TypeError, match=r"perturbations\[0\]\[0\] must be"):
        zfl.run_batch("kanayama", _short(T=0.2), seeds=[0],
                      perturbations=[[3]])


# -- the loop ---------------------------------------------------------------

def test_blocks_appear_in_the_printed_loop_and_fused_equals_interconnect():
    sc = _short(T=1.5)
    loop = zfl.closed_loop(zfl.controller("fl1"), zfl.unicycle(dt=sc.h),
                           perturbations=list(KINDS.values()))
    text = str(loop.system)
    for name in ("pose_noise", "dropout", "dropout_2", "delay", "wheel_gain",
                 "wheel_stuck", "wheel_speed_limit", "fl1.x <- delay.x_m",
                 "unicycle.v <- wheel_speed_limit.v_a"):
        assert name in text
    t = sc.timepts
    U = np.vstack([sc.reference_inputs(), zfl.wheel_noise(t, "low", seed=1)])
    X0 = loop.initial_state(sc.initial_pose)
    params = {zp.SEED_PARAM: 4}
    fused = zfl.simulate(loop, t, U, X0, params=params)
    ic = zfl.simulate(loop, t, U, X0, method="interconnect", params=params)
    np.testing.assert_allclose(fused.outputs, ic.outputs, rtol=0, atol=ATOL)
    np.testing.assert_allclose(fused.states, ic.states, rtol=0, atol=ATOL)


@pytest.mark.parametrize("controller", ["fl1", "kanayama"])
def test_batch_rows_equal_the_per_run_path(controller):
    sc = _short(T=1.0)
    for kind in KINDS.values():
        batch = zfl.run_batch(controller, sc, seeds=[3, 8], noise="low",
                              perturbations=[kind])
        for i, seed in enumerate((3, 8)):
            ref = zfl.run(controller, sc, noise="low", seed=seed,
                          perturbations=[kind])
            got = batch[i].response
            assert got.output_labels == ref.response.output_labels
            assert got.params == ref.response.params
            assert batch[i].info == ref.info
            np.testing.assert_allclose(got.outputs, ref.response.outputs,
                                       rtol=0, atol=ATOL)
            np.testing.assert_allclose(got.states, ref.response.states,
                                       rtol=0, atol=ATOL)
            for key in ("IAE_D", "D_end", "track_lost"):
                assert batch.metrics[key][i] == pytest.approx(
                    ref.metrics[key], abs=1e-12)


def test_per_run_perturbation_lists_group_and_match_runs():
    sc = _short(T=1.0)
    lists = [[zp.Delay(k=1)], [zp.Delay(k=4)], [zp.Delay(k=1)]]
    batch = zfl.run_batch("fl1", sc, seeds=[0, 1, 2], perturbations=lists)
    assert batch.metrics["perturbations"].tolist() == [
        "delay(k=1)", "delay(k=4)", "delay(k=1)"]
    for i, lst in enumerate(lists):
        ref = zfl.run("fl1", sc, seed=i, perturbations=lst)
        np.testing.assert_allclose(batch[i].response.outputs,
                                   ref.response.outputs, rtol=0, atol=ATOL)
    with pytest.raises(ValueError, match="keep='metrics'"):
        zfl.run_batch("fl1", sc, seeds=[0, 1], perturbations=[
            [zp.Delay(k=1)], [zp.Dropout(p=0.2)]])
    m = zfl.run_batch("fl1", sc, seeds=[0, 1], keep="metrics",
                      perturbations=[[zp.Delay(k=1)], [zp.Dropout(p=0.2)]])
    assert np.isfinite(m.metrics["IAE_D"]).all()


def test_no_perturbation_is_the_default_loop_bit_for_bit():
    sc = _short(T=2.0)
    ref = zfl.run("zfl", sc, noise="high", seed=5)
    for perts in (None, []):
        got = zfl.run("zfl", sc, noise="high", seed=5, perturbations=perts)
        np.testing.assert_array_equal(got.response.outputs,
                                      ref.response.outputs)
        assert {k: got.metrics[k] for k in ref.metrics} == ref.metrics
    assert set(got.metrics) - set(ref.metrics) == {"D_end", "track_lost"}


def test_same_seed_same_run_other_seed_other_draws():
    sc = _short(T=2.0)
    kind = [KINDS["noise"], KINDS["bursts"]]
    a = zfl.run("fl1", sc, seed=2, perturbations=kind)
    b = zfl.run("fl1", sc, seed=2, perturbations=kind)
    c = zfl.run("fl1", sc, seed=3, perturbations=kind)
    np.testing.assert_array_equal(a.response.outputs, b.response.outputs)
    assert not np.array_equal(a.signal("x_meas"), c.signal("x_meas"))


# -- analytic oracles -------------------------------------------------------

def test_dropout_p0_is_bit_identical_to_no_perturbation():
    sc = _short(T=2.0)
    ref = zfl.run("zfl", sc, noise="low", seed=1)
    got = zfl.run("zfl", sc, noise="low", seed=1,
                  perturbations=[zp.Dropout(p=0.0)])
    n = len(ref.response.output_labels)
    np.testing.assert_array_equal(got.response.outputs[:n],
                                  ref.response.outputs)
    assert (got.signal("meas_age") == 0).all()
    assert (got.signal("meas_fresh") == 1).all()


def test_dropout_p1_after_t0_holds_the_last_pose():
    sc = _short(T=2.0)
    t0 = 1.0
    res = zfl.run("fl1", sc, noise="low", seed=1,
                  perturbations=[zp.Dropout(p=1.0, start=t0)])
    t = res.response.time
    k0 = int(np.searchsorted(t, t0 - 1e-9))      # first lost sample
    for s in ("x", "y", "theta"):
        meas, true = res.signal(f"{s}_meas"), res.signal(s)
        np.testing.assert_array_equal(meas[:k0], true[:k0])
        assert (meas[k0:] == true[k0 - 1]).all()
    np.testing.assert_array_equal(res.signal("meas_age")[k0:],
                                  np.arange(1, len(t) - k0 + 1))
    # the controller sees a constant pose: with a static controller and a
    # fixed reference its command is a function of the reference alone
    assert not np.allclose(res.signal("x")[k0:], res.signal("x")[k0])


@pytest.mark.parametrize("p, burst", [(0.3, None), (0.4, 4.0)])
def test_dropout_share_and_burst_length(p, burst):
    """The draws against the chain's stationary share p and mean burst L
    (independent losses: bursts of mean 1/(1-p)), over 40,000 samples."""
    draws = zp.SeededDraws(7, zp.Dropout(p=p, mean_burst=burst)._chunk())
    fresh = draws.table(11, 40_000)[:, 0]
    lost = fresh == 0.0
    share = lost.mean()
    edges = np.flatnonzero(np.diff(np.r_[0, lost.astype(int), 0]))
    runs = (edges[1::2] - edges[::2])
    mean_run = runs.mean()
    L = burst if burst is not None else 1.0 / (1.0 - p)
    assert share == pytest.approx(p, abs=0.02)
    assert mean_run == pytest.approx(L, rel=0.08)


def test_bias_on_x_seen_through_the_controllers_own_map():
    """With a bias b on x the command is the fuzzy map at the DH of
    (x + b, y, theta), computed here by hand (eqs. 9-10)."""
    sc = _short("line", T=2.0)
    b = 0.3
    res = zfl.run("fl1", sc, perturbations=[
        zp.MeasurementNoise(bias=(b, 0.0, 0.0))])
    x, y, th = (res.signal(s) for s in ("x", "y", "theta"))
    xr, yr = res.signal("xr_out"), res.signal("yr_out")
    D = np.hypot(xr - (x + b), yr - y)
    phi = np.angle(np.exp(1j * (np.arctan2(yr - y, xr - (x + b)) - th)))
    cmd = zfl.fuzzy_map("fl1")(np.column_stack([D, phi]))
    keep = D > 1e-3                     # away from the DH's D ~ 0 guard
    np.testing.assert_allclose(res.signal("v")[keep], cmd[keep, 0],
                               atol=1e-9)
    np.testing.assert_allclose(res.signal("omega")[keep], cmd[keep, 1],
                               atol=1e-9)
    np.testing.assert_array_equal(res.signal("x_meas"), x + b)
    # and the bias changes the path (the monitor reads the true pose)
    ref = zfl.run("fl1", sc)
    assert abs(res.metrics["IAE_D"] - ref.metrics["IAE_D"]) > 1e-3


@pytest.mark.parametrize("k", [1, 4])
def test_delay_equals_a_hand_stepped_delayed_loop(k):
    sc = _short("circle", T=2.0)
    t = sc.timepts
    noise = zfl.wheel_noise(t, "high", seed=2)
    res = zfl.run("fl1", sc, noise="high", seed=2,
                  perturbations=[zp.Delay(k=k)])
    ctrl, plant = zfl.controller("fl1"), zfl.unicycle(dt=sc.h)
    ref = sc.reference_inputs()
    pose = np.array(sc.initial_pose, dtype=float)
    poses, cmds = [], []
    for j, tj in enumerate(t):
        poses.append(pose)
        seen = poses[j - k] if j >= k else poses[0]
        u = ctrl.output(tj, [], np.r_[ref[:, j], seen], ctrl.params)
        cmds.append(u)
        pose = plant.dynamics(tj, pose, np.r_[u, noise[:, j]], plant.params)
    poses, cmds = np.array(poses), np.array(cmds)
    np.testing.assert_allclose(res.signal("x"), poses[:, 0], atol=ATOL)
    np.testing.assert_allclose(res.signal("theta"), poses[:, 2], atol=ATOL)
    np.testing.assert_allclose(res.signal("omega"), cmds[:, 1], atol=ATOL)


def test_speed_limit_block_equals_the_plants_own_clip():
    sc = _short("circle", T=3.0)
    block = zfl.run("zfl", sc, noise="low", seed=1,
                    perturbations=[zp.WheelSpeedLimit(limit=3.0)])
    plant = zfl.run("zfl", sc, noise="low", seed=1,
                    params={"wheel_speed_limit": 3.0})
    # the block's eq. 2 round trip rounds in the last bits; the fuzzy
    # loop amplifies them a little over the run
    np.testing.assert_allclose(block.signal("x"), plant.signal("x"),
                               atol=1e-8)
    assert block.metrics["IAE_D"] == pytest.approx(plant.metrics["IAE_D"],
                                                   abs=1e-7)


def test_stuck_wheel_by_eq2_and_pass_through_outside_its_window():
    sc = _short("circle", T=3.0)
    res = zfl.run("kanayama", sc, perturbations=[
        zp.WheelStuck(wheel="right", start=1.0, stop=2.0)])
    t = res.response.time
    v, om = res.signal("v"), res.signal("omega")
    va, oa = res.signal("v_act"), res.signal("omega_act")
    L, r = 0.39, 0.10                      # the unicycle's geometry
    inside = (t >= 1.0) & (t < 2.0)
    wl = (v - om * L / 2) / r              # the left wheel's command
    np.testing.assert_allclose(va[inside], (wl * r / 2)[inside], atol=1e-12)
    np.testing.assert_allclose(oa[inside], (-wl * r / L)[inside], atol=1e-12)
    np.testing.assert_array_equal(va[~inside], v[~inside])
    np.testing.assert_array_equal(oa[~inside], om[~inside])


def test_meas_age_reaches_a_controller_that_reads_it():
    """The contract of docs/architecture.md: an input named meas_age is
    wired to the dropout block's age, and is 0 without a dropout."""
    def out(t, x, u, params):
        return np.array([0.2, 0.01 * u[5]])
    ctrl = ct.nlsys(None, out, inputs=("xr", "yr", "x", "y", "theta",
                                       "meas_age"),
                    outputs=("v", "omega"), name="aged", dt=None)
    sc = _short("line", T=2.0)
    res = zfl.run(ctrl, sc, seed=4, perturbations=[zp.Dropout(p=0.5)])
    age = res.signal("meas_age")
    assert age.max() >= 2
    np.testing.assert_array_equal(res.signal("omega"), 0.01 * age)
    batch = zfl.run_batch(ctrl, sc, seeds=[4], perturbations=[
        zp.Dropout(p=0.5)])
    np.testing.assert_array_equal(batch[0].signal("omega"), 0.01 * age)
    plain = zfl.run(ctrl, sc, perturbations=[zp.Delay(k=1)])
    assert (plain.signal("omega") == 0).all()


# -- guarantees -------------------------------------------------------------

#: Strong perturbations, one of each kind, for the guarantees.
HARSH = {
    "noise": zp.MeasurementNoise(sigma=(0.3, 0.3, 1.5), bias=(0.2, -0.2, 0.5)),
    "bursts": zp.Dropout(p=0.8, mean_burst=10.0),
    "delay": zp.Delay(k=10),
    "gain": zp.WheelGain(wheel="right", gain=0.1),
    "stuck": zp.WheelStuck(wheel="left"),
    "limit": zp.WheelSpeedLimit(limit=0.5),
}


def _bounds(res):
    """(v_lo, v_hi, omega_max) of a run's controller, or None (FL-PID
    declares no bound)."""
    if res.controller == "flpid":
        return None
    p = res.info
    omega_max = float(p.get("omega_max", 6.0)) if not isinstance(
        p.get("omega_max"), str) else 6.0
    return 0.0, 0.5, omega_max


@pytest.mark.parametrize("controller", zfl.available_controllers())
def test_every_perturbed_run_is_finite_and_commands_in_bounds(controller):
    sc = _short("lemniscate", T=1.0)
    for name, kind in HARSH.items():
        res = zfl.run(controller, sc, noise="high", seed=1,
                      perturbations=[kind])
        out = res.response.outputs
        assert np.isfinite(out).all(), (controller, name)
        assert np.isfinite([res.metrics[k] for k in PAPER_METRICS
                            + ("D_end", "track_lost")]).all()
        v, om = res.signal("v"), res.signal("omega")
        bounds = _bounds(res)
        if bounds is not None:
            lo, hi, wmax = bounds
            assert (v >= lo - 1e-12).all() and (v <= hi + 1e-12).all(), name
            assert (np.abs(om) <= wmax + 1e-12).all(), name


def test_a_run_that_loses_track_is_a_failure_not_an_error():
    sc = _short("circle", T=6.0)
    res = zfl.run("kanayama", sc, perturbations=[zp.WheelStuck()])
    assert res.metrics["track_lost"] == 1.0
    assert res.metrics["D_end"] > max(res.signal("D")[0], LOST_TRACK_D)
    fine = zfl.run("kanayama", sc, perturbations=[zp.Delay(k=1)])
    assert fine.metrics["track_lost"] == 0.0


def test_tracking_failure_rule_by_hand():
    D = np.array([[1.0] * 18 + [0.6, 0.6],      # ends nearer than it began
                  [0.2] * 18 + [0.6, 0.6],      # beyond 0.5 m and D0
                  [0.2] * 18 + [0.4, 0.4]])     # within 0.5 m
    rows = tracking_failure_rows(D)
    np.testing.assert_allclose(rows["D_end"], [0.6, 0.6, 0.4])
    assert rows["track_lost"].tolist() == [0.0, 1.0, 0.0]


# -- the p3dx plant's friction ----------------------------------------------

def test_ground_friction_window_on_the_p3dx_plant():
    """Friction 1 in the window (the model's own) is the plain run bit for
    bit; a slippery window changes the path; batch rows equal runs; the
    kinematic plant refuses it, naming the perturbation."""
    pytest.importorskip("mujoco")
    sc = _short("circle", T=1.5)
    plain = zfl.run("kanayama", sc, plant="p3dx", noise="low", seed=1)
    same = zfl.run("kanayama", sc, plant="p3dx", noise="low", seed=1,
                   perturbations=[zp.GroundFriction(friction=1.0)])
    n = len(plain.response.output_labels)
    np.testing.assert_array_equal(same.response.outputs[:n],
                                  plain.response.outputs)
    assert same.info["plant"] == "p3dx_slip"
    ice = [zp.GroundFriction(friction=0.02, start=0.5, stop=1.0)]
    slip = zfl.run("kanayama", sc, plant="p3dx", noise="low", seed=1,
                   perturbations=ice)
    t = slip.response.time
    before = t <= 0.5 + 1e-9             # the window acts from t = 0.5 s
    np.testing.assert_array_equal(slip.signal("x")[before],
                                  plain.signal("x")[before])
    assert np.abs(slip.signal("x") - plain.signal("x")).max() > 1e-4
    batch = zfl.run_batch("kanayama", sc, plant="p3dx", noise="low",
                          seeds=[1, 2], perturbations=ice)
    np.testing.assert_allclose(batch[0].response.outputs,
                               slip.response.outputs, rtol=0, atol=ATOL)
    with pytest.raises(ValueError, match=r"ground_friction\(friction=0.02"
                       r".*needs plant='p3dx'"):
        zfl.run("kanayama", sc, perturbations=ice)
    with pytest.raises(ValueError, match="GroundFriction.friction = 0.0"):
        zp.GroundFriction(friction=0)
