"""The one verdict rule (``paper/claims/rule.py``) on hand-made tables.

Every expectation is worked by hand from the rule's statement (issue 13
item 4): a difference is established when it is >= 5 % of the rival's
mean and, in a noisy cell, the Holm-adjusted Wilcoxon p < 0.05;
comparisons equal by construction are untestable, comparisons with a
controller that does not track are uninformative; neither counts.
"""
import functools
import math

import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.paper import claims
from zfl_analysis.paper.claims import rule
from zfl_analysis import statistics as zst

RIVALS = ("fl1", "fl2", "flpid")


# ------------------------------------------------------------ the rule
@pytest.mark.parametrize("a, b, p, varied, expected", [
    (0.90, 1.0, 0.001, True, -1),       # 10 % lower, significant
    (1.10, 1.0, 0.001, True, +1),
    (0.97, 1.0, 1e-9, True, 0),         # 3 %: no difference, whatever p
    (0.90, 1.0, 0.20, True, 0),         # 10 % but not significant
    (0.90, 1.0, math.nan, True, 0),     # noisy cell without a test
    (0.90, 1.0, math.nan, False, -1),   # deterministic: the margin alone
    (0.97, 1.0, math.nan, False, 0),
    (0.95, 1.0, math.nan, False, -1),   # exactly 5 % counts (>=)
    (0.0, 0.0, math.nan, False, 0),
    (0.1, 0.0, math.nan, False, +1),    # against zero: infinitely higher
])
def test_established(a, b, p, varied, expected):
    assert rule.established(a, b, p, varied) == expected


def test_one_threshold_for_noisy_and_noise_free():
    """The same 3 % difference is no difference in both kinds of cell."""
    assert rule.established(0.97, 1.0, 1e-6, True) == \
        rule.established(0.97, 1.0, math.nan, False) == 0


@pytest.mark.parametrize("labels, quantifier, expected", [
    (["holds"] * 3, "all", "reproduced"),
    (["holds", "holds", "fails"], "all", "mixed"),
    (["holds", "fails", "fails"], "all", "not reproduced"),
    (["holds", "fails", "fails", "untestable", "untestable"], "most",
     "mixed"),                           # 1/3 counted -> mixed for "most"
    (["holds"] + ["untestable"] * 9, "all", "reproduced"),
    (["untestable"] * 4, "all", "untestable"),
    (["untestable", "uninformative"], "all", "uninformative"),
    ([], "all", "not tested"),
])
def test_verdict(labels, quantifier, expected):
    assert rule.verdict(labels, quantifier) == expected


def test_verdict_refuses_unknown_labels():
    with pytest.raises(ValueError, match="'maybe'"):
        rule.verdict(["holds", "maybe"], "all")
    with pytest.raises(ValueError, match="'some'"):
        rule.verdict(["holds"], "some")


# ------------------------------------------------- hand-made contexts
def _rows(values):
    return [{"scenario": s, "controller": c, "noise": n, "seed": k,
             "metric": m, "value": float(v)}
            for (s, c, n), metrics in values.items()
            for m, vs in metrics.items() for k, v in enumerate(vs)]


def _context(zfl_factor, *, seeds=10, override=None):
    """Every scenario and metric; Z-FL's values are the rival's times
    `zfl_factor`, seed by seed (so every noisy difference has one sign and
    the Wilcoxon p is at its floor). `override(s, c, n, metric, values)`
    may replace values."""
    rng = np.random.default_rng(3)
    metrics = (list(zfl.metrics.PAPER_METRICS)
               + ["mean_v_ground", "std_v_ground", "TV_v_ground",
                  "TV_omega"] + list(claims.TRANSIENT))
    values = {}
    for s in zfl.SCENARIOS:
        for noise, n in (("none", 1), ("low", seeds), ("high", seeds)):
            base = {m: 1 + rng.random(n) for m in metrics}
            base["mean_v_ground"] = np.full(n, 0.3)    # tracks everywhere
            for c in RIVALS:
                values[s, c, noise] = {m: v.copy() for m, v in base.items()}
            values[s, "zfl", noise] = {
                m: v * (zfl_factor if m != "mean_v_ground" else 1.0)
                for m, v in base.items()}
    if override is not None:
        for (s, c, n), metrics_ in values.items():
            for m in metrics_:
                metrics_[m] = override(s, c, n, m, metrics_[m])
    rows = _rows(values)
    cmp = zst.compare(rows, "zfl", list(RIVALS), n_resamples=200)
    return claims.Context(rows={"sim": rows, "real_robot": rows},
                          comparisons={"sim": cmp, "real_robot": cmp},
                          controllers=["zfl", *RIVALS],
                          scenarios=list(zfl.SCENARIOS), seeds=seeds)


@functools.lru_cache(maxsize=None)
def _plain(zfl_factor):
    """:func:`_context` without override, computed once per factor."""
    return _context(zfl_factor)


def _results(ctx):
    return {r.claim.id: r for r in claims.evaluate(ctx)}


def test_a_significant_difference_under_the_margin_is_no_difference():
    """Z-FL 3 % lower on every seed: p at its floor, yet no claim of
    "Z-FL lower" holds — and "no significant difference" does."""
    res = _results(_plain(0.97))
    iv_c1 = res["IV-C.1"]            # Z-FL lower on IAE_xy/IAE_D: fails
    assert iv_c1.total == 24 and iv_c1.holds == 0
    assert iv_c1.verdict == "not reproduced"
    low = [o for _, os_ in iv_c1.parts for o in os_ if o.noise == "low"]
    assert low and all(o.p_holm < zst.ALPHA for o in low)
    assert all(not o.holds and o.direction == 0 for o in low)
    assert res["IV-C.2"].verdict == "reproduced"      # pairs "equal"


def test_a_difference_beyond_the_margin_holds_noisy_and_noise_free():
    res = _results(_plain(0.8))
    for cid in ("IV-C.1", "IV-C.6", "IV-D.1", "V-A.3", "V-A.4"):
        assert res[cid].verdict == "reproduced", res[cid].statistic
        assert res[cid].holds == res[cid].total > 0
    assert res["IV-C.2"].verdict == "not reproduced"
    assert res["IV-D.2"].verdict == "not reproduced"  # Z-FL *is* lower


def test_start_error_comparisons_are_untestable():
    """MAE_xy and max_D set to each scenario's error at t = 0 for every
    controller: those comparisons cannot fail, so they do not count."""
    ctx0 = _plain(1.0)
    initial = {(s, m): ctx0.initial_error("sim", s, m)
               for s in zfl.SCENARIOS for m in ("MAE_xy", "max_D")}

    def start_error(s, c, n, m, v):
        return np.full(v.shape, initial[s, m]) if (s, m) in initial else v

    res = _results(_context(0.8, override=start_error))
    iv_c2 = res["IV-C.2"]            # only MAE_xy, max_D: all untestable
    assert iv_c2.verdict == "untestable"
    assert iv_c2.total == 0 and iv_c2.untestable == 36
    iv_c6 = res["IV-C.6"]            # five metrics; two are start errors
    assert iv_c6.untestable == 2 / 5 * (iv_c6.total + iv_c6.untestable)
    assert iv_c6.verdict == "reproduced"   # the other three hold
    assert res["V-A.5"].verdict == "untestable"


def test_exact_ties_are_untestable():
    res = _results(_plain(1.0))       # Z-FL equal to FL, FL-Type 2 …
    assert res["IV-C.1"].verdict == "untestable"


def test_controllers_that_do_not_track_are_uninformative():
    """Every controller's path over ground set to 1 % of the reference's:
    every comparison is uninformative, however it would come out."""
    def stand_still(s, c, n, m, v):
        return np.full(v.shape, 1e-4) if m == "mean_v_ground" else v

    res = _results(_context(0.8, override=stand_still))
    for cid in ("IV-C.1", "IV-D.1", "V-A.3", "V-A.5"):
        assert res[cid].verdict == "uninformative", res[cid].statistic
        assert res[cid].total == 0 and res[cid].uninformative > 0


def test_one_side_tracking_is_a_real_difference():
    """Only Z-FL stands still: its comparisons still count (a controller
    that tracks against one that does not)."""
    def zfl_still(s, c, n, m, v):
        return np.full(v.shape, 1e-4) if (c == "zfl" and
                                          m == "mean_v_ground") else v

    res = _results(_context(0.8, override=zfl_still))
    iv_c1 = res["IV-C.1"]
    assert iv_c1.uninformative == 0 and iv_c1.total == 24


def test_the_tracking_criterion_is_half_the_reference_path():
    ctx = _plain(1.0)
    # circle (eq. 24): radius 1 m, parameter rate 0.3 rad/s, 25 s; the
    # path over the samples is the sum of chords 2 sin(w h / 2)
    for cfg, h in (("sim", 0.05), ("real_robot", 1.0)):
        duration, length = ctx._paths[cfg, "circle"]
        assert duration == pytest.approx(25.0)
        assert length == pytest.approx(25.0 / h * 2 * math.sin(0.3 * h / 2),
                                       rel=1e-12)
    length = 7.5
    assert rule.tracks(0.5 * length, length)
    assert not rule.tracks(0.499 * length, length)
    assert rule.tracks(None, length) is None


def test_claims_markdown_states_the_rule_and_marks_left_out(tmp_path):
    ctx = _plain(1.0)
    path = claims.write_markdown(tmp_path / "claims.md",
                                 claims.evaluate(ctx), ctx)
    text = path.read_text(encoding="utf-8")
    assert "publishes no numbers" in text
    assert "untestable" in text and "∅" in text
