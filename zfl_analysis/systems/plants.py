"""Plants by name: ``zfl.run(..., plant="p3dx")``.

``"unicycle"`` is the exact kinematic plant; ``"p3dx"`` the MuJoCo Pioneer
3DX (:func:`~zfl_analysis.systems.p3dx.p3dx_plant`, needs ``mujoco``).
"""
from .._checks import check_choice
from .unicycle import WheelGeometry, unicycle

__all__ = ["PLANTS", "named_plant"]

#: Plant names accepted by :func:`named_plant` and ``zfl.run(plant=...)``.
PLANTS = ("unicycle", "p3dx")


def named_plant(name, dt, geometry=None, **options):
    """Build a plant by name at sample time `dt` (s).

    Parameters
    ----------
    name : {"unicycle", "p3dx"}
    dt : float
        Sample time, s.
    geometry : WheelGeometry, optional
        Track, wheel radius and wheel-speed limit.  Default: the paper's
        robot for the unicycle, the real Pioneer 3DX (0.331 m, 0.0975 m)
        for ``"p3dx"``.
    **options
        Further keyword arguments of :func:`~zfl_analysis.systems.p3dx.p3dx_plant`
        (``mass``, ``friction``, ``torque_limit``, ...).

    Returns
    -------
    control.NonlinearIOSystem

    Examples
    --------
    >>> plant = named_plant("unicycle", dt=0.05)
    >>> plant.name, plant.dt
    ('unicycle', 0.05)
    """
    check_choice(name, "plant", PLANTS)
    if name == "unicycle":
        if options:
            raise TypeError(f"the unicycle plant takes no options, got "
                            f"{sorted(options)}")
        return unicycle(dt=dt, geometry=geometry or WheelGeometry())
    from .p3dx import p3dx_plant
    if geometry is not None:
        options = dict(track=geometry.track,
                       wheel_radius=geometry.wheel_radius,
                       wheel_speed_limit=geometry.wheel_speed_limit, **options)
    return p3dx_plant(dt=dt, **options)
