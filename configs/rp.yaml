# The paper's RP arm example (section 12), for urdf/rp.urdf: the law as printed.
#   gid-sim --robot rp --config rp
# (111) with the gain (56), the paper's Q = 60 I of (126), guard none (singular at e_q = 0, as printed),
# in the continuous mode, where it converges (RK4, the law at every stage, on the arm's own model).
# The same arm with the default controller (guard feedforward, the momentum observer), sampled at 1 kHz
# against a plant: configs/rp_sampled.yaml.
reference:
  type: paper_rp      # (114)-(115)
  l: 1.0              # l of (113) [m]
initial:
  q: [-pi/2, 2.8]     # theta [rad], d [m]
  u: [0.4, -0.2]      # theta_dot [rad/s], d_dot [m/s]
controller:
  a1: 7.0             # servo-constraint (10) [1/s]
  a2: 4.0             # servo-constraint (10) [1/s^2]
  Q: 60               # (126)
  gamma: 100          # (83); used by the design checks, not by the law
  p: 4                # p-norm of the DSGI (22)
  beta: 0.6           # damping threshold of (109) on |A|
  delta: 0.1          # h(delta) = 1 - delta in (24)
  reference_velocity: integrated
  reference_inverse: ccgi
  scaling: p_power
  nullspace_gain: projected
  sylvester: closed_form
  guard: none         # the law as printed (docs/robustness.md, "Bounded at the goal", for the guards)
simulation:
  mode: continuous
  duration: 40.0      # [s]
  dt: 0.001           # RK4 step [s]
  integrator: rk4
  log_interval: 0.01  # [s]
