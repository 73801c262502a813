"""Model layer: a fixed-base arm from a URDF, through Pinocchio.

The paper's model (1)-(3) is

    M(q) q_dd + C(q, u) + G(q) = F,        u = q_d,

with M from CRBA, G from ``computeGeneralizedGravity``, C(q, u) = RNEA(q, u, 0) - G,
and C_m(q, u) = 1/2 dC/du (57) from ``computeRNEADerivatives`` (its ``dtau_dv``).

Everything works in the tangent space: positions are Pinocchio configurations
(``nq`` numbers), velocities and errors live in R^nv, the error is
``e_q = pin.difference(model, q_r, q)`` and states advance with ``pin.integrate``,
so continuous joints (nq = 2, nv = 1) work.  Only 1-DoF joints are accepted; a
floating base or other multi-DoF joint is refused with :class:`URDFError`.
"""

from __future__ import annotations

import math
import os
import tempfile
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .. import arguments
from ..errors import DimensionError, JointNotFound, ParameterError, URDFError, URDFWarning
from ..limits import echo
from .urdf_check import check_urdf, mimic_joints

#: gravity used when nothing else is given [m/s^2]
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


@dataclass
class RobotModel:
    """A Pinocchio model of a fixed-base arm with 1-DoF joints, and its dynamics terms.

    Attributes:
        model: the (possibly reduced) Pinocchio model.
        joint_names: names of the model's joints in model order (``universe`` excluded).
        source: path of the URDF it came from.
    """

    model: pin.Model
    source: str = "<model>"
    #: where ``package://`` meshes of the URDF resolve, and (with the URDF's directory) the only places a mesh is read
    #: from (visualisation; :func:`gid_pin.dynamics.packages.package_dirs_for`)
    package_dirs: tuple[str, ...] = ()
    #: load meshes outside the URDF's and the package directories (--allow-mesh-outside)
    allow_mesh_outside: bool = False
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.data = self.model.createData()
        self.neutral = pin.neutral(self.model)
        #: only revolute and prismatic joints: a configuration is its joint coordinates (neutral = 0)
        self.flat = self.model.nq == self.model.nv and not np.any(self.neutral)
        self._lower = np.tril_indices(self.model.nv, -1)

    # ------------------------------------------------------------------ sizes
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def joint_names(self) -> list[str]:
        """Names of the model's joints in model order (a copy; read once from the model, which is fixed)."""
        names = self.__dict__.get("_joint_names")
        if names is None:
            names = self.__dict__["_joint_names"] = tuple(self.model.names)[1:]
        return list(names)

    # ---------------------------------------------------- configuration space
    def configuration(self, x: Sequence[float]) -> np.ndarray:
        """Configuration q (size nq) of joint coordinates x (size nv) [rad or m].

        q = integrate(neutral, x): for revolute and prismatic joints q = x, for a
        continuous joint q = (cos x, sin x).
        """
        x = self.check_vector(x, self.nv, "joint coordinates")
        return pin.integrate(self.model, self.neutral, x)

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """Joint coordinates x = difference(neutral, q) (a continuous joint's angle wraps to (-pi, pi])."""
        return pin.difference(self.model, self.neutral, q)

    def difference(self, q_r: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Generalized coordinates error e_q = q - q_r (5), in the tangent space."""
        return pin.difference(self.model, q_r, q)

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Configuration reached from q along the tangent vector v."""
        return pin.integrate(self.model, q, v)

    # ------------------------------------------------------------ dynamics (1)
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix M(q) of (1) from CRBA, symmetrized [kg, kg m, kg m^2]."""
        M = np.array(pin.crba(self.model, self.data, q))
        M[self._lower] = M.T[self._lower]  # CRBA fills the upper triangle
        return M

    def mass_matrix_inverse(self, q: np.ndarray) -> np.ndarray:
        """M(q)^-1 from Pinocchio's ``computeMinverse`` (upper triangle filled in)."""
        Minv = np.array(pin.computeMinverse(self.model, self.data, q))
        Minv[self._lower] = Minv.T[self._lower]
        return Minv

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravitational forces G(q) of (1) [N, N m]."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def coriolis(self, q: np.ndarray, u: np.ndarray, G: np.ndarray | None = None) -> np.ndarray:
        """Coriolis and centrifugal forces C(q, u) = RNEA(q, u, 0) - G(q) of (1) [N, N m]."""
        if G is None:
            G = self.gravity(q)
        return pin.rnea(self.model, self.data, q, u, np.zeros(self.nv)) - G

    def coriolis_jacobian(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """C_m(q, u) = 1/2 dC/du (57), from ``computeRNEADerivatives`` (dtau_dv).

        G does not depend on u, so dRNEA/dv = dC/du.  The law evaluates it at (q, u_r) as (56) asks.
        """
        _, dtau_dv, _ = pin.computeRNEADerivatives(self.model, self.data, q, u, np.zeros(self.nv))
        return 0.5 * np.array(dtau_dv)

    def forward_dynamics(self, q: np.ndarray, u: np.ndarray, F: np.ndarray) -> np.ndarray:
        """Plant acceleration u_dot = M^-1 (F - C - G) from Pinocchio's ABA, (3) with (4)."""
        return pin.aba(self.model, self.data, q, u, F).copy()

    # -------------------------------------------------------------- utilities
    def check_vector(self, x: Sequence[float], n: int, what: str, finite: bool = False) -> np.ndarray:
        """x as a float array of size n (DimensionError otherwise); with ``finite``, ParameterError on inf or nan."""
        try:
            arr = np.asarray(x, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError.invalid(what, f"{n} numbers", x) from None
        if arr.size != n:
            raise DimensionError(f"{what}: expected {n} values for {self.source}, got {arr.size}")
        if finite and not np.all(np.isfinite(arr)):
            raise ParameterError.invalid(what, f"{n} finite numbers", "inf or nan")
        return arr

    def joint_index(self, name: str, where: str = "") -> int:
        """Index (0-based, in R^nv) of the joint called ``name``."""
        names = self.joint_names
        if name not in names:
            raise JointNotFound(name, names, where)
        return self.model.joints[self.model.getJointId(name)].idx_v

    def effort_limits(self) -> np.ndarray:
        """Effort limits of the URDF per joint [N or N m] (inf where the URDF gives none or 0)."""
        eff = np.array(self.model.effortLimit, dtype=float)
        return np.where(eff > 0, eff, np.inf)

    def velocity_limits(self) -> np.ndarray:
        """Velocity limits of the URDF per joint [rad/s or m/s] (inf where the URDF gives none or 0)."""
        vel = np.array(self.model.velocityLimit, dtype=float)
        return np.where(vel > 0, vel, np.inf)

    def position_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint-coordinate bounds from the URDF [rad or m] (inf where unbounded or lower = upper)."""
        lo = np.full(self.nv, -np.inf)
        hi = np.full(self.nv, np.inf)
        for jid in range(1, self.model.njoints):
            j = self.model.joints[jid]
            if j.nq == j.nv:  # revolute / prismatic: q holds the coordinate itself
                lo[j.idx_v] = self.model.lowerPositionLimit[j.idx_q]
                hi[j.idx_v] = self.model.upperPositionLimit[j.idx_q]
        # Pinocchio stores "no limit" as +-max float; a zero-width range (lower = upper, a common
        # placeholder in URDFs for a joint that is meant to move) counts as no limit either
        lo[lo < -1e300] = -np.inf
        hi[hi > 1e300] = np.inf
        empty = lo >= hi
        lo[empty], hi[empty] = -np.inf, np.inf
        return lo, hi


def _parse_with_pinocchio(path: Path) -> pin.Model:
    """pin.buildModelFromUrdf, with the C-level stderr it writes captured: into the error when it fails,
    into a :class:`URDFWarning` when it succeeds but urdfdom said something (nothing is dropped silently)."""
    with tempfile.TemporaryFile(mode="w+b") as err:
        saved = os.dup(2)
        os.dup2(err.fileno(), 2)
        try:
            model = pin.buildModelFromUrdf(str(path))
            failure = None
        except (ValueError, RuntimeError) as exc:
            model, failure = None, exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        err.seek(0)
        details = err.read().decode(errors="replace").strip()
    if failure is not None:
        reason = details.splitlines()[0] if details else str(failure).splitlines()[0]
        raise URDFError(str(path), f"Pinocchio cannot parse the URDF ({echo(reason, 200)})")
    if details:
        warnings.warn(f"{path}: urdfdom: {echo(details.splitlines()[0], 200)}", URDFWarning, stacklevel=3)
    return model


def _check_joints(model: pin.Model, source: str) -> None:
    if model.nv == 0:
        raise URDFError(source, "the robot has no movable joint")
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nv != 1:
            kind = j.shortname()
            what = "a floating base" if "FreeFlyer" in kind else f"a {j.nv}-DoF joint"
            raise URDFError(
                source,
                f"joint {model.names[jid]!r} is {what} ({kind}); the GID law needs a fixed-base "
                "arm with 1-DoF joints (revolute, continuous, prismatic)",
            )


def _sample_configurations(robot: RobotModel, n: int, seed: int = 0) -> list[np.ndarray]:
    lo, hi = robot.position_bounds()
    lo = np.where(np.isfinite(lo), lo, -math.pi)
    hi = np.where(np.isfinite(hi), hi, math.pi)
    rng = np.random.default_rng(seed)
    out = [robot.neutral]
    for _ in range(n):
        out.append(robot.configuration(rng.uniform(lo, hi)))
    return out


def check_mass_matrix(robot: RobotModel, samples: int = 8) -> None:
    """Refuse a model whose M(q) is not symmetric positive definite at sampled configurations.

    (1) assumes M positive definite; a link with no mass makes it singular and ABA return NaN.
    """
    for q in _sample_configurations(robot, samples):
        M = robot.mass_matrix(q)
        w, V = np.linalg.eigh(M)
        scale = max(1.0, float(np.abs(np.diag(M)).max()))
        if not np.all(np.isfinite(M)) or w[0] <= 1e-12 * scale:
            k = int(np.argmax(np.abs(V[:, 0])))
            name = robot.joint_names[_joint_of_velocity_index(robot.model, k)]
            raise URDFError(
                robot.source,
                f"mass matrix is not positive definite (smallest eigenvalue {w[0]:.3g}); "
                f"joint {name!r} moves no mass: give the links it carries a mass > 0 and an inertia, or lock it",
                joint=name,
            )


def _joint_of_velocity_index(model: pin.Model, k: int) -> int:
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.idx_v <= k < j.idx_v + j.nv:
            return jid - 1
    raise IndexError(k)


def _locked(locked_joints: Mapping[str, float] | None) -> dict[str, float]:
    """locked_joints as {joint name: finite coordinate} (ParameterError naming the entry otherwise)."""
    if locked_joints is None:
        return {}
    if not isinstance(locked_joints, Mapping):
        raise ParameterError.invalid("locked_joints", "a mapping joint name -> coordinate [rad or m]", locked_joints)
    out = {}
    for name, value in locked_joints.items():
        if not isinstance(name, str) or not name:
            raise ParameterError.invalid("locked_joints", "joint names as keys", name)
        out[name] = arguments.number(f"locked_joints.{name}", value, unit="[rad or m]")
    return out


def load_urdf(
    path: str | os.PathLike,
    locked_joints: Mapping[str, float] | None = None,
    gravity: Sequence[float] | None = None,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    nonphysical_inertia: str = "error",
    armature="urdf",
) -> RobotModel:
    """Load a fixed-base arm from a URDF file.

    Args:
        path: the URDF file.
        locked_joints: joints to lock (Pinocchio ``buildReducedModel``), name -> coordinate
            [rad or m] at which it is locked.
        gravity: gravity vector in the world frame [m/s^2]; default (0, 0, -9.81).
        package_dirs: directories in which ``package://`` meshes resolve, and from which (with the
            URDF's own directory) meshes may be read (only the viewer loads meshes), besides
            example-robot-data's package and the ROS package the URDF lies in (see
            :func:`gid_pin.dynamics.packages.package_dirs_for`).
        nonphysical_inertia: ``error`` (default) or ``warn`` for a moving link whose inertia no
            rigid body has (see :func:`gid_pin.dynamics.urdf_check.check_urdf`).
        armature: the drives' rotor inertia on M's diagonal, into ``model.armature`` [kg m^2 or kg]
            (:func:`gid_pin.dynamics.armature.armature_of`): ``urdf`` (default: motor_inertia x gear_ratio^2
            where the URDF's ``<dynamics>`` declares both, outside the standard; 0 elsewhere), ``none``, one
            number, one per joint, or a mapping joint -> value.

    Raises:
        URDFError: the file is missing, does not parse, fails a check of
            :func:`gid_pin.dynamics.urdf_check.check_urdf` (non-finite numbers, non-physical inertias,
            lower > upper, loops, ...), has a floating base or multi-DoF joint, or a mass matrix
            that is not positive definite.
        ParameterError: gravity is not 3 finite numbers, a locked joint's coordinate is not a finite number,
            or a package directory does not exist or is ``/`` or a home directory.
        JointNotFound: a locked joint is not in the model.
    """
    path = Path(path)
    locked_joints = _locked(locked_joints)
    if not path.is_file():
        raise URDFError(str(path), "no such file")
    urdf = check_urdf(path, tuple(locked_joints), nonphysical_inertia)
    model = _parse_with_pinocchio(path)
    _check_joints(model, str(path))
    # Pinocchio parses a mimic joint as an independent joint: M, C, G would describe another robot
    # (a mimic joint Pinocchio did not make a joint of the model, e.g. one it dropped, is no concern)
    names = set(model.names)
    unlocked = [(j, m) for j, m in mimic_joints(urdf).items() if j in names and j not in (locked_joints or {})]
    if unlocked:
        j, m = unlocked[0]
        with_leader = f", usually with {m!r} too" if m in names else f"; the joint {m!r} it mimics is not in the model"
        raise URDFError(
            str(path),
            f"joint {j!r} mimics {m!r}; gid_pin does not support mimic joints: lock it "
            f"(robot.locked_joints: {{{j}: 0.0}}{with_leader})",
            joint=j,
            related=(m,) if m in names else (),
        )
    if locked_joints:
        full = RobotModel(model, str(path))
        q_lock = full.neutral.copy()
        x = full.coordinates(q_lock)
        ids = []
        for name, value in locked_joints.items():
            x[full.joint_index(name, "robot.locked_joints")] = float(value)
            ids.append(model.getJointId(name))
        q_lock = full.configuration(x)
        model = pin.buildReducedModel(model, sorted(ids), q_lock)
        if model.nv == 0:
            raise URDFError(str(path), "every joint is locked: nothing is left to control")
    g = arguments.vector("gravity", DEFAULT_GRAVITY if gravity is None else gravity, 3, "[m/s^2]")
    model.gravity.linear = g
    from .armature import armature_of

    model.armature = armature_of(armature, list(model.names)[1:], path)
    from .packages import package_dirs_for
    from .urdf_check import mesh_packages

    dirs = package_dirs_for(path, package_dirs or (), mesh_packages(urdf))
    robot = RobotModel(model, str(path), tuple(str(d) for d in dirs))
    check_mass_matrix(robot)
    return robot
