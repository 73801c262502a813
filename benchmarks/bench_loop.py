"""The cost of a shipped sampled config's run, beside the same controller without its compensation (issue "One house",
item 7): wall time of ``Run.simulate()`` on the Pinocchio plant, side by side in one run (ratios, not timed
assertions), and which loop each took (the compiled one, or Python's).

    python benchmarks/bench_loop.py [--duration 10] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

from threadpoolctl import threadpool_limits

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.sim import compiled

#: (robot, config) of the shipped sampled configs
CONFIGS = (("rp", "rp_sampled"), ("ur5", "ur5"), ("panda", "panda"), ("panda", "panda_task"), ("ur5", "ur5_task"))


def _urdf(name: str) -> str:
    shipped = gp.shipped.shipped_urdf(name)
    return str(shipped) if shipped is not None else str(gp.find_robot(name).urdf)


def wall(robot: str, config: str, duration: float, repeat: int, *overrides: str) -> tuple[float, str]:
    """The best of ``repeat`` wall times [s] of the config's run, and the loop it took."""
    cfg = load_config(gp.shipped.config_path(config), [f"simulation.duration={duration}", "plant.engine=pinocchio",
                                                       *overrides])  # fmt: skip
    run = cfg.build(load_model(_urdf(robot), cfg))
    loop = "compiled" if compiled.sampled_supported(run.controller, run.make_plant()) else "python"
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        res = run.simulate()
        best = min(best, time.perf_counter() - start)
        assert res.status == "ok", res.message
    return best, loop


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated time per run [s]")
    p.add_argument("--repeat", type=int, default=3, help="runs per cell (the best is kept)")
    args = p.parse_args(argv)
    print(f"Wall time of a {args.duration:g} s run on the Pinocchio plant (best of {args.repeat}), BLAS 1 thread")
    print("| config | shipped (compensated) [s] | its loop | compensation none [s] | its loop | ratio |")
    print("|---|---|---|---|---|---|")
    with threadpool_limits(limits=1, user_api="blas"):
        for robot, config in CONFIGS:
            shipped, loop = wall(robot, config, args.duration, args.repeat)
            bare, bare_loop = wall(robot, config, args.duration, args.repeat, "controller.compensation=none",
                                   "controller.model_friction=false")  # fmt: skip
            print(f"| {config} | {shipped:.3f} | {loop} | {bare:.3f} | {bare_loop} | {shipped / bare:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
