# Franka Research 3 (fingers locked: 7 arm joints) through five joint goals from its home pose and back, each reached
# at rest and held 1 s, the motions between them timed by Ruckig within 0.3 x the arm's limits (the URDF's velocity
# limits, robot.limits' acceleration and jerk): goals, not a trajectory someone computed. The goals are checked
# against the joint limits and the URDF's self-collision geometry before the arm moves.
#   gid-sim --robot fr3 --config fr3_waypoints                                        # the Pinocchio plant
#   gid-sim --robot fr3 --config fr3_waypoints --set plant.engine=franka --set plant.host=127.0.0.1  # franky-sim
# The controller is configs/fr3.yaml's with the candidate reading of docs/robustness.md ("The joint-space law's
# precision": rho_0 1e-12, reference_velocity desired), which holds each goal to ~1e-6 rad (the default floor
# rho_0 = 1e-6 leaves 1-3e-4 rad at a goal); see docs/franka.md, "Goals".
robot:
  limits:               # the FR3's published joint limits (Franka's datasheet; the URDF has velocity and effort)
    acceleration: 10.0  # [rad/s^2] every joint: on the robot a run stops past it (robot_guard)
    jerk: 5000.0        # [rad/s^3]
    torque_rate: 1000.0 # [N m/s] libfranka's kMaxTorqueRate: a motion's jerk keeps its torque within half of it
  locked_joints: {fr3_finger_joint1: 0.0, fr3_finger_joint2: 0.0}   # [m]; finger 2 mimics finger 1
  rated_payload: 3.0    # [kg]
reference:
  type: waypoints
  points:               # [rad] joint goals, in order; the first motion starts at initial.q (or the arm's pose)
    - [0.3, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]
    - [0.3, 0.3, 0.0, -1.8, 0.0, 1.9, 0.785]
    - [-0.2, 0.3, 0.3, -1.8, 0.3, 1.9, 0.5]
    - [-0.2, -0.2, 0.3, -2.0, 0.3, 1.6, 0.5]
    - [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]
  speed_fraction: 0.3   # of the velocity, acceleration and jerk limits
  hold: 1.0             # [s] at each goal
initial:
  q: [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]       # [rad] franky-sim's home pose
controller:
  a1: 30.0     # [1/s]    servo-constraint (10): roots -10 and -20, omega = 10 1/s
  a2: 200.0    # [1/s^2]
  Q: 40
  gamma: 4
  guard: feedforward
  rho_0: 1.0e-12                  # the candidate reading (docs/robustness.md): the goals held to ~1e-6 rad
  reference_velocity: desired
  compensation: [observer, coulomb]
  observer_gain: 150       # K_O [1/s]
  observer_filter: 300     # [1/s]
simulation:
  duration: 10.0       # [s] the five motions and their holds take 8.9 s
  mode: sampled
  control_rate: 1000   # [Hz] the robot's rate
  log_interval: 0.001  # [s] every tick (the goals' holds measured from it)
plant:
  engine: pinocchio    # or mujoco, or franka (with plant.host)
