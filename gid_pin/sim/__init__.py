"""Closed loops: continuous and sampled, the plants, results on disk, and the config that builds a run."""
