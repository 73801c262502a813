"""The ``task:`` section of a config: a frame of the URDF tracks a path in space (issue "Task space").

A config with a ``task`` section runs a task-space controller (:mod:`gid_pin.control.task`) in the
sampled loop instead of a joint-space one; the other sections keep their meaning (``controller``
for the type, a1, a2, the guard and the compensation; ``initial``, ``simulation``, ``plant``,
``loop``), and the joint ``reference`` section gives way to ``task.reference``:

    task:
      frame: panda_hand               # a link of the URDF
      origin: start                   # the path's points are relative to the frame at initial.q (or: world)
      reference: {type: circle, center: [0, 0.1, 0.05], radius: 0.1, frequency: 0.2, normal: [1, 0, 0]}
      objectives: {posture: {weight: 10}, joint_limits: {weight: 0.1, activation: 0.3}}

``controller.type`` is one of :data:`TASK_CONTROLLER_TYPES`; the peers run at the GID's bandwidth
(K_p = omega^2, K_d = 2 omega, omega of a1 and a2) unless controller.kp / controller.kd say
otherwise; ``pink_gid`` is pink's IK making a joint reference that the joint-space GID tracks
(:mod:`gid_pin.control.task.pink_gid`).  Without initial.q the start is the damped least-squares IK
to x_r(0) from the middle of the joint ranges (:func:`gid_pin.dynamics.ik.inverse_kinematics`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..arguments import did_you_mean
from ..control.guards import servo_bandwidth
from ..control.task.controller import TaskParameters, TaskSpaceGIDController
from ..control.task.objectives import OBJECTIVES, JointLimits, Posture
from ..control.task.peers import CartesianImpedanceController, OperationalSpaceController
from ..dynamics.frames import check_moves_in_3d, frame_id, frame_position
from ..dynamics.model import RobotModel
from ..errors import GIDError, ParameterError
from ..reference.smooth_start import TaskSmoothStart
from ..reference.task import Circle, Hold, Offset, TaskExpression, TaskReference, Waypoints
from ..sim.run import Run
from . import compensation, loop, simulation
from . import controller as controller_config
from . import plant as plant_config
from . import robot as robot_config
from .base import is_task

#: the keys of the task section
KEYS = ("frame", "kind", "origin", "W", "reference", "orientation", "objectives", "task_damping", "jacobian_damping",
        "scaling", "null_stiffness")
#: controller.type in a task config
TASK_CONTROLLER_TYPES = ("gid", "operational_space", "cartesian_impedance", "task_qp", "pink_gid")
#: each task reference type and its keys (task.reference.type)
TASK_REFERENCE_KEYS: dict[str, tuple[str, ...]] = {
    "circle": ("center", "radius", "frequency", "normal", "phase", "ramp"),
    "line": ("start", "goal", "duration", "t0", "ramp"),
    "waypoints": ("points", "durations", "t0", "ramp"),
    "hold": ("point",),
    "expression": ("expressions", "ramp"),
}
#: each objective's keys (task.objectives.NAME)
OBJECTIVE_KEYS: dict[str, tuple[str, ...]] = {
    "posture": ("weight", "nominal"),
    "joint_limits": ("weight", "activation"),
    "manipulability": ("weight",),
    "gravity_torque": ("weight",),
    "damping": ("weight",),
}
#: without task.objectives: a posture toward the start and the limits' barrier (the bare law's self-motion drifts:
#: on MuJoCo a Panda joint ends 4.2 rad past its limit in 30 s, see docs/task_space.md)
DEFAULT_OBJECTIVES = ("posture", "joint_limits")
#: controller keys of the joint-space law only
JOINT_ONLY = ("Q", "gamma", "beta", "delta", "kappa", "epsilon")
#: the compensations a task controller takes (the others act on the joint-space error)
TASK_COMPENSATIONS = ("observer", "coulomb", "none")


def check(cfg) -> None:
    """Everything of a task config that needs no robot: the keys, the types, the values."""
    from ..control.controller import READINGS

    t = cfg.section("task")
    if "frame" not in t or not isinstance(t["frame"], str):
        raise cfg.error("task.frame", "a link of the URDF (the frame that tracks the path)", t.get("frame"))
    kind_of_task = t.get("kind", "position")
    if kind_of_task not in ("position", "pose"):
        raise cfg.error("task.kind", "position (the frame's origin) or pose (and its orientation held)", kind_of_task)
    if "orientation" in t:
        if kind_of_task != "pose":
            raise cfg.error("task.orientation", "task.kind: pose (a position task holds no orientation)")
        _orientation(cfg, None)
    if kind_of_task == "pose" and cfg.section("controller").get("type", "gid") != "gid":
        raise cfg.error("controller.type", "gid for a pose task (the peers here take a position task)",
                        cfg.section("controller").get("type"))  # fmt: skip
    if t.get("origin", "world") not in ("world", "start"):
        raise cfg.error("task.origin", "world (the path in the world's axes) or start (relative to the frame at "
                        "initial.q)", t.get("origin"))  # fmt: skip
    if cfg.data.get("reference") is not None:
        raise cfg.error("reference", "no joint reference in a task config (the path is task.reference)")
    c = cfg.section("controller")
    for k in (*JOINT_ONLY, *READINGS):
        if k in c:
            raise cfg.error(f"controller.{k}", "no key of the joint-space law in a task config (the task's weight "
                            "is task.W)")  # fmt: skip
    kind = c.get("type", "gid")
    if kind not in TASK_CONTROLLER_TYPES:
        raise cfg.error("controller.type", f"one of {', '.join(TASK_CONTROLLER_TYPES)} in a task config", kind)
    comp = c.get("compensation")
    items = comp if isinstance(comp, list) else [] if comp is None else [comp]
    for x in items:
        if isinstance(x, str) and x not in TASK_COMPENSATIONS:
            raise cfg.error("controller.compensation", f"{', '.join(TASK_COMPENSATIONS)} in a task config ({x} acts "
                            "on the joint-space error)", comp)  # fmt: skip
    if simulation.options(cfg).mode != "sampled":
        raise cfg.error("simulation.mode", "sampled in a task config (the task loop is the sampled one)",
                        cfg.section("simulation").get("mode"))  # fmt: skip
    parameters(cfg)
    _objective_items(cfg)
    ref = t.get("reference")
    if not isinstance(ref, Mapping):
        raise cfg.error("task.reference", "a mapping with type (" + ", ".join(TASK_REFERENCE_KEYS) + ") and its keys",
                        ref)  # fmt: skip
    reference(cfg)
    for k in ("kp", "kd"):
        if k in c:
            cfg.number(c[k], f"controller.{k}", positive=True, unit="[1/s^2]" if k == "kp" else "[1/s]")
    if "null_stiffness" in t:
        cfg.number(t["null_stiffness"], "task.null_stiffness", nonneg=True, unit="[1/s^2]")


def parameters(cfg) -> TaskParameters:
    """The task-space law's parameters: a1, a2, p, rho_0 and guard from the controller section, W and the rest from
    the task section."""
    c, t = cfg.section("controller"), cfg.section("task")
    kw: dict[str, Any] = {}
    for name in ("a1", "a2", "p", "rho_0"):
        if name in c:
            kw[name] = cfg.number(c[name], f"controller.{name}")
    if "guard" in c:
        kw["guard"] = c["guard"]
    for name in ("task_damping", "jacobian_damping"):
        if name in t:
            kw[name] = cfg.number(t[name], f"task.{name}")
    if "scaling" in t:
        kw["scaling"] = t["scaling"]
    pose = t.get("kind", "position") == "pose"
    if "W" in t:
        W = t["W"]
        sizes = (3, 6) if pose else (3,)
        if isinstance(W, (int, float, str)) and not isinstance(W, bool):
            kw["W"] = cfg.number(W, "task.W", positive=True) * np.eye(sizes[-1])
        elif isinstance(W, list) and len(W) in sizes and all(isinstance(r, list) and len(r) == len(W) for r in W):
            kw["W"] = np.array([[cfg.number(x, f"task.W[{i}][{j}]") for j, x in enumerate(r)]
                                for i, r in enumerate(W)])  # fmt: skip
        else:
            what = "a 3x3 (the position's) or 6x6" if pose else "a 3x3"
            raise cfg.error("task.W", f"a number > 0 (W = number * I) or {what} symmetric positive definite matrix", W)
    try:
        return TaskParameters(**kw)
    except ParameterError as exc:
        key = exc.key or ""
        section = "task" if key in ("W", "task_damping", "jacobian_damping", "scaling") else "controller"
        raise cfg.error(f"{section}.{key}" if key else section, exc.expected or str(exc),
                        cfg.section(section).get(key)) from None  # fmt: skip


def _objective_items(cfg) -> list[tuple[str, dict]]:
    """(name, its mapping) per objective of task.objectives, in the config's order (the default without it)."""
    t = cfg.section("task")
    if "objectives" not in t:
        return [(name, {}) for name in DEFAULT_OBJECTIVES]
    objs = t["objectives"]
    if objs is None:
        return []
    if not isinstance(objs, Mapping):
        raise cfg.error("task.objectives", "a mapping objective -> its keys (" + ", ".join(OBJECTIVES) + "), or {}",
                        objs)  # fmt: skip
    out = []
    for name, keys in objs.items():
        if name not in OBJECTIVE_KEYS:
            raise cfg.error(f"task.objectives.{name}", f"an objective ({', '.join(OBJECTIVE_KEYS)})",
                            hint=did_you_mean(name, OBJECTIVE_KEYS))  # fmt: skip
        keys = keys or {}
        if not isinstance(keys, Mapping):
            raise cfg.error(f"task.objectives.{name}", f"a mapping of its keys ({', '.join(OBJECTIVE_KEYS[name])})",
                            keys)  # fmt: skip
        for k in keys:
            if k not in OBJECTIVE_KEYS[name]:
                raise cfg.error(f"task.objectives.{name}.{k}", f"a key of {name} ({', '.join(OBJECTIVE_KEYS[name])})")
        for k in ("weight", "activation"):
            if k in keys:
                cfg.number(keys[k], f"task.objectives.{name}.{k}", positive=True)
        out.append((name, dict(keys)))
    return out


def objectives(cfg, robot: RobotModel, start: np.ndarray) -> list:
    """The objectives of task.objectives for ``robot``; ``start``: the joint coordinates the posture defaults to."""
    lo, hi = robot.position_bounds()
    out = []
    for name, keys in _objective_items(cfg):
        key = f"task.objectives.{name}"
        kw = {k: cfg.number(keys[k], f"{key}.{k}", positive=True) for k in ("weight", "activation") if k in keys}
        if name == "posture":
            nominal = start
            if "nominal" in keys:
                nominal = np.array(cfg.vector(keys["nominal"], f"{key}.nominal", robot.nv, robot, unit="[rad or m]"))
            out.append(Posture(nominal, **kw))
        elif name == "joint_limits":
            out.append(JointLimits(lo, hi, **kw))
        else:
            out.append(OBJECTIVES[name](**kw))  # manipulability, gravity_torque, damping: a weight alone
    return out


def reference(cfg, origin: np.ndarray | None = None) -> TaskReference:
    """task.reference; with ``origin`` (the frame's start, for ``origin: start``) its points moved by it."""
    r = cfg.section("task")["reference"]
    kind = r.get("type")
    if not isinstance(kind, str) or kind not in TASK_REFERENCE_KEYS:
        raise cfg.error("task.reference.type", f"one of {', '.join(TASK_REFERENCE_KEYS)}", kind)
    allowed = TASK_REFERENCE_KEYS[kind]
    for k in r:
        if k != "type" and k not in allowed:
            raise cfg.error(f"task.reference.{k}", f"a key of a {kind} path ({', '.join(allowed)})")
    key = "task.reference."

    def need(*names):
        for n in names:
            if n not in r:
                raise cfg.error(key + n, f"this key for a {kind} path")

    def point(name, default=None):
        v = r.get(name, default)
        return np.array(cfg.vector(v, key + name, 3, unit="[m]"))

    def num(name, default=None, **kw):
        return cfg.number(r.get(name, default), key + name, **kw)

    try:
        if kind == "circle":
            need("center", "radius", "frequency")
            ref: TaskReference = Circle(point("center"), num("radius", positive=True), num("frequency", nonneg=True),
                                        point("normal", [1, 0, 0]), num("phase", 0.0))  # fmt: skip
        elif kind == "line":
            need("start", "goal", "duration")
            ref = Waypoints([point("start"), point("goal")], num("duration", positive=True), num("t0", 0.0))
        elif kind == "waypoints":
            need("points", "durations")
            pts = r["points"]
            if not isinstance(pts, list) or len(pts) < 2:
                raise cfg.error(key + "points", "a list of at least two points [m]", pts)
            ps = [np.array(cfg.vector(p, f"{key}points[{i}]", 3, unit="[m]")) for i, p in enumerate(pts)]
            d = r["durations"]
            ds = cfg.number(d, key + "durations", positive=True) if not isinstance(d, list) else [
                cfg.number(x, f"{key}durations[{i}]", positive=True) for i, x in enumerate(d)]  # fmt: skip
            ref = Waypoints(ps, ds, num("t0", 0.0))
        elif kind == "hold":
            need("point")
            ref = Hold(point("point"))
        else:
            need("expressions")
            ex = r["expressions"]
            if not isinstance(ex, list) or len(ex) != 3:
                raise cfg.error(key + "expressions", "3 expressions in t [m], one per axis", ex)
            ref = TaskExpression([str(e) for e in ex])
            ref(0.0)
    except (ParameterError, GIDError) as exc:
        if exc.__class__.__name__ == "ConfigError":
            raise
        raise cfg.error(key + (getattr(exc, "key", None) or "type"), getattr(exc, "expected", None) or str(exc)) \
            from None
    ref = ref if origin is None else Offset(ref, origin)
    if "ramp" in r:  # a smooth start: the path's motion ramped in over its first seconds, begun at rest
        ref = TaskSmoothStart(ref, num("ramp", positive=True, unit="[s]"))
    return ref


def _orientation(cfg, start: np.ndarray | None) -> np.ndarray | None:
    """task.orientation of a pose task: ``start`` (the frame's orientation at the start, the default) or
    ``{rpy: [roll, pitch, yaw]}`` [rad] in the world's axes; R_r (None while the start is not known)."""
    v = cfg.section("task").get("orientation", "start")
    if v == "start":
        return start
    if not isinstance(v, Mapping) or list(v) != ["rpy"]:
        raise cfg.error("task.orientation", "start (the frame's orientation at initial.q) or {rpy: [roll, pitch, "
                        "yaw]} [rad]", v)  # fmt: skip
    import pinocchio as pin

    return np.array(pin.rpy.rpyToMatrix(*cfg.vector(v["rpy"], "task.orientation.rpy", 3, unit="[rad]")))


def build(cfg, robot: RobotModel, plant: RobotModel | None = None, read: bool = True):
    """The task run of ``cfg`` on ``robot``: a :class:`gid_pin.sim.run.Run` of a task controller (``read``: a
    robot's state read from it, else the config's initial state)."""
    from ..dynamics.ik import inverse_kinematics

    t, init = cfg.section("task"), cfg.section("initial")
    if plant_config.move_to_start(cfg) is not None:
        raise cfg.error("plant.move_to_start", "a joint-space config (a task run starts where the arm is; move it "
                        "with a joint config's plant.move_to_start first: not built for a task path yet)",
                        True)  # fmt: skip
    try:
        fid = frame_id(robot, t["frame"])
    except ParameterError as exc:
        raise cfg.error("task.frame", exc.expected or "", t["frame"]) from None
    lo, hi = robot.position_bounds()
    now = plant_config.robot_start(cfg, robot) if read else None  # a robot's state, read: the run starts there
    if now is not None:
        x0 = now[0]
    elif "q" in init:
        x0 = np.array(cfg.vector(init["q"], "initial.q", robot.nv, robot, unit="[rad or m]"))
    else:  # the middle of the joint ranges (0 where a joint has no range), then IK to the path's start
        x0 = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (np.nan_to_num(lo) + np.nan_to_num(hi)), 0.0)
    origin = frame_position(robot, fid, robot.configuration(x0)) if t.get("origin", "world") == "start" else None
    ref = reference(cfg, origin)
    if now is not None or "q" in init:
        q0 = robot.configuration(x0)
    else:
        try:
            q0 = inverse_kinematics(robot, fid, ref(0.0).x, x0)
        except GIDError as exc:
            raise cfg.error("task.reference", f"a path whose start the frame reaches ({exc})") from None
    try:
        check_moves_in_3d(robot, fid, q0)
    except ParameterError as exc:
        raise cfg.error("task.frame", exc.expected or str(exc), t["frame"]) from None
    if now is not None:
        u0 = now[1]
    else:
        u0 = np.array(cfg.vector(init["u"], "initial.u", robot.nv, robot, unit="[rad/s or m/s]")) if "u" in init \
            else np.zeros(robot.nv)
    if t.get("kind", "position") == "pose":  # the orientation held beside the path
        from ..dynamics.frames import frame_pose_state
        from ..reference.task import OrientationHold

        ref = OrientationHold(ref, _orientation(cfg, frame_pose_state(robot, fid, q0, np.zeros(robot.nv)).R))
    prm = parameters(cfg)
    c = cfg.section("controller")
    kind = c.get("type", "gid")
    watchdog = controller_config.watchdog(cfg)
    start = robot.coordinates(q0)
    if kind == "gid":
        controller = TaskSpaceGIDController(robot, t["frame"], ref, prm, objectives(cfg, robot, start), watchdog)
    elif kind == "pink_gid":
        from ..control.task.pink_gid import PinkGIDController

        opt = simulation.options(cfg)
        try:
            controller = PinkGIDController(robot, t["frame"], ref, prm.a1, prm.a2, opt.duration, opt.control_rate,
                                           watchdog=watchdog)  # fmt: skip
        except ParameterError as exc:
            raise cfg.error("controller.type", str(exc), kind) from None
    else:
        omega = servo_bandwidth(prm.a1, prm.a2)
        kp = cfg.number(c["kp"], "controller.kp", positive=True) if "kp" in c else omega * omega
        kd = cfg.number(c["kd"], "controller.kd", positive=True) if "kd" in c else 2.0 * omega
        k_n = cfg.number(t.get("null_stiffness", 10.0), "task.null_stiffness", nonneg=True)
        if kind == "task_qp":
            from ..control.task.task_qp import TaskQPController

            try:
                controller = TaskQPController(robot, t["frame"], ref, kp, kd, start, k_n, watchdog=watchdog)
            except ParameterError as exc:
                raise cfg.error("controller.type", str(exc), kind) from None
        else:
            cls = OperationalSpaceController if kind == "operational_space" else CartesianImpedanceController
            controller = cls(robot, t["frame"], ref, kp, kd, start, k_n, watchdog)
    opt = simulation.options(cfg)
    controller = compensation.wrap(controller, compensation.spec(cfg, opt), prm.a1, prm.a2)
    spec, _ = plant_config.plant_parts(cfg, robot, plant)
    from ..control.realisable import observer_gain
    from .safety import collision

    guard = collision(cfg, robot, spec, observer_gain(controller) is not None, opt.mode == "sampled")
    return Run(controller, q0, u0, opt, None, spec, loop.loop_options(cfg, robot),
               locked_joints=robot_config.locked_joints(cfg), plant_base=plant, safety=guard)  # fmt: skip


__all__ = ["DEFAULT_OBJECTIVES", "KEYS", "OBJECTIVE_KEYS", "TASK_CONTROLLER_TYPES", "TASK_REFERENCE_KEYS", "build",
           "check", "is_task", "objectives", "parameters", "reference"]
