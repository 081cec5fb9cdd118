"""The perturbation kinds of the robustness grid, and their levels.

A :class:`Kind` turns a level (a number in the kind's unit) into what a
run needs: loop perturbations (:mod:`zfl_analysis.perturbations`) and/or
controller options. The second is the hook for kinds that are not loop
blocks (a sparse rule base, Z-FL's reliability following the
measurement): such a kind returns options and no perturbations, and the
grid runs it the same way. :func:`register_kind` adds one.
"""
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

from ... import perturbations as zp
from ...fuzzy import load_rule_base, sparsify

__all__ = ["Kind", "KINDS", "register_kind", "kind", "available_kinds",
           "UNRELIABLE_DATA", "RELIABILITY_BY_AGE", "sparse_table1"]


@dataclass(frozen=True)
class Kind:
    """One perturbation kind of the grid.

    Attributes
    ----------
    name : str
        Column value in the tables (``pose_noise``, ...).
    title : str
        For figures and the summary.
    level_label : str
        The level's meaning and unit (the x axis).
    levels : tuple of float
        The grid's levels, increasing; level 0 is the unperturbed run,
        shared by every kind.
    make : callable
        ``make(level) -> (perturbations, options)``: a list of
        declarations for the loop and a dict of controller options.
    unreliable_data : bool
        Whether the kind makes the *information* unreliable (measurement
        noise, dropouts, delay) rather than the actuators; these kinds
        make the headline verdict of the summary.
    controllers : tuple of str or None
        The controllers the kind applies to (its options are theirs: a
        sparse rule base for the rule-based maps, Z-FL's reliability
        path); None: every controller of the design.
    """

    name: str
    title: str
    level_label: str
    levels: tuple
    make: Callable
    unreliable_data: bool = True
    controllers: tuple = None

    def applies_to(self, controller):
        """Whether the grid runs `controller` under this kind."""
        return self.controllers is None or controller in self.controllers

    def __call__(self, level):
        perts, options = self.make(level)
        return tuple(perts), dict(options)


def _noise(level):
    return [zp.MeasurementNoise(sigma=(level, level, 2.0 * level))], {}


def _dropout(level):
    return [zp.Dropout(p=level, mean_burst=3.0)], {}


def _delay(level):
    return [zp.Delay(k=int(level))], {}


#: Z-FL's observation reliability by the measurement's age (samples since
#: the last received pose): "A" fresh, "U" one missed, "S" older
#: (docs/method.md §5c).
RELIABILITY_BY_AGE = ("A", "U", "S")


def _dropout_by_age(level):
    return ([zp.Dropout(p=level, mean_burst=3.0)],
            {"reliability_by_age": RELIABILITY_BY_AGE})


@lru_cache(maxsize=None)
def sparse_table1(removed, seed=0):
    """Table 1 with the share `removed` of its 153 cells removed at random
    (:func:`zfl_analysis.fuzzy.sparsify`, draw `seed`), at the shipped
    omega_max (6 rad/s)."""
    return sparsify(load_rule_base(scales={"omega_max": 6.0}),
                    keep=round(1.0 - removed, 6), seed=seed)


def _sparse(level):
    return [], {"rule_base": sparse_table1(level)}


def _gain(level):
    return [zp.WheelGain(wheel="left", gain=1.0 - level)], {}


def _stuck(level):
    return [zp.WheelStuck(wheel="right", start=2.0, stop=2.0 + level)], {}


_KINDS = {}


def register_kind(k):
    """Add (or replace) a :class:`Kind` of the grid."""
    if not isinstance(k, Kind):
        raise TypeError(f"register_kind needs a Kind, got {k!r}")
    if not k.levels or any(b <= a for a, b in zip(k.levels, k.levels[1:])) \
            or k.levels[0] <= 0:
        raise ValueError(f"kind {k.name!r}: levels must be positive and "
                         f"increasing, got {k.levels!r}")
    _KINDS[k.name] = k
    return k


for _k in (
        Kind("pose_noise", "Pose-measurement noise",
             "σ of x and y, m (σ of θ: twice it, rad)",
             (0.01, 0.02, 0.05, 0.1), _noise),
        Kind("dropout", "Lost pose updates (bursts, mean 3 samples)",
             "share of samples lost", (0.2, 0.4, 0.6, 0.75), _dropout),
        Kind("delay", "Measurement delay", "delay, samples of h = 0.05 s",
             (1, 2, 4, 8), _delay),
        Kind("wheel_gain", "Weak left wheel", "loss of the left wheel's gain",
             (0.1, 0.25, 0.5, 0.75), _gain, unreliable_data=False),
        Kind("wheel_stuck", "Right wheel stuck from t = 2 s",
             "time stuck, s", (0.5, 1.0, 2.0, 4.0), _stuck,
             unreliable_data=False),
        # Z-FL alone: the same dropouts (same draws: a draw is a function of
        # the seed, the block and the sample) with its reliability by age;
        # compared with Z-FL's own dropout rows in the summary
        Kind("dropout_reliability", "Lost pose updates, Z-FL's observation "
             "reliability by the measurement's age (A, U, S)",
             "share of samples lost", (0.2, 0.4, 0.6, 0.75), _dropout_by_age,
             unreliable_data=False, controllers=("zfl",)),
        Kind("sparse_rules", "Sparse rule base (Table 1's cells removed at "
             "random, draw 0)", "share of Table 1's cells removed",
             (0.25, 0.5, 0.75, 0.9), _sparse, unreliable_data=False,
             controllers=("zfl", "fl1", "fl2"))):
    register_kind(_k)
del _k


def available_kinds():
    """Names of the registered kinds, in registration order."""
    return tuple(_KINDS)


def kind(name):
    """The registered :class:`Kind` `name` (error naming the choices)."""
    try:
        return _KINDS[name]
    except KeyError:
        raise ValueError(f"unknown perturbation kind {name!r}; choose from "
                         f"{', '.join(_KINDS)}") from None


#: Kinds registered here (default grid).
KINDS = available_kinds()
#: Of those, the kinds that make the measurement unreliable.
UNRELIABLE_DATA = tuple(k for k in KINDS if _KINDS[k].unreliable_data)
