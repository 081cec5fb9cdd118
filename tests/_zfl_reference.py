"""Shared by the Z-FL inference tests: a hand implementation of spec section 3.

A straightforward implementation of the whole algorithm (index
coordinates, A* spread interpolation, 11 alpha-levels, Euclidean
combination, f = delta**-p with the exact-match rule, normalisation,
P(B*) P(R*)) written here from the spec with loops and NumPy; it uses
nothing from the package.  Table 1 and the membership functions are
written here and in ``tests/_rulefiles.py`` from spec sections 1.2 and 2.
Also the spec's constants (P(U), the reliability triangles, 11 alpha
levels), random test points, the rule-number grid of a loaded rule base,
and the ``rb`` fixture (the shipped rule base at omega_max = 6 rad/s),
which the test modules import by its bound name ``rb_fixture``.
"""
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import load_rule_base

from _rulefiles import D_CORES, D_TERMS, PHI_CORES, PHI_TERMS, table_values

W6 = 6.0
ALPHAS = [i / 10 for i in range(11)]
P_U = (0.7 + 4 * 0.85 + 1.0) / 6            # 0.85
TRI_U = (0.7, 0.85, 1.0)
TRI_A = (0.9, 1.0, 1.0)
TRI_ONE = (1.0, 1.0, 1.0)

# ------------------------------------------------- spec Table 1 (§1.2, §2)
V_TRI = {"O": (-0.125, 0, 0.125), "SL": (0.125, 0.25, 0.375),
         "F": (0.375, 0.5, 0.625)}
W_TRI = {"N": (-1.25, -1, -0.75), "SN": (-0.75, -0.5, -0.25),
         "O": (-0.25, 0, 0.25), "SP": (0.25, 0.5, 0.75), "P": (0.75, 1, 1.25)}


# -------------------------------------------------------- hand reference
def hand_index(x, cores):
    """Spec §3.1: clip, cell k, position s; returns (u, k, s)."""
    n = len(cores)
    x = min(max(x, cores[0]), cores[-1])
    k = 0
    for i in range(n):
        if cores[i] <= x:
            k = i
    k = min(max(k, 0), n - 2)
    s = (x - cores[k]) / (cores[k + 1] - cores[k])
    return k + s, k, s


def hand_spreads(n, tris=None, cores=None):
    """Left/right spreads of the terms in index coordinates: 1 for interior
    sides, 0 for a shoulder's outer side (Ruspini); for other triangles
    (vertices inside the universe) the index coordinates of their feet."""
    if tris is None:
        left = [0.0] + [1.0] * (n - 1)
        right = [1.0] * (n - 1) + [0.0]
        return left, right
    left = [k - hand_index(t[0], cores)[0] for k, t in enumerate(tris)]
    right = [hand_index(t[2], cores)[0] - k for k, t in enumerate(tris)]
    return left, right


def hand_observation(x, cores, tris=None):
    """Spec §3.2: A* = (u - l, u, u + r) with interpolated spreads."""
    u, k, s = hand_index(x, cores)
    left, right = hand_spreads(len(cores), tris, cores)
    l_ = (1 - s) * left[k] + s * left[k + 1]
    r_ = (1 - s) * right[k] + s * right[k + 1]
    return (u - l_, u, u + r_)


def hand_terms(n, tris=None, cores=None):
    left, right = hand_spreads(n, tris, cores)
    return [(k - left[k], float(k), k + right[k]) for k in range(n)]


def hand_distance(a, b):
    """Spec §3.3: mean over the 11 levels of (|dL| + |dU|) / 2."""
    total = 0.0
    for al in ALPHAS:
        la, ua = a[0] + al * (a[1] - a[0]), a[2] - al * (a[2] - a[1])
        lb, ub = b[0] + al * (b[1] - b[0]), b[2] - al * (b[2] - b[1])
        total += 0.5 * (abs(la - lb) + abs(ua - ub))
    return total / len(ALPHAS)


def hand_zfl(D, phi_deg, p, w_max=W6, p_u=P_U, obs_rel=TRI_U,
             ante_rel=(TRI_U, TRI_U), G=None, cons_rel=None,
             return_weights=False, d_tris=None, phi_tris=None):
    """The whole of spec §3 for one observation (D [m], phi_e [deg]).

    ante_rel: the antecedent reliability triangles of D and phi_e terms;
    cons_rel: GMIR of each rule's consequent reliability, (17, 9, 2) (default
    p_u everywhere).
    """
    G = table_values(w_max) if G is None else G
    obs_d = hand_observation(D, D_CORES, d_tris)
    obs_p = hand_observation(phi_deg, PHI_CORES, phi_tris)
    dd = [hand_distance(obs_d, t) for t in hand_terms(9, d_tris, D_CORES)]
    dp = [hand_distance(obs_p, t)
          for t in hand_terms(17, phi_tris, PHI_CORES)]
    dr_d = hand_distance(obs_rel, ante_rel[0])
    dr_p = hand_distance(obs_rel, ante_rel[1])
    d_rel = math.sqrt(dr_d ** 2 + dr_p ** 2)
    delta = np.empty((17, 9))
    for a in range(17):
        for b in range(9):
            delta[a, b] = math.sqrt(dd[b] ** 2 + dp[a] ** 2) + d_rel
    if delta.min() <= 1e-12:
        f = (delta <= 1e-12).astype(float)
    else:
        f = delta ** (-float(p))
    f = f / f.sum()
    if return_weights:
        return f
    rel = np.full((17, 9, 2), p_u) if cons_rel is None else cons_rel
    pb = [(f * G[:, :, o]).sum() for o in range(2)]
    pr = [(f * rel[:, :, o]).sum() for o in range(2)]
    v = min(max(pb[0] * pr[0], 0.0), 0.5)
    w = min(max(pb[1] * pr[1], -w_max), w_max)
    return v, w


def random_points(rng, n):
    """(D [m], phi_e [rad]) over the universes and a little beyond in D.

    D >= 0 (a negative distance is an error) and phi_e inside (-pi, pi)
    (beyond, the map wraps it: tests/test_maps.py), so that the hand
    implementation, which clips, sees what the map sees.
    """
    D = rng.uniform(0.0, 2.7, n)
    phi = rng.uniform(-math.pi, math.pi, n)
    near = rng.uniform(0, 0.3, n // 4), rng.uniform(-0.4, 0.4, n // 4)
    return np.column_stack([np.concatenate([D, near[0]]),
                            np.concatenate([phi, near[1]])])


def rule_index(rb):
    """(17, 9) array: rule number of (phi_e term a, D term b)."""
    idx = np.full((17, 9), -1)
    for i, (b, a) in enumerate(rb.antecedents):
        assert rb.inputs[0].term_names[b] == D_TERMS[b]
        assert rb.inputs[1].term_names[a] == PHI_TERMS[a]
        idx[a, b] = i
    assert np.all(idx >= 0)
    return idx


@pytest.fixture(scope="module", name="rb")
def rb_fixture():
    return load_rule_base(scales={"omega_max": W6})
