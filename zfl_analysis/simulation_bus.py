"""The bus of a closed loop and the fused per-run simulator.

:class:`BusLayout` places every signal and state of a
:class:`~zfl_analysis.simulation.ClosedLoop` on one vector from the loop's
wiring table (:attr:`~zfl_analysis.simulation.ClosedLoop.wiring`);
:class:`_FusedLoop` evaluates each block once per step on it (the per-run
fused simulator of :func:`zfl_analysis.simulate`), and the lock-step
simulator (:mod:`zfl_analysis.simulation_batch`) does the same on an
``(N, size)`` bus.
"""
import numpy as np

from .signals import LOOP_INPUTS

__all__ = ["BusLayout"]


class BusLayout:
    """Where every signal and state of a closed loop lives, from :data:`WIRING`.

    Signals live on one "bus" vector: the loop's inputs, then each block's
    outputs (in the order of evaluation), then a constant 0 for block
    inputs the wiring leaves open (as the interconnect does); states are
    laid out as in the interconnect (its syslist order). The per-run and
    the lock-step simulators share it; the wiring is the loop's
    (:attr:`ClosedLoop.wiring`: :data:`WIRING` without perturbations).

    Attributes
    ----------
    zero, size : int
        Index of the constant 0; length of the bus.
    nstates : int
    states : dict of str -> slice
        Each block's states in the loop state.
    outputs_of : dict of str -> slice
        Each block's outputs on the bus.
    loop_outputs : ndarray of int
        Bus indices of the loop's outputs (:data:`OUTPUT_WIRING`).
    """

    def __init__(self, loop):
        self.blocks = blocks = loop.blocks
        self._order = loop.block_order
        self._bus = bus = {("loop", s): i for i, s in enumerate(LOOP_INPUTS)}
        at = len(LOOP_INPUTS)
        self.outputs_of = {}
        for b in self._order:
            labels = blocks[b].output_labels
            self.outputs_of[b] = slice(at, at + len(labels))
            bus.update({(b, s): at + j for j, s in enumerate(labels)})
            at += len(labels)
        self.zero, self.size = at, at + 1
        self._source = {(b, s): (src, o) for b, s, src, o in loop.wiring}
        self.states, at = {}, 0
        for b in loop.state_order:
            self.states[b] = slice(at, at + blocks[b].nstates)
            at += blocks[b].nstates
        self.nstates = at
        self.loop_outputs = np.array(
            [bus[(b, s)] for _, b, s in loop.output_wiring], dtype=int)

    def ordered(self):
        """``(block name, system)`` in the order of evaluation."""
        return [(b, self.blocks[b]) for b in self._order]

    def gather(self, block):
        """Bus indices of `block`'s inputs, in its input order."""
        source = self._source
        return np.array(
            [self._bus[source[(block, s)]] if (block, s) in source
             else self.zero for s in self.blocks[block].input_labels],
            dtype=int)


class _FusedLoop:
    """Per-step evaluation plan of a closed loop, from :data:`WIRING`.

    Signals live on one "bus" vector: the loop's inputs, then each block's
    outputs (in the order of evaluation), then a constant 0 for block
    inputs the wiring leaves open (as the interconnect does). Every block
    input is a gather from the bus by name; every block is called through
    ``output``/``dynamics`` with the parameters the interconnect would
    give it.
    """

    def __init__(self, loop, params=None):
        layout = BusLayout(loop)
        self.zero, self.size, self.nstates = (layout.zero, layout.size,
                                              layout.nstates)
        # python-control's rule: the block's own params, then the
        # interconnect's (the union of all blocks'), then the call's
        shared = dict(loop.system.params, **(params or {}))
        self.plan = [(sys, layout.states[b], layout.gather(b),
                      layout.outputs_of[b], dict(sys.params, **shared))
                     for b, sys in layout.ordered()]
        self.outputs = layout.loop_outputs

    def run(self, timepts, U, X0):
        T = len(timepts)
        x = np.array(X0, dtype=float)
        states = np.empty((self.nstates, T))
        outputs = np.empty((len(self.outputs), T))
        bus = np.zeros(self.size)
        n_in = len(LOOP_INPUTS)
        plan, out_index = self.plan, self.outputs
        for k in range(T):
            t = timepts[k]
            states[:, k] = x
            bus[:n_in] = U[:, k]
            for sys, xs, gather, ys, params in plan:
                bus[ys] = sys.output(t, x[xs], bus[gather], params)
            outputs[:, k] = bus[out_index]
            x_next = np.empty_like(x)
            for sys, xs, gather, ys, params in plan:
                if sys.nstates:
                    x_next[xs] = sys.dynamics(t, x[xs], bus[gather], params)
            x = x_next
        return states, outputs
