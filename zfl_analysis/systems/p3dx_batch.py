"""Lock-step batch of the MuJoCo Pioneer 3DX plant: n loops, one call a step.

:meth:`P3DXPlant.batch(n, params) <zfl_analysis.systems.p3dx.P3DXPlant.batch>`
returns a :class:`P3DXBatch`: the evaluator of the lock-step batch
protocol (``output(t, X, U)``, ``dynamics(t, X, U)`` on ``(n, size)``
arrays) for n closed loops whose plant is this MuJoCo robot.

Each loop owns one ``MjData`` (built once, in the constructor); a control
period loads row i of ``X`` into loop i's data, sets its wheel commands and
takes the plant's ``substeps`` physics steps through the same function as
the per-run plant (:func:`~zfl_analysis.systems.p3dx_physics.advance_fn`),
so row i is the per-run plant's trajectory bit for bit.  MuJoCo's batched
``mujoco.rollout`` and one model holding many robots were measured and not
used (``docs/method.md``, "Physics plant (MuJoCo)": rollout returns no
solver warm start, a many-robot model couples the loops' contact solves).
"""
import numbers
import weakref
from collections.abc import Mapping, Sequence

import numpy as np

from ..signals import PLANT_INPUTS
from .p3dx_physics import _Warnings, _yaw, advance_fn, bad_state, diverged

__all__ = ["P3DXBatch"]


class P3DXBatch:
    """Lock-step evaluator of one :func:`~zfl_analysis.p3dx_plant` for n loops.

    Build it with ``plant.batch(n, params)``.

    Parameters
    ----------
    plant : P3DXPlant
        The per-run plant (its model, substeps and params checks are used).
    n : int
        Number of loops, >= 1.
    params : sequence of n dicts
        Loop i's params (``wheel_speed_limit`` in rad/s or None; a missing
        key takes the plant's default).
    threads : int, default 1
        Threads stepping the loops' physics (blocks of loops in parallel;
        MuJoCo releases the GIL in ``mj_step``). The results do not depend
        on it.

    Attributes
    ----------
    n : int
    nstates : int
        Length of one loop's state (the MuJoCo integration state).
    datas : list of mujoco.MjData
        One per loop; ``datas[i]`` holds loop i's state after the last
        :meth:`dynamics` call.
    """

    def __init__(self, plant, n, params, threads=1):
        if isinstance(threads, bool) or not isinstance(
                threads, numbers.Integral) or threads < 1:
            raise ValueError(f"{plant.name}.batch: threads must be a positive "
                             f"integer, got {threads!r}")
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) \
                or n < 1:
            raise ValueError(f"{plant.name}.batch: n must be a positive "
                             f"integer (the number of loops), got {n!r}")
        n = int(n)
        if isinstance(params, (Mapping, str, bytes)) or not isinstance(
                params, Sequence):
            raise TypeError(f"{plant.name}.batch: params must be a sequence "
                            f"of {n} dicts (one per loop), got "
                            f"{type(params).__name__}")
        if len(params) != n:
            raise ValueError(f"{plant.name}.batch: params has {len(params)} "
                             f"entries for n = {n} loops; give one dict per "
                             "loop")
        physics = plant.physics
        mj = physics.mujoco
        self.name = plant.name
        self.n = n
        self.nstates = physics.nstate
        self._wheels = []
        for i, p in enumerate(params):
            if p is not None and not isinstance(p, Mapping):
                raise TypeError(f"{plant.name}.batch: params[{i}] must be a "
                                f"dict, got {type(p).__name__}")
            try:
                self._wheels.append(plant.wheel_speeds(p))
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"{plant.name}.batch: params[{i}] (loop {i})"
                                f": {exc}") from exc
        self.datas = [mj.MjData(physics.model) for _ in range(n)]
        self._warnings = [_Warnings(mj, d) for d in self.datas]
        self._who = [f"{plant.name} (loop {i} of a batch of {n})"
                     for i in range(n)]
        self._advance = advance_fn(physics)
        # a friction window: a second model stepped inside it
        self._window = getattr(plant, "friction_window", None)
        if self._window is not None:
            model2 = self._window[2].model
            self._datas2 = [mj.MjData(model2) for _ in range(n)]
            self._warnings2 = [_Warnings(mj, d) for d in self._datas2]
        self._physics = physics
        self._q = physics.i_qpos
        # contiguous blocks of loops, one per thread (mj_step releases the
        # GIL); each loop still has its own MjData, so the bits do not
        # depend on the threads
        self.threads = min(int(threads), n)
        edges = np.linspace(0, n, self.threads + 1).round().astype(int)
        self._blocks = [range(a, b) for a, b in zip(edges[:-1], edges[1:])]
        self._pool = None
        if self.threads > 1:
            from concurrent.futures import ThreadPoolExecutor
            self._pool = ThreadPoolExecutor(
                self.threads, thread_name_prefix=f"{plant.name}-batch")
            weakref.finalize(self, self._pool.shutdown, wait=False)

    def _check(self, X, U, t):
        X = np.ascontiguousarray(X, dtype=float)
        U = np.asarray(U, dtype=float)
        if X.shape != (self.n, self.nstates):
            raise ValueError(f"{self.name} batch: X must have shape "
                             f"({self.n}, {self.nstates}), got {X.shape}")
        if U.shape != (self.n, len(PLANT_INPUTS)):
            raise ValueError(f"{self.name} batch: U must have shape "
                             f"({self.n}, {len(PLANT_INPUTS)}), got "
                             f"{U.shape}")
        finite = np.isfinite(U)
        if not finite.all():
            i, j = np.argwhere(~finite)[0]
            raise ValueError(f"{self._who[i]}: input {PLANT_INPUTS[j]} must "
                             f"be finite at t = {t} s, got {U[i, j]!r}")
        return X, U

    def output(self, t, X, U):
        """Poses ``(x, y, theta)`` of the n loops, shape ``(n, 3)``.

        From the state only (no feedthrough); `U` is not read.
        """
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape != (self.n, self.nstates):
            raise ValueError(f"{self.name} batch: X must have shape "
                             f"({self.n}, {self.nstates}), got {X.shape}")
        q = self._q
        Y = np.empty((self.n, 3))
        Y[:, 0] = X[:, q]
        Y[:, 1] = X[:, q + 1]
        # the scalar _yaw of the per-run plant, row by row (math.atan2,
        # not NumPy's, whose SIMD kernels may differ in the last bit)
        Y[:, 2] = [_yaw(*r) for r in X[:, q + 3:q + 7].tolist()]
        return Y

    def dynamics(self, t, X, U):
        """States after one control period, shape ``(n, nstates)``.

        Raises
        ------
        ValueError
            For a bad shape or a non-finite input or state, or a diverged
            physics step, naming the loop, the signal and `t`.
        """
        X, U = self._check(X, U, t)
        if not np.isfinite(X).all():
            i = int(np.argmin(np.isfinite(X).all(axis=1)))
            raise bad_state(self._physics, X[i], self._who[i], t)
        out = np.empty((self.n, self.nstates))
        ok = np.ones(self.n, dtype=bool)
        rows = U.tolist()
        w = self._window
        slip = w is not None and w[0] <= t < w[1]
        if self._pool is None:
            self._step_rows(range(self.n), X, rows, out, ok, slip)
        else:
            for f in [self._pool.submit(self._step_rows, b, X, rows, out, ok,
                                        slip)
                      for b in self._blocks]:
                f.result()
        if not ok.all() or not np.isfinite(out).all():
            # the lowest loop that diverged, as the serial path would find
            i = int(np.argmin(ok & np.isfinite(out).all(axis=1)))
            raise diverged(self._who[i], t, self.datas[i])
        return out

    def _step_rows(self, block, X, rows, out, ok, slip=False):
        if slip:
            advance, datas, warnings = (self._window[3], self._datas2,
                                        self._warnings2)
        else:
            advance, datas, warnings = (self._advance, self.datas,
                                        self._warnings)
        wheels = self._wheels
        for i in block:
            wr, wl = wheels[i](*rows[i])
            ok[i] = advance(X[i], wr, wl, datas[i], warnings[i], out[i])
