"""URDF to Pinocchio: the model and its checks, robots by name, the RP arm's closed forms."""
