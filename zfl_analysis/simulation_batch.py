"""The lock-step batch simulator: N closed loops, one vectorised step.

:class:`FusedBatchLoop` is the per-run fused loop of
:mod:`zfl_analysis.simulation_bus` (``_FusedLoop``) on a bus of shape
``(N, size)``: the same wiring (:data:`~zfl_analysis.simulation.WIRING`),
the same evaluation order (plant, monitor, controller), the same
parameters per loop (a block's params, then the interconnect's, then the
run's), but every block is evaluated once per step for all N loops,
through its lock-step evaluator
(:func:`~zfl_analysis.systems.batch.batch_evaluator`: the block's own
``batch(n, params)``, or the row-by-row fallback). Row i of the result
is what :func:`~zfl_analysis.simulation.simulate` returns for loop i
(docs/method.md, "Lock-step batch simulation", names the differences and
their bounds).
"""
import numpy as np

from .signals import LOOP_INPUTS
from .simulation_bus import BusLayout
from .systems.batch import batch_evaluator

__all__ = ["FusedBatchLoop"]


class FusedBatchLoop:
    """Lock-step evaluation plan of N copies of one closed loop.

    Parameters
    ----------
    loop : ClosedLoop
        The loop (one set of blocks shared by the N runs).
    params : sequence of N dicts or None
        Each run's run-time parameters (as ``simulate(params=...)``),
        already checked against ``loop.system.params``.

    Attributes
    ----------
    evaluators : dict
        ``{"controller", "plant", "monitor"}`` -> the block's lock-step
        evaluator (with any per-loop records, e.g. ``run_statistics``).
    """

    def __init__(self, loop, params):
        layout = BusLayout(loop)
        self.n = n = len(params)
        self.zero, self.size, self.nstates = (layout.zero, layout.size,
                                              layout.nstates)
        shared = [dict(loop.system.params, **(p or {})) for p in params]
        self.plan, self.evaluators = [], {}
        for b, sys in layout.ordered():
            evaluator = batch_evaluator(
                sys, n, [dict(sys.params, **p) for p in shared])
            self.evaluators[b] = evaluator
            self.plan.append((evaluator, layout.states[b], layout.gather(b),
                              layout.outputs_of[b], sys.nstates))
        self.outputs = layout.loop_outputs

    def run(self, timepts, U, X0):
        """Simulate the N loops.

        Parameters
        ----------
        timepts : ndarray, shape (T,)
            Sample times, s.
        U : ndarray, shape (N, 4, T)
            Loop inputs per run (``xr, yr`` m, ``dwr, dwl`` rad/s).
        X0 : ndarray, shape (N, nstates)
            Initial loop states.

        Returns
        -------
        states : ndarray, shape (N, nstates, T)
        outputs : ndarray, shape (N, noutputs, T)
        """
        T = len(timepts)
        n = self.n
        x = np.array(X0, dtype=float).reshape(n, self.nstates)
        # time-major while stepping (contiguous writes), run-major after
        states = np.empty((T, n, self.nstates))
        outputs = np.empty((T, n, len(self.outputs)))
        Ut = np.ascontiguousarray(np.moveaxis(U, 2, 0))       # (T, N, 4)
        bus = np.zeros((n, self.size))
        n_in = len(LOOP_INPUTS)
        plan, out_index = self.plan, self.outputs
        for k in range(T):
            t = timepts[k]
            states[k] = x
            bus[:, :n_in] = Ut[k]
            for ev, xs, gather, ys, _ in plan:
                bus[:, ys] = ev.output(t, x[:, xs], bus[:, gather])
            outputs[k] = bus[:, out_index]
            x_next = np.empty_like(x)
            for ev, xs, gather, ys, nst in plan:
                if nst:
                    x_next[:, xs] = ev.dynamics(t, x[:, xs], bus[:, gather])
            x = x_next
        return (np.ascontiguousarray(np.moveaxis(states, 0, 2)),
                np.ascontiguousarray(np.moveaxis(outputs, 0, 2)))
