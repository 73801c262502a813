"""The plant integrated by RK4 on Pinocchio's ABA, with the spec's friction, payload (or pick-up) and push.

The joint friction b u + c tanh(u / v_c) is stiff where a light link carries it: its slope at u = 0,
b + c / v_c, through M^-1 is a rate lambda [1/s] (the largest of D x = lambda M x, D = diag(b + c / v_c)),
and RK4 is stable on u_dot = -lambda u only for lambda h <= 2.785.  The URDF of the Unitree z1 (c = 1 N m,
M = 3e-4 kg m^2 at the gripper) gives lambda h = 34 at plant_dt = 1e-4 s: integrated at that step the
joint chatters inside the tanh's band and never follows a torque.  So each step is plant_dt, or
STABLE_STEP / lambda(q) where that is shorter (:func:`plant_step`, at the start of each period), and
the run's summary says the steps it took (``plant.rk4_step_s``).

Where the compiled core is in use and the plant does not change with time, a period's RK4 steps run in one
C++ call (``gid_pin._native.Plant.advance``, the same steps as :meth:`PinocchioPlant.advance` here).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ...control import native
from ...dynamics.model import RobotModel
from ...limits import MIN_DT
from .spec import PlantError, PlantSpec, Push, joint_frictions, perturbed_model

#: RK4's steps keep lambda h at most this (stable up to 2.785 on the real axis)
STABLE_STEP = 2.0


def friction_stiffness(robot: RobotModel, viscous: np.ndarray, coulomb: np.ndarray, coulomb_velocity: float,
                       q: np.ndarray) -> float:  # fmt: skip
    """The friction's rate at q [1/s]: the largest lambda of D x = lambda M(q) x, D = diag(b + c / v_c) (0 without
    friction)."""
    D = np.asarray(viscous, dtype=float) + np.asarray(coulomb, dtype=float) / coulomb_velocity
    if not D.any():
        return 0.0
    from scipy.linalg import eigh

    return float(eigh(np.diag(D), robot.mass_matrix(q), eigvals_only=True)[-1])


def plant_step(robot: RobotModel, viscous: np.ndarray, coulomb: np.ndarray, coulomb_velocity: float, plant_dt: float,
               q: np.ndarray) -> float:  # fmt: skip
    """The RK4 step at q [s]: plant_dt, or STABLE_STEP / :func:`friction_stiffness` where that is shorter."""
    lam = friction_stiffness(robot, viscous, coulomb, coulomb_velocity, q)
    return min(plant_dt, STABLE_STEP / lam) if lam > 0 else plant_dt


def check_step(robot: RobotModel, viscous: np.ndarray, coulomb: np.ndarray, coulomb_velocity: float, h: float,
               q: np.ndarray, engine: str) -> None:  # fmt: skip
    """Refuse (PlantError, one line naming the joint) a step ``h`` [s] below limits.MIN_DT: the friction a URDF
    declares on a light joint can ask RK4 for steps no run can afford (the Allegro hand's: 10 N m on a finger of
    1.7e-5 kg m^2, 8.5e-9 s)."""
    if h >= MIN_DT:
        return
    from scipy.linalg import eigh

    D = np.asarray(viscous, dtype=float) + np.asarray(coulomb, dtype=float) / coulomb_velocity
    lam, vec = eigh(np.diag(D), robot.mass_matrix(q))
    j = int(np.argmax(np.abs(vec[:, -1])))
    dry = bool(np.any(coulomb))
    soften = f"plant.coulomb_velocity (now {coulomb_velocity:g}) larger, " if dry else ""
    what = "b + c / coulomb_velocity" if dry else "its damping b"
    raise PlantError(f"{engine} plant: the friction of joint {robot.joint_names[j]!r} ({what} = {D[j]:.3g} N m s/rad "
                     f"through M(q)^-1: a rate of {lam[-1]:.3g} 1/s) asks RK4 for steps of {h:.3g} s, "
                     f"below {MIN_DT:g} s (limits.MIN_DT); make {soften}or the URDF's <dynamics> of that joint "
                     "smaller")  # fmt: skip


class PinocchioPlant:
    """The robot integrated by RK4 on Pinocchio's ABA, with step ``plant_dt``, F held over each period."""

    engine = "pinocchio"

    @classmethod
    def from_spec(cls, robot: RobotModel, urdf, locked_joints, spec: PlantSpec) -> PinocchioPlant:
        """The plant of ``spec`` for the controller's model (the URDF and locked joints are already in it)."""
        return cls(robot, spec)

    def __init__(self, robot: RobotModel, spec: PlantSpec = PlantSpec()):
        self.spec = spec
        self.robot = perturbed_model(robot, spec)  #: the plant's model (with its payload, once picked up)
        pickup = spec.payload is not None and spec.payload.at is not None
        #: the model before the pick-up, and the time of it (None: the payload is there from the start)
        self._before = perturbed_model(robot, spec, with_payload=False) if pickup else None
        self.viscous, self.coulomb = joint_frictions(self.robot, spec)
        self._has_friction = bool(self.viscous.any() or self.coulomb.any())
        self._push = _PushForces(self.robot, spec.push) if spec.push is not None else None
        self.q = self.robot.neutral.copy()
        self.u = np.zeros(self.robot.nv)
        self.t = 0.0  #: the plant's time [s]
        self._core = None  #: the compiled plant (built at the first advance where it applies), or False: none

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_core"] = None  # a C++ object: rebuilt where the plant is unpickled
        return state

    def _compiled(self):
        """The compiled plant, where the core is in use and the plant does not change with time; else None."""
        if self._core is None:
            ok = native.available() and not self.time_dependent
            self._core = native.module().Plant(native.model_text(self.robot), self.viscous, self.coulomb,
                                               self.spec.coulomb_velocity, self.spec.plant_dt) if ok else False
        return self._core or None

    @property
    def time_dependent(self) -> bool:
        """Does the plant change with time (a pick-up, a push)? Then only the Python loop runs it."""
        return self._before is not None or self._push is not None

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        self.q = np.array(q, dtype=float)
        self.u = np.array(u, dtype=float)
        self.t = 0.0
        self._first_step = self.step(self.q)
        check_step(self.robot, self.viscous, self.coulomb, self.spec.coulomb_velocity, self._first_step, self.q,
                   self.engine)  # fmt: skip

    def step(self, q: np.ndarray) -> float:
        """The RK4 step at q [s] (:func:`plant_step`): plant_dt, or shorter where the joint friction is stiff."""
        if not self._has_friction:
            return self.spec.plant_dt
        core = self._compiled()
        if core is not None:
            return core.step(np.asarray(q, dtype=float))
        return plant_step(self.robot, self.viscous, self.coulomb, self.spec.coulomb_velocity, self.spec.plant_dt, q)

    def report(self) -> dict | None:
        """For the run's summary (``plant``): the RK4 steps at the start and at the end, where the friction made them
        shorter than plant_dt; else None."""
        first = getattr(self, "_first_step", self.spec.plant_dt)
        last = self.step(self.q)
        if min(first, last) >= self.spec.plant_dt:
            return None
        return {"engine": self.engine, "plant_dt": self.spec.plant_dt, "rk4_step_s": {"start": first, "end": last},
                "why": "the joint friction is stiff (b + c / coulomb_velocity through M^-1): RK4 needs a shorter step"}

    def model_at(self, t: float) -> RobotModel:
        """The plant's model at time t: before the pick-up, or with the payload."""
        if self._before is not None and t < self.spec.payload.at:
            return self._before
        return self.robot

    def friction(self, u: np.ndarray) -> np.ndarray:
        """Joint friction force [N m or N]: -b u - c tanh(u / coulomb_velocity)."""
        return -self.viscous * u - self.coulomb * np.tanh(u / self.spec.coulomb_velocity)

    def acceleration(self, q: np.ndarray, u: np.ndarray, F: np.ndarray, t: float | None = None) -> np.ndarray:
        """u_dot at (q, u) with F applied (and the friction, the push and the payload of time t, when given)."""
        if self._has_friction:
            F = F + self.friction(u)
        if t is None:
            return self.robot.forward_dynamics(q, u, F)
        robot = self.model_at(t)
        if self._push is not None and self._push.push.active(t):
            return self._push.acceleration(robot, q, u, F)
        return robot.forward_dynamics(q, u, F)

    def advance(self, F: np.ndarray, duration: float) -> None:
        """Integrate over ``duration`` [s] with F held, in RK4 steps of at most plant_dt.

        A push or a pick-up changes the plant between the steps of RK4, at the step's start time: the
        events fall on the plant's step grid."""
        core = self._compiled()
        if core is not None:
            self.q, self.u = core.advance(self.q, self.u, np.asarray(F, dtype=float), duration)
            self.t += duration
            return
        n = max(1, math.ceil(duration / self.step(self.q) - 1e-9))
        h = duration / n
        integrate = self.robot.integrate
        timed = self.time_dependent
        q, u = self.q, self.u
        for j in range(n):
            t = self.t + j * h if timed else None
            acc = self.acceleration
            a1 = acc(q, u, F, t)
            u2 = u + h / 2 * a1
            a2 = acc(integrate(q, h / 2 * u), u2, F, t)
            u3 = u + h / 2 * a2
            a3 = acc(integrate(q, h / 2 * u2), u3, F, t)
            u4 = u + h * a3
            a4 = acc(integrate(q, h * u3), u4, F, t)
            q = integrate(q, h / 6 * (u + 2 * u2 + 2 * u3 + u4))
            u = u + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        self.q, self.u = q, u
        self.t += duration


class _PushForces:
    """A push as Pinocchio's external forces: the world force at the carrying body's centre of mass, in the local
    frame of its joint, for ABA."""

    def __init__(self, robot: RobotModel, push: Push):
        self.push = push
        frame = robot.model.frames[robot.model.getFrameId(push.link)]
        self.joint = frame.parentJoint
        self.force = np.asarray(push.force, dtype=float)

    def acceleration(self, robot: RobotModel, q: np.ndarray, u: np.ndarray, F: np.ndarray) -> np.ndarray:
        model, data = robot.model, robot.data
        pin.forwardKinematics(model, data, q)
        f_local = data.oMi[self.joint].rotation.T @ self.force
        c = model.inertias[self.joint].lever  # the body's centre of mass, in the joint frame
        fext = pin.StdVec_Force()
        for i in range(model.njoints):
            fext.append(pin.Force(f_local, np.cross(c, f_local)) if i == self.joint else pin.Force.Zero())
        return pin.aba(model, data, q, u, F, fext).copy()


__all__ = ["PinocchioPlant", "STABLE_STEP", "check_step", "friction_stiffness", "plant_step"]
