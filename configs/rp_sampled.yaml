# The paper's RP arm (section 12) with the default controller, sampled at 1 kHz against a plant.
#   gid-sim --robot rp --config rp_sampled
#   gid-sim robustness --robot rp --config rp_sampled --engine mujoco
# The paper's reference (114)-(115) and initial state, the feedforward guard and the momentum observer.
# omega = 1.5 1/s (roots -1.5 and -3 of (10)): the paper's start is 2.4 rad off its reference, and
# `gid-sim design` puts the bound of the effort limits at omega <= 1.74 for it (the rate allows 532).
# The law as printed is configs/rp.yaml.
reference:
  type: paper_rp      # (114)-(115)
  l: 1.0              # l of (113) [m]
initial:
  q: [-pi/2, 2.8]     # theta [rad], d [m]
  u: [0.4, -0.2]      # theta_dot [rad/s], d_dot [m/s]
controller:
  a1: 4.5             # servo-constraint (10) [1/s]: roots -1.5 and -3, omega = 1.5 1/s
  a2: 4.5             # [1/s^2]
  Q: 6                # Q/2 = 2 omega (docs/robustness.md, "Bounded at the goal")
  gamma: 100          # (83); used by the design checks, not by the law
  p: 3                # the DSGI's power (22), the floor and u_r = q_r_dot (no (41)): chosen by this arm's matrix
  beta: 0.6
  delta: 0.1
  guard: feedforward  # bounded at e_q = 0
  rho_0: 1.0e-14      # [rad^2] (docs/robustness.md, "precision": ahead of computed torque in every case; was 1e-6,
  reference_velocity: desired   # p 4 and integrated, the paper's, as configs/rp.yaml keeps them)
  compensation: [observer, coulomb]   # the momentum observer, and the Coulomb friction learnt from it ("Model error")
  observer_gain: 400       # K_O [1/s]; K_O dt = 0.4 at 1 kHz; the estimate's lag 1/K_O + 1/filter = 5 ms (the matrix's;
  observer_filter: 400     # [1/s]   100 and 200 until 2026-12-24: docs/robustness.md, "The Panda's default")
simulation:
  duration: 40.0      # [s]
  mode: sampled
  control_rate: 1000  # [Hz]
  plant_dt: 0.0001    # [s]
  log_interval: 0.01  # [s]
plant:
  engine: pinocchio   # or mujoco
