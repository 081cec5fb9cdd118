"""Rule bases with moved term cores: :func:`with_cores`, :func:`warped_cores`.

The paper publishes no membership-function parameters, so every verdict
depends on the cores this project chose (``docs/method.md`` §2). Tuning and
the sensitivity sweeps move them through one parameterisation that keeps
what the table needs:

- **ordered** terms: a strictly increasing map of the cores;
- the **universe** unchanged: the end cores stay where they are;
- **symmetric** inputs stay symmetric: for a universe symmetric about 0
  (phi_e on [-180, 180] deg) the map acts on ``|core|`` and keeps the sign;
- the **Ruspini** partition: each term's feet are its neighbours' cores.

:func:`warped_cores` is the one-number family used by the tuner: core
``c`` on ``[lo, hi]`` (or ``|c|`` on ``[0, hi]`` for a symmetric input)
goes to ``lo + (hi - lo) * ((c - lo) / (hi - lo)) ** gamma``: gamma > 1
moves the inner cores towards the centre of the table (zero heading error,
zero distance — a steeper map near the origin, a higher loop gain),
gamma < 1 away from it.
"""
import numpy as np

from .rules import RuleBase, RuleBaseError
from .variables import LinguisticVariable

__all__ = ["warped_cores", "with_cores", "with_warped_cores", "core_warp_key"]


def _symmetric(cores):
    return bool(np.allclose(cores, -cores[::-1], rtol=0, atol=1e-12))


def warped_cores(cores, gamma):
    """Cores moved by the power warp of the module docstring.

    Parameters
    ----------
    cores : array_like, shape (n,)
        Strictly increasing term cores.
    gamma : float
        Warp exponent, > 0; 1 returns the cores unchanged.

    Returns
    -------
    ndarray, shape (n,)
        Strictly increasing, with the same end cores (and the same symmetry
        about 0).

    Examples
    --------
    >>> warped_cores([0.0, 0.5, 1.0], 2.0)
    array([0.  , 0.25, 1.  ])
    >>> warped_cores([-10.0, -5.0, 0.0, 5.0, 10.0], 2.0)
    array([-10. ,  -2.5,   0. ,   2.5,  10. ])
    """
    c = np.asarray(cores, dtype=float)
    gamma = float(gamma)
    if not (np.isfinite(gamma) and gamma > 0):
        raise ValueError(f"core warp gamma must be finite and > 0, got "
                         f"{gamma!r}")
    if c.ndim != 1 or c.size < 2 or not np.all(np.isfinite(c)) or not np.all(
            np.diff(c) > 0):
        raise ValueError(f"cores must be finite and strictly increasing, "
                         f"got {c.tolist()}")
    if _symmetric(c):
        hi = c[-1]
        out = np.sign(c) * hi * (np.abs(c) / hi) ** gamma
        out[np.abs(c) <= 1e-12 * hi] = 0.0
    else:
        lo, hi = c[0], c[-1]
        out = lo + (hi - lo) * ((c - lo) / (hi - lo)) ** gamma
    out[0], out[-1] = c[0], c[-1]
    if not np.all(np.diff(out) > 0):
        # a warp so strong that two inner cores round together
        raise ValueError(f"core warp gamma = {gamma} merges cores "
                         f"{c.tolist()} (too far from 1)")
    return out


def core_warp_key(core_warp):
    """A core warp in its one hashable form: sorted ``(input, gamma)`` pairs.

    The run-time parameter ``core_warp`` of a fuzzy map
    (:func:`zfl_analysis.maps.fuzzy_map`) is kept in this form, so that
    equal warps are one cache key (a dict is not hashable) and a batch
    groups them.

    Parameters
    ----------
    core_warp : None, dict of str -> float, or sequence of (str, float)
        Warp exponent by input name (e.g. ``{"phi_e": 1.3}``); each finite
        and > 0. None or empty: no warp.

    Returns
    -------
    tuple of (str, float) or None
        None for no warp (an exponent of 1 is kept: the warp's arithmetic
        may move a core by an ulp, and a warped map is what it names).

    Raises
    ------
    TypeError, ValueError
        For another type, a non-string name, or an exponent that is not a
        finite positive number (naming it).

    Examples
    --------
    >>> core_warp_key({"phi_e": 1.3, "D": 1})
    (('D', 1.0), ('phi_e', 1.3))
    >>> core_warp_key({}) is None
    True
    """
    if core_warp is None:
        return None
    if isinstance(core_warp, dict):
        items = list(core_warp.items())
    elif isinstance(core_warp, (tuple, list)) and all(
            isinstance(p, (tuple, list)) and len(p) == 2 for p in core_warp):
        items = [tuple(p) for p in core_warp]
    else:
        raise TypeError(f"core_warp must be a dict of input name -> warp "
                        f"exponent, e.g. {{'phi_e': 1.3}}, got {core_warp!r}")
    out = {}
    for name, gamma in items:
        if not isinstance(name, str):
            raise TypeError(f"core_warp: input names must be strings, got "
                            f"{name!r}")
        if isinstance(gamma, bool) or not isinstance(
                gamma, (int, float, np.integer, np.floating)):
            raise TypeError(f"core_warp[{name!r}] must be a number, got "
                            f"{gamma!r}")
        g = float(gamma)
        if not (np.isfinite(g) and g > 0):
            raise ValueError(f"core_warp[{name!r}] must be finite and > 0, "
                             f"got {gamma!r}")
        out[name] = g
    if not out:
        return None
    return tuple(sorted(out.items()))


def _ruspini(cores):
    c = np.asarray(cores, dtype=float)
    left = np.concatenate([[c[0]], c[:-1]])
    right = np.concatenate([c[1:], [c[-1]]])
    return np.stack([left, c, right], axis=1)


def with_cores(rule_base, **cores):
    """A copy of `rule_base` with some inputs' term cores replaced.

    Parameters
    ----------
    rule_base : RuleBase
        Every input named must be a Ruspini partition
        (:meth:`LinguisticVariable.is_ruspini`).
    **cores : array_like
        New cores by input name (e.g. ``D=[...]``, in the input's unit);
        strictly increasing, one per term. The triangles are rebuilt as a
        Ruspini partition on them.

    Returns
    -------
    RuleBase
        Same rules, consequents and reliabilities.

    Raises
    ------
    RuleBaseError
        For an unknown input, a non-Ruspini input, or cores that are not
        strictly increasing or not one per term (naming the input).
    """
    known = {v.name: v for v in rule_base.inputs}
    unknown = sorted(set(cores) - set(known))
    if unknown:
        raise RuleBaseError(f"{rule_base.source}: no input {unknown}; "
                            f"inputs: {sorted(known)}")
    inputs = []
    for var in rule_base.inputs:
        if var.name not in cores:
            inputs.append(var)
            continue
        new = np.asarray(cores[var.name], dtype=float)
        if not var.is_ruspini():
            raise RuleBaseError(f"{rule_base.source}: input {var.name!r} is "
                                "not a Ruspini partition; its cores cannot "
                                "be moved alone")
        if new.shape != (var.n_terms,) or not np.all(np.isfinite(new)) or \
                not np.all(np.diff(new) > 0):
            raise RuleBaseError(
                f"{rule_base.source}: input {var.name!r} needs "
                f"{var.n_terms} finite, strictly increasing cores, got "
                f"{np.asarray(cores[var.name]).tolist()}")
        inputs.append(LinguisticVariable(
            var.name, var.term_names, _ruspini(new), unit=var.unit,
            description=var.description, reliability=var.reliability))
    return RuleBase(tuple(inputs), rule_base.outputs, rule_base.antecedents,
                    rule_base.consequents, rule_base.reliability,
                    rule_base.antecedent_reliability,
                    rule_base.consequent_reliability, name=rule_base.name,
                    source=rule_base.source, labels=rule_base.labels)


def with_warped_cores(rule_base, **gammas):
    """:func:`with_cores` with each named input's cores moved by
    :func:`warped_cores` (e.g. ``with_warped_cores(rb, phi_e=1.3)``)."""
    known = {v.name: v for v in rule_base.inputs}
    unknown = sorted(set(gammas) - set(known))
    if unknown:
        raise RuleBaseError(f"{rule_base.source}: no input {unknown}; "
                            f"inputs: {sorted(known)}")
    warped = with_cores(rule_base, **{
        name: warped_cores(known[name].cores, g) for name, g in
        gammas.items()})
    note = ", ".join(f"{k} x^{float(g):g}" for k, g in gammas.items())
    return RuleBase(warped.inputs, warped.outputs, warped.antecedents,
                    warped.consequents, warped.reliability,
                    warped.antecedent_reliability,
                    warped.consequent_reliability, name=warped.name,
                    source=f"{rule_base.source} (cores warped: {note})",
                    labels=warped.labels)
