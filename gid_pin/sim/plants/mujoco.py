"""The plant in MuJoCo (the optional extra ``gid_pin[mujoco]``), built from the same URDF: visuals and collisions
stripped, contacts and joint limits off, RK4 with step ``plant_dt``; at load its M(q) and C(q, u) u + G(q) are checked
against Pinocchio's."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ...dynamics.model import RobotModel
from .pinocchio import check_step, plant_step
from .spec import (
    COM_SHIFT_DIRECTION,
    MUJOCO_TOLERANCE,
    PAYLOAD_INERTIA,
    PlantDiverged,
    PlantError,
    PlantSpec,
    joint_frictions,
    perturbed_model,
)


class MuJoCoWarning(UserWarning):
    """A warning of MuJoCo itself (a NaN in its state, a bad acceleration it reset), one line through Python's
    warnings instead of MuJoCo's own stderr print and its MUJOCO_LOG.TXT in the working directory."""


def _mujoco_warning(message: str) -> None:
    text = " ".join(str(message).split())[:300]
    warnings.warn(f"MuJoCo: {text}", MuJoCoWarning, stacklevel=2)


def held_force(F, n: int) -> np.ndarray:
    """The torque a MuJoCo plant holds over a step: ``n`` finite numbers, else :class:`PlantError` naming F."""
    try:
        F = np.asarray(F, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise PlantError(f"F: expected {n} torques [N m or N]") from None
    if F.shape != (n,):
        raise PlantError(f"F: expected {n} torques [N m or N], got {F.size}")
    if not np.all(np.isfinite(F)):
        raise PlantDiverged(f"the torque applied is not finite ({np.count_nonzero(~np.isfinite(F))} of {n})")
    return F


def stepped(mujoco, d, before: int, t: float) -> None:
    """Refuse a step after which MuJoCo reset the state (its bad-acceleration warning counted up since ``before``):
    it would have returned the reference pose as the plant's state."""
    if int(d.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number) > before:
        raise PlantDiverged(f"MuJoCo reset the state after a bad acceleration at t = {t:.6g} s (mjWARN_BADQACC)")


def _import_mujoco():
    try:
        import mujoco
    except ImportError:
        raise PlantError(
            "plant.engine mujoco needs the optional extra: pip install 'gid_pin[mujoco]' (PyPI mujoco)"
        ) from None
    if mujoco.get_mju_user_warning() is None:  # MuJoCo's warnings through Python's, never a log file in the cwd
        mujoco.set_mju_user_warning(_mujoco_warning)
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
        limit = joint.find("limit")
        if limit is not None and _floats(limit.get("lower"), 1, math.nan) == _floats(limit.get("upper"), 1, math.inf):
            # lower = upper is no range (gid_pin reads it so too); MuJoCo ignores it, with a warning in the
            # working directory's MUJOCO_LOG.TXT (the asr_twodof's joints, 0 and 0)
            del limit.attrib["lower"], limit.attrib["upper"]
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


#: plant.mujoco_friction ``coulomb``: the frictionloss constraint's time constant, in plant steps (MuJoCo asks at
#: least 2), and its impedance (d0, d_width).  MuJoCo's default (0.02 s, 0.9 .. 0.95) lets a light joint slide
#: under its friction: the Unitree z1's gripper (3e-4 kg m^2, friction 1 N m) at 0.39 rad/s under 0.5 N m, and at
#: 1.17 rad/s under 1.5 N m where the declared friction and damping give 0.5; with these, 0.0017 and 0.5000
FRICTION_TIMECONST = 2.0
FRICTION_IMPEDANCE = (0.99, 0.99)


class MuJoCoPlant:
    """The robot in MuJoCo, from the same URDF: RK4 with step plant_dt, F held over each period.

    The URDF's damping is explicit in MuJoCo's RK4, stable for b / M h <= 2.785: each period's steps are plant_dt,
    or shorter where the damping through M(q)^-1 needs it (``STABLE_STEP`` of the Pinocchio plant).  Its friction
    is MuJoCo's frictionloss constraint, as stiff as ``plant.mujoco_friction`` says.

    Joints are mapped by name to the controller's model.  Contacts and joint limits are off.
    At load, M(q) and C(q, u) u + G(q) are compared with Pinocchio's (the perturbed model's)
    at a few random states; a relative difference above :data:`MUJOCO_TOLERANCE` is refused.
    """

    engine = "mujoco"

    @classmethod
    def from_spec(cls, robot: RobotModel, urdf: str | Path, locked_joints: dict[str, float] | None,
                  spec: PlantSpec) -> MuJoCoPlant:  # fmt: skip
        """The plant of ``spec`` for the controller's model ``robot``, compiled from ``urdf`` with its locked joints."""
        return cls(robot, urdf, locked_joints, spec)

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
        self._damping = np.array(self.model.dof_damping[self._dof], dtype=float)
        self._damped = bool(self._damping.any())
        self._first_step = spec.plant_dt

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
            b, c = joint_frictions(self.robot, PlantSpec(viscous=spec.viscous, coulomb=spec.coulomb))
            m.dof_damping[dof] = b
            m.dof_frictionloss[dof] = c
            if spec.mujoco_friction == "coulomb":  # the declared Coulomb friction, not MuJoCo's soft default
                m.dof_solref[dof] = (FRICTION_TIMECONST * spec.plant_dt, 1.0)
                m.dof_solimp[dof, :2] = FRICTION_IMPEDANCE
            m.dof_armature[dof] = np.asarray(self.robot.model.armature, dtype=float)  # the URDF importer has none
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

    def step(self, q: np.ndarray) -> float:
        """The plant's step at q [s]: plant_dt, or STABLE_STEP / (the damping's rate through M(q)^-1) where that is
        shorter (the friction is a constraint, not a rate)."""
        if not self._damped:
            return self.spec.plant_dt
        return plant_step(self.robot, self._damping, np.zeros(self.robot.nv), 1.0, self.spec.plant_dt, q)

    def report(self) -> dict | None:
        """For the run's summary (``plant``): the steps at the start and at the end, where the damping made them
        shorter than plant_dt; else None."""
        first, last = self._first_step, self.step(self.q)
        if min(first, last) >= self.spec.plant_dt:
            return None
        return {"engine": self.engine, "plant_dt": self.spec.plant_dt, "rk4_step_s": {"start": first, "end": last},
                "why": "the joint damping is stiff (b through M^-1): MuJoCo's RK4 needs a shorter step"}

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        if self._before is not None:
            self.model, self.data = self._before
        self._mj.mj_resetData(self.model, self.data)
        self.q, self.u = np.array(q, dtype=float), np.array(u, dtype=float)
        self._to_mujoco(self.q, self.u)
        self.t = 0.0
        self._first_step = self.step(self.q)
        check_step(self.robot, self._damping, np.zeros(self.robot.nv), 1.0, self._first_step, self.q, self.engine)

    def advance(self, F: np.ndarray, duration: float) -> None:
        """Integrate over ``duration`` [s] with F held, in MuJoCo steps of plant_dt.

        A pick-up swaps in the model with the payload, the state carried over, at the first step that starts at or
        after its time; a push is MuJoCo's ``xfrc_applied`` (a world force at the body's centre of mass) on the
        steps that start inside its window."""
        mujoco = self._mj
        F = held_force(F, len(self._dof))
        bad = int(self.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number)
        n = max(1, math.ceil(duration / self.step(self.q) - 1e-9))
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
            stepped(mujoco, d, bad, t)
        self.q, self.u = self._from_mujoco()
        self.t += duration


__all__ = ["MuJoCoPlant", "mujoco_urdf"]
