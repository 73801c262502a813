"""``gid-sim robots``: the example-robot-data models usable with ``--robot NAME``, and whether each loads."""

from __future__ import annotations

import argparse
import warnings

from ..dynamics.model import load_urdf
from ..errors import GIDError
from .common import Parser


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="gid-sim robots", description="The fixed-base models of example-robot-data, and whether each loads."
    )
    p.add_argument("--names", action="store_true", help="print only the names, one a line")
    return p


def run(args: argparse.Namespace) -> int:
    from ..dynamics.robots import find_robot, robot_names

    names = robot_names()
    if args.names:
        print("\n".join(names))
        return 0
    print(f"{'name':28s} {'nv':>3s}  status")
    noted: list[str] = []
    for name in names:
        entry = find_robot(name)
        with warnings.catch_warnings(record=True) as caught:  # said after the table, not inside it
            warnings.simplefilter("always")
            try:
                robot = load_urdf(entry.urdf)
                print(f"{name:28s} {robot.nv:3d}  loads" + (f" ({len(caught)} warning(s) below)" if caught else ""))
            except GIDError as exc:
                why = str(exc).removeprefix(f"{entry.urdf}: ")
                print(f"{name:28s} {'-':>3s}  does not load as is: {why}")
        noted += [f"{name}: {str(w.message).removeprefix(f'{entry.urdf}: ')}" for w in caught]
    from ..dynamics.robots import free_flyer_names, urdf_of
    from ..shipped import config_names, urdf_names

    for line in noted:
        print(f"warning: {line}")
    left = free_flyer_names()
    print(f"left out of --robot: {len(left)} models to which example-robot-data's loader gives a free-flyer base "
          "(the law needs a fixed one); their URDFs load fixed to the world with --urdf:")  # fmt: skip
    for name in left:
        print(f"  {name:26s} --urdf {urdf_of(name)}")
    print(f"shipped with gid_pin: --robot {', '.join(urdf_names())} (the paper's RP arm); "
          f"--config {', '.join(config_names())}")  # fmt: skip
    return 0


__all__ = ["parser", "run"]
