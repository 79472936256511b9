"""Geometry backends: the contract (:mod:`skelcsp.backends.protocol`) and the built-ins.

Importing this package imports no simulator; each backend lives in its own subpackage and
is loaded through the ``skelcsp.backends`` entry-point group.
"""

from skelcsp.backends.protocol import TUCK, Backend, Held, Verdict, World

__all__ = ["Backend", "Verdict", "World", "Held", "TUCK"]
