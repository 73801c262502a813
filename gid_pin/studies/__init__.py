"""Many runs: the design procedure, sweeps, robustness matrices, and where runs go (local, Dask)."""
