"""``skelcsp backends``, ``skelcsp robots`` and ``skelcsp robot-check``: the installed plugins."""

from __future__ import annotations

import argparse

from skelcsp.cli._common import EXIT_INPUT, EXIT_OK

__all__ = ["register"]


def register(subparsers) -> None:
    """Add ``backends``, ``robots`` and ``robot-check`` to the ``skelcsp`` parser."""
    subparsers.add_parser("backends", help="list installed backends").set_defaults(run=_lister("skelcsp.backends"))
    subparsers.add_parser("robots", help="list installed robots").set_defaults(run=_lister("skelcsp.robots"))
    p = subparsers.add_parser(
        "robot-check", help="validate a robot plugin: URDF, hands, joints, tuck, IK reach",
        description="Check a robot plugin (a name from `skelcsp robots`) or a robot description "
        "YAML file: the URDF loads in each backend, hands and joints exist, the tuck pose is "
        "collision-free, IK reaches grasp poses in front of the base. Exit 0 when all is well, "
        "2 when something needs fixing.")
    p.add_argument("name", help="robot plugin name, or a robot description YAML file")
    p.add_argument("--backend", default="all",
                   help="pybullet, dart, another installed backend, or all installed (default: all)")
    p.set_defaults(run=_robot_check)


def _robot_check(args: argparse.Namespace) -> int:
    from skelcsp.robot_check import check_robot

    report = check_robot(args.name, args.backend, out=print)
    if report.problems:
        print(f"\n{len(report.problems)} problem{'s' if len(report.problems) != 1 else ''} "
              f"with robot {report.robot!r}:")
        for text in report.problems:
            print(f"  - {text}")
        return EXIT_INPUT
    print(f"\nrobot {report.robot!r}: no problems")
    return EXIT_OK




def _lister(group: str):
    def run(args) -> int:
        from skelcsp.plugins import available

        found = available(group)
        if not found:
            print(f"no plugins in {group}")
        for info in sorted(found.values(), key=lambda i: i.name):
            print(f"{info.name:<16} {info.target:<50} from {info.distribution}")
        return EXIT_OK
    return run
