"""The robot description of every robot of a scene, from the robot plugins."""

from __future__ import annotations

from skelcsp.schemas.errors import InputError, PluginError, did_you_mean
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

__all__ = ["load_robots"]


def load_robots(scene: Scene) -> dict[str, RobotDescription]:
    """The robot description of every scene robot, errors pointing into the scene."""
    from skelcsp.plugins import load_robot

    problems, robots = [], {}
    for rname, robot in scene.robots.items():
        try:
            robots[rname] = load_robot(robot.plugin)
        except PluginError as exc:
            if scene.source is None:
                raise
            problems.append(scene.diagnostic(("robots", rname, "plugin"), str(exc)))
            continue
        for hand in robot.hands:
            if hand not in robots[rname].hands:
                problems.append(scene.diagnostic(("robots", rname, "hands", hand),
                                                 f"robot plugin {robot.plugin!r} has no hand {hand!r}",
                                                 did_you_mean(hand, robots[rname].hands)))
    if problems:
        raise InputError(problems)
    return robots
