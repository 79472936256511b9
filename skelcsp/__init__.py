"""skelcsp: motion feasibility checking of task plan skeletons as constraint satisfaction."""

__version__ = "0.1.0"
