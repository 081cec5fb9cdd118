"""Metrics (paper eqs. 18-22, zfl-method.md Sec. 6.3) on hand-worked signals."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import trapezoid

from zfl_analysis.metrics import METRIC_UNITS, PAPER_METRICS, tracking_metrics

SMOOTHNESS = ("mean_v", "std_v", "std_omega", "TV_v", "TV_omega")


def test_names_order_and_units():
    assert PAPER_METRICS == ("IAE_xy", "IAE_D", "MAE_xy", "max_D", "RMSE_D")
    assert set(METRIC_UNITS) == set(PAPER_METRICS) | set(SMOOTHNESS)
    assert METRIC_UNITS["IAE_xy"] == METRIC_UNITS["IAE_D"] == "m·s"
    assert METRIC_UNITS["MAE_xy"] == METRIC_UNITS["RMSE_D"] == "m"
    assert METRIC_UNITS["std_omega"] == "rad/s"


def test_constant_3_4_5_error():
    # X_e = 3, Y_e = -4 everywhere: D = 5 m over T = 10 s.
    t = np.linspace(0, 10, 201)
    zeros = np.zeros_like(t)
    m = tracking_metrics(t, zeros, zeros + 4, zeros + 3, zeros)
    assert list(m) == list(PAPER_METRICS)
    assert m["IAE_xy"] == pytest.approx(70.0, rel=1e-14)     # (3 + 4) * 10
    assert m["IAE_D"] == pytest.approx(50.0, rel=1e-14)
    assert m["MAE_xy"] == 4.0
    assert m["max_D"] == 5.0
    assert m["RMSE_D"] == pytest.approx(5.0, rel=1e-15)


def test_linear_ramp_trapezoid_is_exact():
    # D(t) = 0.5 t on [0, 4]: integral 4 exactly, even on a coarse,
    # uneven grid, because the trapezoidal rule is exact for a line.
    t = np.array([0.0, 0.3, 1.0, 2.5, 4.0])
    xr = 0.5 * t
    zeros = np.zeros_like(t)
    m = tracking_metrics(t, zeros, zeros, xr, zeros)
    assert m["IAE_D"] == pytest.approx(4.0, rel=1e-15)
    assert m["IAE_xy"] == pytest.approx(4.0, rel=1e-15)
    assert m["max_D"] == 2.0
    # RMSE over the samples, not the time integral (Sec. 6.3).
    assert m["RMSE_D"] == pytest.approx(np.sqrt(np.mean(xr ** 2)))


def test_trapezoid_not_left_riemann():
    # D = 1, 3 at t = 0, 1: trapezoid 2; left Riemann would give 1.
    m = tracking_metrics([0, 1], [0, 0], [0, 0], [1, 3], [0, 0])
    assert m["IAE_D"] == 2.0


def test_rmse_is_sample_mean_not_time_integral():
    # D = (0, 0, 3, 4): mean of squares 25/4, RMSE 2.5, whatever h is.
    for h in (0.05, 1.0):
        t = np.arange(4) * h
        m = tracking_metrics(t, [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 3, 0],
                             [0, 0, 0, 4])
        assert m["RMSE_D"] == pytest.approx(2.5, rel=1e-15)


def test_mae_uses_absolute_values():
    # Signed maxima are 0.2 (X_e) and 0.1 (Y_e); absolute maximum is 1.5.
    t = np.arange(4.0)
    xr = np.array([0.2, -1.5, 0.0, 0.1])
    yr = np.array([0.1, -0.3, 0.0, 0.0])
    zeros = np.zeros(4)
    m = tracking_metrics(t, zeros, zeros, xr, yr)
    assert m["MAE_xy"] == 1.5
    assert m["max_D"] == pytest.approx(np.hypot(1.5, 0.3))


def test_error_sign_convention_does_not_matter():
    # Robot ahead of or behind the reference by the same amount.
    t = np.arange(5.0)
    a = tracking_metrics(t, t, 2 * t, t + 1, 2 * t - 2)
    b = tracking_metrics(t, t, 2 * t, t - 1, 2 * t + 2)
    assert a == b


def test_smoothness_figures():
    t = np.arange(5.0)
    zeros = np.zeros(5)
    v = np.array([0.0, 0.2, 0.1, 0.4, 0.3])
    omega = np.array([1.0, -1.0, 1.0, -1.0, 1.0])
    m = tracking_metrics(t, zeros, zeros, zeros, zeros, v=v, omega=omega)
    assert set(m) == set(PAPER_METRICS) | set(SMOOTHNESS)
    assert m["mean_v"] == pytest.approx(0.2)
    assert m["std_v"] == pytest.approx(np.sqrt(0.02))   # population std
    assert m["TV_v"] == pytest.approx(0.2 + 0.1 + 0.3 + 0.1)
    assert m["std_omega"] == pytest.approx(np.sqrt(0.96))
    assert m["TV_omega"] == pytest.approx(8.0)


def test_v_and_omega_are_independent_options():
    t, zeros = np.arange(3.0), np.zeros(3)
    only_v = tracking_metrics(t, zeros, zeros, zeros, zeros, v=[1, 1, 1])
    assert {"mean_v", "std_v", "TV_v"} <= set(only_v)
    assert "std_omega" not in only_v and "TV_omega" not in only_v
    only_w = tracking_metrics(t, zeros, zeros, zeros, zeros, omega=[0, 1, 0])
    assert only_w["TV_omega"] == 2.0 and "mean_v" not in only_w


def test_values_are_plain_floats():
    m = tracking_metrics([0, 1], [0, 0], [0, 0], [1, 1], [0, 0],
                         v=[0, 1], omega=[0, 1])
    assert all(type(value) is float for value in m.values())


@settings(max_examples=100, deadline=None)
@given(data=st.data(), n=st.integers(2, 60))
def test_against_scipy_and_bounds(data, n):
    finite = st.floats(-10, 10, allow_nan=False)
    steps = data.draw(arrays(float, n - 1, elements=st.floats(0.01, 2.0)))
    t = np.concatenate([[0.0], np.cumsum(steps)])
    x, y, xr, yr = (data.draw(arrays(float, n, elements=finite))
                    for _ in range(4))
    m = tracking_metrics(t, x, y, xr, yr)
    D = np.hypot(xr - x, yr - y)
    assert m["IAE_D"] == pytest.approx(trapezoid(D, t), rel=1e-12, abs=1e-12)
    assert m["IAE_xy"] == pytest.approx(
        trapezoid(np.abs(xr - x) + np.abs(yr - y), t), rel=1e-12, abs=1e-12)
    # |X_e|, |Y_e| <= D <= |X_e| + |Y_e| gives these orderings.
    assert m["MAE_xy"] <= m["max_D"] + 1e-12
    assert m["max_D"] <= np.sqrt(2) * m["MAE_xy"] + 1e-12
    assert m["IAE_D"] <= m["IAE_xy"] + 1e-9
    assert m["RMSE_D"] <= m["max_D"] + 1e-12


def test_perfect_tracking_is_all_zero():
    t = np.linspace(0, 1, 11)
    m = tracking_metrics(t, np.sin(t), np.cos(t), np.sin(t), np.cos(t))
    assert all(m[key] == 0.0 for key in PAPER_METRICS)


# -- bad input ---------------------------------------------------------------

GOOD = dict(t=[0.0, 1.0, 2.0], x=[0.0, 0.0, 0.0], y=[0.0, 0.0, 0.0],
            xr=[1.0, 1.0, 1.0], yr=[0.0, 0.0, 0.0])


@pytest.mark.parametrize("name", ["t", "x", "y", "xr", "yr", "v", "omega"])
def test_nan_is_rejected_and_named(name):
    args = dict(GOOD, **{name: [0.0, np.nan, 2.0]})
    with pytest.raises(ValueError, match=rf"^{name} must be finite"):
        tracking_metrics(**args)


@pytest.mark.parametrize("name", ["x", "y", "xr", "yr", "v", "omega"])
def test_wrong_length_is_rejected_and_named(name):
    args = dict(GOOD, **{name: [0.0, 1.0]})
    with pytest.raises(ValueError, match=rf"^{name} has 2 samples but t has 3"):
        tracking_metrics(**args)


def test_too_few_samples():
    with pytest.raises(ValueError, match="at least 2"):
        tracking_metrics([0.0], [0.0], [0.0], [0.0], [0.0])


@pytest.mark.parametrize("t", [[0.0, 1.0, 1.0], [0.0, 2.0, 1.0]])
def test_time_must_increase(t):
    with pytest.raises(ValueError, match="t must be strictly increasing"):
        tracking_metrics(**dict(GOOD, t=t))


def test_two_dimensional_signal_is_rejected():
    with pytest.raises(ValueError, match="^x must have 1 dimension"):
        tracking_metrics(**dict(GOOD, x=np.zeros((3, 1))))


def test_non_numeric_signal_is_rejected():
    with pytest.raises(TypeError, match="^yr must be numeric"):
        tracking_metrics(**dict(GOOD, yr=["a", "b", "c"]))
