"""A MuJoCo model file as the plant (``plant.mjcf: PATH``): a plant gid_pin did not write, e.g. franky-sim's FR3
(``franky_sim/assets/fr3.xml``), with the armature, damping and dry friction its URDF does not say.

Its joints are matched by name to the controller's model (every model joint must be there; others, a gripper's
fingers, keep their own actuators).  The actuators on the model's joints are silenced (gain and bias 0, as
franky-sim does): the loop's torque drives those joints through ``qfrc_applied``.  Everything else is the file's
own: inertias, armature, damping, frictionloss, joint limits, contacts, integrator and timestep (a control period
is split into equal steps no longer than it).  M(q) and C(q, u) u + G(q) are compared with the controller's model
at load, and the largest difference is kept (:attr:`MJCFPlant.difference`), not refused: it is what the file has
that the URDF lacks.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from ...dynamics.model import RobotModel
from ...limits import MIN_DT
from .mujoco import MuJoCoPlant, MuJoCoWarning, _import_mujoco, held_force, stepped
from .spec import PlantError, PlantSpec


def compile_mjcf(mujoco, path: Path):
    """The MjModel of the file; where it names a mesh directory that is not there and a ``meshes/`` directory lies
    beside it (as franky-sim ships fr3.xml: ``meshdir="assets"``, its meshes in ``assets/meshes``), that one.  A
    warning of MuJoCo's while it reads or compiles the file (a NaN in it) refuses the file, in one line."""
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always", MuJoCoWarning)
        try:
            spec = mujoco.MjSpec.from_file(str(path))
        except (ValueError, RuntimeError, OSError) as exc:
            raise PlantError(f"plant.mjcf {path}: MuJoCo does not read it: {_first(exc)}") from None
        beside = path.parent / "meshes"
        if spec.meshdir and not (path.parent / spec.meshdir).is_dir() and beside.is_dir():
            spec.meshdir = str(beside)
        try:
            model = spec.compile()
        except (ValueError, RuntimeError) as exc:
            raise PlantError(f"plant.mjcf {path}: MuJoCo does not compile it: {_first(exc)}") from None
    for w in said:
        if issubclass(w.category, MuJoCoWarning):
            raise PlantError(f"plant.mjcf {path}: {w.message}")
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return model


def _first(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else "no message"


class MJCFPlant(MuJoCoPlant):
    """The MuJoCo model of ``spec.mjcf`` driven by the loop's torque on the controller's joints."""

    engine = "mujoco"

    @classmethod
    def from_spec(cls, robot: RobotModel, urdf, locked_joints, spec: PlantSpec) -> MJCFPlant:
        return cls(robot, spec.mjcf, spec)

    def __init__(self, robot: RobotModel, path: str | Path, spec: PlantSpec = PlantSpec(engine="mujoco")):
        mujoco = _import_mujoco()
        self._mj, self.spec, self.robot, self.path = mujoco, spec, robot, Path(path)
        m = compile_mjcf(mujoco, self.path)
        names = robot.joint_names
        mj_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
        missing = [n for n in names if n not in mj_names]
        if missing:
            raise PlantError(f"plant.mjcf {self.path}: no joint {missing[0]!r} of the model (its joints: "
                             f"{', '.join(str(n) for n in mj_names)})")  # fmt: skip
        ids = [mj_names.index(n) for n in names]
        one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        bad = [names[i] for i, j in enumerate(ids) if int(m.jnt_type[j]) not in one_dof]
        if bad:
            raise PlantError(f"plant.mjcf {self.path}: joint {bad[0]!r} is not a hinge or a slide")
        for a in range(m.nu):  # the model's joints are the loop's: their actuators silenced
            if int(m.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and int(m.actuator_trnid[a, 0]) in ids:
                m.actuator_gainprm[a, :] = 0.0
                m.actuator_biasprm[a, :] = 0.0
        self.model, self.data = m, mujoco.MjData(m)
        self._qadr = np.array([m.jnt_qposadr[j] for j in ids])
        self._dof = np.array([m.jnt_dofadr[j] for j in ids])
        self._continuous = np.zeros(len(names), dtype=bool)
        self.timestep = float(m.opt.timestep)  #: the file's own step [s]
        if not (math.isfinite(self.timestep) and self.timestep >= MIN_DT):
            raise PlantError(f"plant.mjcf {self.path}: <option timestep>: expected a step >= {MIN_DT:g} s "
                             f"(limits.MIN_DT), got {self.timestep!r}")  # fmt: skip
        self._before = None
        self._push_body = None
        self.difference = self.compare_with_model()
        self.q = robot.neutral.copy()
        self.u = np.zeros(robot.nv)
        self.t = 0.0

    @property
    def time_dependent(self) -> bool:
        return False

    def report(self) -> None:
        """Nothing for the summary: the file's own steps and friction are the plant's."""
        return None

    def compare_with_model(self, states: int = 4, seed: int = 0) -> dict[str, float]:
        """The largest relative differences of the file's M(q) and C(q, u) u + G(q) from the controller's model's, at
        a few states inside the joint limits (the file's extra joints at their reference pose)."""
        rng = np.random.default_rng(seed)
        lo, hi = self.robot.position_bounds()
        worst = {"M": 0.0, "bias": 0.0}
        for _ in range(states):
            x = rng.uniform(np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi))
            q, u = self.robot.configuration(x), rng.uniform(-1.0, 1.0, self.robot.nv)
            self._mj.mj_resetData(self.model, self.data)
            M_mj, b_mj = self.dynamics_terms(q, u)
            G = self.robot.gravity(q)
            for key, a, b in (("M", M_mj, self.robot.mass_matrix(q)), ("bias", b_mj, self.robot.coriolis(q, u, G) + G)):
                worst[key] = max(worst[key], float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
        return worst

    def reset(self, q: np.ndarray, u: np.ndarray) -> None:
        self._mj.mj_resetData(self.model, self.data)
        self.q, self.u = np.array(q, dtype=float), np.array(u, dtype=float)
        self._to_mujoco(self.q, self.u)
        self._mj.mj_forward(self.model, self.data)
        self.t = 0.0

    def advance(self, F: np.ndarray, duration: float) -> None:
        """Integrate over ``duration`` [s] with F held on the model's joints, in the file's own steps (equal ones, no
        longer than its timestep)."""
        F = held_force(F, len(self._dof))
        n = max(1, math.ceil(duration / self.timestep - 1e-9))
        m, d = self.model, self.data
        bad = int(d.warning[int(self._mj.mjtWarning.mjWARN_BADQACC)].number)
        m.opt.timestep = duration / n
        for _ in range(n):
            d.qfrc_applied[:] = 0.0
            d.qfrc_applied[self._dof] = F
            self._mj.mj_step(m, d)
            stepped(self._mj, d, bad, self.t)
        self.q, self.u = self._from_mujoco()
        self.t += duration


__all__ = ["MJCFPlant"]
