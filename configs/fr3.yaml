# Franka Research 3 (fingers locked: 7 arm joints) tracking a 0.3 rad, 0.2 Hz sinusoid about its start: the same
# config on the robot (libfranka), on franky-sim standing in for it, and on the simulated plants.
#   gid-sim --robot fr3 --config fr3                                       # the Pinocchio plant (the URDF's dynamics)
#   gid-sim --robot fr3 --config fr3 --set plant.engine=franka --set plant.host=127.0.0.1   # franky-sim, or an FR3
# --robot fr3 is franky-sim's fr3.urdf (pip install 'gid_pin[franka]'); on a real arm pass its own URDF with --urdf.
# On a robot the run starts where the arm is: initial.q is franky-sim's home pose, checked against the arm's
# (within 0.05 rad). See docs/franka.md for the conventions (gravity excluded, the torque rate limited) and what
# the URDF does not say of the arm (its armature and dry friction: gid-sim identify).
robot:
  limits:               # the FR3's published joint limits (Franka's datasheet; the URDF has velocity and effort)
    acceleration: 10.0  # [rad/s^2] every joint: on the robot a run stops past it (robot_guard)
    jerk: 5000.0        # [rad/s^3]
    torque_rate: 1000.0 # [N m/s] libfranka's kMaxTorqueRate: a motion's jerk keeps its torque within half of it
  locked_joints: {fr3_finger_joint1: 0.0, fr3_finger_joint2: 0.0}   # [m]; finger 2 mimics finger 1
  rated_payload: 3.0    # [kg]
reference:
  type: sinusoid
  offset: start         # about the start pose
  amplitude: [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]    # [rad]
  frequency: 0.2                                    # [Hz]: peak velocity 0.38 rad/s
  phase: 0.0                                        # [rad]: q_r(0) is the start pose
  ramp: 1.0             # [s] a smooth start: the motion ramped in over the first second, q_r_dot(0) = 0 as the arm
                        # at rest (without it the sinusoid starts at 0.38 rad/s: 0.10 rad of error at the start)
initial:
  q: [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]       # [rad] franky-sim's home pose
controller:
  a1: 30.0     # [1/s]    servo-constraint (10): roots -10 and -20, omega = 10 1/s (configs/panda.yaml's gains)
  a2: 200.0    # [1/s^2]
  Q: 40
  gamma: 4
  guard: feedforward
  compensation: [observer, coulomb]
  observer_gain: 150       # K_O [1/s]
  observer_filter: 300     # [1/s]
simulation:
  duration: 30.0
  mode: sampled
  control_rate: 1000   # [Hz] the robot's rate
  log_interval: 0.01   # [s]
plant:
  engine: pinocchio    # or mujoco, or franka (with plant.host)
