"""The DART backend: :class:`~skelcsp.backends.geometric.GeometricBackend` on dartpy
(:class:`DartSimulator`): FCL collision checking, DART's own inverse kinematics.

Nothing here imports pybullet: the Panda's URDF of ``pybullet_data`` is located with
``importlib.util.find_spec``, which does not execute the package. Needs the ``dart``
extra (``pip install 'skelcsp[dart]'``).
"""

from skelcsp.backends.geometric import GeometricBackend
from skelcsp.backends.dart._sim import DartSimulator

__all__ = ["DartBackend", "DartSimulator"]


class DartBackend(GeometricBackend):
    """Predicates answered by DART's FCL collision queries, its IK module and OMPL."""

    name = "dart"
    simulator_class = DartSimulator
