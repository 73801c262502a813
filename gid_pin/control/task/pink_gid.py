"""``pink_gid``: pink's differential IK makes a joint reference, and the joint-space GID tracks it (the optional
``pink`` extra: ``pip install -e '.[pink]'``, PyPI ``pin-pink``).

This is how many users put a task on an arm today: inverse kinematics turns the path into joint
trajectories, and a joint-space controller follows them.  At ``reset`` (the start q0), pink
(``solve_ik`` on ProxQP) runs along x_r(t) on its own configuration, open loop as pink is used:

    q_{k+1} = q_k + v_k dt,  v_k = argmin |J v dt - (x_r(t_{k+1}) - x(q_k))|^2 w_x + |v dt - (q_n - q_k)|^2 w_q
              within the URDF's position and velocity limits (pink's ConfigurationLimit, VelocityLimit),

a FrameTask of position cost 1 and orientation cost 0 (gain 1, aimed at the next tick's target, so
the path is followed without the lag of a first-order IK) and a PostureTask toward q0 (cost
``posture_cost``).  Before the first tick the same solve is repeated at t0 until the frame is on
x_r(t0) (to the residual the posture's cost leaves: 2.2e-7 m on the Panda's circle): the joint reference
starts on the path, and the robot (5 cm off it) starts with the
joint error e_q(0) the GID then closes.  q_r(t) is the cubic spline through the q_k, with its
derivatives; :class:`gid_pin.control.controller.GIDController` tracks it, with the joint-space
defaults of configs/panda.yaml at the same a1, a2 (Q = 4 omega I: Q/2 = 2 omega).

``last`` is a :class:`gid_pin.control.task.controller.TaskStep` of the frame (e_x, phi = |e_x|^2),
with the joint step's forces, and qd_r the joint reference's velocity.  Cost: the IK is paid once,
at reset (about 1 ms a tick of the run), the step is the joint-space GID's.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ...dynamics.frames import frame_state
from ...errors import GIDError, ParameterError
from ...reference.trajectories import Reference, ReferenceSample
from ..controller import GIDController, GIDParameters
from ..guards import servo_bandwidth
from ..watchdog import DEFAULT_WATCHDOG
from .controller import TaskController, TaskStep


def pink():
    """pink's module, or a ParameterError that says how to install it."""
    try:
        import pink as module
    except ImportError:
        raise ParameterError("pink_gid needs pink: pip install -e '.[pink]' (PyPI pin-pink)") from None
    return module


class SplineReference(Reference):
    """q_r(t) as the cubic spline through joint coordinates sampled at times ``t`` (rows x nv), held at the ends."""

    def __init__(self, t: np.ndarray, x: np.ndarray):
        self.n = x.shape[1]
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.spline = CubicSpline(t, x, axis=0)
        self._d1, self._d2 = self.spline.derivative(1), self.spline.derivative(2)

    def __call__(self, t: float) -> ReferenceSample:
        if t >= self.t1:
            return ReferenceSample(self.spline(self.t1), np.zeros(self.n), np.zeros(self.n))
        t = max(t, self.t0)
        return ReferenceSample(self.spline(t), self._d1(t), self._d2(t))


class PinkGIDController(TaskController):
    """pink's IK along the path, then the joint-space GID on the joint reference it makes."""

    name = what = "pink_gid"

    def __init__(self, robot, frame, reference, a1: float, a2: float, duration: float, rate: float,
                 posture_cost: float = 1e-3, watchdog=DEFAULT_WATCHDOG):  # fmt: skip
        super().__init__(robot, frame, reference, watchdog)
        self._pink = pink()
        self.a1, self.a2, self.duration, self.rate = a1, a2, float(duration), float(rate)
        self.posture_cost = posture_cost
        self.joint: GIDController | None = None
        omega = servo_bandwidth(a1, a2)
        self.params = GIDParameters(a1=a1, a2=a2, Q=4.0 * omega * np.eye(robot.nv), gamma=4.0, p=4.0, beta=0.6,
                                    delta=0.1, guard="feedforward")  # fmt: skip

    def joint_reference(self, t0: float, q0: np.ndarray) -> SplineReference:
        """pink along x_r from t0 for the run's duration (and one tick more), from the configuration q0."""
        pk, robot = self._pink, self.robot
        from pink.tasks import FrameTask, PostureTask

        frame_name = robot.model.frames[self.fid].name
        task = FrameTask(frame_name, position_cost=1.0, orientation_cost=0.0)
        posture = PostureTask(cost=self.posture_cost)
        posture.set_target(np.array(q0, dtype=float))
        config = pk.Configuration(robot.model, robot.model.createData(), np.array(q0, dtype=float))
        dt = 1.0 / self.rate

        def aim(t: float) -> None:
            target = config.get_transform_frame_to_world(frame_name).copy()
            target.translation = self.reference(t).x
            task.set_target(target)

        def advance(t_next: float) -> None:
            aim(t_next)
            v = pk.solve_ik(config, [task, posture], dt, solver="proxqp", safety_break=False)
            config.integrate_inplace(v, dt)

        def gap() -> float:
            return float(np.linalg.norm(frame_state(robot, self.fid, config.q, np.zeros(robot.nv)).x
                                        - self.reference(t0).x))  # fmt: skip

        before = gap()
        for _ in range(5000):  # onto the path's start, at pink's velocity limits, until it stops moving
            advance(t0)
            now = gap()
            if now < 1e-9 or abs(before - now) < 1e-14:
                break
            before = now
        if now > 1e-4:  # the posture's cost leaves a residual of order posture_cost x |q_n - q| (2e-7 m here)
            raise GIDError(f"pink_gid: pink's IK stopped {now:.3g} m from the path's start of {frame_name!r}")
        steps = int(round(self.duration * self.rate)) + 2
        times = t0 + dt * np.arange(steps)
        xs = np.empty((steps, robot.nv))
        xs[0] = robot.coordinates(config.q)
        for k in range(1, steps):
            advance(times[k])
            xs[k] = robot.coordinates(config.q)
        return SplineReference(times, xs)

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        super().reset(t0, q0, u0)
        self.joint = GIDController(self.robot, self.joint_reference(t0, q0), self.params, watchdog=None)
        self.joint.reset(t0, q0, u0)

    @property
    def reference_velocity(self) -> np.ndarray:
        return self.joint.reference_velocity

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, _state=None) -> TaskStep:
        s = self.joint(t, q, u, self.joint.reference_velocity)
        return self._task_step(t, q, u, s.F, s.tau, s.qd_r)

    def _task_step(self, t, q, u, F, tau, qd_r) -> TaskStep:
        """The frame's TaskStep beside the joint step's forces (qd_r: the joint reference's velocity it sampled)."""
        fs = frame_state(self.robot, self.fid, q, u)
        ref = self.reference(t)
        e_x, e_xd = fs.x - ref.x, fs.x_dot - ref.xd
        zero = np.zeros(self.robot.nv)
        return TaskStep(tau, F, fs.x, ref.x, ref.xd, e_x, e_xd, float(e_x @ e_x), float(2.0 * e_x @ e_xd), zero, zero,
                        0.0, zero, {}, qd_r)  # fmt: skip

    def elapse(self, h: float) -> None:
        """A late tick: the joint-space GID's u_r goes on over h [s] (:meth:`GIDController.elapse`)."""
        if self.joint is not None:
            self.joint.elapse(h)

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        if self.joint is None:
            raise ParameterError("call reset(t0, q0, u0) before step()")
        F = self.joint.step(t, q, u, dt)
        js = self.joint.last
        out = self._task_step(t, q, u, F, js.tau, js.qd_r)
        wd = self.watchdog
        if wd is not None:
            bound = wd.bound(self._effort)
            if not ((np.abs(F) <= bound).all() and np.linalg.norm(out.e_x) <= wd.error_bound):
                wd.check(t, F, out.e_x, self._effort, self.robot.joint_names, bound)
        self.last = out
        return F


__all__ = ["PinkGIDController", "SplineReference", "pink"]
