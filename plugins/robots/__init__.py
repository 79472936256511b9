"""Built-in robot descriptions, registered in the ``skelcsp.robots`` entry-point group."""

from importlib.resources import files

from skelcsp.schemas.robot import RobotDescription

__all__ = ["mobile_panda"]


def mobile_panda() -> RobotDescription:
    """The Franka Panda of pybullet_data on a holonomic box base."""
    return RobotDescription.from_yaml(files(__package__) / "mobile-panda.yaml")
