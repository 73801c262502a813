"""gid-sim, and a run directory written as a unit."""

from .main import main

__all__ = ["main"]
