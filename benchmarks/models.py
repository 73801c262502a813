"""The models of the speed benchmark (also used by tests/test_fastlaw.py, so both cover the same set).

RP arm (2), UR5 (6), Panda with the fingers locked (7), generated serial chains of n revolute
links, and talos_full of example-robot-data with a fixed base (its mimic joints locked).
"""

from __future__ import annotations

import tempfile
from os.path import join
from pathlib import Path

import gid_pin as gp
from gid_pin.dynamics.robots import load_with_locks

ROOT = Path(__file__).resolve().parents[1]
CHAIN_SIZES = (2, 5, 10, 20, 30, 50)


def serial_chain_urdf(n: int, path: Path) -> Path:
    """A chain of n revolute links, 0.3 m each, 1 kg, axes alternating y / z (so gravity acts on half of them)."""
    parts = ['<?xml version="1.0"?>', f'<robot name="chain{n}">', '  <link name="base"/>']
    parent = "base"
    for i in range(n):
        axis = "0 1 0" if i % 2 == 0 else "0 0 1"
        z = 0.0 if i == 0 else 0.3
        parts += [
            f'  <joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>',
            f'    <origin xyz="0 0 {z}" rpy="0 0 0"/><axis xyz="{axis}"/>',
            '    <limit lower="-3.14" upper="3.14" effort="100" velocity="5"/></joint>',
            f'  <link name="l{i}"><inertial><origin xyz="0 0 0.15"/><mass value="1"/>',
            '    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial></link>',
        ]
        parent = f"l{i}"
    parts.append("</robot>")
    path.write_text("\n".join(parts) + "\n")
    return path


def talos_fixed_base() -> gp.RobotModel:
    """talos_full with its base fixed to the world, mimic joints locked (loaded from the URDF, no free flyer)."""
    from example_robot_data import robots_loader
    from example_robot_data.robots_loader import getModelPath

    cls = robots_loader.ROBOTS["talos_full"]
    sub = join(cls.path, cls.urdf_subpath, cls.urdf_filename)
    urdf = Path(join(cls.model_path or getModelPath(sub), sub))
    return load_with_locks(urdf)[0]


def benchmark_models(chain_sizes=CHAIN_SIZES, talos: bool = True) -> dict[str, gp.RobotModel]:
    """name -> model, in the order of the benchmark table."""
    out = {
        "rp": gp.load_urdf(ROOT / "urdf" / "rp.urdf"),
        "ur5": gp.load_urdf(gp.find_robot("ur5").urdf),
        "panda": gp.load_urdf(gp.find_robot("panda").urdf, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}),
    }
    with tempfile.TemporaryDirectory(prefix="gid_chain_") as tmp:  # the models live in memory: no file is left
        for n in chain_sizes:
            out[f"chain{n}"] = gp.load_urdf(serial_chain_urdf(n, Path(tmp) / f"chain{n}.urdf"))
    if talos:
        try:
            out["talos_full (fixed base)"] = talos_fixed_base()
        except gp.GIDError as exc:
            print(f"talos_full does not load with a fixed base: {exc}")
    return out
