"""The peer row of bench_step.py: Drake's InverseDynamicsController tracking the same Panda task.

Drake (PyPI ``drake``, the optional ``bench`` extra) is only needed here.  The task is the GID
benchmark's: the Panda with its fingers locked, the default sinusoidal reference of
:func:`gid_pin.default_reference`, 10 s from the same initial state.  Drake's controller is
computed torque, M(q) (qdd_r + Kd e_dot + Kp e) + C + G, with the reference from Drake's own
``Sine`` systems (no Python in the loop).  Two plants:

- continuous MultibodyPlant, RK3 at a fixed 1 ms (``rk3``);
- discrete MultibodyPlant at 1 ms (``discrete``).

Each returns the real-time factor (simulated s / wall s) and the final |e_q|.
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET

import numpy as np


def available() -> str:
    """'' when pydrake imports, else why not."""
    try:
        import pydrake  # noqa: F401
    except ImportError as exc:
        return f"pydrake not installed ({exc}); pip install -e '.[bench]'"
    return ""


def _urdf_text(urdf, locked: dict[str, float]) -> str:
    from gid_pin.sim.plants import PlantSpec, mujoco_urdf

    root = ET.fromstring(mujoco_urdf(urdf, locked, PlantSpec()))  # visuals, collisions stripped; locks fixed
    for el in root.findall("mujoco"):
        root.remove(el)
    for joint in root.findall("joint"):  # tags Drake does not read (it warns about each)
        for el in joint.findall("safety_controller") + joint.findall("calibration"):
            joint.remove(el)
    return ET.tostring(root, encoding="unicode")


def _actuate(plant) -> None:
    """An actuator on every joint that moves (the URDF's transmissions were stripped with the visuals)."""
    from pydrake.all import JointIndex

    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_velocities() == 1:
            plant.AddJointActuator(joint.name(), joint)


def run(urdf, locked: dict[str, float], reference, q0: np.ndarray, duration: float, mode: str,
        kp: float = 100.0, kd: float = 20.0) -> dict:  # fmt: skip
    """Simulate Drake's closed loop for ``duration`` s: {"rtf", "error", "wall"}."""
    from pydrake.all import (
        Adder,
        AddMultibodyPlantSceneGraph,
        ConstantVectorSource,
        DiagramBuilder,
        InverseDynamicsController,
        MultibodyPlant,
        Multiplexer,
        Parser,
        ResetIntegratorFromFlags,
        Simulator,
        Sine,
    )

    text = _urdf_text(urdf, locked)
    step = 1e-3 if mode == "discrete" else 0.0
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=step)
    Parser(plant).AddModelsFromString(text, "urdf")
    root = plant.GetBodyByName(ET.fromstring(text).find("link").get("name"))
    plant.WeldFrames(plant.world_frame(), root.body_frame())
    _actuate(plant)
    plant.Finalize()
    model = MultibodyPlant(0.0)
    Parser(model).AddModelsFromString(text, "urdf")
    model.WeldFrames(model.world_frame(), model.GetBodyByName(root.name()).body_frame())
    _actuate(model)
    model.Finalize()
    n = plant.num_positions()
    idc = builder.AddSystem(InverseDynamicsController(model, np.full(n, kp), np.zeros(n), np.full(n, kd), True))
    # q_r = offset + a sin(w t + phase): Sine gives the value and its two derivatives
    sine = builder.AddSystem(Sine(reference.amplitude, reference.omega, reference.phase))
    offset = builder.AddSystem(ConstantVectorSource(reference.offset))
    add = builder.AddSystem(Adder(2, n))
    builder.Connect(sine.get_output_port(0), add.get_input_port(0))
    builder.Connect(offset.get_output_port(), add.get_input_port(1))
    mux = builder.AddSystem(Multiplexer([n, n]))
    builder.Connect(add.get_output_port(), mux.get_input_port(0))
    builder.Connect(sine.get_output_port(1), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), idc.get_input_port_desired_state())
    builder.Connect(sine.get_output_port(2), idc.get_input_port_desired_acceleration())
    builder.Connect(plant.get_state_output_port(), idc.get_input_port_estimated_state())
    builder.Connect(idc.get_output_port_control(), plant.get_actuation_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetPositions(pctx, q0)
    plant.SetVelocities(pctx, np.zeros(n))
    if mode == "rk3":
        integ = ResetIntegratorFromFlags(sim, "runge_kutta3", 1e-3)
        integ.set_fixed_step_mode(True)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    q = plant.GetPositions(pctx)
    return {"rtf": duration / wall, "error": float(np.linalg.norm(q - reference(duration).q)), "wall": wall}
