# The UR5 tracking a planner's 50 Hz joint-space trajectory (examples/planner_csv.py), the default controller.
#   gid-sim --robot ur5 --config examples/planner_ur5.yaml
reference:
  type: csv
  path: planner_ur5.csv    # header t, then one column per joint (relative to this file)
initial:
  q: [0.0, -1.2, 1.4, -1.6, -1.5, 0.0]   # [rad] the plan's first sample, at rest
controller:
  a1: 30.0
  a2: 200.0
  Q: 40
  gamma: 4
  guard: feedforward
  compensation: [observer, coulomb]
  observer_gain: 150
  observer_filter: 300
simulation:
  duration: 6.0        # [s] the 4 s plan, then 2 s held at its last sample
  mode: sampled
  control_rate: 1000
  log_interval: 0.01
  tolerance: 0.001     # [rad] over the last 3 s
