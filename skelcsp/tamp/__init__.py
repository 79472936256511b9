"""Task and motion planning: Fast Downward proposes skeletons, skelcsp checks them.

Needs the optional extra ``skelcsp[planning]``. See docs/planning.md.
"""

from skelcsp.tamp.run import plan_and_check

__all__ = ["plan_and_check"]
