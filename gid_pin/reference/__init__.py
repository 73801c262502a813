"""What the arm tracks: trajectories, and the expression language for them."""
