# A generic config for any arm: no reference and no initial state, so gid_pin's defaults apply
# (a sinusoid about the middle of each joint's range, inside the URDF's limits, and an initial
# state 0.2 rad / 2 cm off it; see the README, "Any arm").
#   gid-sim --robot ur10 --config configs/default.yaml
controller:
  a1: 6.0      # [1/s]    servo-constraint (10): roots -2 and -4
  a2: 8.0      # [1/s^2]
  Q: 60
  p: 4
  beta: 0.6    # [rad or m]
  delta: 0.1
simulation:
  duration: 10.0   # [s]
  dt: 0.001        # [s]
  log_interval: 0.01
