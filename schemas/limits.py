"""The bounds every input is checked against, in one place (docs/limits.md explains them).

A value outside them is bad input (an :class:`~skelcsp.schemas.errors.InputError`, exit 2),
said where it was written. They keep every command's memory and time bounded whatever
it is given: a file is read at most :data:`MAX_FILE_BYTES`, its YAML nests at most
:data:`MAX_DEPTH` deep and expands (counting each use of an alias) to at most
:data:`MAX_VALUES` values; a scene lies within :data:`WORLD_HALF_WIDTH` of the origin and
no variable gets more than :data:`MAX_CANDIDATES` candidates.
"""

from __future__ import annotations

import math

__all__ = ["MAX_FILE_BYTES", "MAX_DEPTH", "MAX_VALUES", "WORLD_HALF_WIDTH", "WORLD_HEIGHT",
           "MIN_LENGTH", "MAX_ANGLE", "MAX_ROBOTS", "MAX_PLANES", "MAX_BODIES", "MAX_STEPS",
           "MAX_RING_ANGLES", "MAX_GRID", "MAX_OFFSETS", "MAX_CANDIDATES", "MAX_RING_DISTANCE",
           "MAX_HAND_OFFSET", "MAX_TIMEOUT", "MAX_ACTION_COST", "MAX_JOBS_FILE_BYTES", "MAX_REPLAY_STATES"]

# -- files ------------------------------------------------------------------------------
#: Largest input file read, bytes (1 MiB); scenes and skeletons are a few kB.
MAX_FILE_BYTES = 1 << 20
#: Largest jobs file of ``skelcsp batch`` (64 MiB: some 300,000 jobs).
MAX_JOBS_FILE_BYTES = 64 << 20
#: Deepest nesting of YAML lists and mappings.
MAX_DEPTH = 64
#: Most values one YAML file may hold, counting everything an alias repeats.
MAX_VALUES = 100_000

# -- the world (metres, radians) -------------------------------------------------------
#: Every x and y of a scene lies within this distance of the origin: a 100 m square.
WORLD_HALF_WIDTH = 50.0
#: Every z and height lies in [0, WORLD_HEIGHT].
WORLD_HEIGHT = 10.0
#: Smallest size of anything (a table's height, a box side, a gripper's opening): 1 mm.
MIN_LENGTH = 0.001
#: Largest angle magnitude (a yaw, a tool frame's roll, pitch or yaw): one turn.
MAX_ANGLE = 2 * math.pi

# -- counts ---------------------------------------------------------------------------
MAX_ROBOTS = 8
MAX_PLANES = 200
#: Objects of a scene, and obstacles.
MAX_BODIES = 1000
#: Actions of one skeleton.
MAX_STEPS = 200
#: Angles of one sampling ring (equations 1 and 3).
MAX_RING_ANGLES = 360
#: Rows or columns of a placement grid (equation 4).
MAX_GRID = 100
#: Entries of a ring's ``distances`` or ``heights``.
MAX_OFFSETS = 20
#: Candidates one sampler may give one variable.
MAX_CANDIDATES = 1000
#: Largest distance of a base-pose ring from its target, m.
MAX_RING_DISTANCE = 10.0
#: Largest hand offset from the object (ring distance, height, back-off, lift), m.
MAX_HAND_OFFSET = 2.0

#: States one replay of a plan's trajectories may take (the Table 2 plan takes 1,718 at
#: the default 1 cm and 1 degree).
MAX_REPLAY_STATES = 100_000

# -- PDDL --------------------------------------------------------------------------------
#: Largest action cost or numeric value of a PDDL task: Fast Downward sums costs in 32
#: bits and fails on larger ones, negative ones and fractions.
MAX_ACTION_COST = 1_000_000

# -- the command line ----------------------------------------------------------------
#: Largest --timeout, seconds (a day).
MAX_TIMEOUT = 86_400.0
