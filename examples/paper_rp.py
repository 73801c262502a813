"""The paper's RP arm example (section 12) from the library, with the files gid_pin ships.

    python examples/paper_rp.py [--duration 40]

Runs from any directory, also with gid_pin installed from a wheel: the URDF and the config
come from :func:`gid_pin.examples_dir` (a source checkout's ``urdf/`` and ``configs/``, or the
wheel's copy of them).  The same run as ``gid-sim --robot rp --config rp``: the paper's law as
printed (Q = 60 I of (126), guard none, the continuous mode).  Measured: the 40 s run ends at
|e_q(T)| = 3.541e-05 (the README's quick start).
"""

from __future__ import annotations

import argparse

import gid_pin as gp


def main(duration: float = 40.0) -> gp.SimulationResult:
    data = gp.examples_dir()
    cfg = gp.load_config(data / "configs" / "rp.yaml", [f"simulation.duration={duration}"])
    robot = gp.load_urdf(data / "urdf" / "rp.urdf")
    result = cfg.build(robot).simulate()
    print(f"{result.status}: |e_q(T)| = {result.e_q_norm[-1]:.4g} at t = {result.final_time:g} s "
          f"({result.steps} steps, {result.wall_time_s:.2f} s wall)")  # fmt: skip
    return result


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=40.0, help="simulated seconds")
    main(ap.parse_args().duration)
