# A generic config for any arm: no reference and no initial state, so gid_pin's defaults apply
# (a sinusoid about the middle of each joint's range, inside the URDF's limits, and an initial
# state 0.2 rad / 2 cm off it; see docs/arms.md).
#   gid-sim --robot ur10 --config configs/default.yaml
# omega = 5 1/s, half the Panda's and UR5's: an arm nobody has measured yet; `gid-sim design`
# prints the bandwidths the rate and the arm's effort limits allow for it.
controller:
  a1: 15.0     # [1/s]    servo-constraint (10): roots -5 and -10, omega = 5 1/s
  a2: 50.0     # [1/s^2]
  Q: 20        # Q/2 = 2 omega, computed torque's K_d (docs/robustness.md, "Bounded at the goal"); not (81)
  p: 4
  beta: 0.6    # [rad or m]
  delta: 0.1
  guard: feedforward   # w = M^-1 (C + G) + qdd_r outside the servo-constraint
  compensation: [observer, coulomb]   # the momentum observer, and the Coulomb friction learnt from it ("Model error")
simulation:
  duration: 10.0   # [s]
  mode: sampled        # step() at control_rate, torque held (zero-order hold), as a real arm runs it;
  control_rate: 1000   # [Hz]                 `mode: continuous` is the law at every RK4 stage instead
  plant_dt: 0.0001     # [s] the plant's own RK4 step
  dt: 0.001            # [s] the RK4 step of the continuous mode
  log_interval: 0.01   # [s] a whole number of control periods
plant:
  engine: pinocchio    # or mujoco (pip install -e '.[mujoco]'): a plant the controller did not write
