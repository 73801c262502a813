# UR5 of example-robot-data tracking a per-joint sinusoid.
#   gid-sim --robot ur5 --config configs/ur5.yaml
# The reference stays far inside the URDF's limits (+-2 pi rad, 3.15 rad/s). Gains for the rate
# (docs/robustness.md, "Model error"): servo bandwidth omega = 10 1/s, the roots of (10) at -10 and
# -20 (a1 = 30, a2 = 200), Q = 40 I (Q/2 = 2 omega); `gid-sim design` puts the bound of the 1 kHz rate
# at omega <= 532 and of the effort limits, for this start, at omega <= 14.1. The controller's model
# gets the URDF's friction, and the momentum observer (K_O = 400 1/s, its residual filtered at 400 1/s;
# 150 and 300 until 2026-12-24: docs/robustness.md, "The Panda's default") estimates what it still misses.
# The default before the model-error issue: --set controller.compensation=none (with a1 = 6, a2 = 8,
# Q = 8: omega = 2). The law as printed needs Q = 400 I for (81): --set controller.guard=none
# --set controller.Q=400 --set controller.compensation=none.
robot:
  rated_payload: 5.0    # [kg] the UR5's rated payload (the payload_rated and pickup cases of gid-sim robustness)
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
  a1: 30.0     # [1/s]    servo-constraint (10): roots -10 and -20, omega = 10 1/s
  a2: 200.0    # [1/s^2]
  Q: 40        # Q/2 = 2 omega, computed torque's K_d (docs/robustness.md, "Bounded at the goal"); not (81)
  gamma: 2.5
  p: 4
  beta: 0.6
  delta: 0.1
  guard: feedforward   # w = M^-1 (C + G) + qdd_r outside the servo-constraint
  rho_0: 1.0e-14              # [rad^2] the guard's floor, and u_r = q_r_dot (no (41)): chosen by the UR5's matrix
  reference_velocity: desired # (docs/robustness.md, "precision"): nominal 1.38e-6 rad, was 9.85e-5 (1e-6, integrated)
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
