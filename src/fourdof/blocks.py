"""The chain of ownership: which block takes what and gives which outputs.

Each output name is a key of ``SolveResult.to_dict()`` (``corners.*`` per corner,
``axles.*`` per axle, ``body.*``). The convergence ladder's check that pass 2 moves
nothing the blocks it leaves out give is written against this table
(``fourdof.analyses.ladder.PASS_2_UNCHANGED``, its owners checked by a test), and
``fourdof blocks`` prints it. docs/design.md section 1 is the source.

``functions`` names each block's equations as the assembly
(``fourdof.solver.assembly``) wires them; ``tests/solver/test_solver_blocks.py``
checks that every one exists in its block's module, that the assembly calls
exactly these, and that every output named here is a key of a solved result.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Block:
    name: str
    module: str
    takes: tuple[str, ...]
    gives: tuple[str, ...]
    functions: tuple[str, ...] = ()


BLOCKS: tuple[Block, ...] = (
    Block("tyre", "fourdof.tire",
          takes=("corners.slip_angle_deg", "corners.inclination_deg", "corners.normal_load_N",
                 "each wheel's share of the longitudinal force (brakes, powertrain)"),
          gives=("corners.lateral_force_N", "corners.aligning_moment_N_m",
                 "corners.longitudinal_force_N", "corners.longitudinal_slip",
                 "balance.longitudinal_force_demand_N"),
          functions=("TireModel.lateral_force", "TireModel.forces",
                     "drive.longitudinal_force_demand_N", "drive.wheel_force_targets_N",
                     "drive.slip_ratios")),
    Block("brakes", "fourdof.brakes",
          takes=("balance.longitudinal_force_demand_N",),
          gives=("corners.brake_share",),
          functions=("wheel_shares", "axle_torque_limited")),
    Block("powertrain", "fourdof.powertrain",
          takes=("balance.longitudinal_force_demand_N", "corners.normal_load_N", "speed"),
          gives=("corners.drive_share", "balance.tractive_force_limit_N"),
          functions=("drive_shares", "max_tractive_force_N")),
    Block("kinematics", "fourdof.kinematics",
          takes=("corners.wheel_travel_m", "body.steer_deg"),
          gives=("corners.camber_deg", "corners.inclination_deg", "corners.steer_deg",
                 "corners.contact_patch_y_m", "corners.installation_ratio",
                 "corners.bar_installation_ratio", "axles.roll_centre_height_m",
                 "corners.reaction_line_tan",
                 "axles.roll_centre_lateral_m", "body.rack_travel_m",
                 "body.steering_wheel_angle_deg"),
          functions=("AxleKinematics.evaluate_channels",
                     "steer.SteeredAxle.evaluate_channels_at_road_wheel_angle",
                     "wheel.wheel_angles", "anti.corner_reaction_tables")),
    Block("springs & bars", "fourdof.springs",
          takes=("corners.installation_ratio", "corners.bar_installation_ratio",
                 "corners.wheel_travel_m"),
          gives=("corners.wheel_rate_N_per_m", "corners.elastic_force_N", "corners.bar_force_N",
                 "corners.bump_stop_force_N", "axles.roll_stiffness_N_m_per_deg",
                 "axles.spring_roll_stiffness_N_m_per_deg", "axles.bar_roll_stiffness_N_m_per_deg"),
          functions=("elastic_rows", "elastic_rows_constants", "elastic_total_from",
                     "elastic_parts_from", "axle_pair", "roll_stiffness", "axle_elements")),
    Block("roll / load transfer", "fourdof.roll",
          takes=("corners.lateral_force_N", "corners.elastic_force_N", "axles.roll_centre_height_m",
                 "lateral acceleration", "masses and CG heights"),
          gives=("corners.normal_load_N", "corners.jacking_force_N", "corners.wheel_travel_m",
                 "body.roll_front_deg", "body.roll_rear_deg", "body.heave_front_m",
                 "body.heave_rear_m", "body.pitch_deg", "axles.load_transfer_N",
                 "corners.longitudinal_jacking_force_N", "axles.longitudinal_load_transfer_N"),
          functions=("wheel_travel_rows", "suspension_loads", "body_residuals",
                     "longitudinal_suspension_loads", "pitch_inertia_moment_N_m",
                     "unsprung_longitudinal_coefficient", "longitudinal_load_transfer_split",
                     "half_body_weight_terms", "held_attitude_residuals", "aero_corner_loads",
                     "rigid_split_loads", "static_loads", "load_transfer_split", "rigid_chassis_estimate")),
    Block("chassis", "fourdof.chassis",
          takes=("body.roll_front_deg", "body.roll_rear_deg", "axles.roll_stiffness_N_m_per_deg"),
          gives=("body.chassis_torque_N_m",),
          functions=("torsion_moments", "roll_residuals")),
    Block("lateral & yaw balance", "fourdof.balance",
          takes=("corners.lateral_force_N", "corners.longitudinal_force_N", "speed", "radius",
                 "longitudinal acceleration"),
          gives=("body.steer_deg", "body.body_slip_deg", "corners.slip_angle_deg",
                 "axles.lateral_force_N", "balance.longitudinal_force_residual_N"),
          functions=("wheel_slip", "vehicle_forces", "vehicle_frame_acceleration",
                     "lateral_balance_residual_N", "longitudinal_balance_residual_N")),
    Block("solver", "fourdof.solver",
          takes=("all blocks",),
          gives=("converged", "convergence"),
          functions=("stacked_newton.newton_problems", "core.fixed_point")),
)


def owner_of(output: str) -> str | None:
    """The block that gives ``output`` (e.g. ``"corners.camber_deg"``), or None."""
    for b in BLOCKS:
        if output in b.gives:
            return b.name
    return None


def ownership_table() -> str:
    """The ownership chain as text."""
    lines = [f"{'block':24s} {'gives':s}"]
    for b in BLOCKS:
        lines.append(f"{b.name:24s} {', '.join(b.gives)}")
        lines.append(f"{'':24s} takes: {', '.join(b.takes)}")
        if b.functions:
            lines.append(f"{'':24s} functions ({b.module}): {', '.join(b.functions)}")
    return "\n".join(lines)
