"""The optional hooks a controller or plant may offer, as ``typing.Protocol``.

A controller is any python-control ``NonlinearIOSystem`` with inputs
``xr, yr, x, y, theta`` and outputs ``v, omega``; a plant, any with inputs
``v, omega, dwr, dwl`` and outputs ``x, y, theta``. Beyond that the
simulation and the experiments look for a few attributes by name (duck
typing); these protocols write them down, so that a system of your own
can offer them and a type checker can see what is meant.

>>> import zfl_analysis as zfl
>>> from zfl_analysis.systems.protocols import HasFuzzyMap, HasStateFromPose
>>> isinstance(zfl.controller("zfl"), HasFuzzyMap)
True
>>> isinstance(zfl.unicycle(dt=0.05), HasStateFromPose)
False
"""
from typing import Protocol, runtime_checkable

__all__ = ["HasInitialState", "HasRunStatistics", "HasFuzzyMap",
           "HasStateFromPose", "HasBatch", "HasRecordedFiring",
           "check_records_firing"]


@runtime_checkable
class HasInitialState(Protocol):
    """A controller with internal state that starts somewhere else than 0.

    :meth:`zfl_analysis.simulation.ClosedLoop.initial_state` uses it
    (e.g. FL-PID's previous errors, NMPC's warm start); default zeros.
    """

    initial_state: object       # array_like, shape (nstates,)


@runtime_checkable
class HasRunStatistics(Protocol):
    """A controller that reports numbers besides the tracking metrics.

    :func:`zfl_analysis.run` adds the numbers of
    ``run_statistics(response)`` to the run's metrics (e.g. NMPC's solver
    failures and solve times) and keeps all of it, per-step records
    included, in ``RunResult.statistics``.
    """

    def run_statistics(self, response):
        """``{name: value}`` read from the run's ``TimeResponseData``:
        numbers (metrics) and anything else (e.g. per-step statuses)."""


@runtime_checkable
class HasFuzzyMap(Protocol):
    """A controller built on a static fuzzy map of ``(D, phi_e)``.

    The analysis (control surfaces, describing functions) and the run's
    ``info`` read ``fuzzy_map`` (a :class:`~zfl_analysis.FuzzyMap`).
    """

    fuzzy_map: object


@runtime_checkable
class HasStateFromPose(Protocol):
    """A plant whose state is not the pose ``(x, y, theta)`` itself.

    :meth:`~zfl_analysis.simulation.ClosedLoop.initial_state` calls
    ``state_from_pose(pose)`` (e.g. the MuJoCo plant's whole integration
    state); a plant without it has the pose as its state.
    """

    def state_from_pose(self, pose):
        """The plant's state vector for a pose ``(x, y, theta)``."""


@runtime_checkable
class HasBatch(Protocol):
    """A block that evaluates N loops in lock-step (:func:`zfl_analysis.run_batch`).

    ``batch(n, params)`` does the set-up once (vectorised closures,
    per-loop records) and returns an object with ``output(t, X, U) -> (n,
    noutputs)`` and ``dynamics(t, X, U) -> (n, nstates)`` (called only if
    the block has states) on ``X`` of shape ``(n, nstates)`` and ``U`` of
    shape ``(n, ninputs)``, and optionally ``run_statistics(i, response)``
    (what the block's own ``run_statistics(response)`` reports for loop
    i). ``params`` is a sequence of n dicts: for loop i, what
    python-control would pass the block (its params, then the
    interconnect's, then the run's). Row i must equal the per-run call
    ``output(t, X[i], U[i], params[i])`` to 1e-12 (bit for bit where the
    same floating-point operations are done; docs/method.md names the
    differences). A block without ``batch`` is evaluated row by row
    (:class:`zfl_analysis.systems.batch.RowwiseBatch`).
    """

    def batch(self, n, params):
        """The lock-step evaluator of this block for `n` loops."""


@runtime_checkable
class HasRecordedFiring(Protocol):
    """A controller whose rule activations a run can record.

    ``zfl.run(..., record_firing=True)`` (and ``zfl.run_batch``) calls
    ``recorded_firing(response, params)`` after the run: the activations
    at every step, recomputed from the run's ``TimeResponseData`` (the
    simulation is not touched; docs/method.md §19). The static fuzzy
    controllers return a :class:`~zfl_analysis.fuzzy.firing.RuleFiring`,
    FL-PID a dict of them, one per loop.
    """

    def recorded_firing(self, response, params=None):
        """The run's activations (``values`` of shape ``(T, n_rules)``)."""


def check_records_firing(controller):
    """Refuse, before a run, a controller that cannot record activations.

    Raises
    ------
    ValueError
        Naming the controller.
    """
    if not callable(getattr(controller, "recorded_firing", None)):
        raise ValueError(
            "record_firing needs a controller with rules (zfl, fl1, fl2, "
            "flpid or zfl.fuzzy_controller(...)); controller "
            f"{getattr(controller, 'name', controller)!r} has none "
            "(no recorded_firing(response, params) method)")
