"""Plants for a sampled loop: the simulated robot that a controller's held torque drives.

A plant integrates (3)-(4), M(q) u_dot + C(q, u) u + G(q) = F + F_friction, with its own
step ``plant_dt``, over one control period during which F is held (zero-order hold).

- :class:`PinocchioPlant`: ABA of Pinocchio, RK4 with step ``plant_dt``.
- :class:`MuJoCoPlant`: MuJoCo (the optional extra ``gid_pin[mujoco]``) built from the same
  URDF, visuals and collisions stripped, contacts and joint limits off, RK4 with step
  ``plant_dt``.  At load it checks M(q) and C(q, u) u + G(q) against Pinocchio.

Both take the same :class:`PlantSpec` of perturbations: masses and inertias scaled, a point
payload at a named link, and joint friction (viscous and Coulomb) on top of the URDF's own
``<dynamics damping friction>``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..dynamics.model import RobotModel
from ..errors import GIDError, ParameterError

ENGINES = ("pinocchio", "mujoco")
#: the relative agreement with Pinocchio that the MuJoCo plant must show at load
MUJOCO_TOLERANCE = 1e-8


class PlantError(GIDError):
    """A plant cannot be built as asked (a missing engine, a link that does not exist, a model that disagrees)."""


@dataclass(frozen=True)
class Payload:
    """A point mass [kg] at ``offset`` [m] in the frame of the URDF link ``link``, from the start or picked up at
    time ``at`` [s]."""

    link: str
    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    at: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ParameterError(f"payload mass: expected a number > 0 [kg], got {self.mass!r}")
        if len(self.offset) != 3 or not all(math.isfinite(x) for x in self.offset):
            raise ParameterError(f"payload offset: expected 3 finite numbers [m], got {self.offset!r}")
        if self.at is not None and not (math.isfinite(self.at) and self.at >= 0):
            raise ParameterError(f"payload at: expected a time >= 0 [s], got {self.at!r}")


@dataclass(frozen=True)
class Push:
    """A force ``force`` [N] (world frame) on the URDF link ``link``, at the centre of mass of the body that carries
    it, from ``start`` for ``duration`` [s]: an external push."""

    link: str
    force: tuple[float, float, float]
    start: float
    duration: float

    def __post_init__(self) -> None:
        if len(self.force) != 3 or not all(math.isfinite(x) for x in self.force):
            raise ParameterError(f"push force: expected 3 finite numbers [N], got {self.force!r}")
        for name in ("start", "duration"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"push {name}: expected a time >= 0 [s], got {v!r}")

    def active(self, t: float) -> bool:
        """Is the push on at time t (over [start, start + duration))?"""
        return self.start <= t < self.start + self.duration


#: the direction, in each moving body's joint frame, along which ``com_shift`` moves its centre of mass
COM_SHIFT_DIRECTION = np.ones(3) / math.sqrt(3.0)


#: the tiny rotational inertia [kg m^2] a point payload carries, so every engine accepts it
PAYLOAD_INERTIA = 1e-9


@dataclass(frozen=True)
class PlantSpec:
    """What the plant is: its engine, its integration step, and its deviations from the URDF.

    Attributes:
        engine: ``pinocchio`` or ``mujoco``.
        plant_dt: the plant's integration step [s].
        mass_scale: every link's mass and rotational inertia times this (the plant's model error).
        payload: a point mass at a link, or None.
        viscous: viscous friction per joint [N m s/rad or N s/m], added to the URDF's damping.
        coulomb: Coulomb friction per joint [N m or N], added to the URDF's friction.  Pinocchio
            applies -c tanh(u / coulomb_velocity); MuJoCo its own frictionloss constraint.
        coulomb_velocity: the velocity [rad/s or m/s] of the tanh smoothing of the Pinocchio plant.
        joint_limits: MuJoCo only: keep the URDF's joint limits as MuJoCo limit constraints
            (off by default: the controller's model has none).
        com_shift: every moving body's centre of mass (with all that is welded to it, a payload
            included) moved by this distance [m] along :data:`COM_SHIFT_DIRECTION` of its joint frame,
            its rotational inertia about it kept.
        push: an external force on a link over a time window, or None.
    """

    engine: str = "pinocchio"
    plant_dt: float = 1e-4
    mass_scale: float = 1.0
    payload: Payload | None = None
    viscous: tuple[float, ...] | None = None
    coulomb: tuple[float, ...] | None = None
    coulomb_velocity: float = 1e-2
    joint_limits: bool = False
    com_shift: float = 0.0
    push: Push | None = None

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise ParameterError(f"plant.engine: expected one of {', '.join(ENGINES)}, got {self.engine!r}")
        if not (math.isfinite(self.plant_dt) and self.plant_dt > 0):
            raise ParameterError(f"plant_dt: expected a step > 0 [s], got {self.plant_dt!r}")
        if not (math.isfinite(self.mass_scale) and self.mass_scale > 0):
            raise ParameterError(f"mass_scale: expected a number > 0, got {self.mass_scale!r}")
        for name in ("viscous", "coulomb"):
            v = getattr(self, name)
            if v is not None and not all(math.isfinite(x) and x >= 0 for x in v):
                raise ParameterError(f"{name} friction: expected numbers >= 0, got {v!r}")
        if not (math.isfinite(self.coulomb_velocity) and self.coulomb_velocity > 0):
            raise ParameterError(f"coulomb_velocity: expected a number > 0, got {self.coulomb_velocity!r}")
        if not (math.isfinite(self.com_shift) and self.com_shift >= 0):
            raise ParameterError(f"com_shift: expected a distance >= 0 [m], got {self.com_shift!r}")
        if self.joint_limits and self.engine != "mujoco":
            raise ParameterError("plant.joint_limits: only the mujoco engine enforces joint limits")


def _frictions(robot: RobotModel, spec: PlantSpec) -> tuple[np.ndarray, np.ndarray]:
    """(viscous, Coulomb) per joint: the URDF's <dynamics> (as Pinocchio parsed it) plus the spec's."""
    b = np.array(robot.model.damping, dtype=float).copy()
    c = np.array(robot.model.friction, dtype=float).copy()
    for arr, extra, name in ((b, spec.viscous, "viscous"), (c, spec.coulomb, "coulomb")):
        if extra is not None:
            if len(extra) != robot.nv:
                raise ParameterError(f"{name} friction: expected {robot.nv} values ({', '.join(robot.joint_names)})")
            arr += np.asarray(extra, dtype=float)
    return b, c


def perturbed_model(robot: RobotModel, spec: PlantSpec, with_payload: bool = True) -> RobotModel:
    """A copy of ``robot`` with the spec's masses scaled, centres of mass shifted and its payload attached
    (Pinocchio side; ``with_payload=False``: the model before a pick-up)."""
    model = robot.model.copy()
    if spec.mass_scale != 1.0:
        for i in range(1, model.njoints):
            Y = model.inertias[i]
            model.inertias[i] = pin.Inertia(Y.mass * spec.mass_scale, Y.lever, Y.inertia * spec.mass_scale)
    if spec.payload is not None and spec.payload.link not in link_names(robot):
        links = ", ".join(link_names(robot))
        raise PlantError(f"payload link {spec.payload.link!r} is not a link of {robot.source}; links: {links}")
    if spec.push is not None and spec.push.link not in link_names(robot):
        links = ", ".join(link_names(robot))
        raise PlantError(f"push link {spec.push.link!r} is not a link of {robot.source}; links: {links}")
    if spec.payload is not None and with_payload:
        p = spec.payload
        frame = model.frames[model.getFrameId(p.link)]
        # the point mass in the parent joint's frame: placement of the link times the offset
        lever = frame.placement.act(np.asarray(p.offset, dtype=float))
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + pin.Inertia(
            p.mass, lever, PAYLOAD_INERTIA * np.eye(3)
        )
    if spec.com_shift:  # after the payload: a body's centre of mass with all that is welded to it, as MuJoCo fuses it
        for i in range(1, model.njoints):
            Y = model.inertias[i]
            model.inertias[i] = pin.Inertia(Y.mass, Y.lever + spec.com_shift * COM_SHIFT_DIRECTION, Y.inertia)
    suffix = []
    if spec.mass_scale != 1.0:
        suffix.append(f"masses x{spec.mass_scale:g}")
    if spec.com_shift:
        suffix.append(f"centres of mass moved {spec.com_shift:g} m")
    if spec.payload is not None and with_payload:
        suffix.append(f"{spec.payload.mass:g} kg at {spec.payload.link}")
    source = robot.source + (f" ({', '.join(suffix)})" if suffix else "")
    out = RobotModel(model, source, robot.package_dirs)
    out.model.gravity = robot.model.gravity
    return out


class PinocchioPlant:
    """The robot integrated by RK4 on Pinocchio's ABA, with step ``plant_dt``, F held over each period."""

    engine = "pinocchio"

    def __init__(self, robot: RobotModel, spec: PlantSpec = PlantSpec()):
        self.spec = spec
        self.robot = perturbed_model(robot, spec)  #: the plant's model (with its payload, once picked up)
        pickup = spec.payload is not None and spec.payload.at is not None
        #: the model before the pick-up, and the time of it (None: the payload is there from the start)
        self._before = perturbed_model(robot, spec, with_payload=False) if pickup else None
        self.viscous, self.coulomb = _frictions(self.robot, spec)
        self._has_friction = bool(self.viscous.any() or self.coulomb.any())
        self._push = _PushForces(self.robot, spec.push) if spec.push is not None else None
        self.q = self.robot.neutral.copy()
        self.u = np.zeros(self.robot.nv)
        self.t = 0.0  #: the plant's time [s]

    @property
    def time_dependent(self) -> bool:
        """Does the plant change with time (a pick-up, a push)? Then only the Python loop runs it."""
        return self._before is not None or self._push is not None

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        self.q = np.array(q, dtype=float)
        self.u = np.array(u, dtype=float)
        self.t = 0.0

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
        n = max(1, math.ceil(duration / self.spec.plant_dt - 1e-9))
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


# ------------------------------------------------------------------------------------------ MuJoCo


def _import_mujoco():
    try:
        import mujoco
    except ImportError:
        raise PlantError(
            "plant.engine mujoco needs the optional extra: pip install 'gid_pin[mujoco]' (PyPI mujoco)"
        ) from None
    return mujoco


def _rpy_matrix(rpy) -> np.ndarray:
    r, p, y = rpy
    return pin.rpy.rpyToMatrix(float(r), float(p), float(y))


def _floats(text: str | None, n: int, default: float = 0.0) -> list[float]:
    if text is None:
        return [default] * n
    return [float(x) for x in text.split()]


def mujoco_urdf(urdf: str | Path, locked_joints: dict[str, float], spec: PlantSpec) -> str:
    """The URDF text MuJoCo compiles for the plant.

    Visuals and collisions are stripped; locked joints become fixed joints at their locked
    coordinate (their motion folded into the joint origin); masses and inertias are scaled;
    the payload becomes a fixed child link; viscous and Coulomb friction join each joint's
    ``<dynamics damping friction>``.  A ``<mujoco><compiler>`` element keeps the URDF's
    inertials as they are (no inertia from geoms, no balancing, static bodies fused).
    """
    root = ET.parse(str(urdf)).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
        inertial = link.find("inertial")
        if inertial is not None and spec.mass_scale != 1.0:
            mass = inertial.find("mass")
            if mass is not None:
                mass.set("value", repr(float(mass.get("value", "0")) * spec.mass_scale))
            inertia = inertial.find("inertia")
            if inertia is not None:
                for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    inertia.set(k, repr(float(inertia.get(k, "0")) * spec.mass_scale))
    for el in root.findall("transmission") + root.findall("gazebo") + root.findall("mujoco"):
        root.remove(el)
    for joint in root.findall("joint"):
        name = joint.get("name")
        mimic = joint.find("mimic")
        if mimic is not None:
            joint.remove(mimic)
        if name in locked_joints:
            _fix_joint(joint, float(locked_joints[name]))
    if spec.payload is not None:
        p = spec.payload
        if p.link not in {link.get("name") for link in root.findall("link")}:
            raise PlantError(f"payload link {p.link!r} is not a link of {urdf}")
        link = ET.SubElement(root, "link", name="gid_pin_payload")
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=" ".join(repr(float(x)) for x in p.offset), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(float(p.mass)))
        i = repr(PAYLOAD_INERTIA)
        ET.SubElement(inertial, "inertia", ixx=i, iyy=i, izz=i, ixy="0", ixz="0", iyz="0")
        joint = ET.SubElement(root, "joint", name="gid_pin_payload_joint", type="fixed")
        ET.SubElement(joint, "parent", link=p.link)
        ET.SubElement(joint, "child", link="gid_pin_payload")
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", discardvisual="true", fusestatic="true", balanceinertia="false",
                  inertiafromgeom="false", boundmass="0", boundinertia="0", angle="radian")  # fmt: skip
    return ET.tostring(root, encoding="unicode")


def _fix_joint(joint: ET.Element, value: float) -> None:
    """Turn a joint into a fixed one at coordinate ``value``: origin <- origin * motion(value)."""
    kind = joint.get("type")
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    xyz = np.array(_floats(origin.get("xyz"), 3))
    R = _rpy_matrix(_floats(origin.get("rpy"), 3))
    axis_el = joint.find("axis")
    axis = np.array(_floats(axis_el.get("xyz") if axis_el is not None else None, 3, 0.0))
    if axis_el is None:
        axis = np.array([1.0, 0.0, 0.0])
    axis = axis / np.linalg.norm(axis)
    if kind == "prismatic":
        xyz = xyz + R @ (axis * value)
    elif kind in ("revolute", "continuous"):
        R = R @ pin.AngleAxis(value, axis).matrix()
    origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
    origin.set("rpy", " ".join(repr(float(x)) for x in pin.rpy.matrixToRpy(R)))
    joint.set("type", "fixed")
    for tag in ("axis", "limit", "dynamics", "safety_controller", "calibration"):
        for el in joint.findall(tag):
            joint.remove(el)


class MuJoCoPlant:
    """The robot in MuJoCo, from the same URDF: RK4 with step plant_dt, F held over each period.

    Joints are mapped by name to the controller's model.  Contacts and joint limits are off.
    At load, M(q) and C(q, u) u + G(q) are compared with Pinocchio's (the perturbed model's)
    at a few random states; a relative difference above :data:`MUJOCO_TOLERANCE` is refused.
    """

    engine = "mujoco"

    def __init__(self, robot: RobotModel, urdf: str | Path, locked_joints: dict[str, float] | None = None,
                 spec: PlantSpec = PlantSpec(engine="mujoco"), check_states: int = 4):  # fmt: skip
        mujoco = _import_mujoco()
        self._mj = mujoco
        self.spec = spec
        self.robot = perturbed_model(robot, spec)  # what the MuJoCo model must agree with
        locked = dict(locked_joints or {})
        self.model = self._compile(urdf, locked, spec)
        self.data = mujoco.MjData(self.model)
        self._map_joints()
        self.check_against_pinocchio(check_states)
        # a payload picked up at time `at`: a second model without it, run until then (same joints, same state)
        self._before = None
        if spec.payload is not None and spec.payload.at is not None:
            empty = replace(spec, payload=None)
            m0 = self._compile(urdf, locked, empty)
            phases = (self.model, self.data, self.robot)
            self.model, self.data, self.robot = m0, mujoco.MjData(m0), perturbed_model(robot, spec, with_payload=False)
            self.check_against_pinocchio(check_states)
            if list(m0.jnt_qposadr) != list(phases[0].jnt_qposadr):  # the payload is a fixed body: same joints
                raise PlantError(f"{urdf}: MuJoCo's model with the payload has another joint layout")
            self._before = (self.model, self.data)
            self._after = phases[:2]
            self.model, self.data, self.robot = phases
        self._push_body = None
        if spec.push is not None:
            frame = self.robot.model.frames[self.robot.model.getFrameId(spec.push.link)]
            joint = self.robot.model.names[frame.parentJoint]
            self._push_body = int(self.model.jnt_bodyid[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT,
                                                                           joint)])  # fmt: skip
        self.q = self.robot.neutral.copy()
        self.u = np.zeros(self.robot.nv)
        self.t = 0.0

    @property
    def time_dependent(self) -> bool:
        return self._before is not None or self._push_body is not None

    def _compile(self, urdf, locked: dict[str, float], spec: PlantSpec):
        """The MjModel of the plant: the URDF as :func:`mujoco_urdf` writes it, RK4, no contacts, the spec's
        friction, and the centres of mass moved by ``com_shift`` (in each joint's body frame)."""
        mujoco = self._mj
        text = mujoco_urdf(urdf, locked, spec)
        try:
            m = mujoco.MjModel.from_xml_string(text)
        except ValueError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "no message"
            raise PlantError(f"{urdf}: MuJoCo does not compile this URDF: {first}") from None
        m.opt.timestep = spec.plant_dt
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        if not spec.joint_limits:
            m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
        m.opt.gravity[:] = np.array(self.robot.model.gravity.linear)
        names = self.robot.joint_names
        mj_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
        if sorted(mj_names) == sorted(names):
            dof = np.array([m.jnt_dofadr[mj_names.index(n)] for n in names])
            b, c = _frictions(self.robot, PlantSpec(viscous=spec.viscous, coulomb=spec.coulomb))
            m.dof_damping[dof] = b
            m.dof_frictionloss[dof] = c
            if spec.com_shift:
                # a body's frame is its joint's (URDF: the child link's frame): the shift of Pinocchio's inertias
                for n in names:
                    body = m.jnt_bodyid[mj_names.index(n)]
                    m.body_ipos[body] = m.body_ipos[body] + spec.com_shift * COM_SHIFT_DIRECTION
                    # MuJoCo skips the inertial offset of a body compiled with it at its frame's origin
                    m.body_sameframe[body] = 0
        return m

    def _map_joints(self) -> None:
        mujoco, m = self._mj, self.model
        names = self.robot.joint_names
        mj_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
        if sorted(mj_names) != sorted(names):
            raise PlantError(
                f"{self.robot.source}: MuJoCo's joints ({', '.join(mj_names)}) differ from the model's "
                f"({', '.join(names)})"
            )
        self._qadr = np.array([m.jnt_qposadr[mj_names.index(n)] for n in names])
        self._dof = np.array([m.jnt_dofadr[mj_names.index(n)] for n in names])
        self._continuous = np.array([self.robot.model.joints[self.robot.model.getJointId(n)].nq == 2 for n in names])

    # --- state maps between Pinocchio's configuration and MuJoCo's qpos
    def _to_mujoco(self, q: np.ndarray, u: np.ndarray) -> None:
        x = self.robot.coordinates(q)
        self.data.qpos[self._qadr] = x
        self.data.qvel[self._dof] = u

    def _from_mujoco(self) -> tuple[np.ndarray, np.ndarray]:
        x = np.array(self.data.qpos[self._qadr])
        return self.robot.configuration(x), np.array(self.data.qvel[self._dof])

    def dynamics_terms(self, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's M(q) and C(q, u) u + G(q), in the model's joint order."""
        mujoco, m, d = self._mj, self.model, self.data
        self._to_mujoco(q, u)
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        return M[np.ix_(self._dof, self._dof)], np.array(d.qfrc_bias[self._dof])

    def check_against_pinocchio(self, states: int = 4, seed: int = 0) -> float:
        """Largest relative difference of M and C u + G from Pinocchio's at random states; refuses above tolerance."""
        rng = np.random.default_rng(seed)
        lo, hi = self.robot.position_bounds()
        worst = 0.0
        for _ in range(states):
            x = rng.uniform(np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi))
            q, u = self.robot.configuration(x), rng.uniform(-1.0, 1.0, self.robot.nv)
            M_mj, b_mj = self.dynamics_terms(q, u)
            M_pin = self.robot.mass_matrix(q)
            G = self.robot.gravity(q)
            b_pin = self.robot.coriolis(q, u, G) + G
            for a, b, what in ((M_mj, M_pin, "M(q)"), (b_mj, b_pin, "C(q, u) u + G(q)")):
                rel = float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))
                worst = max(worst, rel)
                if not rel <= MUJOCO_TOLERANCE:
                    raise PlantError(
                        f"{self.robot.source}: MuJoCo's {what} differs from Pinocchio's by {rel:.3g} (relative) "
                        f"at q = {np.round(x, 4).tolist()}; expected at most {MUJOCO_TOLERANCE:g}"
                    )
        return worst

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        if self._before is not None:
            self.model, self.data = self._before
        self._mj.mj_resetData(self.model, self.data)
        self.q, self.u = np.array(q, dtype=float), np.array(u, dtype=float)
        self._to_mujoco(self.q, self.u)
        self.t = 0.0

    def advance(self, F: np.ndarray, duration: float) -> None:
        """Integrate over ``duration`` [s] with F held, in MuJoCo steps of plant_dt.

        A pick-up swaps in the model with the payload, the state carried over, at the first step that starts at or
        after its time; a push is MuJoCo's ``xfrc_applied`` (a world force at the body's centre of mass) on the
        steps that start inside its window."""
        mujoco = self._mj
        n = max(1, math.ceil(duration / self.spec.plant_dt - 1e-9))
        h = duration / n
        push = self.spec.push
        for j in range(n):
            t = self.t + j * h
            if self._before is not None and self.model is self._before[0] and t >= self.spec.payload.at:
                qpos, qvel = np.array(self.data.qpos), np.array(self.data.qvel)
                self.model, self.data = self._after
                mujoco.mj_resetData(self.model, self.data)
                self.data.qpos[:], self.data.qvel[:] = qpos, qvel
            m, d = self.model, self.data
            m.opt.timestep = h
            d.qfrc_applied[:] = 0.0
            d.qfrc_applied[self._dof] = F
            if self._push_body is not None:
                d.xfrc_applied[:] = 0.0
                if push.active(t):
                    d.xfrc_applied[self._push_body, :3] = push.force
            mujoco.mj_step(m, d)
        self.q, self.u = self._from_mujoco()
        self.t += duration


def make_plant(robot: RobotModel, urdf: str | Path, locked_joints: dict[str, float] | None, spec: PlantSpec):
    """The plant of ``spec.engine`` for the controller's model ``robot`` (loaded from ``urdf``)."""
    if spec.engine == "mujoco":
        return MuJoCoPlant(robot, urdf, locked_joints, spec)
    return PinocchioPlant(robot, spec)


def link_names(robot: RobotModel) -> list[str]:
    """The URDF links of the model (Pinocchio's body frames)."""
    return [f.name for f in robot.model.frames if f.type == pin.FrameType.BODY]


def last_link(robot: RobotModel) -> str:
    """The URDF link moved by the model's last joint (where a payload goes by default)."""
    model = robot.model
    last = model.njoints - 1
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == last]
    if not bodies:
        raise PlantError(f"{robot.source}: no link is moved by the last joint {model.names[last]!r}")
    return bodies[0].name


__all__ = ["COM_SHIFT_DIRECTION", "ENGINES", "MUJOCO_TOLERANCE", "MuJoCoPlant", "Payload", "PinocchioPlant",
           "PlantError", "PlantSpec", "Push", "last_link", "link_names", "make_plant", "mujoco_urdf",
           "perturbed_model"]  # fmt: skip
