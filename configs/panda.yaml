# Franka Panda of example-robot-data (fingers locked: 7 arm joints) tracking a per-joint sinusoid.
#   gid-sim --robot panda --config configs/panda.yaml
# The reference stays inside the URDF's position limits and below a quarter of its velocity limits;
# gains: the servo-constraint roots of (10) are -2 and -4 (a1 = 6, a2 = 8); the feedforward guard
# with Q = 8 I (Q/2 = 2 omega), well inside the 1 kHz rate's bound c <= 500 (gid-sim design
# --robot panda --config configs/panda.yaml). The law as printed needs (81), c > 1822, which the
# rate forbids: --set controller.guard=none --set controller.Q=2000 runs it.
robot:
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}   # [m]; finger 2 mimics finger 1
reference:
  type: sinusoid
  offset: [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]     # [rad], inside the limits
  amplitude: [0.5, 0.4, 0.5, 0.4, 0.5, 0.4, 0.5]    # [rad]
  frequency: 0.1                                    # [Hz]: peak velocity 0.31 rad/s
  phase: [0.0, 0.9, 1.8, 2.7, 3.6, 4.5, 5.4]        # [rad]
initial:
  q: [0.3, -0.1, 0.5, -1.9, -0.4, 1.4, 0.6]         # [rad]: |e_q(0)| = 0.42 rad
  u: [0, 0, 0, 0, 0, 0, 0]                          # [rad/s]
controller:
  a1: 6.0
  a2: 8.0
  Q: 8         # Q/2 = 2 omega, computed torque's K_d (docs/robustness.md, "Bounded at the goal"); not (81)
  gamma: 4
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
