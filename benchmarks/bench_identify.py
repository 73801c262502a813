"""The cost of ``gid-sim identify`` on a 7-joint arm (issue "What the URDF does not say": at most 60 s of wall time for
a 30 s excitation): the excitation's run and each fit, side by side in one run (ratios to the run, not timed
assertions).  The arm is franky-sim's FR3 on its own MuJoCo model (``plant.mjcf``; the Panda on the Pinocchio plant
with armature where franky-sim is not installed).

    python benchmarks/bench_identify.py [--duration 30] [--quick]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.config.reference import self_collision
from gid_pin.studies import identify as idf
from gid_pin.studies.optimal_excitation import optimise


def _plant() -> tuple[str, str, list[str]]:
    """(robot, config, overrides) of the plant: fr3.xml if franky-sim is there, else the Panda with armature."""
    try:
        import franky_sim
    except ImportError:
        return "panda", "panda", ["plant.armature=0.1"]
    xml = Path(franky_sim.__file__).parent / "assets" / "fr3.xml"
    return "fr3", "fr3", ["plant.engine=mujoco", f"plant.mjcf={xml}"]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=30.0, help="the excitation's length [s] (default 30)")
    p.add_argument("--quick", action="store_true", help="the UR5 on the Pinocchio plant, 4 s, two fits (seconds)")
    args = p.parse_args(argv)
    robot_name, config, over = ("ur5", "ur5", ["plant.armature=0.05"]) if args.quick else _plant()
    duration = 4.0 if args.quick else args.duration
    cfg = load_config(gp.shipped.config_path(config), [*over, "simulation.mode=sampled",
                                                        f"simulation.duration={duration}"])  # fmt: skip
    cfg.data["simulation"]["log_interval"] = 1.0 / cfg.options().control_rate
    cfg.data["reference"] = {"type": "excitation", "seed": 0}
    cfg.cache.clear()
    robot = load_model(gp.find_robot(robot_name).urdf, cfg)
    rows = []
    start = time.perf_counter()
    built = cfg.build(robot)  # the excitation drawn and checked for self-collision
    rows.append(("build (draws, self-collision check)", time.perf_counter() - start))
    start = time.perf_counter()
    res = built.simulate()
    run_time = time.perf_counter() - start
    assert res.status == "ok", res.message
    rows.append((f"the {duration:g} s excitation's run ({cfg.plant_spec(robot).engine})", run_time))
    for mode in ("none", "base") if args.quick else ("none", "prior", "base", "consistent"):
        start = time.perf_counter()
        idf.fit(res, robot, inertial=mode)
        rows.append((f"fit, inertial={mode}", time.perf_counter() - start))
    if not args.quick:
        drawn = built.controller.reference
        start = time.perf_counter()
        optimise(drawn, robot, collides=self_collision(robot, drawn.start)[0])
        rows.append(("optimise the excitation (--optimise)", time.perf_counter() - start))
    print(f"{robot_name} ({robot.nv} joints), {duration:g} s excitation")
    print(f"{'step':48s} {'wall [s]':>9s} {'/ run':>7s}")
    for name, t in rows:
        print(f"{name:48s} {t:9.2f} {t / run_time:7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
