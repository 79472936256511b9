"""Robot-check: validate a robot plugin against its URDF and in each backend."""

from skelcsp.robot_check.check import Report, check_robot

__all__ = ["check_robot", "Report"]
