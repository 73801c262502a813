# UR5 of example-robot-data tracking a per-joint sinusoid. Run with
#   gid-sim --urdf "$(python -c 'from example_robot_data import robots_loader as r; print(r.ROBOTS["ur5"]().df_path)')" --config configs/ur5.yaml
reference:
  type: sinusoid
  offset: [0.0, -1.2, 1.4, -1.6, -1.57, 0.0]   # [rad]
  amplitude: 0.3                               # [rad], every joint
  frequency: 0.1                               # [Hz]
  phase: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]        # [rad]
initial:
  q: [0.1, -1.0, 1.5, -1.5, -1.5, 0.1]         # [rad]
  u: [0, 0, 0, 0, 0, 0]                        # [rad/s]
controller:
  a1: 7.0
  a2: 4.0
  Q: 60
  gamma: 100
  p: 4
  beta: 0.6
  delta: 0.1
simulation:
  duration: 20.0
  dt: 0.001
  log_interval: 0.01
