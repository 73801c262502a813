"""The config reference: what each key of the YAML config means, with its default.

The table of docs/config.md is generated from this and :data:`gid_pin.config.config.SCHEMA` and
committed, so a reader on a forge sees it too: ``python -m gid_pin.config.docs docs/config.md``
writes it between the page's two markers.  A test checks that every key of the schema is
described here and nothing else is, and that the committed page holds exactly the generated table,
so the reference cannot drift from the loader.
"""

from __future__ import annotations

from .schema import SCHEMA

#: dotted key -> (default, meaning), Markdown
KEYS: dict[str, tuple[str, str]] = {
    'robot.gravity': ('`[0, 0, -9.81]`', 'gravity in the world frame [m/s²]'),
    'robot.locked_joints': ('`{}`', 'joints to lock, `{name: coordinate [rad or m]}` (Pinocchio `buildReducedModel`)'),
    'robot.nonphysical_inertia': ('`error`', 'a moving link whose inertia no rigid body has (not positive semi-definite, or breaking the triangle inequality): `error`, or `warn` to accept it with a warning (allegro and alex_psyonic hands of example-robot-data need it); on a link welded to the base it is always a warning'),
    'robot.package_dirs': ('`[]`', 'directories where `package://` meshes resolve, and the only places besides the URDF\'s own directory, example-robot-data\'s package and the ROS packages the URDF lies in (an ancestor holding a `package.xml`: the nearest, and those its `package://` URIs name; a directory without a `package.xml` is never a package, whatever its name) from which a mesh is read for `--html`/`--view`; never `/` or a home directory as a whole; relative to the config file (also `--package-dir DIR`)'),
    'robot.limits': ('none', 'the arm\'s joint limits the URDF does not give, as its maker publishes them: `acceleration` [rad/s^2] and `jerk` [rad/s^3], a number or one per joint (configs/fr3.yaml: 10 and 5000; configs/panda.yaml: libfranka\'s); on a robot a joint accelerating past its limit stops the run (the damping stop)'),
    'robot.payload': ('none', 'a payload or tool the arm carries: `{mass [kg], com [m] (in the link\'s frame), inertia [kg m^2] (3 principal moments about the com, or a 3 × 3 matrix), link}` (default link: the one the last joint moves, the FR3\'s `fr3_link7`; `fr3_link8` is its flange); in the controller\'s model (M, C, G) and in a URDF plant (the arm carries it); on a Franka given to the robot too (libfranka\'s `set_load`, its centre of mass in the flange frame) so that the gravity the robot adds holds it'),
    'robot.rated_payload': ('none', 'the payload the arm is rated for [kg] (Panda 3, UR5 5): the `payload_rated` and `pickup` cases of `gid-sim robustness`'),
    'robot.plant_urdf': ('none', 'a second URDF simulated as the plant (same joints), for model-mismatch studies; relative to the config file'),
    'reference.type': ('—', '`paper_rp`, `sinusoid`, `quintic`, `expression`, `csv` (a planner\'s trajectory from a file), `waypoints` (joint goals, timed by Ruckig within the arm\'s limits) or `excitation` (an identification\'s band-limited Fourier series about the start, at rest at both ends, inside the limits)'),
    'reference.l': ('`1.0`', '`paper_rp`: the l of (113) [m]; q_r from (114)–(115)'),
    'reference.offset': ('`0`', '`sinusoid`: q_r = offset + amplitude sin(2π frequency t + phase) [rad or m]; `start`: the joint coordinates the run starts from (`initial.q`, or the robot\'s pose)'),
    'reference.amplitude': ('`0`', '`sinusoid` [rad or m]'),
    'reference.frequency': ('`0`', '`sinusoid` [Hz]'),
    'reference.phase': ('`0`', '`sinusoid` [rad]'),
    'reference.path': ('—', '`csv`: a planner\'s trajectory, a CSV file (relative to the config): a header `t` [s] then one column per joint named as the URDF\'s (`NAME` or `q[NAME]`, any order) [rad or m], optional `qd[NAME]` and `qdd[NAME]` (both or neither); a clamped cubic spline through the positions (at rest at both ends), or the quintic Hermite spline through all three, held at the last sample after it; every row inside the URDF\'s position and velocity limits'),
    'reference.harmonics': ('`5`', '`excitation`: harmonics L of the band-limited Fourier series per joint (`gid-sim identify`\'s excitation: docs/franka.md, "What the URDF does not say")'),
    'reference.base_frequency': ('`0.1`', '`excitation`: its base frequency f_0 [Hz] (period 1 / f_0, harmonics up to L f_0)'),
    'reference.seed': ('`0`', '`excitation`: the seed its coefficients are drawn from (the best conditioned of 8 draws is kept)'),
    'reference.ramp': ('`1`', '`excitation`: the time [s] it takes to ramp up from rest at the start, and down to it at the end'),
    'reference.margin': ('`0.1`', '`excitation`: how far [rad or m] it stays inside the joint limits'),
    'reference.coefficients': ('—', '`excitation`: the series\' coefficients `{a: [[...]], b: [[...]]}`, one row a joint, one column a harmonic, scaled to the limits as a draw is (instead of the seed\'s draws; `gid-sim identify --optimise` gives its run those it optimised, docs/identify.md); refused where the arm would touch itself'),
    'reference.speed_fraction': ('`0.4`', '`excitation`: its largest joint speed, a fraction of the URDF\'s velocity limits; `waypoints` (default `0.2`): the fraction of the URDF\'s velocity limits and of `robot.limits`\' acceleration and jerk the motions keep within'),
    'reference.points': ('—', '`waypoints`: a list of joint goals [rad or m], each reached at rest from the one before (the first from the run\'s start: `initial.q`, or the robot\'s pose), the motions timed by Ruckig (time-optimal, jerk-limited, every joint synchronised; q_r is C²); each goal within the URDF\'s limits by 0.1 and the whole path free of self-collision (the URDF\'s collision geometry), else refused before the arm moves; needs `robot.limits`'),
    'reference.hold': ('`0.5`', '`waypoints`: how long [s] each goal is held before the next motion (after the last, q_r stays there)'),
    'reference.start': ('—', '`quintic`: start coordinates [rad or m], or `start` (the run\'s start, as for `offset`)'),
    'reference.goal': ('—', '`quintic`: goal coordinates [rad or m]'),
    'reference.duration': ('—', '`quintic`: duration of the rest-to-rest move [s]'),
    'reference.t0': ('`0`', '`quintic`: start time [s]'),
    'reference.expressions': ('—', '`expression`: one expression in `t` per joint, e.g. `pi*sin(pi/6*t)`; `+ - * / ^ **`, `pi`, `e`, sin cos tan exp log sqrt sinh cosh tanh atan. Parsed as data and differentiated exactly, never evaluated as code'),
    'initial.q': ('—', 'initial joint coordinates [rad or m]; in a task config without it, the damped least-squares IK to the path\'s start from the middle of the joint ranges'),
    'initial.u': ('—', 'initial joint velocities [rad/s or m/s]'),
    'controller.type': ('`gid`', '`gid` (the paper\'s law), `computed_torque` or `pd_gravity` (baselines, see "Real loops"); in a task config `gid` (the task-space law), `operational_space`, `cartesian_impedance`, `task_qp` or `pink_gid` (docs/task_space.md)'),
    'controller.guard': ('`feedforward`', '`feedforward`, `handoff`, `floor`, `error_damping` or `none` (the law as printed): see "Bounded at the goal"'),
    'controller.rho_0': ('`1e-6`', 'the floor ρ_0 of `floor`, `feedforward` and `handoff` [rad², the units of ‖A‖²], > 0 (a task config: default `1e-14` [m²], chosen by the matrix: docs/task_space.md; `configs/ur5.yaml` and '
                         '`configs/rp_sampled.yaml` set `1e-14` rad², chosen by theirs: docs/robustness.md, "precision")'),
    'controller.kappa': ('`0.001`', 'κ of `error_damping`, ρ = κ‖A‖ [rad or m], > 0'),
    'controller.epsilon': ('`0.001`', 'ε of `handoff`: linear error feedback inside ‖e_q‖ < ε, blended up to 2ε [rad or m], > 0'),
    'controller.compensation': ('`[observer, coulomb]` (sampled), `none` (continuous)', 'what estimates and cancels the torque the model misses, for every `controller.type` alike (`gid_pin/control/compensation/`): `observer` (the generalized-momentum disturbance observer), `coulomb` (after `observer`: Coulomb friction learnt from the jump of the observer\'s residual at each reversal of the reference velocity, and fed forward on it), `integral` (integral action on the error dynamics, with anti-windup), `adaptive` (the observer and an online estimate of the last body\'s inertial parameters: the payload\'s mass is learnt and reported), a list of them (not observer with adaptive; `observer` alone is the default before `coulomb` was added), or `none` (the controller alone, the default before the model-error issue); sampled mode only (see "Model error")'),
    'controller.adaptation_gain': ('`20`', '`adaptive`: γ [1/s] of the normalised gradient that fits the last body\'s parameters to the observer\'s residual'),
    'controller.adapted_parameters': ('`mass`', '`adaptive`: `mass` (a point payload: its mass and offset, within 0.5 m of the body\'s frame) or `all` (the body\'s ten inertial parameters, kept physical; the rotational inertia is poorly excited by a slow reference)'),
    'controller.observer_gain': ('`100`', '`observer`: K_O [1/s], the bandwidth at which the residual r follows the missing torque; the rate needs K_O·dt < 1 (`gid-sim design`)'),
    'controller.observer_filter': ('`200`', '`observer`: bandwidth [1/s] of the low pass on r before it is applied (cuts the sensor noise K_O M σ_u that reaches the command), or `none`'),
    'controller.integral_gain': ('ω³/16', '`integral`: K_I [1/s³] of F_I = −M(q) K_I ∫e_q dt, ω the servo-constraint\'s bandwidth (the Routh bound of the linearised loop is 2ω³)'),
    'controller.model_friction': ('`true`', "sampled mode: the URDF's `<dynamics damping friction>` in the controller's model, F += b u + c tanh(v / `coulomb_velocity`), v per `coulomb_on`; `false` leaves it out (the default before the model-error issue)"),
    'controller.coulomb_velocity': ('`0.01`', "the tanh smoothing velocity of the model's Coulomb friction, declared and learnt [rad/s or m/s]"),
    'controller.coulomb_on': ('`reference` (a task config: `measured`)', "the velocity v of the declared Coulomb friction c tanh(v / v_c): `reference` (q̇_r, fed forward: it breaks the friction of a light joint the law alone cannot; with `measured`, the default before the own-arm issue, the z1 ends 0.056 rad off, docs/arms.md) or `measured` (u). In task space q̇_r is J_# ẋ_r, without the self-motion: there `measured` is the default (the FR3 through libfranka, identified: 7.9e-5 m, 2.7e-4 at `reference`; docs/franka.md)"),
    'controller.kp': ('bandwidth', 'baselines: K_p per joint (a number or one per joint); `computed_torque` [1/s²] default ω², `pd_gravity` [N m/rad or N/m] default ω² diag M(q0); in a task config the peers\' task stiffness K_p [1/s²], one number, default ω²'),
    'controller.kd': ('bandwidth', 'baselines: K_d per joint; `computed_torque` [1/s] default 2ω, `pd_gravity` [N m s/rad or N s/m] default 2ω diag M(q0); in a task config the peers\' task damping K_d [1/s], one number, default 2ω'),
    'controller.watchdog_force_factor': ('`10`', "`step()` raises `WatchdogError` rather than return \\|F_j\\| above this multiple of joint j's URDF effort limit (joints without a limit are not checked); `inf` disables"),
    'controller.watchdog_error_bound': ('`10`', '`step()` raises `WatchdogError` when ‖e_q‖ exceeds this [rad, m mixed]; `inf` disables'),
    'controller.a1': ('`7`', 'servo-constraint coefficient a1 of (10) [1/s], > 0 (a task config: default `30`)'),
    'controller.a2': ('`4`', 'servo-constraint coefficient a2 of (10) [1/s²], > 0 (a task config: default `200`)'),
    'controller.Q': ('—', 'Q of (68): a number c (Q = c I) or an n×n symmetric positive definite matrix'),
    'controller.gamma': ('`100`', 'γ of (71)/(83), > 0; used by design checks, not by the law'),
    'controller.p': ('`4`', 'the vector p-norm of the DSGI (22), ≥ 1 (`configs/rp_sampled.yaml` sets `3`: docs/robustness.md, '
                         '"The DSGI\'s power p")'),
    'controller.beta': ('`0.6`', 'threshold β of the damped CCNP (109) on ‖A‖; `0` switches the damped form off'),
    'controller.delta': ('`0.1`', 'δ of the perturbed CCNP (24), h(δ) = 1 − δ; δ = 0 (h = 1) and δ = −1 (h = 2) are refused'),
    'controller.reference_velocity': ('`integrated`', '`integrated` or `desired` (see readings; `configs/ur5.yaml` and '
                                      '`configs/rp_sampled.yaml` set `desired`, chosen by their matrices: docs/robustness.md, '
                                      '"precision")'),
    'controller.reference_inverse': ('`ccgi`', '`ccgi` or `dsgi` (see readings)'),
    'controller.scaling': ('`p_power`', '`p_power`, `squared` or `none` (see readings)'),
    'controller.nullspace_gain': ('`projected`', '`projected` or `literal` (see readings)'),
    'controller.sylvester': ('`closed_form`', '`closed_form` or `kronecker`: how (56) is solved; both give the same gain'),
    'simulation.duration': ('`40`', 'simulated time [s]'),
    'simulation.dt': ('`0.001`', 'RK4 step [s]; the law is evaluated at every stage'),
    'simulation.integrator': ('`rk4`', '`rk4` (fixed step) or `adaptive` (scipy RK45)'),
    'simulation.log_interval': ('`0.01`', 'interval of the rows of `trajectory.csv` [s]; a whole multiple of `dt` for `rk4`'),
    'simulation.divergence_threshold': ('`1e6`', 'a run stops as diverged when a component of u or u_r exceeds this [rad/s or m/s] (or any state is not finite)'),
    'simulation.rtol': ('`1e-8`', '`adaptive` only: relative tolerance'),
    'simulation.atol': ('`1e-10`', '`adaptive` only: absolute tolerance'),
    'simulation.max_step': ('`0.01`', '`adaptive` only: largest step [s]'),
    'simulation.mode': ('`continuous`', '`continuous` (the law at every RK4 stage, on the controller\'s own model; the paper\'s figures) or `sampled` (`step()` once per control period, torque held, against a plant: see "Real loops")'),
    'simulation.control_rate': ('`1000`', '`sampled`: control rate [Hz]; `log_interval` must be a whole number of its periods'),
    'simulation.tolerance': ('`0.01` (joint space), `0.001` (task)', "the verdict: a finished run whose largest error over its tail (the last 10 s, or the last half of a shorter run) is past this [rad or m] has the status `off-track`, with its worst joint or axis (`--check`: exit 4)"),
    'simulation.plant_dt': ('`1e-4`', "`sampled`: the plant's own RK4 step [s] (a period is split into equal steps no longer than this)"),
    'plant.engine': ('`pinocchio`', "`sampled`: `pinocchio` (ABA, RK4), `mujoco` (the optional extra `pip install -e '.[mujoco]'`) or `franka`, a robot through libfranka (`pip install -e '.[franka]'`, with `plant.host`; the simulated plant's keys are refused then: docs/franka.md)"),
    'plant.mass_scale': ('`1`', "every plant link's mass and rotational inertia times this (the controller keeps the URDF's)"),
    'plant.payload': ('none', "a point mass in the plant, `{link: NAME, mass: KG, offset: [x, y, z], at: T}` (offset [m] in the link's frame, default 0; `at` [s]: picked up at that time, sampled mode only; default: there from the start)"),
    'plant.com_shift': ('`0`', "every moving body's centre of mass in the plant moved by this distance [m] along (1, 1, 1)/√3 of its joint frame (the controller keeps the URDF's)"),
    'plant.push': ('none', "`sampled`: an external push, `{link: NAME, force: [fx, fy, fz], start: T, duration: D}`: a world-frame force [N] at the centre of mass of the body carrying the link, over [T, T + D) [s] (MuJoCo's `xfrc_applied`, Pinocchio's external forces in ABA)"),
    'plant.viscous_friction': ('`0`', "`sampled`: viscous joint friction, added to the URDF's `<dynamics damping>` [N m s/rad or N s/m] (a number or one per joint)"),
    'plant.coulomb_friction': ('`0`', "`sampled`: Coulomb joint friction, added to the URDF's `<dynamics friction>` [N m or N]. Pinocchio: −c tanh(u / `coulomb_velocity`); MuJoCo: its `frictionloss`"),
    'plant.mujoco_friction': ('`coulomb`', "`mujoco`: how stiff MuJoCo's `frictionloss` (the URDF's `friction`) is: `coulomb` (its `solreffriction` 2 `plant_dt`, `solimpfriction` 0.99: the declared Coulomb friction, a joint held below it creeps at < 1 % of what `soft` lets it) or `soft` (MuJoCo's defaults, 0.02 s: the Unitree z1's gripper slides at 0.39 rad/s under half its friction, 2.3 x the speed that the declared friction allows above it; the default before the own-arm issue)"),
    'plant.joint_limits': ('`false`', "`mujoco` only: keep the URDF's joint limits as MuJoCo limit constraints (the controller's model has no limits)"),
    'plant.coulomb_velocity': ('`0.01`', "the smoothing velocity of the Pinocchio plant's Coulomb friction [rad/s or m/s]"),
    'plant.armature': ('`0`', "`sampled`: rotor inertia added to every joint's in the plant [kg m² or kg] (a number or one per joint): what the controller's model lacks of the drives"),
    'plant.mjcf': ('none', "`mujoco`: a MuJoCo model file run as the plant instead of the URDF (relative to the config; e.g. franky-sim's `fr3.xml`), its joints matched by name, their actuators silenced; its own inertias, armature, damping, frictionloss, limits, contacts, integrator and timestep (the URDF plant's keys are refused with it)"),
    'plant.host': ('—', "`franka` only: the robot's address (an FR3 or Panda's FCI, e.g. `172.16.0.2`; franky-sim's on loopback, e.g. `127.0.0.1`); the run starts where the arm is (docs/franka.md)"),
    'plant.realtime': ('`ignore`', "`franka` only: the loop's real-time scheduling: `ignore` (libfranka's `kIgnore`: its connection sets `SCHED_FIFO` 99 where it silently may), `fifo` (the loop's thread `SCHED_FIFO` 99 and the memory locked, on any kernel, or the run refused: a busy workstation, franky-sim) or `enforce` (the same and libfranka's `kEnforce`: a real arm on a PREEMPT_RT kernel); refused in one line where the system does not allow it; whatever the mode, the thread's own scheduling is given back when the robot is released, and summary.json's `plant.scheduling` says what the loop ran at"),
    'safety.collision': ('`{enabled: auto}`', "collision detection on the momentum observer's residual (docs/safety.md): `enabled` `auto` (on where the plant is a robot or a MuJoCo file and the controller has `compensation: [observer, ...]`), `true` (any sampled run; refused without the observer) or `false`; `threshold` [N m or N] per joint, a number or one per joint (default 0.2 × the URDF's effort limit), on the residual's departure from its own slow baseline (`baseline`, a low pass of 2 1/s: the model's error drifts slower, a contact rises faster); `reaction` `stop` (the run ends `stopped`, the message naming the joint; on a robot the damping stop) or `none` (recorded only). On a Franka the robot's own collision behaviour is set from it too (libfranka's `set_collision_behavior`: its contact thresholds the same, its reflex at twice them). Each event is in summary.json's `safety.collision.events`, with the run's peak per joint"),
    'plant.move_to_start': ('`false`', "a robot only, joint-space configs: `true` (or `{speed_fraction: s}`, default 0.2) brings the arm from where it is to `initial.q` first, at rest, by a Ruckig motion within s × the URDF\'s velocity and `robot.limits`\' acceleration and jerk limits, tracked by the run\'s own controller; the run follows, its clock shifted by the move (summary.json\'s `phases`; `simulation.duration` is the run\'s, the move added to it). Without it an arm more than 0.05 rad from `initial.q` is refused"),
    'plant.recover': ('`false`', "a robot only: `true` runs libfranka's automatic error recovery before the control starts (a reflex or an error of an earlier run cleared; summary.json's `plant.settings`)"),
    'plant.max_stall': ('0.05', "a robot only: the stall rule, the longest gap [s] between two states of the robot (its clock, lost periods included) a run rides through; past it the run stops, the arm brought to rest (at most 1 s). Below it every integrator of the controller is told the time that really passed"),
    'plant.max_error': ('`{joint: 0.1, task: 0.03}`', "a robot only: the tracking-error bound, `joint` ‖e_q‖ [rad] (at most 0.2) and `task` the frame's position error ‖e_x‖ [m] (at most 0.05); past it the run stops, the arm brought to rest (the controller's `watchdog_error_bound` is the law's divergence check, 10 rad)"),
    'loop.noise_q': ('`0`', '`sampled`: Gaussian sensor noise on q, σ per joint [rad or m]'),
    'loop.noise_u': ('`0`', '`sampled`: Gaussian sensor noise on u, σ per joint [rad/s or m/s]'),
    'loop.seed': ('`0`', '`sampled`: seed of the noise (the same seed gives the same run)'),
    'loop.delay': ('`0`', '`sampled`: whole control periods between a command and the plant (the first command is held until then)'),
    'loop.saturation': ('none', "`sampled`: `true` clips F to the URDF's effort limits, or a number / one per joint [N m or N]"),
    'design.q_lower': ('URDF lower limits', '`gid-sim design`: lower bounds of the admissible q [rad or m] (joints without limits: −π)'),
    'design.q_upper': ('URDF upper limits', '`gid-sim design`: upper bounds of the admissible q [rad or m] (joints without limits: π)'),
    'design.velocity_bound': ('max \\|q̇_r\\| over the run', '`gid-sim design`: bounds on \\|u_r\\| per joint [rad/s or m/s]'),
    'design.samples': ('`2000`', '`gid-sim design`: random samples before local refinement'),
    'design.seed': ('`0`', '`gid-sim design`: seed of the samples'),
    'robot.armature': ('`urdf`', "the drives' rotor inertia on M's diagonal (Pinocchio's `model.armature`) of the controller's model and the plant [kg m² or kg]: `urdf` (motor_inertia × gear_ratio² where the URDF's `<dynamics>` declares both, outside the standard; 0 elsewhere), `none`, a number, or one per joint"),
    'robot.identified': ('none', "an `identified.yaml` written by `gid-sim identify` (relative to the config): each joint's armature, viscous and Coulomb friction, and the bodies' inertial parameters where it holds them (`--consistent`), into the controller's model (not the simulated plant's)"),
    'task.frame': ('—', 'a task config (docs/task_space.md): the link of the URDF whose origin tracks `task.reference` (3 joints go to the task, the rest to `task.objectives`); a config with a `task` section has no `reference` section and runs the sampled loop'),
    'task.kind': ('`position`', '`position`: φ = e_xᵀ W e_x with e_x = x − x_r [m]; `pose`: the 6-D error e = (x − x_r, log3(R R_rᵀ)) [m, rad] with the orientation R_r held (`task.orientation`), the `gid` type only, on the Python law'),
    'task.origin': ('`world`', '`world`: the path\'s points in the world\'s axes [m]; `start`: relative to the frame\'s origin at `initial.q`'),
    'task.W': ('`1`', 'the task\'s weight W: a number (W = number · I) or a 3×3 symmetric positive definite matrix; a pose task\'s also 6×6 (position, then orientation [m²/rad²]), a 3×3 one weighing the position beside I for the orientation'),
    'task.orientation': ('`start`', 'a pose task\'s held orientation R_r: `start` (the frame\'s at the start) or `{rpy: [roll, pitch, yaw]}` [rad] in the world\'s axes'),
    'task.reference': ('—', 'the path x_r(t), a mapping with `type`: `circle` (`center` [m], `radius` [m], `frequency` [Hz], `normal` default `[1, 0, 0]`, `phase` [rad]), `line` (`start`, `goal` [m], `duration` [s], `t0`), `waypoints` (`points` [m], `durations` [s] one per segment or one for all, `t0`; minimum-jerk timing), `hold` (`point` [m]) or `expression` (`expressions`: three expressions in `t` [m])'),
    'task.objectives': ('`{posture: {}, joint_limits: {}}`', 'the secondary objectives in the null-control, `{name: {key: value}}`: `posture` (`weight` [1/s²] default 10, `nominal` default the start), `joint_limits` (`weight` default 0.1, `activation` [rad or m] default 0.3: a barrier inside that distance of every limit), `manipulability` (`weight` default 30), `gravity_torque` (`weight` default 1e-3), `damping` of the self-motion (`weight` [1/s]; always on, default 2√k of the strongest weight); `{}`: no posture, limits or other potential, the damping still on (the self-motion then drifts: docs/task_space.md)'),
    'task.task_damping': ('2ω', 'D_x [1/s], the damping of the task error\'s motion across e_x (in the null-control)'),
    'task.jacobian_damping': ('`1e-8`', 'λ of the dynamically consistent inverse J_# = M⁻¹Jᵀ(J M⁻¹ Jᵀ + λI)⁻¹'),
    'task.scaling': ('`p_power`', 'the DSGI\'s scaling (22) on ė_x: `p_power` (‖ė_x‖_p^p added, as printed: it keeps the law bounded after a push, docs/task_space.md) or `none` (A_s^+ = Aᵀ/(‖A‖² + ρ_0), realised to ρ_0/‖A‖²)'),
    'task.null_stiffness': ('`10`', 'the peers\' nullspace posture stiffness K_n [1/s²] (`operational_space`, `cartesian_impedance`, `task_qp`)'),
}


#: the markers of docs/config.md between which the generated table stands
BEGIN = "<!-- config-keys: generated by `python -m gid_pin.config.docs docs/config.md`; do not edit -->"
END = "<!-- config-keys: end -->"


def markdown_table() -> str:
    """The reference as a Markdown table, in the order of :data:`SCHEMA` (KeyError for a key without a description)."""
    out = ["| key | default | meaning |", "|---|---|---|"]
    for section, keys in SCHEMA.items():
        for key in keys:
            default, meaning = KEYS[f"{section}.{key}"]
            out.append(f"| `{section}.{key}` | {default} | {meaning} |")
    return "\n".join(out) + "\n"


__all__ = ["KEYS", "markdown_table"]


def render(page: str) -> str:
    """The page with the generated table between :data:`BEGIN` and :data:`END` (ValueError without the markers)."""
    if BEGIN not in page or END not in page.split(BEGIN, 1)[1]:
        raise ValueError(f"expected the markers {BEGIN!r} and {END!r}")
    head, rest = page.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    return f"{head}{BEGIN}\n{markdown_table()}{END}{tail}"


def main(argv: list[str] | None = None) -> int:
    """``python -m gid_pin.config.docs PAGE``: write the generated table into PAGE (docs/config.md)."""
    import sys
    from pathlib import Path

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m gid_pin.config.docs docs/config.md", file=sys.stderr)
        return 2
    page = Path(args[0])
    text = page.read_text()
    new = render(text)
    if new != text:
        page.write_text(new)
        print(f"wrote {page}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
