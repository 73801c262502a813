# UR5 (6 joints): tool0 tracks a circle in space, GID on the task's deviation norm phi = e_x^T W e_x
# (docs/task_space.md), with a posture and the joint limits in the null-control.
#   gid-sim --robot ur5 --config configs/ur5_task.yaml
# The circle: 0.1 m radius, 0.2 Hz, in the y-z plane; its start 5 cm above tool0 at initial.q. 3 of the 6
# joints go to the task, 3 are left to the objectives.
robot:
  rated_payload: 5.0    # [kg]
task:
  frame: tool0
  origin: start
  reference: {type: circle, center: [0.0, 0.1, 0.05], radius: 0.1, frequency: 0.2, normal: [1, 0, 0]}
  W: 1
  objectives:
    posture: {weight: 10}
    joint_limits: {weight: 0.1, activation: 0.3}
initial:
  q: [0.1, -1.0, 1.5, -1.5, -1.5, 0.1]          # [rad]
controller:
  type: gid
  a1: 30.0
  a2: 200.0
  guard: feedforward
  compensation: [observer, coulomb]
  observer_gain: 150
  observer_filter: 300
simulation:
  duration: 30.0
  control_rate: 1000
  plant_dt: 0.0001
  log_interval: 0.01
plant:
  engine: pinocchio
