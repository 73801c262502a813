"""Identify an arm from its own runs, then track with that model: the library's side of ``gid-sim identify``.

    python examples/identify_then_track.py [--duration 10] [--out runs/ur5_identified]

The plant is a UR5 whose bodies are 1.2 x the URDF's and whose drives have 0.05 kg m^2 of rotor inertia (what its
URDF does not say).  ``identify`` runs configs/ur5.yaml's controller along two excitations on that plant, fits the
bodies (physically consistent) and each joint's armature and friction, and predicts the held-out run's torque;
the file it gives is then the controller's model (``robot.identified``), and the same run is tracked with and
without it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.studies.identify_run import IdentifyOptions, identified_text, identify

ROOT = Path(__file__).resolve().parents[1]
CONFIG = str(ROOT / "configs" / "ur5.yaml")
#: the plant: what the URDF does not say
PLANT = ["plant.engine=pinocchio", "plant.mass_scale=1.2", "plant.armature=0.05"]


def track(urdf: str, overrides: list[str], duration: float) -> float:
    """The config's run on the plant; the largest |e_q| over its last fifth [rad]."""
    cfg = load_config(CONFIG, [*PLANT, "simulation.mode=sampled", f"simulation.duration={duration}", *overrides])
    res = cfg.build(load_model(urdf, cfg)).simulate()
    if res.status != "ok":
        raise SystemExit(f"the run did not finish: {res.message}")
    return float(np.max(res.error_norm[res.t >= 0.8 * res.final_time]))


def main(duration: float = 10.0, out: str = "runs/ur5_identified") -> dict[str, float]:
    urdf = str(gp.find_robot("ur5").urdf)
    run = identify(urdf, CONFIG, PLANT, IdentifyOptions(duration=duration, inertial="consistent"))
    path = Path(out) / "identified.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(identified_text(run))
    print("armature [kg m^2], the plant's 0.05 (a first joint's also holds its link's moment about the same axis, "
          "which the torque cannot tell from it):")
    for name, f in run.ident.joints.items():
        print(f"  {name:22s} {f.armature:.4g}")
    held_out = run.ident.validation["relative_rms_error"]
    print(f"held-out torque error {100 * held_out:.2g} % of its RMS; {run.wall_s:.1f} s; wrote {path}")
    urdf_only = track(urdf, [], duration)
    identified = track(urdf, [f"robot.identified={path.resolve()}"], duration)
    print(f"tracking the same plant, max |e_q| over the last {0.2 * duration:g} s: {urdf_only:.2e} rad with the "
          f"URDF's model, {identified:.2e} with the identified one")  # fmt: skip
    return {"held_out": held_out, "urdf": urdf_only, "identified": identified}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=10.0, help="each excitation's and the tracking run's length [s]")
    ap.add_argument("--out", default="runs/ur5_identified", help="where identified.yaml goes")
    args = ap.parse_args()
    main(args.duration, args.out)
