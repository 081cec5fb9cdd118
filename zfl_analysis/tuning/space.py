"""A controller's tunable parameter space, read from its spec.

:class:`ParameterSpace` maps points of the unit cube ``[0, 1]^d`` (where
the optimizer searches) to controller options: each dimension is one
:class:`~zfl_analysis.systems.controllers.spec.Tunable` of the
controller's :class:`~zfl_analysis.systems.controllers.ControllerSpec`,
searched on a linear or logarithmic scale between its bounds; a dotted
name ``"option.key"`` sets one entry of a mapping option (NMPC's
``weights``, the fuzzy maps' ``core_warp``). ``omega_max`` and the wheel
limits are the robot's, never a tunable.
"""
from dataclasses import dataclass
import math

import numpy as np

from ..systems.controllers import controller_spec

__all__ = ["ParameterSpace"]

#: Options that belong to the robot, not the controller: never tuned.
ROBOT_OPTIONS = ("omega_max", "wheel_limits", "geometry", "v_max")


@dataclass(frozen=True)
class ParameterSpace:
    """The tunable dimensions of one controller.

    Attributes
    ----------
    controller : str
    tunables : tuple of Tunable
    """

    controller: str
    tunables: tuple

    @classmethod
    def of(cls, controller):
        """The space declared by the spec of `controller` (a name).

        Raises
        ------
        ValueError
            For a controller with no tunable parameter, or a tunable that
            names a robot option.
        """
        spec = controller_spec(controller)
        tunables = tuple(spec.tunable)
        if not tunables:
            raise ValueError(f"controller {controller!r} declares no tunable "
                             "parameter (ControllerSpec.tunable)")
        for t in tunables:
            if t.name.split(".")[0] in ROBOT_OPTIONS:
                raise ValueError(f"controller {controller!r}: {t.name!r} is "
                                 "the robot's, not a tunable")
        return cls(controller, tunables)

    @property
    def names(self):
        return tuple(t.name for t in self.tunables)

    @property
    def dim(self):
        return len(self.tunables)

    def values(self, z):
        """Parameter values of unit-cube points.

        Parameters
        ----------
        z : array_like, shape (d,) or (S, d)
            In [0, 1] (clipped: the optimizer's points are inside).

        Returns
        -------
        ndarray, same shape, in each parameter's unit.
        """
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        out = np.empty_like(z)
        for j, t in enumerate(self.tunables):
            zj = z[..., j]
            if t.transform == "log":
                lo, hi = math.log(t.low), math.log(t.high)
                out[..., j] = np.exp(lo + zj * (hi - lo))
            else:
                out[..., j] = t.low + zj * (t.high - t.low)
            # the end points exactly (exp/log round-off)
            out[..., j] = np.where(zj == 0.0, t.low, np.where(
                zj == 1.0, t.high, np.clip(out[..., j], t.low, t.high)))
        return out

    def unit(self, values):
        """Inverse of :meth:`values` (values outside the bounds are an
        error naming the parameter)."""
        v = np.asarray(values, dtype=float)
        z = np.empty_like(v)
        for j, t in enumerate(self.tunables):
            vj = v[..., j]
            if np.any((vj < t.low) | (vj > t.high)) or not np.all(
                    np.isfinite(vj)):
                raise ValueError(f"{self.controller}: {t.name} = "
                                 f"{vj.tolist()} outside [{t.low}, {t.high}]")
            if t.transform == "log":
                lo, hi = math.log(t.low), math.log(t.high)
                z[..., j] = (np.log(vj) - lo) / (hi - lo)
            else:
                z[..., j] = (vj - t.low) / (t.high - t.low)
        return z

    def options(self, values, base=None):
        """Controller options setting the parameters to `values` (shape
        (d,)), on top of `base` (a dict, copied; mapping options merged)."""
        opts = {k: (dict(v) if isinstance(v, dict) else v)
                for k, v in (base or {}).items()}
        for t, v in zip(self.tunables, np.asarray(values, dtype=float)):
            head, _, key = t.name.partition(".")
            if key:
                opts.setdefault(head, {})
                opts[head][key] = float(v)
            else:
                opts[head] = float(v)
        return opts

    def defaults(self, probe_params):
        """The controller's default value of each parameter.

        From `probe_params` (the ``params`` of a controller built with
        default options) where a parameter is a run-time parameter there;
        a core warp's default is 1 (the cores as shipped); otherwise the
        middle of the searched scale (said so by the second return).

        Returns
        -------
        values : ndarray, shape (d,)
        known : list of bool
            Whether each value is the controller's own default.
        """
        values, known = [], []
        for t in self.tunables:
            head, _, key = t.name.partition(".")
            v = probe_params.get(t.name, probe_params.get(head))
            if key and isinstance(v, dict):
                v = v.get(key)
            elif key:
                v = None
            if v is None and head == "core_warp":
                v = 1.0
            if isinstance(v, (int, float)) and not isinstance(v, bool) \
                    and t.low <= v <= t.high:
                values.append(float(v))
                known.append(True)
            else:
                values.append(float(self.values(np.full(self.dim, 0.5))[
                    len(values)]))
                known.append(False)
        return np.array(values), known
