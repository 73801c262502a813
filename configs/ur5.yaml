# UR5 of example-robot-data tracking a per-joint sinusoid.
#   gid-sim --robot ur5 --config configs/ur5.yaml
# The reference stays far inside the URDF's limits (+-2 pi rad, 3.15 rad/s); gains: the
# servo-constraint roots of (10) are -2 and -4 (a1 = 6, a2 = 8), the feedforward guard with
# Q = 8 I (Q/2 = 2 omega). gamma = 2.5 >= gamma_min = 2.16 of (83); the law as printed needs
# Q = 400 I for (81): --set controller.guard=none --set controller.Q=400.
reference:
  type: sinusoid
  offset: [0.0, -1.2, 1.4, -1.6, -1.57, 0.0]   # [rad]
  amplitude: 0.4                               # [rad], every joint
  frequency: 0.1                               # [Hz]: peak velocity 0.25 rad/s
  phase: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]        # [rad]
initial:
  q: [0.1, -1.0, 1.5, -1.5, -1.5, 0.1]         # [rad]
  u: [0, 0, 0, 0, 0, 0]                        # [rad/s]
controller:
  a1: 6.0
  a2: 8.0
  Q: 8         # Q/2 = 2 omega, computed torque's K_d (docs/robustness.md, "Bounded at the goal"); not (81)
  gamma: 2.5
  p: 4
  beta: 0.6
  delta: 0.1
  guard: feedforward   # w = M^-1 (C + G) + qdd_r outside the servo-constraint
simulation:
  duration: 10.0
  mode: sampled        # step() at control_rate, torque held (zero-order hold), as a real arm runs it;
  control_rate: 1000   # [Hz]                 `mode: continuous` is the law at every RK4 stage instead
  plant_dt: 0.0001     # [s] the plant's own RK4 step
  dt: 0.001            # [s] the RK4 step of the continuous mode
  log_interval: 0.01   # [s] a whole number of control periods
plant:
  engine: pinocchio    # or mujoco (pip install -e '.[mujoco]'): a plant the controller did not write
