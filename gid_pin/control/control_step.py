"""What one evaluation of the law returns: :class:`ControlStep`."""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np


class ControlStep(NamedTuple):
    """Everything the law computed at one state."""

    tau: np.ndarray  #: tau_s (111) [m/s^2 or rad/s^2]
    F: np.ndarray  #: F = M tau_s (4) [N or N m]
    u_r: np.ndarray  #: reference velocity used
    u_r_dot: np.ndarray  #: reference internal dynamics (41)
    e_q: np.ndarray  #: q - q_r (5)
    e_u: np.ndarray  #: u - u_r (23)
    phi: float  #: (6)
    phi_dot: float  #: (8)
    A: np.ndarray  #: (12)
    A_s: np.ndarray  #: the DSGI A_s^+ (22) used in tau_s
    B: float  #: (13)
    X: np.ndarray  #: nullprojected gain P K of (56)
    damped: bool  #: |A| < beta, the damped branch of (109)
    q_r: np.ndarray  #: reference joint coordinates
    qd_r: np.ndarray  #: reference velocity q_r_dot

    @property
    def realisation(self) -> float:
        """The DSGI realisation factor A A_s^+ of (96): 1 when (10) is realised exactly, < 1 while scaled."""
        return float(self.A @ self.A_s)


class Controller(Protocol):
    """What every controller of gid_pin offers (GIDController, ComputedTorqueController, PDGravityController).

    ``__call__`` evaluates the law at a state (the continuous RK4 calls it at every stage);
    ``reset`` and ``step`` run it once per tick in a sampled loop, with ``last`` what the last
    step computed and ``reference_velocity`` the controller's u_r state.
    """

    robot: object
    reference: object
    last: ControlStep | None

    def __call__(self, t: float, q, u, u_r_state) -> ControlStep: ...

    def initial_reference_velocity(self, t0: float = 0.0): ...

    def reset(self, t0: float, q0, u0) -> None: ...

    def step(self, t: float, q, u, dt: float): ...

    def elapse(self, h: float) -> None:
        """The last step's interval lasted h [s] longer than the dt it was told (a robot's late tick): every
        integrator of the controller goes on over h with the last tick's rates, as the robot held the command."""

    @property
    def reference_velocity(self): ...


__all__ = ["ControlStep", "Controller"]
