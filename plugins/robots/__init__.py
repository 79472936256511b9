"""Built-in robot descriptions, registered in the ``skelcsp.robots`` entry-point group.

Each is a YAML file next to this module (a :class:`~skelcsp.schemas.RobotDescription`);
the factories only add what data cannot say: that ``pr2`` and ``tiago`` need the
``example-robot-data`` distribution (the ``robots`` extra), checked before anything is
read so that a missing install says how to fix it.
"""

from importlib.resources import files

from skelcsp.schemas.errors import PluginError
from skelcsp.backends.robot_files import package_installed
from skelcsp.schemas.robot import RobotDescription

__all__ = ["mobile_panda", "pr2", "tiago", "describe"]


def describe(yaml_file, requires: str | None = None, extra: str | None = None,
             robot: str | None = None) -> RobotDescription:
    """The description in ``yaml_file``; ``requires`` names a distribution its URDF
    comes from, and ``extra`` the skelcsp extra installing it, for the error when it is
    missing."""
    if requires is not None and not package_installed(requires):
        how = (f"pip install 'skelcsp[{extra}]'" if extra else f"pip install {requires}")
        raise PluginError(f"robot {robot or str(yaml_file)!r} needs the {requires} package "
                          f"(its URDF and meshes), which is not installed; install it with: {how}")
    return RobotDescription.from_yaml(yaml_file)


def mobile_panda() -> RobotDescription:
    """The Franka Panda of pybullet_data on a holonomic box base."""
    return describe(files(__package__) / "mobile-panda.yaml")


def pr2() -> RobotDescription:
    """Willow Garage's PR2 from example-robot-data: its own holonomic base, two arms
    (``rgripper``, ``lgripper``), torso and head held."""
    return describe(files(__package__) / "pr2.yaml", "example-robot-data", "robots", "pr2")


def tiago() -> RobotDescription:
    """PAL Robotics' TIAGo from example-robot-data: its own base, one arm with the Hey5
    hand (``gripper``), torso and head held."""
    return describe(files(__package__) / "tiago.yaml", "example-robot-data", "robots", "tiago")
