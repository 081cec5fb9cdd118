"""What every perturbation shares: declaration checks, seeded draws, windows.

A perturbation is declared as a frozen dataclass (its parameters checked
in ``__post_init__``, an error naming the perturbation, the field and
the value) and built by :meth:`Perturbation.block` into a python-control
``NonlinearIOSystem`` that :func:`zfl_analysis.closed_loop` inserts into
the loop: a *measurement* block between the plant's pose and the
controller, or an *actuator* block between the controller's command and
the plant.

Randomness is a pure function of the run's seed (the run-time parameter
:data:`SEED_PARAM`, which :func:`zfl_analysis.run` and
:func:`zfl_analysis.run_batch` set to the run's seed), of a salt fixed by
the block's kind and position in the loop, and of the step index
``k = round(t / dt)``: :class:`SeededDraws` generates the draws in fixed
chunks of :data:`CHUNK` steps, each from its own
``numpy.random.SeedSequence([seed, salt, chunk])``, so a run and every
row of a lock-step batch with the same seed see the same numbers, in
whatever order the steps are evaluated.
"""
import math
import numbers
import zlib
from dataclasses import dataclass

import numpy as np

__all__ = ["Perturbation", "SeededDraws", "SEED_PARAM", "CHUNK",
           "MEASUREMENT", "ACTUATOR", "PLANT", "check_number", "check_window",
           "step_index", "salt"]

#: The run-time parameter every random block reads its seed from.
SEED_PARAM = "perturbation_seed"
#: Steps of draws generated at once (a chunk has its own seed sequence).
CHUNK = 256
#: Where a perturbation sits in the loop.
MEASUREMENT, ACTUATOR, PLANT = "measurement", "actuator", "plant"


def check_number(value, where, *, low=None, high=None, open_low=False,
                 open_high=False, integer=False, allow_inf=False):
    """`value` as a float (or int), refused with a message naming `where`.

    Parameters
    ----------
    value : object
    where : str
        E.g. ``"Dropout.p"``.
    low, high : float, optional
        Bounds, closed unless `open_low` / `open_high`.
    integer : bool
        Require an integer (returns an int).
    allow_inf : bool
        Accept ``+inf`` (a window that never ends).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{where} must be a number, got {value!r}")
    if integer:
        if not isinstance(value, numbers.Integral):
            raise TypeError(f"{where} must be an integer, got {value!r}")
        value = int(value)
    else:
        value = float(value)
        if math.isnan(value) or (math.isinf(value)
                                 and not (allow_inf and value > 0)):
            raise ValueError(f"{where} must be finite, got {value!r}")
    bad = ((low is not None and (value <= low if open_low else value < low))
           or (high is not None
               and (value >= high if open_high else value > high)))
    if bad:
        lo = "" if low is None else ("(" if open_low else "[") + f"{low:g}"
        hi = "" if high is None else f"{high:g}" + (")" if open_high else "]")
        raise ValueError(f"{where} = {value!r} is out of range: it must be in"
                         f" {lo or '(-inf'}, {hi or 'inf)'}")
    return value


def check_window(owner, start, stop):
    """``(start, stop)`` in s, checked: ``0 <= start < stop <= inf``."""
    start = check_number(start, f"{owner}.start", low=0.0)
    stop = check_number(stop, f"{owner}.stop", low=0.0, allow_inf=True)
    if not stop > start:
        raise ValueError(f"{owner}: the window needs start < stop, got "
                         f"start = {start!r} s, stop = {stop!r} s")
    return start, stop


def step_index(t, dt):
    """The sample index ``k = round(t / dt)`` of time `t` (s)."""
    return int(round(t / dt))


def salt(kind, position):
    """A stable integer naming a block's kind and position in its loop."""
    return (zlib.crc32(kind.encode()) << 8) + int(position)


def _seed(params, who):
    seed = params.get(SEED_PARAM, 0)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) \
            or seed < 0:
        raise ValueError(f"{who}: params[{SEED_PARAM!r}] must be a "
                         f"non-negative integer (the run's seed), got "
                         f"{seed!r}")
    return int(seed)


class SeededDraws:
    """Per-step draws of one block, a pure function of ``(seed, k)``.

    Parameters
    ----------
    salt : int
        The block's :func:`salt`.
    chunk : callable
        ``chunk(rng, previous) -> (CHUNK, width) ndarray``: one chunk of
        draws from `rng`; `previous` is the last row of the chunk before
        (None for the first), for draws with memory (a Markov chain).

    Notes
    -----
    The tables are cached by seed (a cache keyed on values: the outputs
    that read it stay pure functions of their arguments).
    """

    def __init__(self, salt, chunk):
        self.salt, self._chunk = salt, chunk
        self._tables = {}

    def table(self, seed, k):
        """The draws of `seed` for steps ``0..k`` at least, ``(K, width)``."""
        table = self._tables.get(seed)
        while table is None or len(table) <= k:
            c = 0 if table is None else len(table) // CHUNK
            rng = np.random.default_rng(
                np.random.SeedSequence([seed, self.salt, c]))
            part = self._chunk(rng, None if table is None else table[-1])
            table = part if table is None else np.concatenate([table, part])
            table.flags.writeable = False
            self._tables[seed] = table
        return table

    def row(self, params, who, k):
        """Step `k`'s draws for the seed in `params`, a 1-D array."""
        return self.table(_seed(params, who), k)[k]

    def rows(self, seeds, k):
        """Step `k`'s draws of several seeds, ``(n, width)``."""
        return np.stack([self.table(s, k)[k] for s in seeds])


@dataclass(frozen=True)
class Perturbation:
    """Base of every perturbation declaration.

    Subclasses set ``kind`` (a short name, also the block's default
    name), ``stage`` (:data:`MEASUREMENT`, :data:`ACTUATOR` or
    :data:`PLANT`) and ``random`` (whether the block reads
    :data:`SEED_PARAM`), and implement :meth:`block`.
    """

    kind = "perturbation"
    stage = MEASUREMENT
    random = False

    def block(self, dt, name, position, geometry=None):
        """The python-control system of this perturbation in a loop.

        Parameters
        ----------
        dt : float
            The loop's sample time, s.
        name : str
            The block's (unique) name in the loop.
        position : int
            Its position among the loop's perturbations (the draws' salt).
        geometry : WheelGeometry, optional
            The plant's wheel geometry (actuator blocks).
        """
        raise NotImplementedError

    def describe(self):
        """``kind(field=value, ...)`` for tables and errors."""
        fields = ", ".join(f"{k}={v!r}" for k, v in vars(self).items())
        return f"{self.kind}({fields})"
