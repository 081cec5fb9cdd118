"""The one vocabulary of signal names used by every block.

Every factory in :mod:`zfl_analysis.systems` names its inputs, outputs and
states with these tuples, so any controller can be wired to any plant by
name (see ``docs/architecture.md``). Every name a closed loop reports is
unique: an input and an output never share a name, so
``TimeResponseData.plot()`` draws each signal once and ``to_pandas()``
keeps every column.
"""

#: Reference position, m.
REFERENCE = ("xr", "yr")
#: The reference position as recorded by a closed loop's outputs, m: the
#: loop's inputs ``xr, yr`` passed through (by the monitor block), under
#: their own names so that they do not shadow the inputs.
REFERENCE_OUTPUT = ("xr_out", "yr_out")
#: Robot pose: position in m, heading in rad (wrapped to (-pi, pi]).
POSE = ("x", "y", "theta")
#: Body-frame commands: forward speed in m/s, yaw rate in rad/s.
COMMAND = ("v", "omega")
#: Additive wheel angular-velocity disturbances (right, left), rad/s.
WHEEL_DISTURBANCE = ("dwr", "dwl")
#: Tracking error of eqs. 9-10: distance in m, signed heading error in rad.
TRACKING_ERROR = ("D", "phi_e")

#: Age of the pose measurement a controller sees: samples since the last
#: received measurement (0 = fresh). An optional controller input (Z-FL's
#: reliability path, ``reliability_by_age``); a dropout perturbation
#: drives it, and a loop without one holds it at 0.
MEASUREMENT_AGE = "meas_age"

#: Inputs of every controller.
CONTROLLER_INPUTS = REFERENCE + POSE
#: Inputs of every plant.
PLANT_INPUTS = COMMAND + WHEEL_DISTURBANCE
#: External inputs of every closed loop, in order.
LOOP_INPUTS = REFERENCE + WHEEL_DISTURBANCE
#: Outputs of every closed loop, in order.
LOOP_OUTPUTS = POSE + COMMAND + TRACKING_ERROR + REFERENCE_OUTPUT
#: What the controller saw, as recorded by a loop with measurement
#: perturbations (m, m, rad).
MEASURED_OUTPUT = ("x_meas", "y_meas", "theta_meas")
#: The command that reached the plant, as recorded by a loop with actuator
#: perturbations (m/s, rad/s).
ACTUATED_OUTPUT = ("v_act", "omega_act")
