"""A Franka robot (FR3, Panda) through libfranka's torque interface (PyPI ``pylibfranka``, the optional extra
``gid_pin[franka]``): a plant of the sampled loop that is the arm itself, or franky-sim standing in for it.

It reads the state, writes the torque, and lends the loop its clock: each ``advance`` sends one command
and waits for the robot's next state, 1 ms later on the robot's clock (libfranka's ``readOnce`` /
``writeOnce``), however long that takes in wall time. The robot's conventions are enforced here:

- the command excludes gravity: the robot adds G(q) itself, so the controller's F goes out as F - G(q), with
  G of the controller's model;
- the torque rate is limited to :data:`MAX_TORQUE_RATE` per joint (libfranka's ``limitRate``; a real arm
  stops with a reflex above it), and the ticks where the limiter acted are counted;
- the effort limits, the joint position limits (inside :data:`POSITION_MARGIN`) and the velocity limits of the
  controller's URDF are watched: past one, the run stops (:class:`RobotLimit`);
- every tick's compute time (the state in to the torque out, the Python loop included), the lost ticks and
  libfranka's ``control_command_success_rate`` are kept for the run's summary (:meth:`report`);
- the run ends cleanly, whatever ends it (the duration, Ctrl-C, SIGTERM, the watchdog, a limit): the arm is
  brought to rest with a damping command before ``motion_finished`` releases the connection (:meth:`close`).

libfranka's own errors (a refused connection, a control or reflex error) become :class:`FrankaError`: one line
naming the host and what happened.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...dynamics.model import RobotModel
from ...errors import GIDError
from . import realtime as rt
from .franka_probe import HostSilent, probe
from .spec import PlantError, PlantSpec

#: libfranka's torque-rate limit (kMaxTorqueRate) [N m / s]: at 1 kHz, 1 N m per tick
MAX_TORQUE_RATE = 1000.0
#: the robot's control period [s]
PERIOD = 1e-3
#: a run stops where a joint comes this close to its URDF position limit [rad]
POSITION_MARGIN = 0.05
#: the damping [N m s/rad] that brings the arm to rest at the end, and the speed below which it is at rest [rad/s]
STOP_DAMPING, REST_SPEED = 20.0, 1e-3
#: the longest the stop may take [s] (the rate limit keeps the damping command smooth)
STOP_TIME = 2.0
#: the robot's own Cartesian contact thresholds [N, N m] where the run sets its collision behaviour (libfranka's
#: examples' setDefaultBehavior; its reflex at twice them)
CONTACT_FORCE = (20.0, 20.0, 20.0, 25.0, 25.0, 25.0)


#: the Franka's flange frame in its URDF (franka_description: FR3 ``fr3_link8``, Panda ``panda_link8``)
FLANGE_SUFFIX = "_link8"


def flange_load(robot: RobotModel, body) -> tuple[float, list[float], list[float]]:
    """libfranka's ``set_load`` arguments for the payload ``body`` (:class:`gid_pin.dynamics.payload.BodyPayload`):
    its mass, its centre of mass in the flange frame [m] and its inertia about it in the flange's axes, column
    major [kg m^2]."""
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    flanges = [f.name for f in model.frames if f.name.endswith(FLANGE_SUFFIX)]
    if not flanges:
        raise PlantError(f"robot.payload on a Franka: expected the flange frame (*{FLANGE_SUFFIX}) in "
                         f"{robot.source}")  # fmt: skip
    pin.framesForwardKinematics(model, data, robot.neutral)
    X = data.oMf[model.getFrameId(flanges[0])].actInv(data.oMf[model.getFrameId(body.link)])  # link in flange
    com = X.act(np.asarray(body.com, dtype=float))
    inertia = X.rotation @ body.matrix() @ X.rotation.T
    return float(body.mass), [float(x) for x in com], [float(x) for x in inertia.T.reshape(-1)]


class FrankaError(PlantError):
    """libfranka refused or failed (a connection, a control or a reflex error), in one line naming the host."""


class RobotLimit(GIDError):
    """A command or a state of the arm past the robot's limits: the run stops, the arm brought to rest."""


def _import_pylibfranka():
    try:
        import pylibfranka
    except ImportError:
        raise PlantError("plant.engine franka needs the optional extra: pip install 'gid_pin[franka]' (PyPI "
                         "pylibfranka, Franka Robotics' client of libfranka)") from None  # fmt: skip
    return pylibfranka


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def rate_limited(command: np.ndarray, last: np.ndarray, max_step: float) -> np.ndarray:
    """libfranka's ``limitRate`` on torques: ``command`` moved no further than ``max_step`` from ``last``, per
    joint [N m]."""
    return last + np.clip(command - last, -max_step, max_step)


def connect(host: str, realtime: str = "ignore"):
    """A ``pylibfranka.Robot`` connected to ``host``; libfranka's refusal as one :class:`FrankaError` line.

    The host is tried first by a child process (:func:`gid_pin.sim.plants.franka_probe.probe`): one that does not
    answer as a robot within 10 s is one line, and Ctrl-C or SIGTERM act at once while it is tried."""
    franka = _import_pylibfranka()
    try:
        probe(host)
    except HostSilent as exc:
        raise FrankaError(str(exc)) from None
    mode = franka.RealtimeConfig.kEnforce if realtime == "enforce" else franka.RealtimeConfig.kIgnore
    try:
        return franka.Robot(host, mode)
    except Exception as exc:  # noqa: BLE001 - libfranka's NetworkException, IncompatibleVersionException, ...
        raise FrankaError(f"plant.host {host}: libfranka could not connect ({_first_line(exc)})") from None


def read_state(host: str, realtime: str = "ignore") -> tuple[np.ndarray, np.ndarray]:
    """The arm's joint positions and velocities now (one ``read_once`` on a short connection)."""
    robot = connect(host, realtime)
    try:
        s = robot.read_once()
    except Exception as exc:  # noqa: BLE001
        raise FrankaError(f"plant.host {host}: libfranka could not read the state ({_first_line(exc)})") from None
    return np.array(s.q, dtype=float), np.array(s.dq, dtype=float)


class FrankaPlant:
    """The arm at ``spec.host`` through libfranka's torque control, for the controller's model ``robot`` (7 joints,
    the fingers locked).  ``reset`` connects and starts the torque control (the arm stays where it is: the loop
    starts from the state it reads); ``advance`` is one tick of the robot's clock; ``close`` brings the arm to rest
    and releases it."""

    engine = "franka"
    #: the plant is the robot: the loop takes its start and its clock from it, and closes it whatever ends the run
    hardware = True

    @classmethod
    def from_spec(cls, robot: RobotModel, urdf, locked_joints, spec: PlantSpec) -> FrankaPlant:
        return cls(robot, spec)

    def __init__(self, robot: RobotModel, spec: PlantSpec):
        if robot.nv != 7:
            raise PlantError(f"plant.engine franka: expected a 7-joint arm (the fingers locked), got {robot.nv} "
                             f"joints ({', '.join(robot.joint_names)})")  # fmt: skip
        if not spec.host:
            raise PlantError("plant.engine franka: expected plant.host, the robot's address (e.g. 172.16.0.2, or "
                             "127.0.0.1 for franky-sim)")  # fmt: skip
        _import_pylibfranka()
        self.spec, self.robot, self.host = spec, robot, spec.host
        self.effort = robot.effort_limits()
        self.lower, self.upper = robot.position_bounds()
        self.velocity = robot.velocity_limits()
        self.max_step = MAX_TORQUE_RATE * PERIOD
        self.q = robot.neutral.copy()
        self.u = np.zeros(robot.nv)
        self.t = 0.0  #: the robot's clock since the start of control [s]
        self._robot = self._active = None
        self._last = np.zeros(robot.nv)  #: the last torque sent (gravity excluded) [N m]
        self.applied = np.zeros(robot.nv)  #: the last torque sent with the model's gravity added (F's convention)
        self._read_at = 0.0
        self.compute_times: list[float] = []  #: per tick, from the state read to the torque written [s]
        self.rate_limited: list[float] = []  #: the times of the ticks where the rate limiter acted [s]
        self.lost_ticks = 0  #: robot periods that passed without a command (a tick later than 1 ms)
        self.success_rate = float("nan")  #: libfranka's control_command_success_rate at the last state
        self.stopped = ""  #: how the run was closed
        #: the stall rule and the error bound the loop applies (plant.max_stall, plant.max_error)
        self.guard = spec.guard()
        self.max_gap = 0.0  #: the longest gap between two states of the robot [s]
        #: the robot's own collision thresholds [N m] per joint (the run's safety.collision: libfranka's lower
        #: thresholds, its reflex at twice them), set at :meth:`reset`; None: the robot's as they are
        self.collision_thresholds: tuple[float, ...] | None = None
        self.robot_settings: dict = {}  #: what reset set on the robot (recovery, collision behaviour), for report
        self._sched = None  #: the loop thread's scheduling before plant.realtime changed it
        self.scheduling = ""  #: the loop thread's scheduling during the control (plant.realtime)

    @property
    def clock(self) -> float:
        """The loop's time: the robot's [s] since the start of control, lost periods included."""
        return self.t

    def __enter__(self) -> FrankaPlant:
        """``with FrankaPlant(robot, spec) as arm:`` connects and starts the torque control (:meth:`reset`: the arm
        stays where it is, :attr:`q` and :attr:`u` are its state); whatever ends the block, an exception, Ctrl-C
        or SIGTERM included, :meth:`close` brings the arm to rest and releases it."""
        self.reset(self.q, self.u)
        return self

    def __exit__(self, kind, exc, tb) -> None:
        why = "the loop ended" if kind is None else f"the loop ended with {kind.__name__}"
        from ...signals import signals_blocked

        with signals_blocked():
            self.close(why)

    def _fail(self, what: str, exc: BaseException) -> FrankaError:
        return FrankaError(f"plant.host {self.host}: {what} ({_first_line(exc)})")

    def _take(self, state, duration) -> None:
        self.q = self.robot.configuration(np.array(state.q, dtype=float))
        self.u = np.array(state.dq, dtype=float)
        self.success_rate = float(state.control_command_success_rate)
        dt = float(duration.to_sec())
        if dt > 1.5 * PERIOD:
            self.lost_ticks += int(round(dt / PERIOD)) - 1
        self.max_gap = max(self.max_gap, dt)
        self.t += dt
        self._read_at = time.perf_counter()

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        """Connect, start the torque control and read the arm's state (the arm is where it is: ``q`` and ``u`` are
        not imposed; the loop starts from :attr:`q`, :attr:`u`)."""
        self.close()
        before = rt.snapshot()  # libfranka's connection sets SCHED_FIFO where it may: given back at close
        self._robot = connect(self.host, self.spec.realtime)
        self._sched = before
        self.robot_settings = {}
        try:
            if self.spec.recover:  # a reflex of an earlier run cleared first
                self._robot.automatic_error_recovery()
                self.robot_settings["recovered"] = True
            body = getattr(self.robot, "payload", None)
            if body is not None:  # the robot adds the gravity of what it carries too (the command excludes it)
                mass, com, inertia = flange_load(self.robot, body)
                self._robot.set_load(mass, com, inertia)
                self.robot_settings["load"] = {"mass": mass, "com_flange": com}
            if self.collision_thresholds is not None:
                lower = [float(x) for x in self.collision_thresholds]
                self._robot.set_collision_behavior(lower, [2.0 * x for x in lower], list(CONTACT_FORCE),
                                                   [2.0 * x for x in CONTACT_FORCE])  # fmt: skip
                self.robot_settings["collision_behavior"] = {"lower_torque": lower,
                                                             "upper_torque": [2.0 * x for x in lower]}  # fmt: skip
        except Exception as exc:  # noqa: BLE001 - libfranka's CommandException
            self.close()
            raise self._fail("libfranka refused a setting before the control", exc) from None
        try:  # after the connection: the probe's child process would inherit it
            self._sched = rt.acquire(self.spec.realtime, before)
        except rt.RealtimeRefused:
            self.close()
            raise
        self.scheduling = rt.current()
        try:
            self._active = self._robot.start_torque_control()
            state, duration = self._active.readOnce()
        except Exception as exc:  # noqa: BLE001
            self._robot = self._active = None
            raise self._fail("libfranka could not start the torque control", exc) from None
        self.t = 0.0
        self._last = np.zeros(self.robot.nv)
        self.compute_times, self.rate_limited, self.lost_ticks, self.stopped = [], [], 0, ""
        self._take(state, duration)
        self.t, self.max_gap = 0.0, 0.0

    def _write(self, tau: np.ndarray, finished: bool = False) -> None:
        franka = _import_pylibfranka()
        command = franka.Torques(tau.tolist())
        if finished:
            command.motion_finished = True
        self._active.writeOnce(command)

    def _send(self, F: np.ndarray) -> np.ndarray:
        """F as the robot takes it: gravity excluded, the rate limited; checked against the effort limits."""
        g = self.robot.gravity(self.q)
        tau = np.asarray(F, dtype=float) - g
        limited = rate_limited(tau, self._last, self.max_step)
        self.applied = limited + g  # what the arm is sent, with the gravity it adds (F's convention), for the log
        if np.any(limited != tau):
            self.rate_limited.append(self.t)
        over = np.abs(limited) > self.effort
        if over.any():
            j = int(np.argmax(np.abs(limited) / self.effort))
            raise RobotLimit(f"the command at {self.robot.joint_names[j]} is {limited[j]:.4g} N m, past its effort "
                             f"limit {self.effort[j]:g} N m at t = {self.t:.6g} s")  # fmt: skip
        return limited

    def _check_state(self) -> None:
        x = self.robot.coordinates(self.q)
        near = (x < self.lower + POSITION_MARGIN) | (x > self.upper - POSITION_MARGIN)
        if near.any():
            j = int(np.argmax(near))
            raise RobotLimit(f"{self.robot.joint_names[j]} at {x[j]:.4g} rad is within {POSITION_MARGIN:g} rad of its "
                             f"limits [{self.lower[j]:.4g}, {self.upper[j]:.4g}] at t = {self.t:.6g} s")  # fmt: skip
        fast = np.abs(self.u) > self.velocity
        if fast.any():
            j = int(np.argmax(np.abs(self.u) / self.velocity))
            raise RobotLimit(f"{self.robot.joint_names[j]} moves at {self.u[j]:.4g} rad/s, past its velocity limit "
                             f"{self.velocity[j]:g} rad/s at t = {self.t:.6g} s")  # fmt: skip

    def advance(self, F: np.ndarray, duration: float) -> None:
        """One tick: send F (as :meth:`_send` makes it), then read the state one robot period later (``duration``
        is the loop's period; the robot's clock decides)."""
        if self._active is None:
            raise PlantError("call reset(q0, u0) before advance()")
        tau = self._send(F)
        self.compute_times.append(time.perf_counter() - self._read_at)
        try:
            self._write(tau)
            self._last = tau
            state, dt = self._active.readOnce()
        except Exception as exc:  # noqa: BLE001 - a control or reflex error of libfranka
            self._active = None
            raise self._fail("libfranka stopped the control", exc) from None
        self._take(state, dt)
        self._check_state()

    def close(self, why: str = "the run ended") -> None:
        """Bring the arm to rest (a damping command, its rate limited, for at most :data:`STOP_TIME`), finish the
        motion and release the connection; idempotent."""
        if self._active is not None:
            try:
                for _ in range(int(STOP_TIME / PERIOD)):
                    if np.max(np.abs(self.u)) < REST_SPEED:
                        break
                    tau = rate_limited(-STOP_DAMPING * self.u, self._last, self.max_step)
                    tau = np.clip(tau, -self.effort, self.effort)
                    self._write(tau)
                    self._last = tau
                    state, dt = self._active.readOnce()
                    self._take(state, dt)
                self._write(rate_limited(np.zeros(self.robot.nv), self._last, self.max_step), finished=True)
                self.stopped = f"{why}; brought to rest (|u| {np.max(np.abs(self.u)):.2g} rad/s)"
            except Exception as exc:  # noqa: BLE001 - the connection may be gone already
                self.stopped = f"{why}; the stop failed ({_first_line(exc)})"
        self._active = None
        if self._robot is not None:
            try:
                self._robot.stop()
            except Exception:  # noqa: BLE001
                pass
        self._robot = None
        rt.restore(self._sched)
        self._sched = None

    def report(self) -> dict:
        """What the run did on the robot: compute times, the rate limiter's ticks, lost ticks, the success rate."""
        c = np.array(self.compute_times) if self.compute_times else np.full(1, math.nan)
        after = [t for t in self.rate_limited if t >= 1.0]
        return {"host": self.host, "ticks": len(self.compute_times),
                "compute_time_s": {"p50": float(np.percentile(c, 50)), "p99": float(np.percentile(c, 99)),
                                   "max": float(np.max(c))},
                "rate_limited_ticks": len(self.rate_limited), "rate_limited_ticks_after_1s": len(after),
                "lost_ticks": self.lost_ticks, "longest_gap_s": self.max_gap,
                "control_command_success_rate": self.success_rate, "scheduling": self.scheduling,
                **({"settings": self.robot_settings} if self.robot_settings else {}),
                "stop": self.stopped}  # fmt: skip


__all__ = ["FrankaError", "FrankaPlant", "MAX_TORQUE_RATE", "RobotLimit", "connect", "rate_limited", "read_state"]
