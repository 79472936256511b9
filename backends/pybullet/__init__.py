"""The PyBullet backend: :class:`~skelcsp.backends.geometric.GeometricBackend` on a
DIRECT-mode PyBullet client (:class:`PyBulletSimulator`).

Importing this package imports pybullet with its import-time banner silenced, so
``skelcsp check --json`` keeps stdout clean.
"""

from skelcsp.backends.geometric import GeometricBackend
from skelcsp.backends.pybullet._sim import PyBulletSimulator

__all__ = ["PyBulletBackend", "PyBulletSimulator"]


class PyBulletBackend(GeometricBackend):
    """Predicates answered by PyBullet collision queries, its kinematics and OMPL."""

    name = "pybullet"
    simulator_class = PyBulletSimulator
