"""The figures of a task-space run (:class:`gid_pin.sim.task_loop.TaskResult`), as PNG files.

- ``task_error.png``: the frame's x against x_r per axis, and |e_x| on a log scale,
- ``objectives.png``: each secondary objective's measure over time (posture distance, limit
  margin, manipulability, ...), and phi with the realisation factor A A_s^+,
- ``margins.png``: each joint's margin to its nearer URDF limit, and the manipulability
  sqrt(det J J^T),
- ``forces.png``: the applied forces per joint, with the effort limits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import _finish, forces_figure, plt

TASK_PLOT_FILES = ("task_error.png", "objectives.png", "margins.png", "forces.png")
#: what each objective's measure is, for its axis
MEASURES = {"posture": "|q - q_n| [rad, m]", "joint_limits": "min margin [rad, m]",
            "manipulability": "sqrt(det J J^T) [m^3]", "gravity_torque": "|G(q)| [N m, N]",
            "damping": "1/2 u^T M u [J]"}  # fmt: skip


def _positive(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return np.where(v > 0, v, np.nan)


def write_task_plots(res, out_dir: str | Path, lower: np.ndarray, upper: np.ndarray, kinds: list[str] | None = None,
                     effort: np.ndarray | None = None) -> list[Path]:  # fmt: skip
    """Write :data:`TASK_PLOT_FILES` into out_dir; returns their paths.

    lower, upper: the URDF's joint bounds [rad or m] (inf: none); kinds: ``revolute`` or ``prismatic`` per joint.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t, n = res.t, len(res.joint_names)
    kinds = kinds or ["revolute"] * n
    paths = []

    fig, axes = plt.subplots(4, 1, figsize=(7.5, 8.0), sharex=True)
    fig.suptitle(f"Task: {res.frame}'s position x and its reference x_r")
    for i, ax in enumerate(axes[:3]):
        ax.plot(t, res.x_r[:, i], "--", color="0.35", label=f"x_r[{i}]")
        ax.plot(t, res.x[:, i], color="C0", label=f"x[{i}]")
        ax.set_ylabel(f"axis {'xyz'[i]} [m]")
        ax.legend(loc="best", fontsize=8)
    axes[3].semilogy(t, _positive(res.e_x_norm), color="C1", label="|e_x| = |x - x_r| [m]")
    if res.orientation_error is not None:  # a pose task
        axes[3].semilogy(t, _positive(res.orientation_error), color="C4", label="|e_o| = |log3(R R_r^T)| [rad]")
    axes[3].set_ylabel("|e_x| [m], |e_o| [rad]" if res.orientation_error is not None else "|e_x| [m]")
    axes[3].set_xlabel("t [s]")
    axes[3].grid(True, which="both", alpha=0.3)
    axes[3].legend(loc="best", fontsize=8)
    paths.append(_finish(fig, out / "task_error.png"))

    names = list(res.objectives)
    fig, axes = plt.subplots(len(names) + 1, 1, figsize=(7.5, 2.0 * (len(names) + 1) + 0.8), sharex=True,
                             squeeze=False)  # fmt: skip
    axes = axes[:, 0]
    fig.suptitle("Secondary objectives in the null-control, and the servo-constraint on phi")
    for ax, name in zip(axes, names, strict=False):
        ax.plot(t, res.objectives[name], color="C2", label=name)
        ax.set_ylabel(MEASURES.get(name, name), fontsize=8)
        ax.legend(loc="best", fontsize=8)
    ax = axes[-1]
    ax.semilogy(t, _positive(res.phi), color="C0", label="phi = e_x^T W e_x [m^2]")
    twin = ax.twinx()
    twin.plot(t, res.realisation, color="C4", lw=0.8, label="A A_s^+ (right)")
    twin.set_ylim(-0.05, 1.05)
    ax.set_xlabel("t [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    twin.legend(loc="upper right", fontsize=8)
    paths.append(_finish(fig, out / "objectives.png"))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 5.6), sharex=True)
    fig.suptitle("Joint-limit margins and manipulability")
    margins = np.minimum(res.q - lower, upper - res.q)
    for j in range(n):
        if np.isfinite(margins[:, j]).all():
            a1.plot(t, margins[:, j], lw=1.0, label=res.joint_names[j])
    a1.axhline(0.0, color="0.3", lw=0.8)
    a1.set_ylabel("margin to the nearer limit [rad, m]")
    a1.legend(loc="best", fontsize=7, ncol=2)
    a2.plot(t, res.manipulability, color="C5", label="sqrt(det J J^T)")
    a2.set_ylabel("manipulability [m^3]")
    a2.set_xlabel("t [s]")
    a2.legend(loc="best", fontsize=8)
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    paths.append(_finish(fig, out / "margins.png"))

    paths.append(forces_figure(t, res.F, res.joint_names, kinds, effort, "Applied forces F", out / "forces.png"))
    return paths


__all__ = ["MEASURES", "TASK_PLOT_FILES", "write_task_plots"]
