# Franka Panda (fingers locked: 7 joints): the hand tracks a circle in space, GID on the task's deviation norm
# phi = e_x^T W e_x (docs/task_space.md), with a posture and the joint limits in the null-control.
#   gid-sim --robot panda --config configs/panda_task.yaml
# The circle: 0.1 m radius, 0.2 Hz, in the y-z plane; its start 5 cm above the hand at initial.q (issue "Task
# space"'s path). 3 of the 7 joints go to the task, 4 are left to the objectives.
# Peers at the same bandwidth: --set controller.type=operational_space (or cartesian_impedance, task_qp).
robot:
  limits:               # the Panda's published joint limits (libfranka's rate_limiting.h)
    acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]          # [rad/s^2]: on the robot a run stops past it
    jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]  # [rad/s^3]
    torque_rate: 1000.0  # [N m/s] libfranka's kMaxTorqueRate: a motion's jerk keeps its torque within half of it
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}   # [m]
  rated_payload: 3.0    # [kg] (the payload_rated and pickup cases of gid-sim robustness)
task:
  frame: panda_hand
  origin: start         # the path's points relative to the hand at initial.q [m]
  reference: {type: circle, center: [0.0, 0.1, 0.05], radius: 0.1, frequency: 0.2, normal: [1, 0, 0]}
  W: 1                  # phi = e_x^T W e_x, W = 1 I
  objectives:
    posture: {weight: 10}                        # [1/s^2] toward initial.q
    joint_limits: {weight: 0.1, activation: 0.3}  # a barrier within 0.3 rad of every limit
initial:
  q: [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]      # [rad]
controller:
  type: gid
  a1: 30.0     # [1/s]    the servo-constraint (10) on phi: roots -10 and -20, omega = 10 1/s
  a2: 200.0    # [1/s^2]
  guard: feedforward       # w = M^-1 (C + G) + J_# (x_r_ddot - J_dot u) outside the servo-constraint
  compensation: [observer, coulomb]   # the momentum observer and the Coulomb friction learnt from it
  observer_gain: 150       # K_O [1/s]
  observer_filter: 300     # [1/s]
simulation:
  duration: 30.0
  control_rate: 1000   # [Hz] (a task config runs the sampled loop)
  plant_dt: 0.0001     # [s]
  log_interval: 0.01   # [s]
plant:
  engine: pinocchio    # or mujoco (pip install -e '.[mujoco]')
