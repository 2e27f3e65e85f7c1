"""The planar 3R arm whose third link is the palm (issue 10 item 4; ``docs/arm.md``).

* :mod:`~nonprehensile.arm.params`: :class:`ArmParams` (frozen, validated, YAML),
* :mod:`~nonprehensile.arm.kinematics`: forward / closed-form inverse kinematics, the
  Jacobian, joint velocities and accelerations (vectorised over samples),
* :mod:`~nonprehensile.arm.trajectory`: a plan's joint trajectory, the reach / limit /
  singularity checks and a report of where and why the arm cannot follow, CSV / JSON export.

Examples
--------
>>> from nonprehensile.arm import ArmParams, forward_kinematics
>>> [round(float(v), 3) for v in forward_kinematics(ArmParams(), [0.0, 0.0, 0.0])]
[-0.25, 0.33, 1.571]
"""

from nonprehensile.arm.kinematics import (
    IKSolution,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    jacobian_det,
    jdot_qdot,
    joint_accelerations,
    joint_velocities,
    palm_velocities,
    reach_margin,
)
from nonprehensile.arm.params import ArmParams, default_arm_file, load_arm
from nonprehensile.arm.trajectory import (
    COLUMNS,
    ArmReport,
    JointTrajectory,
    Violation,
    check,
    follow,
    joint_trajectory,
    palm_samples,
    write_csv,
    write_json,
)

__all__ = ["ArmParams", "default_arm_file", "load_arm", "IKSolution", "forward_kinematics",
           "inverse_kinematics", "jacobian", "jacobian_det", "jdot_qdot", "joint_accelerations",
           "joint_velocities", "palm_velocities", "reach_margin", "COLUMNS", "ArmReport", "JointTrajectory", "Violation",
           "check", "follow", "joint_trajectory", "palm_samples", "write_csv", "write_json"]
