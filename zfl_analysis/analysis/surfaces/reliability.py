"""How changing rule reliabilities (S, U, A) reshapes the Z-FL surface."""
from dataclasses import dataclass, replace

import numpy as np

from .grid import ControlSurface, control_surface, surface_difference

__all__ = ["select_rules", "ReliabilityEffect", "reliability_effect"]


def select_rules(rule_base, **terms):
    """Indices of the rules whose antecedent terms match.

    Parameters
    ----------
    rule_base : RuleBase
    **terms : str or sequence of str
        Input name -> term name(s), e.g. ``phi_e="OFF"`` or
        ``phi_e=("TVSN", "TVSP"), D="F"``. Inputs not given match any term.

    Returns
    -------
    list of int

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> rb = zfl.fuzzy_map("zfl").rule_base
    >>> len(zfl.analysis.select_rules(rb, phi_e="OFF"))
    9
    """
    names = rule_base.input_names
    mask = np.ones(rule_base.n_rules, dtype=bool)
    for name, wanted in terms.items():
        if name not in names:
            raise ValueError(f"unknown input {name!r}; inputs are "
                             + ", ".join(names))
        var = rule_base.inputs[names.index(name)]
        wanted = (wanted,) if isinstance(wanted, str) else tuple(wanted)
        idx = [var.term_index(t) for t in wanted]
        mask &= np.isin(rule_base.antecedents[:, names.index(name)], idx)
    return [int(i) for i in np.flatnonzero(mask)]


@dataclass(frozen=True, eq=False)
class ReliabilityEffect:
    """The Z-FL surface before and after changing some reliabilities.

    Attributes
    ----------
    base, modified, difference : ControlSurface
        ``difference = modified - base``.
    consequent, antecedent : dict
        The changes (rule index -> reliability name).
    labels : list of str
        Labels of the changed rules.
    """

    base: ControlSurface
    modified: ControlSurface
    difference: ControlSurface
    consequent: dict
    antecedent: dict
    labels: list


def reliability_effect(consequent=None, antecedent=None, *, output="omega",
                       D=None, phi_e=None, rule_base=None, **map_options):
    """How changing rule reliabilities (S, U, A) reshapes the Z-FL surface.

    Parameters
    ----------
    consequent, antecedent : dict, optional
        Rule index -> reliability name (``"S"``, ``"U"``, ``"A"``), as for
        :meth:`~zfl_analysis.fuzzy.RuleBase.with_reliability`; use
        :func:`select_rules` to pick rules by term.
    output : {"omega", "v"}, default "omega"
    D, phi_e : array_like, optional
        Grid (see :func:`control_surface`).
    rule_base : RuleBase, str or Path, optional
        Starting rule base (default the paper's Table 1).
    **map_options
        Other :func:`zfl_analysis.fuzzy_map` options (``p``,
        ``omega_max``, ``observation_reliability``).

    Returns
    -------
    ReliabilityEffect

    Notes
    -----
    Z-FL's output is ``P(B*) * P(R*)`` with ``P(R*)`` the weight-averaged
    GMIR of the consequent reliabilities, so a consequent reliability
    scales the pull of its rule on the output (P(S) = 0.5, P(U) = 0.85,
    P(A) = 0.983); an antecedent reliability other than the observation's
    (U) adds a reliability distance to that rule and weakens it everywhere.
    """
    from ...maps import fuzzy_map

    base_map = fuzzy_map("zfl", rule_base=rule_base, **map_options)
    rb = base_map.rule_base
    consequent, antecedent = dict(consequent or {}), dict(antecedent or {})
    if not consequent and not antecedent:
        raise ValueError("give at least one reliability change "
                         "(consequent= or antecedent=)")
    for i in list(consequent) + list(antecedent):
        if not 0 <= int(i) < rb.n_rules:
            raise ValueError(f"rule index {i} out of range 0..{rb.n_rules - 1}")
    modified_rb = rb.with_reliability(consequent=consequent,
                                      antecedent=antecedent)
    # the modified rule base keeps the base map's scale (RuleBase rule)
    options = {k: v for k, v in map_options.items() if k != "omega_max"}
    mod_map = fuzzy_map("zfl", rule_base=modified_rb, **options)
    base = control_surface(base_map, D, phi_e, output)
    mod = control_surface(mod_map, D, phi_e, output)
    mod = replace(mod, name="zfl (modified reliabilities)")
    changed = sorted(set(consequent) | set(antecedent))
    return ReliabilityEffect(
        base, mod, surface_difference(mod, base, "modified - base"),
        consequent, antecedent, [rb.labels[i] for i in changed])
