"""The paper's objects, the GID controller, its guards and watchdog, the baselines."""
