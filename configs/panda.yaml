# Franka Panda of example-robot-data (fingers locked: 7 arm joints) tracking a per-joint sinusoid.
#   gid-sim --robot panda --config configs/panda.yaml
# The reference stays inside the URDF's position limits and below a quarter of its velocity limits.
# Gains for the rate (docs/robustness.md, "Model error"): servo bandwidth omega = 10 1/s, the roots of
# (10) at -10 and -20 (a1 = 30, a2 = 200), Q = 50 I; `gid-sim design` puts the bound of the 1 kHz rate
# at omega <= 532 and of the effort limits, for this start, at omega <= 15.0. The controller's model gets
# the URDF's friction (damping 0.003 on every joint), and the momentum observer (K_O = 400 1/s, its
# residual filtered at 400 1/s) estimates what it still misses. The floor rho_0 = 1e-12, u_r = q_r_dot,
# Q and the observer were chosen by the Panda's matrix (docs/robustness.md, "The Panda's default");
# on a real arm with noisy velocity take configs/fr3.yaml's observer (150, 300): at 400 the matrix's
# sensor noise makes some joint's torque jump past a Franka's 1 N m a tick on 10 % of the ticks.
# What the URDF lacks is best identified (gid-sim identify, robot.identified: docs/identify.md). The
# paper's reading, the default until 2026-12-24: --set controller.rho_0=1e-6 --set
# controller.reference_velocity=integrated --set controller.Q=40 --set controller.observer_gain=150
# --set controller.observer_filter=300. The law as printed needs (81), c > 1822, which the rate
# forbids: --set controller.guard=none --set controller.Q=2000 --set controller.compensation=none runs it.
robot:
  limits:               # the Panda's published joint limits (libfranka's rate_limiting.h)
    acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]          # [rad/s^2]: on the robot a run stops past it
    jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]  # [rad/s^3]
    torque_rate: 1000.0  # [N m/s] libfranka's kMaxTorqueRate: a motion's jerk keeps its torque within half of it
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}   # [m]; finger 2 mimics finger 1
  rated_payload: 3.0    # [kg] the Panda's rated payload (the payload_rated and pickup cases of gid-sim robustness)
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
  a1: 30.0     # [1/s]    servo-constraint (10): roots -10 and -20, omega = 10 1/s
  a2: 200.0    # [1/s^2]
  Q: 50        # Q/2 = 2.5 omega; not (81). Q = 30-40 leaves a limit cycle in the armature case with this floor
  gamma: 4
  p: 4
  rho_0: 1.0e-12              # [rad^2] the guard's floor, and u_r = q_r_dot (no (41)): chosen by the Panda's matrix
  reference_velocity: desired # (docs/robustness.md, "The Panda's default"); the paper's: 1e-6 and integrated
  beta: 0.6
  delta: 0.1
  guard: feedforward   # w = M^-1 (C + G) + qdd_r outside the servo-constraint
  compensation: [observer, coulomb]   # the momentum observer, and the Coulomb friction learnt from it ("Model error")
  observer_gain: 400       # K_O [1/s]; K_O dt = 0.4 at 1 kHz; the estimate's lag 1/K_O + 1/filter = 5 ms (the matrix's)
  observer_filter: 400     # [1/s] the low pass on its residual (sensor noise)
  model_friction: true     # the URDF's <dynamics damping friction> in the model
simulation:
  duration: 10.0
  mode: sampled        # step() at control_rate, torque held (zero-order hold), as a real arm runs it;
  control_rate: 1000   # [Hz]                 `mode: continuous` is the law at every RK4 stage instead
  plant_dt: 0.0001     # [s] the plant's own RK4 step
  dt: 0.001            # [s] the RK4 step of the continuous mode
  log_interval: 0.01   # [s] a whole number of control periods
plant:
  engine: pinocchio    # or mujoco (pip install -e '.[mujoco]'): a plant the controller did not write
