"""A config built against a robot: the :class:`gid_pin.sim.run.Run` of a joint-space config, or of a task config
(:func:`gid_pin.config.task.build`)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..control.realisable import observer_gain, unrealisable
from ..dynamics.model import RobotModel
from ..sim.run import Run
from . import compensation, controller, initial, loop, plant, reference, robot, safety, simulation, task
from .base import ConfigData, is_task


def build(cfg: ConfigData, model: RobotModel, plant_model: RobotModel | None = None) -> Run:
    """Resolve sizes and joint names against ``model`` (the controller's) and build the run; ``plant_model``: the
    plant's own model (robot.plant_urdf), if not the controller's."""
    ident = robot.identified_model(cfg, model)  # robot.identified: the controller's model, not the plant's
    if ident is not model:
        plant_model, model = (plant_model if plant_model is not None else model), ident
    if plant.on_robot(cfg, model):  # the gains first: nothing of the robot is read for gains it cannot realise
        refuse_unrealisable(cfg, _build(cfg, model, plant_model, read=False))
    return _build(cfg, model, plant_model)


def refuse_unrealisable(cfg: ConfigData, run: Run) -> None:
    """A robot run's gains past what its loop realises (:func:`gid_pin.control.realisable.unrealisable`) refused,
    one line naming the first key, before the arm is read or moved."""
    beyond = unrealisable(run.controller, run.options.control_rate, run.loop.delay)
    if beyond:
        b = beyond[0]
        key = b.key if b.key != "controller.kp" or "kp" in cfg.section("controller") else "controller.a2"
        more = "".join(f"; {x}" for x in beyond[1:])
        raise cfg.error(key, f"{b.expected} (refused before the arm moves)", b.got, more.lstrip("; "))


def _build(cfg: ConfigData, model: RobotModel, plant_model: RobotModel | None, read: bool = True) -> Run:
    """The run of ``cfg``; ``read``: a robot's state read from it (else the config's initial state, as on a
    simulated plant)."""
    if is_task(cfg):
        return task.build(cfg, model, plant_model, read)
    params = controller.parameters(cfg, model.nv)
    now = plant.robot_start(cfg, model) if read else None  # a robot's pose and velocity, read: the run starts there
    init = cfg.section("initial")
    given = np.array(cfg.vector(init["q"], "initial.q", model.nv, model, unit="[rad or m]")) if "q" in init else None
    move = now is not None and given is not None and np.max(np.abs(given - now[0])) > plant.START_TOLERANCE
    start = now[0] if now is not None and not move else given
    ref = reference.reference(cfg, model, start)
    opt = simulation.options(cfg)
    if move:  # plant.move_to_start: the arm brought to the run's start state first, timed by Ruckig
        from ..reference.waypoints import MoveThenRun

        limits = reference.motion_limits(cfg, model, "plant.move_to_start", plant.move_to_start(cfg),
                                         [now[0], ref(0.0).q])  # fmt: skip
        ref = MoveThenRun(now[0], ref, *limits, u_here=now[1])
        opt = dataclasses.replace(opt, duration=opt.duration + ref.move_time)
    q0, u0 = (model.configuration(now[0]), now[1]) if now is not None else initial.joint_start(cfg, model,
                                                                                               ref(0.0).q)
    law = controller.joint_controller(cfg, model, ref, params, q0)
    law = compensation.wrap(law, compensation.spec(cfg, opt), params.a1, params.a2)
    spec, continuous_plant = plant.plant_parts(cfg, model, plant_model)
    guard = safety.collision(cfg, model, spec, observer_gain(law) is not None, opt.mode == "sampled")
    return Run(law, q0, u0, opt, continuous_plant, spec, loop.loop_options(cfg, model),
               locked_joints=robot.locked_joints(cfg), plant_base=plant_model, safety=guard)  # fmt: skip


__all__ = ["build"]
