"""Compiles a task plan skeleton into a constraint satisfaction problem and solves it."""
