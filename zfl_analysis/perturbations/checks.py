"""The ``perturbations=`` argument checked: a list of declarations."""
from collections.abc import Sequence

from .base import Perturbation

__all__ = ["check_perturbations"]


def check_perturbations(perturbations, where="perturbations"):
    """`perturbations` as a tuple of :class:`Perturbation` (None -> ()).

    Raises
    ------
    TypeError
        Naming the entry that is not a perturbation declaration.
    """
    if perturbations is None:
        return ()
    if isinstance(perturbations, Perturbation):
        return (perturbations,)
    if isinstance(perturbations, (str, bytes)) or not isinstance(
            perturbations, Sequence):
        raise TypeError(f"{where} must be a list of zfl.perturbations "
                        f"declarations, got {perturbations!r}")
    out = tuple(perturbations)
    for i, p in enumerate(out):
        if not isinstance(p, Perturbation):
            raise TypeError(
                f"{where}[{i}] must be a zfl.perturbations declaration "
                f"(MeasurementNoise, Dropout, Delay, WheelGain, WheelStuck,"
                f" WheelSpeedLimit), got {p!r}")
    return out
