"""``gid-sim frames``: the links of an arm a task may track (``task.frame``): those its joints move, with each one's
parent joint and the rank of its linear Jacobian at the neutral pose and at its best over random poses within the
joint limits (the rank a start pose away from a singularity gives)."""

from __future__ import annotations

import argparse

import numpy as np

from .common import Parser, robot_args, urdf_path


def parser() -> argparse.ArgumentParser:
    p = Parser(prog="gid-sim frames", description="The links a task may track (task.frame): those the joints move.")
    robot_args(p)
    p.add_argument("--config", help="a config whose robot section loads the URDF (its locked joints, its armature); "
                   "default: the URDF as it is")  # fmt: skip
    return p


def run(args: argparse.Namespace) -> int:
    import pinocchio as pin

    from ..config.config import load_config, load_model
    from ..dynamics.frames import frame_id, linear_rank, moving_links
    from ..dynamics.model import load_urdf
    from ..shipped import config_path

    args.urdf = urdf_path(args)
    if args.config:
        cfg = load_config(config_path(args.config))
        robot = load_model(args.urdf, cfg)
    else:
        robot = load_urdf(args.urdf)
    model = robot.model
    lo = np.clip(model.lowerPositionLimit, -np.pi, np.pi)  # unbounded (continuous) joints: one turn
    hi = np.clip(model.upperPositionLimit, -np.pi, np.pi)
    np.random.seed(0)  # pin.randomConfiguration draws from numpy's generator: the same poses on every call
    poses = [pin.randomConfiguration(model, lo, hi) for _ in range(POSES)]
    print(f"{'link':32s} {'moved by':24s} {'rank J':>6s} {'best':>4s}   (rank of the linear Jacobian at the neutral "
          f"pose, best over {POSES} poses within the limits; a position task needs 3)")  # fmt: skip
    for name in moving_links(robot):
        fid = frame_id(robot, name)
        rank = linear_rank(robot, fid, robot.neutral)
        best = max(linear_rank(robot, fid, q) for q in poses)
        joint = model.names[model.frames[fid].parentJoint]
        print(f"{name:32s} {joint:24s} {rank:6d} {best:4d}")
    return 0


POSES = 20  # random poses for the best rank: enough for a rank that holds almost everywhere


__all__ = ["parser", "run"]
