"""The optimised excitation (Swevers, Ganseman, Tukel, De Schutter, Van Brussel 1997): the Fourier coefficients whose
trajectory conditions the identification best,

    min_{a, b}  log cond( W_b(q_r(t_k), q_r_dot(t_k), q_r_ddot(t_k)), k = 1..K, stacked, its columns normalised ),

W_b the base columns of the torque's regressor W = [Y | diag(u_dot) | diag(u) | diag(sgn u)]
(:mod:`gid_pin.dynamics.base_parameters`: the combinations a fit can determine; the others would make W singular
whatever the trajectory), over one period of the series (or the run, if shorter) between the ramps.  The limits
hold for any a, b: the objective scales each joint's coefficients to its room and speed first
(:func:`gid_pin.reference.excitation.fitted`), as the draws of :func:`~gid_pin.reference.excitation.excitation` are
scaled.  L-BFGS-B with finite-difference gradients, from the best of those draws; the Coulomb columns' sign makes
the objective piecewise smooth, which the finite differences step over.  ``gid-sim identify --optimise`` runs it
on the config's draw and gives the run the result's coefficients (``reference.coefficients``).

Swevers et al. minimise the condition number of the whole regressor of their base parameters, as here; Gaz et al.
2019 do so on the Panda with the same series.  Where the random draws are already well conditioned, the gain is
small; it is measured in docs/identify.md.
"""

from __future__ import annotations

import math

import numpy as np
from threadpoolctl import threadpool_limits

from ..dynamics.base_parameters import BaseParameters, base_parameters, rigid_body_model
from ..dynamics.model import RobotModel
from ..reference.excitation import FourierExcitation, fitted, grid_of

#: the samples of the trajectory the condition number is taken over
SAMPLES = 100
#: L-BFGS-B's iterations at most
ITERATIONS = 30


def sample_times(ref: FourierExcitation, samples: int = SAMPLES) -> np.ndarray:
    """``samples`` times over one period of the series after the ramp up (or up to the ramp down, if sooner)."""
    period = 2 * math.pi / ref.omega
    end = min(ref.ramp + period, ref.duration - ref.ramp)
    return np.linspace(ref.ramp, end, samples, endpoint=False)


def regressor_condition(ref: FourierExcitation, robot: RobotModel, bp: BaseParameters | None = None,
                        samples: int = SAMPLES) -> float:  # fmt: skip
    """cond(W_b) along the excitation, its columns normalised (:func:`sample_times`)."""
    bp = bp if bp is not None else base_parameters(robot)
    model = rigid_body_model(robot)
    with threadpool_limits(1):
        return _condition(ref, robot, bp, model, model.createData(), sample_times(ref, samples))


def _condition(ref, robot, bp, model, data, times) -> float:
    """cond(W_b) at the samples: W (13 n columns, :func:`~gid_pin.dynamics.base_parameters.regressor`) filled in
    place, then its base columns."""
    import pinocchio as pin

    S = ref.samples(times)
    n = robot.nv
    W = np.zeros((len(S), n, 13 * n))
    idx = np.arange(n)
    for k, (x, u, a) in enumerate(S):
        W[k, :, : 10 * n] = pin.computeJointTorqueRegressor(model, data, robot.configuration(x), u, a)
    W[:, idx, 10 * n + idx] = S[:, 2]
    W[:, idx, 11 * n + idx] = S[:, 1]
    W[:, idx, 12 * n + idx] = np.sign(S[:, 1])
    W = W.reshape(-1, 13 * n)[:, bp.base]
    W = W / np.maximum(np.linalg.norm(W, axis=0), 1e-300)
    ev = np.linalg.eigvalsh(W.T @ W)  # the squared singular values (cond < 1e7 here: the Gram loses nothing)
    return float(math.sqrt(ev[-1] / max(ev[0], 1e-300 * ev[-1])))


def optimise(ref: FourierExcitation, robot: RobotModel, iterations: int = ITERATIONS, samples: int = SAMPLES,
             collides=None) -> FourierExcitation:  # fmt: skip
    """The excitation of ``ref``'s start, frequency, duration and ramp whose coefficients minimise cond(W_b), from
    ``ref``'s, inside ``ref.limits`` (room and speed per joint, as :func:`~gid_pin.reference.excitation.excitation`
    sets them).  ``.condition`` holds cond(W_b) of the result, ``.condition_start`` that of ``ref``.

    ``collides`` (as :func:`~gid_pin.reference.excitation.excitation` takes it): where the optimum makes the arm touch
    itself, the coefficients go back toward ``ref``'s (which must not), ``ref + s (optimum - ref)`` for s = 0.9,
    0.8, ..., the first that does not kept (``.backtracked``: s, 1 where the optimum did not touch)."""
    from scipy.optimize import minimize

    room, vmax = ref.limits
    bp = base_parameters(robot)
    model = rigid_body_model(robot)
    data = model.createData()
    times = sample_times(ref, samples)
    coarse = np.linspace(0.0, ref.duration, int(ref.duration * 40) + 1)  # the limits while searching; the result's
    n, harmonics = ref.a.shape                                           # on grid_of's 200 a second
    f0 = ref.omega / (2 * math.pi)

    def build(v, grid=coarse):
        return fitted(ref.start, v[: n * harmonics].reshape(n, harmonics), v[n * harmonics :].reshape(n, harmonics),
                      room, vmax, f0, ref.duration, ref.ramp, grid)  # fmt: skip

    def objective(v):
        return math.log(_condition(build(v), robot, bp, model, data, times))

    v0 = np.concatenate([ref.a.ravel(), ref.b.ravel()])
    v0 = v0 / max(np.abs(v0).max(), 1e-300)  # the scaling is inside the objective: any size is the same
    with threadpool_limits(1):  # small products: OpenBLAS' threads cost more than they give (6 x here)
        start = objective(v0)
        sol = minimize(objective, v0, method="L-BFGS-B", options={"maxiter": iterations, "eps": 1e-6})
        fine = grid_of(ref.duration)
        v = sol.x if sol.fun < start else v0
        backtracked, out = 1.0, build(v, fine)
        if collides is not None:
            for s in (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0):  # 0: ref's own coefficients
                backtracked, out = s, build(v0 + s * (v - v0), fine)
                if s == 0.0 or collides(fine, out.samples(fine)[:, 0]) is None:
                    break
        raw = v0 + backtracked * (v - v0)
        out.raw = (raw[: n * harmonics].reshape(n, harmonics), raw[n * harmonics :].reshape(n, harmonics))
        out.backtracked = backtracked
        out.condition = _condition(out, robot, bp, model, data, times)
        out.condition_start = _condition(ref, robot, bp, model, data, times)
    out.limits = (room, vmax)
    return out


__all__ = ["ITERATIONS", "SAMPLES", "optimise", "regressor_condition", "sample_times"]
