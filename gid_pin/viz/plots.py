"""The figures of a run, as PNG files (matplotlib, no display needed): what the result holds is drawn.

A joint-space run (the paper's figures):

- ``coordinates.png``: q against q_r per joint (the paper's Fig. 2),
- ``velocities.png``: u against q_r_dot, with u_r dashed (Fig. 3),
- ``forces.png``: the control forces F (4) (Fig. 4),
- ``errors.png``: phi (6) and |e_u| (23) on a log scale,
- ``realisation.png``: the DSGI realisation factor A A_s^+ of (96).

A task run:

- ``task_error.png``: the frame's x against x_r per axis, and |e_x| on a log scale,
- ``objectives.png``: each secondary objective's measure over time (posture distance, limit
  margin, manipulability, ...), and phi with the realisation factor A A_s^+,
- ``margins.png``: each joint's margin to its nearer URDF limit, and the manipulability
  sqrt(det J J^T),
- ``forces.png``: the applied forces per joint, with the effort limits.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..sim.result import SimulationResult  # noqa: E402

#: a joint-space run's figures
PLOT_FILES = ("coordinates.png", "velocities.png", "forces.png", "errors.png", "realisation.png")
#: a task run's figures
TASK_PLOT_FILES = ("task_error.png", "objectives.png", "margins.png", "forces.png")
#: what each objective's measure is, for its axis
MEASURES = {"posture": "|q - q_n| [rad, m]", "joint_limits": "min margin [rad, m]",
            "manipulability": "sqrt(det J J^T) [m^3]", "gravity_torque": "|G(q)| [N m, N]",
            "damping": "1/2 u^T M u [J]"}  # fmt: skip
UNITS = {
    "revolute": {"q": "rad", "u": "rad/s", "F": "N m"},
    "prismatic": {"q": "m", "u": "m/s", "F": "N"},
}


def _joint_grid(n: int, title: str):
    cols = 1 if n <= 3 else 2
    rows = int(np.ceil(n / cols))
    width = 7.5 if cols == 1 else 12.0
    fig, axes = plt.subplots(rows, cols, figsize=(width, 2.2 * rows + 0.8), sharex=True, squeeze=False)
    fig.suptitle(title)
    flat = axes.ravel()
    for ax in flat[n:]:
        ax.set_visible(False)
    for k in range(n):
        if k + cols >= n:  # nothing drawn below it: its time axis carries the numbers (sharex hides them otherwise)
            flat[k].set_xlabel("t [s]")
            flat[k].xaxis.set_tick_params(labelbottom=True)
    return fig, flat[:n]


def _finish(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def forces_figure(t, F, names, kinds, effort, title: str, path: Path) -> Path:
    """F per joint against t, with the effort limits dashed at +-limit (inf: none), into path."""
    fig, axes = _joint_grid(len(names), title)
    for i, ax in enumerate(axes):
        ax.plot(t, F[:, i], color="C3", label=f"F {names[i]}")
        if effort is not None and np.isfinite(effort[i]):
            ax.axhline(effort[i], color="0.3", ls="--", lw=0.9, label=f"effort limit {effort[i]:g}")
            ax.axhline(-effort[i], color="0.3", ls="--", lw=0.9)
        ax.set_ylabel(f"F [{UNITS[kinds[i]]['F']}]")
        ax.legend(loc="best", fontsize=8)
    return _finish(fig, path)


def _positive(v) -> np.ndarray:
    """v with its exact zeros (e_u reaches 0 in floating point) as gaps on a log scale."""
    v = np.asarray(v, dtype=float)
    return np.where(v > 0, v, np.nan)


def plot_files(res: SimulationResult) -> tuple[str, ...]:
    """The figures :func:`write_plots` draws of this run."""
    return TASK_PLOT_FILES if res.task else PLOT_FILES


def write_plots(res: SimulationResult, out_dir: str | Path, kinds: list[str] | None = None,
                effort: np.ndarray | None = None, bounds: tuple[np.ndarray, np.ndarray] | None = None
                ) -> list[Path]:  # fmt: skip
    """Write the figures of :func:`plot_files` into out_dir; returns their paths.

    kinds: ``revolute`` or ``prismatic`` per joint (for the units); default revolute.
    effort: the URDF's effort limits per joint, drawn as dashed lines at +-limit on the force plot (inf: none).
    bounds: the URDF's joint bounds (lower, upper) [rad or m] (inf: none), for a task run's margins.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = len(res.joint_names)
    kinds = kinds or ["revolute"] * n
    if res.task:
        lo, hi = bounds if bounds is not None else (np.full(n, -np.inf), np.full(n, np.inf))
        return _task_plots(res, out, lo, hi, kinds, effort)
    t = res.t
    paths = []

    fig, axes = _joint_grid(n, "Generalized coordinates q and reference q_r")
    for i, ax in enumerate(axes):
        ax.plot(t, res.q_r[:, i], "--", color="0.35", label="q_r")
        ax.plot(t, res.q[:, i], color="C0", label="q")
        ax.set_ylabel(f"{res.joint_names[i]} [{UNITS[kinds[i]]['q']}]")
        ax.legend(loc="best", fontsize=8)
    paths.append(_finish(fig, out / "coordinates.png"))

    fig, axes = _joint_grid(n, "Generalized velocities u, reference q_r_dot and u_r")
    for i, ax in enumerate(axes):
        ax.plot(t, res.qd_r[:, i], "--", color="0.35", label="q_r_dot")
        ax.plot(t, res.u_r[:, i], ":", color="C2", label="u_r")
        ax.plot(t, res.u[:, i], color="C0", label="u")
        ax.set_ylabel(f"{res.joint_names[i]} [{UNITS[kinds[i]]['u']}]")
        ax.legend(loc="best", fontsize=8)
    paths.append(_finish(fig, out / "velocities.png"))

    paths.append(forces_figure(t, res.F, res.joint_names, kinds, effort, "Control forces F = M tau_s",
                               out / "forces.png"))  # fmt: skip

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True)
    fig.suptitle("Deviation and velocity error")

    a1.semilogy(t, _positive(res.phi), color="C0", label="phi = |q - q_r|^2")
    a1.set_ylabel("phi [rad^2, m^2]")
    a1.legend(loc="best", fontsize=8)
    a2.semilogy(t, _positive(res.e_u_norm), color="C1", label="|e_u| = |u - u_r| (gaps: exactly 0)")
    a2.set_ylabel("|e_u| [rad/s, m/s]")
    a2.set_xlabel("t [s]")
    a2.legend(loc="best", fontsize=8)
    for ax in (a1, a2):
        ax.grid(True, which="both", alpha=0.3)
    paths.append(_finish(fig, out / "errors.png"))

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True)
    fig.suptitle("DSGI realisation factor A A_s^+ (96): 1 = servo-constraint (10) realised")
    ax.plot(t, res.realisation, color="C4", label="A A_s^+")
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("A A_s^+ [-]")
    ax.legend(loc="best", fontsize=8)
    ax2.semilogy(t, _positive(1.0 - res.realisation), color="C4", label="1 - A A_s^+ (gaps: <= 0 in floating point)")
    ax2.set_ylabel("1 - A A_s^+ [-]")
    ax2.set_xlabel("t [s]")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(loc="best", fontsize=8)
    paths.append(_finish(fig, out / "realisation.png"))
    return paths


def _task_plots(res: SimulationResult, out: Path, lower: np.ndarray, upper: np.ndarray, kinds: list[str],
                effort: np.ndarray | None) -> list[Path]:  # fmt: skip
    """A task run's :data:`TASK_PLOT_FILES` into out."""
    t, n = res.t, len(res.joint_names)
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


__all__ = ["MEASURES", "PLOT_FILES", "TASK_PLOT_FILES", "forces_figure", "plot_files", "write_plots"]
