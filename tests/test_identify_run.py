"""gid-sim identify's procedure (gid_pin/studies/identify_run.py): a noisy loop's logs carry its sensor noise, and
the acceleration ``auto`` is then the Savitzky-Golay derivative; noise-free logs are the plant's state."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import yaml
from conftest import ROOT, RP_URDF

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.sim.imperfections import LoopOptions
from gid_pin.studies.identify_run import (
    JOINT_SPACE_KEYS,
    TASK_EXCITATION_CONTROLLER,
    IdentifyOptions,
    excitation_run,
    identified_text,
    identify,
    joint_space,
    noisy,
    sensed,
)

RP_SAMPLED = str(ROOT / "configs" / "rp_sampled.yaml")


def test_a_noisy_loops_logs_carry_its_noise_and_a_clean_loops_do_not():
    opts = IdentifyOptions(duration=3.0)
    _, robot, clean, _ = excitation_run(str(RP_URDF), RP_SAMPLED, [], opts, 0)
    assert sensed(clean, robot, LoopOptions(), 0) is clean
    loop = LoopOptions(noise_q=1e-3, noise_u=(1e-2, 2e-2), seed=4)
    assert noisy(loop) and not noisy(LoopOptions())
    logged = sensed(clean, robot, loop, 0)
    dq, du = logged.q - clean.q, logged.u - clean.u
    assert np.allclose(dq.std(axis=0), 1e-3, rtol=0.05) and abs(dq.mean()) < 1e-4
    assert np.allclose(du.std(axis=0), [1e-2, 2e-2], rtol=0.05)
    assert np.array_equal(logged.F, clean.F) and np.array_equal(logged.t, clean.t)  # the torque is the loop's own
    again = sensed(clean, robot, loop, 0)
    assert np.array_equal(again.q, logged.q)  # seeded
    assert not np.array_equal(sensed(clean, robot, loop, 1).q, logged.q)  # the held-out excitation's draw differs
    # the run through the config: the same noise is in what the fit reads
    _, _, through, _ = excitation_run(str(RP_URDF), RP_SAMPLED, ["loop.noise_q=1e-3", "loop.noise_u=1e-2"], opts, 0)
    assert np.allclose((through.u - clean.u).std(axis=0), 1e-2, rtol=0.2)


def test_auto_takes_savgol_on_noisy_logs_and_the_difference_on_clean_ones():
    opts = IdentifyOptions(duration=4.0)
    clean = identify(str(RP_URDF), RP_SAMPLED, [], opts)
    assert clean.meta["acceleration"] == "difference" and clean.meta["log_noise"] is False
    assert clean.ident.validation["relative_rms_error"] < 1e-4  # the held torque's difference is exact
    # savgol on the same exact logs, paired with the held torque at the tick's middle: within 1 % (its 50 ms window
    # smooths the tick-to-tick part of the acceleration), the armature near the plant's 0 (measured -0.079 and
    # -0.015 kg m^2; the derivative at t_k, half a tick off the torque held over [t_k, t_k+1], gave -1.19 and -0.041)
    smooth = identify(str(RP_URDF), RP_SAMPLED, [], dataclasses.replace(opts, acceleration="savgol"))
    assert smooth.ident.validation["relative_rms_error"] < 0.01
    assert all(abs(f.armature) < 0.2 for f in smooth.ident.joints.values())
    noisy_run = identify(str(RP_URDF), RP_SAMPLED, ["loop.noise_q=1e-4", "loop.noise_u=1e-3", "loop.seed=1"], opts)
    assert noisy_run.meta["acceleration"] == "savgol" and noisy_run.meta["log_noise"] is True
    err = noisy_run.ident.validation["relative_rms_error"]
    assert 1e-4 < err < 0.05  # the noise is in the held-out logs too: measured, not zero
    text = identified_text(noisy_run, {"urdf": "here"})
    data = yaml.safe_load(text)
    assert list(data["source"])[:2] == ["urdf", "overrides"] and data["source"]["acceleration"] == "savgol"
    cfg = load_config(RP_SAMPLED, [])
    assert set(data["joints"]) == set(load_model(str(RP_URDF), cfg).joint_names)


def test_gid_sim_identify_says_its_logs_carry_the_noise(tmp_path, capsys):
    import json

    from gid_pin.cli import main

    argv = ["identify", "--urdf", str(RP_URDF), "--config", RP_SAMPLED, "--duration", "3", "--out", str(tmp_path / "n"),
            "--set", "loop.noise_u=1e-3"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "logs: q and u with the loop's sensor noise (loop.noise_q, loop.noise_u); u_dot by savgol" in out
    data = json.loads((tmp_path / "n" / "identify.json").read_text())
    assert data["acceleration"] == "savgol" and data["log_noise"] is True
    assert main(["identify", "--urdf", str(RP_URDF), "--config", RP_SAMPLED, "--duration", "3", "--out",
                 str(tmp_path / "c")]) == 0  # fmt: skip
    assert "logs:" not in capsys.readouterr().out
    assert json.loads((tmp_path / "c" / "identify.json").read_text())["acceleration"] == "difference"


def test_a_task_configs_arm_is_identified_under_computed_torque_and_its_file_serves_the_task_law(tmp_path):
    task = str(ROOT / "configs" / "panda_task.yaml")
    cfg = load_config(task, [])
    assert joint_space(cfg) == "gid" and "task" not in cfg.data
    kept = cfg.data["controller"]
    assert kept["type"] == TASK_EXCITATION_CONTROLLER and kept["compensation"] == ["observer", "coulomb"]
    assert set(kept) <= {"type", *JOINT_SPACE_KEYS} and kept["a1"] == 30.0
    joint = load_config(RP_SAMPLED, [])
    before = yaml.safe_dump(joint.data)
    assert joint_space(joint) is None and yaml.safe_dump(joint.data) == before  # a joint config is left as it is
    urdf, plant = str(gp.find_robot("panda").urdf), ["plant.armature=0.1"]
    run = identify(urdf, task, plant, IdentifyOptions(duration=3.0))
    assert run.meta["excitation"]["controller"] == "computed_torque"
    assert run.meta["excitation"]["task_controller"] == "gid"
    assert all(abs(f.armature - 0.1) < 1e-4 for f in run.ident.joints.values()), run.ident.joints  # measured 2e-6
    (tmp_path / "identified.yaml").write_text(identified_text(run))
    tails = []
    for extra in ([], [f"robot.identified={tmp_path / 'identified.yaml'}"]):
        cfg = load_config(task, [*plant, "simulation.duration=3", *extra])
        res = cfg.build(load_model(urdf, cfg)).simulate()
        assert res.status == "ok" and res.task
        tails.append(res.tail_max(1.0))
    assert tails[1] < 0.5 * tails[0], tails  # the task law with the arm's armature: measured 2.7e-6 against 1.2e-5 m


def test_a_robots_lost_ticks_leave_their_pairs_out_of_the_difference_and_savgol_refuses():
    """A robot's clock jumps where a command came late (gid_pin/sim/plants/franka.py counts them): the rows are then
    whole ticks apart, and what acted across the gap is not logged."""
    from gid_pin.studies.identify import IdentificationError, samples

    _, robot, run, _ = excitation_run(str(RP_URDF), RP_SAMPLED, [], IdentifyOptions(duration=3.0), 0)
    lost = [500, 1200, 1201]  # rows the robot never logged: one lost tick, then two in a row
    keep = np.setdiff1d(np.arange(len(run.t)), lost)
    gapped = dataclasses.replace(run, t=run.t[keep], q=run.q[keep], u=run.u[keep], F=run.F[keep])
    full = samples(run, robot, "difference")
    pairs = np.setdiff1d(np.arange(len(run.t) - 1), [499, 500, 1199, 1200, 1201])  # the pairs that touch a lost row
    for a, b in zip(samples(gapped, robot, "difference"), full, strict=True):
        assert np.array_equal(a, b[pairs])  # the pairs one tick apart, exactly; the two across the gaps left out
    with pytest.raises(IdentificationError, match=r"the run lost 3 ticks .* savgol needs evenly spaced rows"):
        samples(gapped, robot, "savgol")
    stall = np.setdiff1d(np.arange(len(run.t)), np.arange(1500, 1540))  # 40 ticks lost in a row (a 41 ms gap, inside
    long_gap = dataclasses.replace(run, t=run.t[stall], q=run.q[stall], u=run.u[stall], F=run.F[stall])  # the stall
    x, *_ = samples(long_gap, robot, "difference")  # rule's 50 ms: the rows on either side are the run's
    assert len(x) == len(full[0]) - 41
    uneven = dataclasses.replace(run, t=run.t + 1e-4 * (np.arange(len(run.t)) % 2))
    with pytest.raises(IdentificationError, match="not evenly spaced"):
        samples(uneven, robot, "difference")


def test_identifys_use_it_line_is_a_command_that_runs_and_a_set_path_is_the_working_directorys(tmp_path, capsys,
                                                                                                monkeypatch):
    """The issue "Safe in contact", item 6: identify's last line is a command that works as printed (the identified
    file by its absolute path), and robot.identified given with --set is relative to the working directory."""
    import shlex

    from gid_pin.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["identify", "--robot", "rp", "--config", str(RP_SAMPLED), "--out", "id", "--duration", "3"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("use it: gid-sim ")
    argv = shlex.split(line.removeprefix("use it: gid-sim ").split("   (or")[0])
    assert main([*argv, "--set", "simulation.duration=0.3", "--out", "run", "--no-plots"]) in (0, 1)
    summ = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summ["model"]["identified"] == str(tmp_path / "id" / "identified.yaml")
    capsys.readouterr()
    assert main(["--robot", "rp", "--config", str(RP_SAMPLED), "--set", "robot.identified=id/identified.yaml", "--set",
                 "simulation.duration=0.3", "--out", "run2", "--no-plots"]) in (0, 1)  # relative to here
    assert main(["--robot", "rp", "--config", str(RP_SAMPLED), "--set", "robot.identified=nope.yaml",
                 "--out", "run3"]) == 2  # fmt: skip
    assert "relative to the working directory: --set gave it" in capsys.readouterr().err


def test_an_excitation_that_does_not_finish_is_exit_1_not_bad_input(tmp_path, capsys):
    from gid_pin.cli import main

    rc = main(["identify", "--robot", "rp", "--config", RP_SAMPLED, "--out", str(tmp_path / "id"), "--duration", "3",
               "--set", "controller.watchdog_error_bound=1e-9"])  # the watchdog refuses at the first tick
    err = capsys.readouterr().err
    assert rc == 1 and "did not finish" in err and err.count("\n") == 1, err
    assert not (tmp_path / "id").exists()
