"""The Franka connection (gid_pin/sim/plants/franka.py) against franky-sim on loopback, through the real libfranka
client (pylibfranka): joint- and task-space runs write a complete run directory, the robot's conventions hold
(gravity excluded, the torque rate limited and counted, the arm brought to rest), a refused connection and a
simulation-only key are one-line errors, and Ctrl-C mid-run stops the arm and leaves the run written whole.

franky-sim is started by a fixture on a free loopback address and stopped after the module; in CI (CI=true) a
missing extra fails instead of skipping."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT

from gid_pin.cli import main

CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _need(module: str):
    try:
        return __import__(module)
    except ImportError:
        if CI:
            raise
        pytest.skip(f"{module} is not installed (pip install -e '.[franka]')")


def _free_loopback() -> str:
    """A 127.0.0.X whose libfranka command port (1337) is free."""
    for x in range(23, 250, 7):
        host = f"127.0.0.{x}"
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((host, 1337))
            except OSError:
                continue
        return host
    raise RuntimeError("no free loopback address for franky-sim")


def _start_sim() -> tuple[subprocess.Popen, str]:
    host = _free_loopback()
    exe = Path(sys.executable).with_name("franky-sim")
    proc = subprocess.Popen([str(exe), "-s", "mujoco", "--hostname", host], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 60
    for line in proc.stdout:
        if "Connect to the server" in line:
            return proc, host
        if time.monotonic() > deadline:
            break
    proc.kill()
    raise RuntimeError("franky-sim did not start")


def _stop_sim(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(10)


@pytest.fixture(autouse=True)
def _own_scheduling():
    """The test process's scheduling as it was: pylibfranka's connection (``Robot(host)``, kIgnore) puts the calling
    thread at SCHED_FIFO 99 where it may (root here) and leaves it so; the plant gives it back, a test that
    connects by itself does not."""
    from gid_pin.sim.plants import realtime

    before = realtime.snapshot()
    yield
    realtime.restore(before)


@pytest.fixture
def franky():
    """A fresh franky-sim (the arm at its home pose) for one test; never left running."""
    _need("pylibfranka")
    _need("franky_sim")
    proc, host = _start_sim()
    try:
        yield host
    finally:
        _stop_sim(proc)


def _config(tmp_path: Path, name: str, **changes) -> Path:
    data = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        data.setdefault(section, {})[key] = value
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _run(tmp_path, config, host, *extra, out="run"):
    return main(["--robot", "fr3", "--config", str(config), "--out", str(tmp_path / out), "--no-plots",
                 "--set", "plant.engine=franka", "--set", f"plant.host={host}", *extra])  # fmt: skip


#: the share of the robot's 1 ms periods the loop may miss before a test calls the connection broken. How many it
#: misses is the machine's load, not the code's (16 of 2000 in a CI run of 2026-12-24 whose suite took 370 s; none
#: in 2 s here with both cores busy): a speed, so measured in docs/franka.md, and only a gross failure asserted here.
LOST_AT_MOST = 0.1


def _every_period_accounted_for(report: dict, duration: float) -> None:
    """Each robot period of the run either carried a command (a tick) or is counted lost, and few are lost."""
    periods = round(duration / 1e-3)
    assert report["ticks"] + report["lost_ticks"] == pytest.approx(periods, abs=2), report
    assert report["lost_ticks"] <= LOST_AT_MOST * periods, report


def test_the_torque_rate_limit_is_libfrankas():
    from gid_pin.sim.plants.franka import MAX_TORQUE_RATE, rate_limited

    last = np.array([0.0, 5.0, -3.0])
    out = rate_limited(np.array([2.5, 5.2, -10.0]), last, MAX_TORQUE_RATE * 1e-3)
    np.testing.assert_allclose(out, [1.0, 5.2, -4.0])  # 1 N m per 1 ms tick at most


def test_a_joint_space_run_on_franky_sim_writes_the_run_and_stops_the_arm(franky, tmp_path, capsys):
    """2 s of the default joint-space controller through libfranka: a complete run directory (summary.json with the
    robot's report), the command's rate limited on few ticks, no lost tick reported as success below 1, and the arm
    at rest after the clean stop."""
    import pylibfranka

    rc = _run(tmp_path, ROOT / "configs" / "fr3.yaml", franky, "--set", "simulation.duration=2", "--set",
              "plant.recover=true")  # fmt: skip
    out = capsys.readouterr()
    assert rc in (0, 1), out.err
    run = tmp_path / "run"
    assert {"trajectory.csv", "summary.json"} <= {p.name for p in run.iterdir()}
    summ = json.loads((run / "summary.json").read_text())
    pl = summ["plant"]
    assert pl["host"] == franky and summ["final_time"] == pytest.approx(2.0, abs=2e-3)
    _every_period_accounted_for(pl, 2.0)
    assert 0 < pl["compute_time_s"]["p50"] <= pl["compute_time_s"]["p99"] <= pl["compute_time_s"]["max"]
    assert 0 <= pl["rate_limited_ticks_after_1s"] <= pl["rate_limited_ticks"] < pl["ticks"]
    assert pl["control_command_success_rate"] > 0.9 and "brought to rest" in pl["stop"]
    # the collision detector on (a robot, the observer), and the robot's own collision behaviour set from it
    assert summ["safety"]["collision"]["events"] == []
    effort = [87.0] * 4 + [12.0] * 3  # fr3.urdf's
    assert pl["settings"]["recovered"] is True
    assert pl["settings"]["collision_behavior"]["lower_torque"] == pytest.approx([0.2 * e for e in effort])
    assert "robot             " in out.out and "tick compute" in out.out
    state = pylibfranka.Robot(franky, pylibfranka.RealtimeConfig.kIgnore).read_once()
    assert np.max(np.abs(state.dq)) < 1e-2  # at rest after the stop


def test_the_command_excludes_gravity(franky, tmp_path):
    """Holding still with F = G(q) of the model: the torque sent is F - G = 0, and franky-sim (which adds its own
    gravity) keeps the arm where it is."""
    import gid_pin as gp
    from gid_pin.config.config import load_config, load_model
    from gid_pin.sim.plants import PlantSpec
    from gid_pin.sim.plants.franka import FrankaPlant

    cfg = load_config(ROOT / "configs" / "fr3.yaml")
    robot = load_model(gp.find_robot("fr3").urdf, cfg)
    plant = FrankaPlant(robot, PlantSpec(engine="franka", host=franky))
    plant.reset(robot.neutral, np.zeros(7))
    try:
        q0 = plant.q.copy()
        for _ in range(300):
            plant.advance(robot.gravity(plant.q), 1e-3)
        assert np.max(np.abs(plant._last)) < 1e-9  # what went out: F - G(q), nothing
        assert np.max(np.abs(robot.coordinates(plant.q) - robot.coordinates(q0))) < 5e-3  # held by the robot's G
        # the robot's clock: 1 ms a tick, and a period more for each the connection lost (a tick later than 1 ms:
        # one in the suite's run of 2026-12-22, 0.301 s)
        assert plant.t == pytest.approx(1e-3 * (300 + plant.lost_ticks), abs=1e-9), plant.lost_ticks
        assert plant.lost_ticks <= LOST_AT_MOST * 300, plant.lost_ticks  # held at 1 kHz, give or take a loaded machine
    finally:
        plant.close()
    assert "brought to rest" in plant.stopped


def test_a_task_space_run_on_franky_sim_writes_its_run(franky, tmp_path, capsys):
    rc = _run(tmp_path, _config(tmp_path, "fr3_task"), franky, "--set", "simulation.duration=1.5")
    out = capsys.readouterr()
    err = out.err
    assert rc in (0, 1), err
    assert "robot             " in out.out and "robot stop        " in out.out  # the robot's lines, as a joint run
    summ = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summ["frame"] == "fr3_hand" and "brought to rest" in summ["plant"]["stop"]
    _every_period_accounted_for(summ["plant"], 1.5)


def test_a_refused_connection_is_one_line_naming_the_host(tmp_path, capsys):
    _need("pylibfranka")
    host = _free_loopback()  # nothing listens there
    rc = _run(tmp_path, ROOT / "configs" / "fr3.yaml", host)
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert f"plant.host {host}" in err and "libfranka could not connect" in err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("key", ["plant.mass_scale=1.2", "plant.push={link: fr3_link7, force: [1, 0, 0], start: 0, "
                                 "duration: 1}", "simulation.plant_dt=1e-4", "loop.delay=1"])  # fmt: skip
def test_a_simulation_only_key_on_the_robot_is_one_line(tmp_path, capsys, key):
    _need("pylibfranka")
    rc = _run(tmp_path, ROOT / "configs" / "fr3.yaml", "127.0.0.1", "--set", key)
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and key.split("=")[0] in err, err
    assert "libfranka" not in err  # refused before any connection


def test_ctrl_c_mid_run_stops_the_arm_and_leaves_the_run_written(franky, tmp_path):
    """SIGINT 1.5 s into a 20 s run: exit 130, one line, the run up to there written whole (status stopped), and
    the arm brought to rest."""
    import pylibfranka

    cfg = _config(tmp_path, "fr3")
    cmd = [sys.executable, "-m", "gid_pin.cli", "--robot", "fr3", "--config", str(cfg), "--out", str(tmp_path / "run"),
           "--no-plots", "--set", "plant.engine=franka", "--set", f"plant.host={franky}", "--set",
           "simulation.duration=20"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".run.*.staging")):  # the run directory is staged right before the first tick
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    time.sleep(1.5)  # about a second of the run (the connection, then 1 ms ticks)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (out, err)
    assert len(err.strip().splitlines()) == 1 and "interrupted (Ctrl-C)" in err and "arm brought to rest" in err
    summ = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summ["status"] == "stopped" and "SIGINT" in summ["message"] and 0 < summ["final_time"] < 20
    assert "brought to rest" in summ["plant"]["stop"]
    state = pylibfranka.Robot(franky, pylibfranka.RealtimeConfig.kIgnore).read_once()
    assert np.max(np.abs(state.dq)) < 1e-2


def test_the_own_loop_example_tracks_and_brings_the_arm_to_rest(franky, capsys):
    """examples/franka_own_loop.py against franky-sim: the library's controller in a user's loop, the arm a context
    manager that stops it and releases it at the block's end."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("franka_own_loop", ROOT / "examples" / "franka_own_loop.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = mod.main(["--host", franky, "--duration", "2"])
    assert out["worst"] < 5e-3, out  # tracking over its last second, the smooth start over
    assert "brought to rest" in out["stop"], out
    _every_period_accounted_for(out, 2.0)


def test_the_arm_as_a_context_manager_is_released_whatever_ends_the_block(franky):
    import gid_pin as gp
    from gid_pin.config.config import load_config, load_model
    from gid_pin.sim.plants import realtime

    robot = load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml"))
    arm = gp.FrankaPlant(robot, gp.PlantSpec(engine="franka", host=franky))
    before = realtime.snapshot()
    with pytest.raises(RuntimeError, match="the user's loop failed"):
        with arm:
            for _ in range(50):
                arm.advance(robot.gravity(arm.q), 1e-3)
            raise RuntimeError("the user's loop failed")
    assert arm._active is None and arm._robot is None
    assert "RuntimeError" in arm.report()["stop"] and "brought to rest" in arm.report()["stop"]
    # libfranka's connection puts the thread at SCHED_FIFO where it may (as root here): the run records it, and the
    # thread has its own scheduling back once the arm is released
    assert arm.report()["scheduling"].startswith(("SCHED_FIFO", "SCHED_OTHER"))
    assert realtime.snapshot() == before
    with arm:  # and it connects again
        arm.advance(robot.gravity(arm.q), 1e-3)
    assert arm.report()["ticks"] == 1
    from gid_pin.dynamics.payload import BodyPayload, with_payload

    carried = with_payload(robot, BodyPayload("fr3_link8", 0.5, (0.0, 0.0, 0.04)))
    with gp.FrankaPlant(carried, gp.PlantSpec(engine="franka", host=franky)) as arm:  # the payload told to the robot
        arm.advance(carried.gravity(arm.q), 1e-3)
    assert arm.report()["settings"]["load"] == {"mass": 0.5, "com_flange": pytest.approx([0.0, 0.0, 0.04])}


def test_move_to_start_brings_the_arm_to_initial_q_then_runs(franky, tmp_path, capsys):
    """The arm 0.3-0.45 rad from initial.q on three joints (initial.q moved, the arm at franky-sim's home):
    refused without plant.move_to_start, and with it a Ruckig move tracked by the run's controller, then the run:
    both phases in summary.json, the run's own duration after the move, the arm on its reference at the end."""
    home = [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]
    start = [home[0] + 0.4, home[1] - 0.3, home[2] + 0.45, *home[3:]]
    config = _config(tmp_path, "fr3", initial__q=start)
    rc = _run(tmp_path, config, franky, "--set", "simulation.duration=2", out="refused")
    err = capsys.readouterr().err
    assert rc == 2 and "plant.move_to_start: true" in err and not (tmp_path / "refused").exists(), err
    rc = _run(tmp_path, config, franky, "--set", "simulation.duration=2", "--set", "plant.move_to_start=true",
              "--set", "simulation.log_interval=0.001")  # fmt: skip
    out = capsys.readouterr()
    assert rc == 0, out.err
    summ = json.loads((tmp_path / "run" / "summary.json").read_text())
    move, run = summ["phases"]
    assert move["name"] == "move to start" and move["t0"] == 0.0 and move["t1"] == run["t0"] > 0.5
    assert summ["final_time"] == pytest.approx(run["t0"] + 2.0, abs=2e-3)
    assert "phases            move to start 0-" in out.out
    rows = np.loadtxt(tmp_path / "run" / "trajectory.csv", delimiter=",", skiprows=1)
    head = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0].split(",")
    qi = [i for i, h in enumerate(head) if h.startswith("q[")]
    e = np.linalg.norm(rows[:, qi] - rows[:, [head.index(head[i].replace("q[", "q_r[", 1)) for i in qi]], axis=1)
    assert e.max() < 1e-2  # the move tracked all along (from the arm's own state: no step at the start)
    at = int(np.argmin(np.abs(rows[:, head.index("t")] - move["t1"])))
    assert np.linalg.norm(rows[at, qi] - np.array(start)) < 1e-2  # at initial.q when the run begins
    assert summ["plant"]["rate_limited_ticks"] <= 5, summ["plant"]  # no torque jump the robot would refuse
