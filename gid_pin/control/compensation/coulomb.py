"""Coulomb friction learnt from the observer's residual at the reversals of the reference velocity, fed forward.

The momentum observer (observer.py) follows everything the model misses, tau_d, through a low pass
of bandwidth K_O: r_dot = K_O (tau_d - r).  Coulomb friction is the one part of tau_d that does not
change smoothly: at a reversal of joint j it jumps by 2 c_j (from -c_j sgn(u_j) to the other sign),
and the residual catches that jump only about 1/K_O later.  On a joint of small inertia this lag is
what is left of the tracking error (the UR5's wrist 3: 6.3e-3 rad with the observer alone against
6.6e-4 with c known).  The reference velocity q_r_dot says when the reversal comes, so the jump can
be fed forward, F += c_hat tanh(q_r_dot / v_c), once c is known.  c is learnt from the jumps.

Write the residual of joint j near a reversal at t_k of q_r_dot_j (its sign s- before, s+ after) as

    r_j(t) = a + b tau + d tau^2 + h H(tau),      tau = t - t_k,  H the unit step,

a smooth part (the mass error, a payload, viscous friction: a quadratic over the short windows) and
a step h.  With the feedforward c_hat in the command, the plant's friction minus the feedforward
steps by h = -(c - c_hat)(s+ - s-) across the reversal: the observer sees only the part of the jump
that the feedforward missed.  So

    c = max(0, c_hat - h / (s+ - s-)),

exact where the smooth part is a quadratic.  Friction jumps at every reversal, a push or a payload
picked up only once: c_hat takes the mean of two consecutive reversals' c once they agree to
``AGREE`` (20 %), so that a one-off step is never learnt alone (the Panda's 3 kg pick-up at 10 s,
inside a reversal's windows, proposed 0.06 N m on one joint; the next reversal proposed 0).  h is
fitted by least squares to the means of r_j over three windows of ``window`` seconds before the
reversal and three after it.  The windows end where |q_r_dot_j| or the joint's own |u_j| falls below
``gap_velocity``, and start where both are above it again with the other sign: the plant's friction
changes sign where u_j does, which on a joint that friction dominates lags q_r_dot_j (the UR5's
wrist 3 on the Pinocchio plant, by 0.2 s), and the feedforward where q_r_dot_j does (its tanh has
settled to 1e-4 at 5 v_c).  So the fit never sees either transition itself.

What it guarantees, and what it does not.  The update is applied only where |h| is at least ``z``
standard errors, the error estimated from the fit's own residual (two degrees of freedom) and the
samples' tick-to-tick differences: sensor noise and a smooth torque that the quadratic fits are not
learnt (on the Panda with noise and no friction, every c_hat stays 0).  Another step inside the
windows (a push, a payload picked up) is not at the reversal: the model (a quadratic and one step at
the gap) then misses the windows' means, and a fit whose misfit exceeds ``FIT`` of its step (2 %; or
z times the means' noise) is not learnt either (the 20 N push on the Panda: 4 % of its 8.8 N m step;
a step of the windows' geometry, anywhere from 5 ms after the gap: 2.5 % at least; a friction jump:
below 0.1 %, and 1.1 to 1.2 % where the plant's armature, masses x1.2 and one tick of delay make the
joint's catch-up after a stick a smooth part that is not a quadratic: the UR5's wrist 3 in the
matrix's ``realistic`` case, which ``FIT`` 1 % never learnt, so it ended 9.4e-3 rad off).  The same
test rejects the small steps that a smooth torque which is not a quadratic over the ~0.5 s of the
windows fakes (before it, the Panda with masses x1.2 learnt
0.016 N m on its third joint, for a true 0; with it, 0).  With c constant, c_hat is learnt at the
second reversal of each joint; a reference that never reverses, or reverses slower than
``gap_velocity`` allows (|q_r_dot| never above it), learns nothing and feeds nothing forward.  c_hat
is bounded by the joint's effort limit.

Cost per tick: a few operations per joint, and a 6 x 4 least-squares fit at the end of a reversal's
windows (in C++ with the observer where the compiled core is in use).  It needs the observer: the
config lists it after ``observer`` (``compensation: [observer, coulomb]``)."""

from __future__ import annotations

import numpy as np

from ... import arguments
from ...dynamics.model import RobotModel
from ..control_step import ControlStep
from .observer import MomentumObserver

#: the defaults, chosen on the robustness matrix's friction case (docs/robustness.md, "Model error")
WINDOW = 0.07  #: [s] each of the three windows on each side
GAP_VELOCITY = 0.05  #: [rad/s or m/s] |q_r_dot| below which a reversal's gap lies
Z = 3.0  #: the jump's significance, in standard errors, below which nothing is learnt
FIT = 0.02  #: the largest misfit of the windows' means, as a fraction of the step (or z times their noise)
AGREE = 0.2  #: two consecutive reversals' c must agree to this fraction for c_hat to take their mean

_MOVING, _GAP, _AFTER = 0, 1, 2


def reversal_jump(before: np.ndarray, after: np.ndarray, t_before: float, t_after: float, dt: float,
                  z: float) -> float | None:  # fmt: skip
    """The step h of r = a + b tau + d tau^2 + h H(tau) fitted to a reversal's windows, or None where it is below z
    standard errors, or where the fit misses the windows' means by more than FIT h (and z times their noise).

    ``before`` and ``after``: the residual's samples, 3 W each (three windows of W ticks), the first at
    ``t_before`` and ``t_after`` [s]; tau is measured from the middle of the gap between them.
    """
    W = before.size // 3
    tc = 0.5 * (t_before + (3 * W - 1) * dt + t_after)
    spread = dt * dt * (W * W - 1) / 12.0  # the variance of the sample times within a window
    X = np.empty((6, 4))
    y = np.empty(6)
    noise = 0.0
    for side, (samples, t0, h) in enumerate(((before, t_before, 0.0), (after, t_after, 1.0))):
        for k in range(3):
            w = samples[k * W:(k + 1) * W]
            x = t0 + (k * W + 0.5 * (W - 1)) * dt - tc
            i = 3 * side + k
            X[i] = (1.0, x, x * x + spread, h)
            y[i] = w.mean()
        d = np.diff(samples)
        noise += float(d @ d)
    N = np.linalg.inv(X.T @ X)
    sol = N @ (X.T @ y)
    res = y - X @ sol
    # the variance of a window's mean: the samples' noise (half the mean square of their differences, which a smooth
    # part barely reaches) over W; at least what the fit's residual says
    misfit = float(res @ res) / 2.0
    s2_noise = noise / (2.0 * 2 * (3 * W - 1)) / W
    h = float(sol[3])
    if abs(h) < z * np.sqrt(max(misfit, s2_noise) * N[3, 3]):
        return None
    # the windows must be a quadratic and a step, to FIT of the step or to the noise: a push or a payload picked up
    # inside them is a step too, but not at the reversal, and leaves a misfit
    if np.sqrt(misfit) > max(FIT * abs(h), z * np.sqrt(s2_noise)):
        return None
    return h


class ReversalCoulomb:
    """c_hat per joint, learnt from the jump of the observer's residual across each reversal of q_r_dot; the
    correction is the feedforward c_hat tanh(q_r_dot / v_c)."""

    name = "coulomb"
    #: its correction is part of the model (a friction feedforward): the observer is not told it as a rigid-body
    #: torque, so that its residual keeps measuring the plant's friction minus this feedforward
    model = True

    def __init__(self, robot: RobotModel, observer: MomentumObserver, coulomb_velocity: float = 1e-2,
                 window: float = WINDOW, gap_velocity: float = GAP_VELOCITY, z: float = Z):  # fmt: skip
        self.robot = robot
        self.observer = observer
        self.coulomb_velocity = arguments.number("coulomb_velocity", coulomb_velocity, positive=True)
        self.window = arguments.number("window", window, positive=True, unit="[s]")
        self.gap_velocity = arguments.number("gap_velocity", gap_velocity, positive=True)
        self.z = arguments.number("z", z, positive=True)
        self._limit = np.asarray(robot.effort_limits(), dtype=float)
        self.reset(0.0, robot.neutral, np.zeros(robot.nv))

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        n = self.robot.nv
        self.c = np.zeros(n)  #: the learnt Coulomb friction per joint [N m or N]
        self._history: list[np.ndarray] = []  # the residual of the last 3 W ticks
        self._W: int | None = None
        self._mode = [_MOVING] * n
        self._before: list = [None] * n  # (samples, t of the first, sign before)
        self._after: list = [None] * n  # (samples so far, t of the first, sign after)
        self._proposal: list = [None] * n  # the c that the last reversal's fit proposed, not yet confirmed
        self._last = np.zeros(n)

    def correction(self, t: float, terms, step: ControlStep, dt: float) -> np.ndarray:
        """The feedforward c_hat tanh(q_r_dot / v_c), after this tick's residual has joined the windows."""
        r = self.observer.r
        W = max(1, int(np.floor(self.window / dt + 0.5)))
        if W != self._W:  # the first tick (or a new rate): start the windows again
            self._history, self._W = [], W
        self._history.append(r.copy())
        if len(self._history) > 3 * W:
            del self._history[0]
        v = np.asarray(step.qd_r, dtype=float)
        u = terms.u
        for j in range(v.size):
            # outside the gap: the reference and the joint both move, the same way, faster than gap_velocity
            g = self.gap_velocity
            mode, fast = self._mode[j], abs(v[j]) >= g and abs(u[j]) >= g and (u[j] > 0) == (v[j] > 0)
            if mode == _MOVING:
                if not fast and len(self._history) == 3 * W:
                    first = t - (3 * W - 1) * dt
                    self._before[j] = (np.array([h[j] for h in self._history]), first, np.sign(v[j]))
                    self._mode[j] = _GAP
            elif mode == _GAP:
                if fast:
                    if np.sign(v[j]) != self._before[j][2]:
                        self._after[j] = ([r[j]], t, np.sign(v[j]))
                        self._mode[j] = _AFTER
                    else:  # slowed down without reversing
                        self._mode[j] = _MOVING
            else:
                samples, first, s_after = self._after[j]
                samples.append(r[j])
                if len(samples) == 3 * W:
                    before, t_before, s_before = self._before[j]
                    h = reversal_jump(before, np.array(samples), t_before, first, dt, self.z)
                    if h is not None:
                        c = min(max(self.c[j] - h / (s_after - s_before), 0.0), self._limit[j])
                        p = self._proposal[j]
                        if p is not None and abs(c - p) <= AGREE * max(c, p):  # two reversals agree: learnt
                            self.c[j] = 0.5 * (c + p)
                            self._proposal[j] = None
                        else:
                            self._proposal[j] = c
                    self._mode[j] = _MOVING
        self._last = self.c * np.tanh(v / self.coulomb_velocity)
        return self._last

    def sent(self, tau: np.ndarray) -> None:
        pass

    def elapse(self, h: float) -> None:
        """A late tick: nothing is integrated here (the windows count ticks; a lost tick shortens one)."""

    def current(self) -> np.ndarray:
        return self._last

    def report(self) -> dict:
        """The learnt Coulomb friction, per joint, for the run's summary."""
        return {"joints": list(self.robot.joint_names), "coulomb": self.c.tolist()}


__all__ = ["AGREE", "FIT", "GAP_VELOCITY", "ReversalCoulomb", "WINDOW", "Z", "reversal_jump"]
