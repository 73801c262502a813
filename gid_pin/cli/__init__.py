"""gid-sim, and a run directory written as a unit."""

from .gid_sim import main

__all__ = ["main"]
