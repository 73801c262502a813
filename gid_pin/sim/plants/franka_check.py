"""Before a run on a Franka: the link and the robot's own model (``gid-sim franka check``), and its gripper
(``gid-sim franka gripper``).

- **The link** (libfranka's ``communication_test`` example, in the loop gid_pin runs): the torque control started,
  a damping command -D u (the arm held where it is, the robot adding its gravity) for ``duration`` seconds of the
  robot's clock, and what the connection measured: ticks, lost ticks, libfranka's success rate, the tick's compute
  time (state in, torque out) p50 / p99 / max, the longest gap.
- **The robot's model** beside the controller's: libfranka's ``Model`` (``load_model``) at the arm's state, its
  M(q), g(q) and Coriolis c(q, u) against Pinocchio's M(q), G(q) and C(q, u) u of the URDF, each the largest
  absolute difference and that relative to the largest entry.  franky-sim serves a model of zeros for g and c
  (measured: its ``Model`` is a stand-in), so there the comparison says only that.
- **The gripper** (pylibfranka's ``Gripper``, franky-sim serves one): homing, a move to a width, a grasp.

Every contact with the host is made after the child-process probe of :mod:`.franka_probe` (a host that does not
answer is one line within 10 s).
"""

from __future__ import annotations

import math

import numpy as np

from ...dynamics.model import RobotModel
from .franka import FrankaError, FrankaPlant, _first_line, _import_pylibfranka, connect
from .franka_probe import HostSilent, probe
from .spec import PlantSpec

#: the damping [N m s/rad] that holds the arm during the link check
HOLD_DAMPING = 10.0
#: the gripper's actions and their arguments
GRIPPER_ACTIONS = ("home", "move", "grasp")


def link_check(robot: RobotModel, host: str, duration: float = 5.0, realtime: str = "ignore") -> dict:
    """The link's figures over ``duration`` [s] of the robot's clock (the module's text)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and 0 < duration <= 600):
        raise FrankaError(f"--duration: expected 0 to 600 s, got {duration!r}")
    plant = FrankaPlant(robot, PlantSpec(engine="franka", host=host, realtime=realtime, max_stall=1.0))
    with plant:
        while plant.clock < duration:
            plant.advance(robot.gravity(plant.q) - HOLD_DAMPING * plant.u, 1e-3)
    out = plant.report()
    periods = max(1, out["ticks"] + out["lost_ticks"])
    out["lost_share"] = out["lost_ticks"] / periods
    out["duration_s"] = float(duration)
    return out


def model_check(robot: RobotModel, host: str, realtime: str = "ignore") -> dict:
    """The robot's own M, g and Coriolis at its state against the URDF's (the module's text)."""
    try:
        probe(host)
    except HostSilent as exc:
        raise FrankaError(str(exc)) from None
    r = connect(host, realtime)
    try:
        state = r.read_once()
        model = r.load_model()
        M_r = np.array(model.mass(state), dtype=float).reshape(7, 7, order="F")
        g_r = np.array(model.gravity(state), dtype=float)
        c_r = np.array(model.coriolis(state), dtype=float)
    except Exception as exc:  # noqa: BLE001 - libfranka's ModelException, NetworkException
        raise FrankaError(f"plant.host {host}: libfranka could not serve its model ({_first_line(exc)})") from None
    finally:
        try:
            r.stop()
        except Exception:  # noqa: BLE001
            pass
    q = robot.configuration(np.array(state.q, dtype=float))
    u = np.array(state.dq, dtype=float)
    G = robot.gravity(q)
    ours = {"M": robot.mass_matrix(q), "g": G, "coriolis": robot.coriolis(q, u, G)}
    theirs = {"M": M_r, "g": g_r, "coriolis": c_r}
    out = {}
    for k, a in ours.items():
        b = theirs[k]
        diff = float(np.max(np.abs(a - b)))
        scale = float(np.max(np.abs(a)))
        out[k] = {"max_abs_difference": diff, "relative": diff / scale if scale > 0 else math.nan,
                  "robot_all_zero": bool(not np.any(b))}  # fmt: skip
    return out


def gripper(host: str, action: str, width: float | None = None, speed: float = 0.1, force: float = 20.0) -> dict:
    """One gripper action (``home``, ``move`` to ``width`` [m] at ``speed`` [m/s], ``grasp`` at ``width`` with
    ``force`` [N]); returns its result and the gripper's state after it."""
    if action not in GRIPPER_ACTIONS:
        raise FrankaError(f"gripper: expected one of {', '.join(GRIPPER_ACTIONS)}, got {action!r}")
    bounds = (("--width", width, 0.0, 0.2), ("--speed", speed, 1e-4, 1.0), ("--force", force, 0.0, 140.0))
    for name, v, lo, hi in bounds:
        if v is None and name == "--width" and action == "home":
            continue
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            raise FrankaError(f"{name}: expected {lo:g} to {hi:g}, got {v!r}")
    franka = _import_pylibfranka()
    try:
        probe(host)
    except HostSilent as exc:
        raise FrankaError(str(exc)) from None
    try:
        g = franka.Gripper(host)
        if action == "home":
            ok = g.homing()
        elif action == "move":
            ok = g.move(float(width), float(speed))
        else:
            ok = g.grasp(float(width), float(speed), float(force), 0.005, 0.005)
        s = g.read_once()
    except Exception as exc:  # noqa: BLE001 - libfranka's GripperException, NetworkException
        raise FrankaError(f"plant.host {host}: the gripper refused {action} ({_first_line(exc)})") from None
    return {"action": action, "succeeded": bool(ok), "width": float(s.width), "max_width": float(s.max_width),
            "is_grasped": bool(s.is_grasped)}  # fmt: skip


__all__ = ["GRIPPER_ACTIONS", "HOLD_DAMPING", "gripper", "link_check", "model_check"]
