# Franka Research 3 (fingers locked): the hand on a 0.1 m circle in space, the task-space GID with a posture and
# the joint limits in the null-control; the same config on the robot (libfranka) and on the simulated plants.
#   gid-sim --robot fr3 --config fr3_task
#   gid-sim --robot fr3 --config fr3_task --set plant.engine=franka --set plant.host=127.0.0.1
robot:
  limits:               # the FR3's published joint limits (Franka's datasheet; the URDF has velocity and effort)
    acceleration: 10.0  # [rad/s^2] every joint: on the robot a run stops past it (robot_guard)
    jerk: 5000.0        # [rad/s^3]
    torque_rate: 1000.0 # [N m/s] libfranka's kMaxTorqueRate: a motion's jerk keeps its torque within half of it
  locked_joints: {fr3_finger_joint1: 0.0, fr3_finger_joint2: 0.0}   # [m]
  rated_payload: 3.0    # [kg]
task:
  frame: fr3_hand
  origin: start         # the path relative to the hand at the start [m]
  # ramp [s]: a smooth start, the circle's motion ramped in over the first second (begun at rest, as the arm)
  reference: {type: circle, center: [0.0, 0.1, 0.0], radius: 0.1, frequency: 0.2, normal: [1, 0, 0], ramp: 1.0}
  W: 1
  objectives:
    posture: {weight: 10}                        # [1/s^2] toward the start
    joint_limits: {weight: 0.1, activation: 0.3}
initial:
  q: [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]   # [rad] franky-sim's home pose (on a robot: checked, within 0.05)
controller:
  type: gid
  a1: 30.0     # [1/s]
  a2: 200.0    # [1/s^2]
  guard: feedforward
  rho_0: 1.0e-10  # [m^2] the floor: the task default 1e-14 chattered into libfranka's rate limiter on 6-8 % of the
                  # ticks after the first second through franky-sim, 1e-10 on 0.1 %, at the same error (docs/franka.md)
  compensation: [observer, coulomb]
  observer_gain: 150
  observer_filter: 300
simulation:
  duration: 30.0
  control_rate: 1000   # [Hz]
  log_interval: 0.01   # [s]
plant:
  engine: pinocchio    # or mujoco, or franka (with plant.host)
