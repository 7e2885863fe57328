"""The serial kind's quantities: name -> derivation (robot, numeric) -> Kernel, and which of them a
given robot has (points of interest, drives, a square Jacobian, a spherical wrist)."""
from __future__ import annotations

from ..model import Robot
from . import (analytic_ik, denoc_serial, derivatives, dynamics, inverse_motion, regressor, singular, star,
               transforms)

DERIVATIONS = {
    "fk": transforms.fk,
    "link_transforms": transforms.link_transforms,
    "points": transforms.points,
    "star_matrices": star.star_matrices,
    "star_rates": star.star_rates,
    "jacobian": star.jacobian,
    "link_jacobians": star.link_jacobians,
    "point_jacobians": star.point_jacobians,
    "link_velocities": star.link_velocities,
    "link_accelerations": star.link_accelerations,
    "point_velocities": star.point_velocities,
    "point_accelerations": star.point_accelerations,
    "statics": star.statics,
    "statics_virtual_work": star.statics_virtual_work,
    "jacobian_det": singular.jacobian_det,
    "analytic_ik": analytic_ik.analytic_ik,
    "jacobian_bias": inverse_motion.jacobian_bias,
    "inverse_velocity": inverse_motion.inverse_velocity,
    "inverse_acceleration": inverse_motion.inverse_acceleration,
    "rnea": dynamics.rnea,
    "denoc": denoc_serial.denoc,
    "gravity": dynamics.gravity,
    "coriolis": dynamics.coriolis,
    "mass_matrix": dynamics.mass_matrix,
    "kinetic_energy": dynamics.kinetic_energy,
    "forward_dynamics": dynamics.forward_dynamics,
    "rnea_tool": dynamics.rnea_tool,
    "rnea_action": dynamics.rnea_action,
    "equivalent_inertia": dynamics.equivalent_inertia,
    "link_kinetic_energy": dynamics.link_kinetic_energy,
    "drive_torques": dynamics.drive_torques,
    "actuator_torques": dynamics.actuator_torques,
    "rnea_derivatives": derivatives.rnea_derivatives,
    "forward_dynamics_derivatives": derivatives.forward_dynamics_derivatives,
    "jacobian_derivative": derivatives.jacobian_derivative,
    "fk_derivatives": derivatives.fk_derivatives,
    "regressor": regressor.regressor,
    "regressor_base": regressor.regressor_base,
    "rnea_base": regressor.rnea_base,
}
# built only when asked for (kinegen.load(robot, kernels=[...]), kinegen build --kernels): the
# identification and derivative kernels are large and most users of a robot never call them
OPTIONAL: frozenset[str] = frozenset({"rnea_derivatives", "forward_dynamics_derivatives", "jacobian_derivative",
                                      "fk_derivatives", "regressor", "regressor_base", "rnea_base"})
NEEDS_POINTS = {"points", "point_jacobians", "point_velocities", "point_accelerations"}
NEEDS_DRIVES = {"drive_torques", "actuator_torques"}
NEEDS_WRIST = {"analytic_ik", "inverse_velocity", "inverse_acceleration"}  # 6R with a spherical wrist


def quantities(robot: Robot) -> list[str]:
    """The quantities kinegen derives for this robot, in a fixed order."""
    return [q for q in DERIVATIONS if (q not in NEEDS_POINTS or robot.points)
            and (q not in NEEDS_DRIVES or dynamics.has_drives(robot))
            and (q != "jacobian_det" or robot.dof == 6)
            and (q not in NEEDS_WRIST or analytic_ik.supported(robot))]
