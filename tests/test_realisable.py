"""Gains a sampled loop can realise (gid_pin/control/realisable.py): the design's bounds at the loop's rate, and a
robot run refused before its arm is read or moved where a gain is past them."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.control.guards import servo_bandwidth
from gid_pin.control.realisable import (
    OBSERVER_INDEX_MAX,
    SAMPLED_INDEX_MAX,
    bandwidth_for_rate,
    servo_gains,
    unrealisable,
)
from gid_pin.errors import ConfigError, GIDError
from gid_pin.sim.loop import simulate_sampled

CONFIGS = ROOT / "configs"


@pytest.fixture(scope="module")
def fr3():
    return load_model(gp.find_robot("fr3").urdf, load_config(CONFIGS / "fr3.yaml"))


def _controller(fr3, config, *sets):
    return load_config(CONFIGS / config, ["simulation.duration=1", *sets]).build(fr3).controller


@pytest.mark.parametrize("config", ["fr3.yaml", "fr3_task.yaml"])
def test_the_shipped_robot_configs_are_realisable(fr3, config):
    assert unrealisable(_controller(fr3, config), 1000.0) == []


def test_each_controllers_bandwidth_is_its_gains(fr3):
    # the GID's and pink's from (10)'s a1, a2; computed torque's and the peers' from their kp, kd
    w, key = servo_gains(_controller(fr3, "fr3.yaml"))
    assert (w, key) == (pytest.approx(10.0), "controller.a2")
    w, key = servo_gains(_controller(fr3, "fr3.yaml", "controller.type=computed_torque", "controller.kp=900",
                                     "controller.kd=60"))  # fmt: skip
    assert (w, key) == (pytest.approx(30.0), "controller.kp")
    w, key = servo_gains(_controller(fr3, "fr3_task.yaml", "controller.type=operational_space", "controller.kp=400",
                                     "controller.kd=100"))  # fmt: skip
    assert (w, key) == (pytest.approx(servo_bandwidth(100.0, 400.0)), "controller.kp")
    assert servo_gains(_controller(fr3, "fr3_task.yaml", "controller.type=cartesian_impedance")) is None


def test_each_bound_is_where_the_design_puts_it(fr3):
    bound = bandwidth_for_rate(1000.0, 0)
    below, above = 0.99 * bound, 1.01 * bound  # a critically damped (10): a1 = 2 w, a2 = w^2
    assert unrealisable(_controller(fr3, "fr3.yaml", f"controller.a1={2 * below}", f"controller.a2={below**2}"),
                        1000.0) == []  # fmt: skip
    (b,) = unrealisable(_controller(fr3, "fr3.yaml", f"controller.a1={2 * above}", f"controller.a2={above**2}"),
                        1000.0)  # fmt: skip
    assert b.key == "controller.a2" and f"{above:.4g} 1/s" == b.got
    assert unrealisable(_controller(fr3, "fr3.yaml", f"controller.a1={2 * below}", f"controller.a2={below**2}"),
                        1000.0, delay=1)  # one tick of delay: the bound is a third  # fmt: skip
    c = 2 * SAMPLED_INDEX_MAX * 1000.0  # lambda_max(Q) at the rate's bound
    assert unrealisable(_controller(fr3, "fr3.yaml", f"controller.Q={0.99 * c}"), 1000.0) == []
    assert [b.key for b in unrealisable(_controller(fr3, "fr3.yaml", f"controller.Q={1.01 * c}"), 1000.0)] == [
        "controller.Q"]
    k_o = OBSERVER_INDEX_MAX * 1000.0
    assert unrealisable(_controller(fr3, "fr3.yaml", f"controller.observer_gain={k_o}",
                                    f"controller.observer_filter={k_o}"), 1000.0) == []  # fmt: skip
    assert [b.key for b in unrealisable(_controller(fr3, "fr3.yaml", f"controller.observer_gain={1.01 * k_o}"),
                                        1000.0)] == ["controller.observer_gain"]  # fmt: skip
    # at 500 Hz the same default gains are still realisable, the bounds halve
    assert bandwidth_for_rate(500.0) == pytest.approx(bound / 2)


def test_the_library_loop_refuses_before_the_robot_is_touched(fr3):
    from test_robot_guard import SkippingRobot

    run = load_config(CONFIGS / "fr3.yaml", ["simulation.duration=1", "controller.a1=3000",
                                             "controller.a2=2000000"]).build(fr3)  # a simulated plant: it builds
    robot = SkippingRobot(fr3, {})
    touched = []
    robot.reset = lambda q, u: touched.append("reset")
    with pytest.raises(GIDError, match=r"refused before the arm moves: controller.a2: expected a servo bandwidth "
                                       r"<= 531.6 1/s.*got 1000 1/s"):  # fmt: skip
        simulate_sampled(run.controller, robot, run.q0, run.u0, run.options)
    assert touched == [] and robot.closed == ""
    sim = simulate_sampled(run.controller, gp.PinocchioPlant(fr3), run.q0, run.u0, run.options)
    assert sim.steps > 0  # on a simulated plant the run is the user's to make (it rings, and says so)


@pytest.mark.parametrize("sets, key", [
    (["controller.a1=3000", "controller.a2=2000000"], "--set controller.a2=2000000"),
    (["controller.type=computed_torque", "controller.kp=1e6", "controller.kd=2000"], "--set controller.kp=1e6"),
    (["controller.observer_gain=1500"], "--set controller.observer_gain=1500"),
])  # fmt: skip
def test_gid_sim_refuses_unrealisable_gains_on_a_robot_without_connecting(tmp_path, sets, key):
    pytest.importorskip("pylibfranka")
    from test_franka_probe import Server

    host = Server(lambda conn: conn.close())  # a loopback host on libfranka's port that counts what it is offered
    try:
        cmd = [sys.executable, "-m", "gid_pin.cli", "--robot", "fr3", "--config", "fr3", "--out", str(tmp_path / "r"),
               "--set", "plant.engine=franka", "--set", f"plant.host={host.host}", *sum((["--set", s] for s in sets),
                                                                                      [])]  # fmt: skip
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    finally:
        host.close()
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert lines[0].startswith(f"gid-sim: error: {key}: expected ") and "(refused before the arm moves)" in lines[0]
    assert host.conns == []  # the arm was not even read
    assert not (tmp_path / "r").exists()


def test_a_task_config_is_judged_by_its_own_law(fr3):
    with pytest.raises(ConfigError, match=r"--set controller.a2=2000000: expected a servo bandwidth"):
        from gid_pin.config.build import refuse_unrealisable

        cfg = load_config(CONFIGS / "fr3_task.yaml", ["controller.a1=3000", "controller.a2=2000000"])
        refuse_unrealisable(cfg, cfg.build(fr3))
    assert np.isfinite(bandwidth_for_rate(1000.0))
