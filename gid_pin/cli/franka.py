"""``gid-sim franka``: a Franka before a run. ``check``: the link (ticks, lost, success rate, the tick's p50 / p99 /
max) and the robot's own model beside the URDF's; ``gripper``: home, move, grasp (:mod:`gid_pin.sim.plants.
franka_check`)."""

from __future__ import annotations

import argparse
import json

from .common import Parser, robot_args, urdf_path


def parser() -> argparse.ArgumentParser:
    p = Parser(prog="gid-sim franka", description="A Franka before a run: the link and the model, the gripper.")
    sub = p.add_subparsers(dest="action", required=True, metavar="check|gripper")
    c = sub.add_parser("check", help="the link (libfranka's communication test) and the robot's model beside the "
                       "URDF's")  # fmt: skip
    c.add_argument("--host", required=True, help="the robot's address (franky-sim: 127.0.0.1)")
    c.add_argument("--duration", type=float, default=5.0, help="seconds of the robot's clock (default 5)")
    c.add_argument("--json", action="store_true", help="print the figures as JSON")
    robot_args(c, required=False)
    g = sub.add_parser("gripper", help="home, move or grasp (pylibfranka's Gripper)")
    g.add_argument("--host", required=True)
    g.add_argument("gripper_action", choices=("home", "move", "grasp"))
    g.add_argument("--width", type=float, help="[m] (move, grasp)")
    g.add_argument("--speed", type=float, default=0.1, help="[m/s] (default 0.1)")
    g.add_argument("--force", type=float, default=20.0, help="[N] (grasp; default 20)")
    return p


def run(args: argparse.Namespace) -> int:
    from ..sim.plants import franka_check

    if args.action == "gripper":
        out = franka_check.gripper(args.host, args.gripper_action, args.width, args.speed, args.force)
        print(f"gripper           {out['action']}: {'done' if out['succeeded'] else 'not done'}; width "
              f"{out['width']:.4g} m of {out['max_width']:.4g}; grasped: {out['is_grasped']}")  # fmt: skip
        return 0 if out["succeeded"] else 1
    from ..config.config import load_config, load_model
    from ..shipped import config_path

    if not (getattr(args, "robot", None) or getattr(args, "urdf", None)):
        args.robot = "fr3"
    args.urdf = urdf_path(args)
    robot = load_model(args.urdf, load_config(config_path("fr3")))  # the fingers locked as configs/fr3.yaml
    link = franka_check.link_check(robot, args.host, args.duration)
    model = franka_check.model_check(robot, args.host)
    if args.json:
        print(json.dumps({"link": link, "model": model}, indent=1))
        return 0
    c = link["compute_time_s"]
    print(f"link              {args.host}: {link['ticks']} ticks in {args.duration:g} s, {link['lost_ticks']} lost "
          f"({100 * link['lost_share']:.2f} %), success rate {link['control_command_success_rate']:.3f}, longest gap "
          f"{1e3 * link['longest_gap_s']:.1f} ms; tick compute p50 {1e6 * c['p50']:.0f} us, p99 {1e6 * c['p99']:.0f} "
          f"us, max {1e6 * c['max']:.0f} us; {link['scheduling']}")  # fmt: skip
    for k, name in (("M", "M(q)"), ("g", "g(q)"), ("coriolis", "c(q, u)")):
        m = model[k]
        note = " (the robot serves zeros: franky-sim's model is a stand-in)" if m["robot_all_zero"] else ""
        print(f"model {name:12s}the robot's against the URDF's: max |difference| {m['max_abs_difference']:.3g}, "
              f"{100 * m['relative']:.2f} % of the largest entry{note}")  # fmt: skip
    return 0
