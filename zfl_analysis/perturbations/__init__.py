"""Perturbations of the tracking loop: unreliable measurements and faults.

Declared with their parameters (checked, errors naming the value), passed
as ``zfl.run(..., perturbations=[...])``, ``zfl.run_batch(...,
perturbations=[...])`` or ``zfl.closed_loop(ctrl, plant,
perturbations=[...])``; each becomes a python-control block of the loop
(``print(loop.system)`` lists it), seeded by the run's seed:

==========================  ==========================================  ===========
declaration                 what it does                                stage
==========================  ==========================================  ===========
``MeasurementNoise``        Gaussian noise and bias on x, y, theta      measurement
``Dropout``                 lost pose updates (independent/bursts)      measurement
``Delay``                   the pose of k samples before                measurement
``WheelGain``               one wheel's gain reduced (a window)         actuator
``WheelStuck``              one wheel at zero speed (a window)          actuator
``WheelSpeedLimit``         lower wheel-speed limit (a window)          actuator
``GroundFriction``          p3dx tyre-floor friction (a window)         plant
==========================  ==========================================  ===========

Measurement blocks chain, in the order given, from the plant's pose to
the controller; actuator blocks from the controller's command to the
plant. The dropout block's ``meas_age`` feeds a controller input of that
name (``docs/architecture.md``, "Perturbations").

>>> import zfl_analysis as zfl
>>> from zfl_analysis import perturbations as zp
>>> res = zfl.run("zfl", "line", seed=1, perturbations=[
...     zp.MeasurementNoise(sigma=(0.01, 0.01, 0.02)), zp.Dropout(p=0.2)])
"""
from .actuator import (ACTUATED_COMMAND, WHEELS, WheelGain, WheelSpeedLimit,
                       WheelStuck)
from .base import (ACTUATOR, MEASUREMENT, SEED_PARAM, Perturbation,
                   SeededDraws)
from .measurement import (MEAS_AGE, MEAS_FRESH, MEASURED_POSE, Delay, Dropout,
                          MeasurementNoise)
from .checks import check_perturbations
from .plant import GroundFriction, plant_options

__all__ = ["Perturbation", "MeasurementNoise", "Dropout", "Delay",
           "WheelGain", "WheelStuck", "WheelSpeedLimit", "SEED_PARAM",
           "MEAS_AGE", "MEAS_FRESH", "MEASURED_POSE", "ACTUATED_COMMAND",
           "MEASUREMENT", "ACTUATOR", "WHEELS", "SeededDraws",
           "check_perturbations", "GroundFriction", "plant_options"]
