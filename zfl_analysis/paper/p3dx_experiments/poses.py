"""The start poses of the physics-plant experiments: one per seed, in a box.

Seed 0 starts at the paper's pose; seed k >= 1 starts at the paper's pose
plus an offset drawn uniformly from the box :data:`~.settings.POSE_BOX`
(±0.25 m in x and y, ±15° in theta) by ``np.random.default_rng(
[POSE_STREAM, k])`` -- the same offset for every controller, scenario,
configuration and plant, so the comparisons stay paired by seed.
"""
import numbers

import numpy as np

from .settings import POSE_BOX, POSE_STREAM

__all__ = ["pose_offset", "start_pose"]


def pose_offset(seed):
    """Offset ``(dx, dy, dtheta)`` (m, m, rad) of seed `seed`'s start pose.

    Parameters
    ----------
    seed : int
        >= 0; 0 gives ``(0, 0, 0)`` (the paper's pose).

    Returns
    -------
    tuple of float
        Inside the box: ``|dx| <= POSE_BOX[0]``, ``|dy| <= POSE_BOX[1]``,
        ``|dtheta| <= POSE_BOX[2]``.

    Examples
    --------
    >>> pose_offset(0)
    (0.0, 0.0, 0.0)
    >>> all(abs(d) <= b for d, b in zip(pose_offset(7), POSE_BOX))
    True
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) \
            or seed < 0:
        raise ValueError(f"a start-pose seed must be an integer >= 0, got "
                         f"{seed!r}")
    if seed == 0:
        return (0.0, 0.0, 0.0)
    u = np.random.default_rng([POSE_STREAM, int(seed)]).uniform(-1.0, 1.0, 3)
    return tuple(float(v) for v in u * np.asarray(POSE_BOX))


def start_pose(pose, seed, dx=0.0):
    """The start pose of seed `seed` around the scenario's `pose`.

    Parameters
    ----------
    pose : (float, float, float)
        The paper's start pose ``(x, y, theta)`` (m, m, rad).
    seed : int
    dx : float, default 0
        Extra shift along x, m (the sensitivity check's 1 µm variant).

    Returns
    -------
    tuple of float
        ``pose + pose_offset(seed) + (dx, 0, 0)``.

    Examples
    --------
    >>> start_pose((0.0, 1.0, 0.0), 0, dx=1e-6)
    (1e-06, 1.0, 0.0)
    """
    off = pose_offset(seed)
    return (float(pose[0]) + off[0] + float(dx), float(pose[1]) + off[1],
            float(pose[2]) + off[2])
