"""Where perturbation blocks go in a closed loop, and their names.

:func:`perturbed_wiring` rewrites the loop's wiring table
(:data:`zfl_analysis.simulation.WIRING`) for a chain of perturbation
blocks: the measurement blocks, in the order given, from the plant's pose
to the controller; the actuator blocks from the controller's command to
the plant. :func:`zfl_analysis.closed_loop` builds the interconnect from
it, and the fused and lock-step simulators their buses, so all three wire
the same signals.
"""
from ..signals import ACTUATED_OUTPUT, COMMAND, MEASURED_OUTPUT, POSE
from ..systems.unicycle import WheelGeometry
from .actuator import ACTUATED_COMMAND
from .base import ACTUATOR, MEASUREMENT
from .measurement import MEAS_AGE, MEAS_FRESH, MEASURED_POSE

__all__ = ["plant_geometry", "perturbation_blocks", "perturbed_wiring"]


def plant_geometry(plant):
    """The wheel geometry of `plant` (for actuator blocks), or None.

    The MuJoCo plant's ``physics.geometry``; a plant with ``track`` and
    ``wheel_radius`` params (the unicycle) from those (their defaults:
    an actuator block is built with them, so a run-time override of the
    plant's geometry does not reach it).
    """
    physics = getattr(plant, "physics", None)
    if getattr(physics, "geometry", None) is not None:
        return physics.geometry
    params = plant.params
    if "track" in params and "wheel_radius" in params:
        return WheelGeometry(track=params["track"],
                             wheel_radius=params["wheel_radius"],
                             wheel_speed_limit=None)
    return None


def perturbation_blocks(perts, dt, plant, taken):
    """``[(stage, system)]`` of the declarations, with unique names."""
    geometry, blocks, seen = plant_geometry(plant), [], set(taken)
    for i, pert in enumerate(perts):
        if pert.stage not in (MEASUREMENT, ACTUATOR):
            raise ValueError(
                f"perturbations[{i}] {pert.describe()} acts on the plant "
                f"(stage {pert.stage!r}); pass it to the plant's factory")
        name, j = pert.kind, 2
        while name in seen:
            name, j = f"{pert.kind}_{j}", j + 1
        seen.add(name)
        blocks.append((pert.stage, pert.block(dt, name, i,
                                              geometry=geometry)))
    return tuple(blocks)


def perturbed_wiring(perturbations, controller, default, default_outputs):
    """The wiring and output wiring of a loop with perturbation blocks.

    Parameters
    ----------
    perturbations : sequence of (stage, system)
        From :func:`perturbation_blocks`.
    controller : control.NonlinearIOSystem
        Its ``meas_age`` input, if any, is wired to the last dropout block.
    default, default_outputs : tuple
        The loop's wiring without perturbations (``(block, signals,
        source)`` rows) and its output wiring.

    Returns
    -------
    wiring : tuple of (block, input, source block, source signal)
    output_wiring : tuple of (loop output, block, block output)
    """
    wiring = [(b, s, src, s) for b, signals, src in default for s in signals
              if not (b == "controller" and signals == POSE)
              and not (b == "plant" and signals == COMMAND)]
    outputs = list(default_outputs)
    source, signals = "plant", POSE
    dropout = None
    for stage, sys in perturbations:
        if stage == MEASUREMENT:
            wiring += [(sys.name, s, source, o) for s, o in zip(POSE,
                                                                signals)]
            source, signals = sys.name, MEASURED_POSE
            if MEAS_AGE in sys.output_labels:
                dropout = sys.name
    wiring += [("controller", s, source, o) for s, o in zip(POSE, signals)]
    if source != "plant":
        outputs += [(m, source, o) for m, o in zip(MEASURED_OUTPUT,
                                                    MEASURED_POSE)]
    if dropout is not None:
        outputs += [(s, dropout, s) for s in (MEAS_AGE, MEAS_FRESH)]
        if MEAS_AGE in controller.input_labels:
            wiring.append(("controller", MEAS_AGE, dropout, MEAS_AGE))
    source, signals = "controller", COMMAND
    for stage, sys in perturbations:
        if stage == ACTUATOR:
            wiring += [(sys.name, s, source, o) for s, o in zip(COMMAND,
                                                                signals)]
            source, signals = sys.name, ACTUATED_COMMAND
    wiring += [("plant", s, source, o) for s, o in zip(COMMAND, signals)]
    if source != "controller":
        outputs += [(a, source, o) for a, o in zip(ACTUATED_OUTPUT,
                                                    ACTUATED_COMMAND)]
    return tuple(wiring), tuple(outputs)
