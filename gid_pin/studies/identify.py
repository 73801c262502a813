"""What the URDF does not say, identified from the arm's own runs: each joint's armature, viscous and Coulomb
friction (``gid-sim identify``).

The run: the config's controller tracks an excitation (:mod:`gid_pin.reference.excitation`, a band-limited
Fourier series per joint inside the limits, Swevers et al. 1997) on the config's plant (Pinocchio, MuJoCo, a
``plant.mjcf``, the Franka connection), logged at every tick: q, u and the torque F the loop applied.

The fit: the torque is linear in the unknowns,

    F = Y(q, u, u_dot) (theta_urdf + delta) + I u_dot + b u + c sign(u)      (per joint, I, b, c diagonal)

with Y Pinocchio's ``computeJointTorqueRegressor`` (ten inertial parameters a body), theta_urdf the URDF's, and
each joint's armature I [kg m^2], viscous b [N m s/rad] and Coulomb c [N m]: one least-squares problem over the
ticks where a joint moves (|u_j| above ``min_speed``: the dry friction's stiction, inside, is no function of u),
the change delta of the bodies' parameters kept small by a ridge prior (the data decides what it can, the URDF
what it cannot: a first joint's rotor inertia and its link's moment about the same axis are one column).  With
``inertial=False`` the URDF's bodies are taken as they are and each joint is fitted alone.

The acceleration is avoided as a measurement: over a tick the torque is held, so u_dot over
[t_k, t_k+1] is (u_k+1 - u_k) / dt, and the state is taken at the tick's middle (``acceleration="difference"``,
exact to O(dt^2) for the held torque); for measured data with noise, ``savgol`` differentiates a zero-phase
Savitzky-Golay fit instead (non-causal: the whole run is known).

Validation: a second excitation (another seed), the torque it applied against the identified model's
prediction; the error's RMS over the torque's RMS, per joint and overall.

What a controller takes from it (``robot.identified``): the armature and the friction; the bodies stay the URDF's
(the change delta is written down, not applied: it is not kept physically consistent).  ``inertial="base"`` fits
the base parameters of Gautier and Khalil instead (:mod:`gid_pin.dynamics.base_parameters`), without a prior.
``inertial="consistent"`` fits bodies that are bodies (each pseudo-inertia positive semi-definite, through its
log-Cholesky parameters, :mod:`gid_pin.dynamics.consistency`): those a controller takes too.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..dynamics.base_parameters import BODY_PARAMETERS, base_parameters, regressor, rigid_body_model, urdf_parameters
from ..dynamics.consistency import TOL, consistency_margin, inertia
from ..dynamics.model import RobotModel
from ..errors import GIDError
from ..sim.result import SimulationResult

#: the ticks a joint's fit uses: those where it moves faster than this [rad/s or m/s]
MIN_SPEED = 0.02
#: how the acceleration is taken from the logged velocities
ACCELERATIONS = ("difference", "savgol")
#: the Savitzky-Golay window of ``savgol`` [s] (the excitation's harmonics are below 1 Hz: a cubic over 50 ms
#: follows them; on the Panda's noisy logs, sigma_u 1e-3, 21 ms left the armature of joints 1 and 2 at -0.22 and
#: -0.35 kg m^2 against the plant's 0, 51 ms at -0.08 and -0.10)
SAVGOL_WINDOW = 0.05
#: how the bodies' inertial parameters are fitted (:func:`fit`)
INERTIAL = ("prior", "base", "consistent", "none")


class IdentificationError(GIDError):
    """The data cannot identify a joint (it never moves, too few ticks, NaN, a run that did not finish), in one
    line."""


@dataclass
class JointFit:
    """One joint's identified parameters and how well they fit."""

    armature: float  #: I [kg m^2 or kg]
    viscous: float  #: b [N m s/rad or N s/m]
    coulomb: float  #: c [N m or N]
    rms_residual: float  #: RMS of F - prediction over the fitted ticks [N m or N]
    rms_torque: float  #: RMS of F over them [N m or N]
    ticks: int  #: ticks used (the joint moving)


@dataclass
class Identification:
    """The fit of every joint, and its validation on a held-out run (if one was given)."""

    joints: dict[str, JointFit]
    acceleration: str
    validation: dict[str, Any] = field(default_factory=dict)
    #: the change of each body's ten inertial parameters from the URDF's (n x 10: m, m c, I), or None
    inertial: np.ndarray | None = None
    #: the base parameters fitted (``inertial="base"``): rank, and each combination with its value and the URDF's
    base: dict[str, Any] | None = None
    #: each fitted body's physical-consistency margin (:func:`gid_pin.dynamics.consistency.consistency_margin` of the
    #: URDF's parameters plus ``inertial``; < 0: no mass distribution has them), by joint, or None
    consistency: dict[str, float] | None = None
    #: how the bodies were fitted (:data:`INERTIAL`); only a ``"consistent"`` fit's bodies go to identified.yaml
    inertial_fit: str = "none"
    #: a consistent fit's bodies by joint ({NAME: {m, mc_x, ..., I_zz}}: what ``robot.identified`` gives a
    #: controller besides the joints), or None
    body_parameters: dict[str, dict[str, float]] | None = None

    def bodies(self, robot: RobotModel) -> np.ndarray | None:
        """The fitted bodies' ten parameters each (n x 10: the URDF's plus ``inertial``), or None."""
        if self.inertial is None:
            return None
        return urdf_parameters(robot)[: 10 * robot.nv].reshape(robot.nv, 10) + self.inertial

    def to_yaml_dict(self) -> dict[str, Any]:
        """identified.yaml's content: ``joints: {NAME: {armature, viscous, coulomb}}``, residuals, validation."""
        return {
            "joints": {j: {"armature": f.armature, "viscous": f.viscous, "coulomb": f.coulomb}
                       for j, f in self.joints.items()},
            "residuals": {j: {"rms_residual": f.rms_residual, "rms_torque": f.rms_torque, "ticks": f.ticks}
                          for j, f in self.joints.items()},
            "acceleration": self.acceleration,
            "inertial_change": None if self.inertial is None else {
                j: [float(v) for v in row] for j, row in zip(self.joints, self.inertial, strict=True)},
            "validation": self.validation,
            **({"base_parameters": self.base} if self.base is not None else {}),
            **({"bodies": self.body_parameters} if self.body_parameters is not None else {}),
            **({"bodies_consistency": {"margin": self.consistency,
                                       "consistent": all(v >= -TOL for v in self.consistency.values())}}
               if self.consistency is not None else {}),  # fmt: skip
            "units": {"armature": "kg m^2 (kg on a prismatic joint)", "viscous": "N m s/rad (N s/m)",
                      "coulomb": "N m (N)", "bodies": "kg, kg m, kg m^2 about the joint's frame"},
        }  # fmt: skip


#: the least share of the ticks a run's rows must hold to be a run logged at every tick (a robot's lost ticks are
#: no rows: the stall rule of the loop, plant.max_stall, bounds each gap; the pairs across one are left out)
MIN_LOGGED = 0.95


def samples(res: SimulationResult, robot: RobotModel, acceleration: str = "difference",
            window: float = SAVGOL_WINDOW) -> tuple[np.ndarray, ...]:  # fmt: skip
    """(q, u, u_dot, F) per sample of a run logged at every tick: the tick's middle state, its mean acceleration
    and its held torque (``difference``), or the same middle of a Savitzky-Golay fit (cubic, over ``window``
    seconds) of u and of its derivative (``savgol``).  A robot's run may have lost ticks (its clock jumps by two
    periods or more where a command came late; the loop's stall rule bounds each gap): ``difference`` leaves
    those pairs out, ``savgol`` refuses.  Rows a whole number of ticks apart, at least :data:`MIN_LOGGED` of the
    run's ticks, are a run logged at every tick.
    F_k is held over [t_k, t_k+1]: a derivative taken at t_k instead is half a tick off, which biased the Panda's
    joint 2's armature by -0.14 kg m^2 on exact logs."""
    if acceleration not in ACCELERATIONS:
        raise IdentificationError(f"acceleration: expected one of {', '.join(ACCELERATIONS)}, got {acceleration!r}")
    t, x, u, F = res.t, res.q, res.u, res.F
    if len(t) < 50:
        raise IdentificationError(f"the run has {len(t)} logged rows: too few to identify (log every tick)")
    for name, a in (("t", t), ("q", x), ("u", u), ("F", F)):
        if not np.all(np.isfinite(a)):
            raise IdentificationError(f"the run's {name} is not finite (the run diverged, or the data has NaN)")
    dt = np.diff(t)
    h = float(np.median(dt)) if len(dt) else 0.0  # the tick
    ticks = dt / h if h > 0 else dt
    whole = np.abs(ticks - np.round(ticks)) <= 1e-6 * np.round(ticks) + 1e-9
    if not (np.all(dt > 0) and np.all(whole)):
        k = int(np.argmax(~((dt > 0) & whole)))
        raise IdentificationError(f"the run's rows are not evenly spaced (rows {k} and {k + 1}, at t = {t[k]:.6g} and "
                                  f"{t[k + 1]:.6g} s, are {dt[k]:.6g} s apart, the tick {h:.6g} s): log every tick "
                                  "(simulation.log_interval = the control period)")  # fmt: skip
    steps = int(getattr(res, "steps", 0) or 0)
    if steps and len(t) < MIN_LOGGED * steps:
        raise IdentificationError(f"the run has {len(t)} rows for its {steps} ticks: log every tick "
                                  "(simulation.log_interval = the control period)")  # fmt: skip
    one = np.round(ticks) == 1  # a pair one tick apart; a lost tick's pair (a robot's clock jumps) spans more
    if acceleration == "difference":  # the pairs across a lost tick are left out: what acted there is not logged
        xm, um = 0.5 * (x[:-1] + x[1:]), 0.5 * (u[:-1] + u[1:])
        return xm[one], um[one], (np.diff(u, axis=0) / h)[one], F[:-1][one]
    if not one.all():
        lost = int(np.round(ticks[~one]).sum() - (~one).sum())
        raise IdentificationError(f"the run lost {lost} ticks (rows more than one tick apart, at t = "
                                  f"{t[:-1][~one][0]:.6g} s first): savgol needs evenly spaced rows; --acceleration "
                                  "difference leaves the pairs across a lost tick out")  # fmt: skip
    from scipy.signal import savgol_filter

    w = max(5, int(round(window / h)) | 1)
    us, a = savgol_filter(u, w, 3, axis=0), savgol_filter(u, w, 3, deriv=1, delta=h, axis=0)
    return 0.5 * (x[:-1] + x[1:]), 0.5 * (us[:-1] + us[1:]), 0.5 * (a[:-1] + a[1:]), F[:-1]


def rigid_body_torque(robot: RobotModel, x: np.ndarray, u: np.ndarray, a: np.ndarray) -> np.ndarray:
    """RNEA of the URDF's rigid-body model (:func:`rigid_body_model`) at every sample (x joint coordinates)."""
    model = rigid_body_model(robot)
    data = model.createData()
    out = np.empty_like(u)
    for k in range(len(u)):
        out[k] = pin.rnea(model, data, robot.configuration(x[k]), u[k], a[k])
    return out


#: the prior's weight on the inertial parameters' change from the URDF's (relative, in the regressor's scaled
#: columns): small, so that the data decides what it can and the URDF what it cannot (the first joints' rotor
#: inertia and their link's moment about the axis are one column: without it their split is arbitrary)
PRIOR = 1e-4
#: the prior's weight in the physically consistent fit (``inertial="consistent"``): the consistency holds the
#: bodies, the prior only settles what the torque does not determine (measured on a UR5 plant with masses x1.2:
#: 1e-6 recovers the base parameters as well as ordinary least squares, 1e-4 holds them 3e-4 back)
CONSISTENT_PRIOR = 1e-6
#: the samples an inertial fit uses at most (every k-th tick; the regressor is 10 parameters a body)
MAX_SAMPLES = 6000


def fit(res: SimulationResult, robot: RobotModel, acceleration: str = "difference", min_speed: float = MIN_SPEED,
        inertial: bool | str = True, prior: float | None = None) -> Identification:  # fmt: skip
    """The armature, viscous and Coulomb friction of every joint from one run (see the module's text).

    ``inertial``: ``True`` or ``"prior"``: fit each body's ten inertial parameters too (Pinocchio's
    ``computeJointTorqueRegressor``), kept near the URDF's by a ridge ``prior``, in one least-squares problem over
    every joint; ``"consistent"``: fit them so that every body is a body (its pseudo-inertia positive
    semi-definite), near the URDF's by the weaker :data:`CONSISTENT_PRIOR` (a ``prior`` replaces it), its bodies
    then in identified.yaml; ``"base"``: fit the base parameters instead (:mod:`gid_pin.dynamics.base_parameters`)
    by ordinary least squares, no prior, the combinations the data cannot split given the URDF's bodies; ``False``
    or ``"none"``: the URDF's rigid body is taken as it is and each joint is fitted alone.
    """
    if isinstance(inertial, bool):
        inertial = "prior" if inertial else "none"
    if inertial not in INERTIAL:
        raise IdentificationError(f"inertial: expected one of {', '.join(INERTIAL)}, got {inertial!r}")
    x, u, a, F = samples(res, robot, acceleration)
    n = robot.nv
    for j, name in enumerate(robot.joint_names):
        moving = int((np.abs(u[:, j]) > min_speed).sum())
        if moving < 30:
            raise IdentificationError(f"joint {name!r} moved faster than {min_speed:g} on {moving} ticks only: it "
                                      "cannot be identified (it never moves)")  # fmt: skip
    base = None
    if inertial == "none":
        r = F - rigid_body_torque(robot, x, u, a)
        theta = np.zeros((3, n))
        for j in range(n):
            m = np.abs(u[:, j]) > min_speed
            X = np.column_stack([a[m, j], u[m, j], np.sign(u[m, j])])
            sc = np.maximum(np.linalg.norm(X, axis=0), 1e-300)
            theta[:, j] = np.linalg.lstsq(X / sc, r[m, j], rcond=None)[0] / sc
        ident = Identification({}, acceleration)
    else:
        if inertial == "base":
            theta, delta, base = _base_fit(robot, x, u, a, F, min_speed)
        elif inertial == "consistent":
            theta, delta = _consistent_fit(robot, x, u, a, F, min_speed, CONSISTENT_PRIOR if prior is None else prior)
        else:
            theta, delta = _inertial_fit(robot, x, u, a, F, min_speed, PRIOR if prior is None else prior)
        ident = Identification({}, acceleration, base=base, inertial_fit=inertial)
        ident.inertial = delta  # the change of each body's ten parameters from the URDF's
        bodies = ident.bodies(robot)
        ident.consistency = {j: consistency_margin(b) for j, b in zip(robot.joint_names, bodies, strict=True)}
        if inertial == "consistent":  # the bodies a controller takes (robot.identified), by joint
            ident.body_parameters = {j: dict(zip(BODY_PARAMETERS, (float(v) for v in b), strict=True))
                             for j, b in zip(robot.joint_names, bodies, strict=True)}  # fmt: skip
    pred = predicted_torque_of(robot, theta, x, u, a, getattr(ident, "inertial", None))
    for j, name in enumerate(robot.joint_names):
        m = np.abs(u[:, j]) > min_speed
        ident.joints[name] = JointFit(float(theta[0, j]), float(theta[1, j]), float(theta[2, j]),
                                      float(np.sqrt(np.mean((F[m, j] - pred[m, j]) ** 2))),
                                      float(np.sqrt(np.mean(F[m, j] ** 2))), int(m.sum()))  # fmt: skip
    return ident


def _stacked(robot, x, u, a, F, min_speed):
    """W (13 n columns) and F stacked over the ticks (every k-th, at most MAX_SAMPLES), the rows of the joints that
    move; and theta_urdf's bodies (10 n)."""
    model = rigid_body_model(robot)
    data = model.createData()
    theta0 = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    every = max(1, len(u) // MAX_SAMPLES)
    rows, ys = [], []
    for k in range(0, len(u), every):
        m = np.abs(u[k]) > min_speed
        rows.append(regressor(robot, model, data, x[k], u[k], a[k])[m])
        ys.append(F[k][m])
    return np.vstack(rows), np.concatenate(ys), theta0


def _inertial_fit(robot, x, u, a, F, min_speed, prior):
    """(armature, viscous, Coulomb) per joint (3 x n) and the bodies' parameter change (n x 10), one ridge
    least-squares problem: tau = Y(q, u, a) (theta_urdf + delta) + I a + b u + c sign(u), |delta| kept small."""
    return _ridge(*_stacked(robot, x, u, a, F, min_speed), robot.nv, prior)


def _column_scale(A: np.ndarray) -> np.ndarray:
    """Each column's norm, and the median of theirs for a column the torque never sees (zero at every tick, but
    for rounding: its parameter then stays where the prior holds it, not rounding / 1e-300)."""
    sc = np.linalg.norm(A, axis=0)
    seen = sc > 1e-8 * sc.max()
    return np.where(seen, sc, np.median(sc[seen]))


def _ridge(A, F_rows, theta0, n, prior):
    y = F_rows - A[:, : 10 * n] @ theta0
    sc = _column_scale(A)
    ridge = np.zeros((10 * n, A.shape[1]))
    ridge[:, : 10 * n] = prior * math.sqrt(len(y)) * np.eye(10 * n)
    sol = np.linalg.lstsq(np.vstack([A / sc, ridge]), np.concatenate([y, np.zeros(10 * n)]), rcond=None)[0] / sc
    return sol[10 * n :].reshape(3, n), sol[: 10 * n].reshape(n, 10)


def _consistent_fit(robot, x, u, a, F, min_speed, prior):
    """(armature, viscous, Coulomb) per joint (3 x n) and the bodies' parameter change (n x 10) of the least-squares
    fit whose every body is a body: each body's ten parameters those of its log-Cholesky parameters z
    (:func:`gid_pin.dynamics.consistency.from_log_cholesky`, Rucker and Wensing 2022), the bodies kept near the URDF's
    by a ridge ``prior`` (:data:`CONSISTENT_PRIOR`, 100 x weaker than the fit near them: it only settles what the
    torque does not determine, such as the first joint's rotor inertia against its link's moment).  The joints'
    armature and friction are not bounded (below 0 the data or the model is wrong; ``robot.identified`` reads it
    as 0).  Nonlinear in z: Levenberg-Marquardt on the QR-reduced problem (R theta = Q^T F: 13 n rows, not the
    ticks'), from two starts, the lower cost kept: the URDF's bodies and the ridge fit's (each made definite where it
    is not, :func:`~gid_pin.dynamics.consistency.log_cholesky`), the ridge fit's joints.  A body whose best fit is
    flat or a line ends at the cone's edge (margin ~0, z_k -> -inf), where the iteration crawls: one start can stop
    on its evaluation budget far from the other's cost (measured on a UR5 plant: 1.6e-4 against 3.4e-7)."""
    from scipy.optimize import least_squares

    from ..dynamics.consistency import from_log_cholesky, log_cholesky

    n = robot.nv
    A, y, theta0 = _stacked(robot, x, u, a, F, min_speed)
    sc = _column_scale(A)  # a column the torque never sees keeps a prior (a zero column of the Jacobian otherwise)
    Q, R = np.linalg.qr(A / sc)
    qy = Q.T @ y
    w = prior * math.sqrt(len(y))
    sb = sc[: 10 * n]
    joints0, delta0 = _ridge(A, y, theta0, n, PRIOR)

    def bodies(v):
        parts = [from_log_cholesky(v[10 * i : 10 * i + 10]) for i in range(n)]
        jac = np.zeros((10 * n, 10 * n))
        for i, (_, d) in enumerate(parts):
            jac[10 * i : 10 * i + 10, 10 * i : 10 * i + 10] = d
        return np.concatenate([p for p, _ in parts]), jac

    def residual(v):
        b, _ = bodies(v)
        return np.concatenate([R @ np.concatenate([b * sb, v[10 * n :]]) - qy, w * (b - theta0) * sb])

    def jacobian(v):
        _, d = bodies(v)
        return np.vstack([np.hstack([R[:, : 10 * n] @ (sb[:, None] * d), R[:, 10 * n :]]),
                          np.hstack([w * sb[:, None] * d, np.zeros((10 * n, 3 * n))])])  # fmt: skip

    best = None
    for start in (theta0, theta0 + delta0.ravel()):  # the URDF's bodies, and the ridge fit's made bodies
        z0 = [log_cholesky(start[10 * i : 10 * i + 10]) for i in range(n)]
        v0 = np.concatenate([*z0, joints0.ravel() * sc[10 * n :]])
        with np.errstate(over="ignore", invalid="ignore"):  # a trial step far out; the iteration rejects it
            sol = least_squares(residual, v0, jacobian, method="lm", x_scale=1.0, max_nfev=300 * n)
        if np.isfinite(sol.cost) and (best is None or sol.cost < best.cost):
            best = sol
    if best is None:
        raise IdentificationError("the physically consistent fit did not converge (a body's parameters are not "
                                  "finite): fit without it, or with a longer excitation")  # fmt: skip
    b, _ = bodies(best.x)
    if not np.all(np.isfinite(b)):
        raise IdentificationError("the physically consistent fit did not converge (a body's parameters are not "
                                  "finite): fit without it, or with a longer excitation")  # fmt: skip
    return (best.x[10 * n :] / sc[10 * n :]).reshape(3, n), (b - theta0).reshape(n, 10)


def _base_fit(robot, x, u, a, F, min_speed):
    """(armature, viscous, Coulomb) per joint (3 x n), the bodies' parameter change (n x 10) and the base parameters
    fitted (a dict for identified.yaml): theta_b by ordinary least squares over the ticks where a joint moves, then the
    full theta with the dependent entries (bodies' parameters only: the armatures and friction come first in the
    base) at the URDF's values, which predicts the same torque as theta_b at every state."""
    bp = base_parameters(robot)
    model = rigid_body_model(robot)
    data = model.createData()
    n = robot.nv
    every = max(1, len(u) // MAX_SAMPLES)
    rows, ys = [], []
    for k in range(0, len(u), every):
        m = np.abs(u[k]) > min_speed
        rows.append(regressor(robot, model, data, x[k], u[k], a[k])[m][:, bp.base])
        ys.append(F[k][m])
    A, y = np.vstack(rows), np.concatenate(ys)
    sc = np.maximum(np.linalg.norm(A, axis=0), 1e-300)
    theta_b = np.linalg.lstsq(A / sc, y, rcond=None)[0] / sc
    theta0 = urdf_parameters(robot)
    theta0[10 * n :] = 0.0  # the URDF says nothing of armature and friction
    theta = bp.expand(theta_b, theta0[bp.dependent])
    fitted = {"rank": bp.rank, "parameters": len(bp.names),
              "base": [{"parameter": e, "value": float(v), "urdf": float(w)}
                       for e, v, w in zip(bp.expressions(), theta_b, bp.reduce(theta0), strict=True)]}  # fmt: skip
    return theta[10 * n :].reshape(3, n), (theta[: 10 * n] - theta0[: 10 * n]).reshape(n, 10), fitted


def predicted_torque_of(robot, theta, x, u, a, inertial=None) -> np.ndarray:
    """F of a model: the URDF's rigid body (its bodies' parameters changed by ``inertial``, n x 10), plus each joint's
    I u_dot + b u + c sign(u) (``theta``: 3 x n)."""
    model = rigid_body_model(robot)
    if inertial is not None:
        for i in range(1, model.njoints):
            model.inertias[i] = inertia(model.inertias[i].toDynamicParameters() + inertial[i - 1])
    data = model.createData()
    out = np.empty_like(u)
    for k in range(len(u)):
        out[k] = pin.rnea(model, data, robot.configuration(x[k]), u[k], a[k])
    return out + theta[0] * a + theta[1] * u + theta[2] * np.sign(u)


def predicted_torque(ident: Identification, robot: RobotModel, x: np.ndarray, u: np.ndarray,
                     a: np.ndarray) -> np.ndarray:  # fmt: skip
    """F of the identified model at every sample."""
    theta = np.array([[ident.joints[j].armature for j in robot.joint_names],
                      [ident.joints[j].viscous for j in robot.joint_names],
                      [ident.joints[j].coulomb for j in robot.joint_names]])  # fmt: skip
    return predicted_torque_of(robot, theta, x, u, a, getattr(ident, "inertial", None))


def validate(ident: Identification, res: SimulationResult, robot: RobotModel,
             min_speed: float = MIN_SPEED) -> dict[str, Any]:  # fmt: skip
    """The identified model's torque prediction on a held-out run: the error's RMS over the torque's RMS per joint
    (the ticks where the joint moves) and for all of them together; kept in ``ident.validation``.  With an inertial
    fit, also the error of what ``robot.identified`` gives a controller (the URDF's bodies, the identified joints):
    ``relative_rms_error_urdf_bodies``."""
    x, u, a, F = samples(res, robot, ident.acceleration)
    pred = predicted_torque(ident, robot, x, u, a)

    def relative(P):
        per, err2, tot2 = {}, 0.0, 0.0
        for j, name in enumerate(robot.joint_names):
            m = np.abs(u[:, j]) > min_speed
            e, f = F[m, j] - P[m, j], F[m, j]
            per[name] = float(np.sqrt(np.mean(e**2)) / max(np.sqrt(np.mean(f**2)), 1e-300))
            err2, tot2 = err2 + float(e @ e), tot2 + float(f @ f)
        return math.sqrt(err2 / max(tot2, 1e-300)), per

    total, per = relative(pred)
    if not math.isfinite(total):
        raise IdentificationError("the identified model's torque on the held-out excitation is not finite (a fitted "
                                  "parameter is not): fit without the bodies (--no-inertial), or with a longer "
                                  "excitation")  # fmt: skip
    ident.validation = {"relative_rms_error": total, "per_joint": per}
    if ident.inertial is not None:
        theta = np.array([[getattr(ident.joints[j], k) for j in robot.joint_names]
                          for k in ("armature", "viscous", "coulomb")])  # fmt: skip
        ident.validation["relative_rms_error_urdf_bodies"] = relative(predicted_torque_of(robot, theta, x, u, a))[0]
    ident._held_out = (res.t[: len(F)], F, pred)  # for the plot
    return ident.validation


def yaml_text(ident: Identification, meta: dict[str, Any]) -> str:
    """identified.yaml's text: the fit, the validation, and ``meta`` (where it came from)."""
    import yaml

    data = {**ident.to_yaml_dict(), "source": meta}
    return ("# gid-sim identify: what the URDF does not say of each joint (robot.identified: this file)\n"
            + yaml.safe_dump(data, sort_keys=False))


def write_yaml(ident: Identification, path: str | Path, meta: dict[str, Any]) -> None:
    """identified.yaml (whole or absent): :func:`yaml_text`."""
    from ..sim.output import atomic_write

    atomic_write(Path(path), yaml_text(ident, meta))


def plot(ident: Identification, joint_names: list[str], path: str | Path) -> None:
    """identify.png: the held-out run's applied torque against the identified model's prediction, per joint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, F, pred = ident._held_out
    n = len(joint_names)
    cols = 1 if n <= 3 else 2
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12.0 if cols == 2 else 7.5, 2.1 * rows + 0.8), sharex=True,
                             squeeze=False)  # fmt: skip
    rel = ident.validation.get("per_joint", {})
    for k, ax in enumerate(axes.ravel()):
        if k >= n:
            ax.set_visible(False)
            continue
        ax.plot(t, F[:, k], color="C0", lw=0.8, label="applied F")
        ax.plot(t, pred[:, k], "--", color="C3", lw=0.8, label="identified model")
        ax.set_ylabel(f"{joint_names[k]} [N m]", fontsize=8)
        ax.set_title(f"RMS error {100 * rel.get(joint_names[k], float('nan')):.2f} % of RMS F", fontsize=8)
        ax.legend(loc="best", fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"Held-out excitation: measured against predicted torque "
                 f"({100 * ident.validation.get('relative_rms_error', float('nan')):.2f} % of RMS overall)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary_dict(ident: Identification) -> dict[str, Any]:
    return {j: asdict(f) for j, f in ident.joints.items()}


__all__ = ["ACCELERATIONS", "CONSISTENT_PRIOR", "INERTIAL", "Identification", "IdentificationError", "JointFit",
           "MAX_SAMPLES", "MIN_LOGGED", "MIN_SPEED", "PRIOR", "SAVGOL_WINDOW", "fit", "plot", "predicted_torque_of",
           "predicted_torque", "rigid_body_model", "rigid_body_torque", "samples", "summary_dict", "validate",
           "write_yaml", "yaml_text"]  # fmt: skip
