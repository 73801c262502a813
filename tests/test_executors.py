"""executors: serial, local pool and Dask give the same outcomes; Dask's faults, security and errors."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import RP_CONFIG, RP_URDF

from gid_pin.errors import GIDError
from gid_pin.studies.executors import DaskExecutor, LocalPoolExecutor, SerialExecutor, guarded, make_executor
from gid_pin.studies.inputs import InputFiles
from gid_pin.studies.robustness import make_specs as robustness_specs
from gid_pin.studies.robustness import run_cell
from gid_pin.studies.sweep import make_specs, run_spec, run_sweep

pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def dask_client():
    """One LocalCluster of 2 workers on 127.0.0.1 for the tests that only use it (start-up is seconds)."""
    client, cluster = DaskExecutor(workers=2).start()
    yield client
    client.close()
    cluster.close()


def sweep_specs(tmp_path, samples=2, horizon=1.0):
    data = yaml.safe_load(RP_CONFIG.read_text())
    cfg = tmp_path / "rp.yaml"
    cfg.write_text(yaml.safe_dump(data))
    files = InputFiles.read(RP_URDF, cfg)
    return make_specs(str(RP_URDF), str(cfg), 2, [0.5, 3.0], samples, horizon, 1e-3, 0, (), files=files)


def test_serial_local_and_dask_give_identical_sweeps(tmp_path):
    specs = sweep_specs(tmp_path)
    serial = run_sweep(specs, SerialExecutor())
    local = run_sweep(specs, LocalPoolExecutor(jobs=2))
    dask = run_sweep(specs, DaskExecutor(workers=2))  # its own LocalCluster, started and stopped by map
    assert serial.outcomes == local.outcomes == dask.outcomes
    assert [o.index for o in dask.outcomes] == list(range(len(specs)))  # in the order of the specs


def test_serial_and_dask_give_identical_robustness_cells(tmp_path, dask_client):
    cfg = tmp_path / "ur5.yaml"
    cfg.write_text((Path(__file__).resolve().parents[1] / "configs" / "ur5.yaml").read_text())
    from gid_pin.dynamics.robots import find_robot

    urdf = str(find_robot("ur5").urdf)
    specs = robustness_specs(urdf, str(cfg), "wrist_3_link", 0.2, "pinocchio", ("gid", "computed_torque"),
                             ("nominal_1kHz", "noise"), (), InputFiles.read(urdf, cfg))  # fmt: skip
    serial = SerialExecutor().map(guarded(run_cell), specs)
    dask = DaskExecutor(client=dask_client).map(guarded(run_cell), specs)
    def numbers(o):  # all but the wall-clock timing of step(), which no two runs share
        return {k: v for k, v in o.__dict__.items() if not k.startswith("step_time")}

    assert [numbers(o) for o in serial] == [numbers(o) for o in dask]
    assert all(o.bounded for o in dask)


def test_the_spec_carries_its_files_so_a_worker_needs_none_of_the_submitters(tmp_path):
    specs = sweep_specs(tmp_path, samples=1)
    before = [run_spec(s) for s in specs]
    (tmp_path / "rp.yaml").unlink()  # the submitter's config is gone: the runs read the spec's bytes
    assert [run_spec(s) for s in specs] == before


def test_a_run_that_raises_is_failed_with_its_message_and_the_sweep_goes_on(tmp_path, dask_client):
    from dataclasses import replace

    specs = sweep_specs(tmp_path, samples=1)
    broken = replace(specs[0], files=None, config=str(tmp_path / "missing.yaml"))
    result = run_sweep([broken, *specs[1:]], DaskExecutor(client=dask_client))
    first, *rest = result.outcomes
    assert first.classification == "failed" and "missing.yaml" in first.message
    assert all(o.classification != "failed" for o in rest)
    assert result.fractions["failed"][0] == 1.0


def test_a_killed_worker_is_retried_and_the_results_are_complete_and_identical(tmp_path):
    import distributed

    specs = sweep_specs(tmp_path, samples=2, horizon=2.0)
    expected = run_sweep(specs, SerialExecutor()).outcomes
    ex = DaskExecutor(workers=2)
    client, cluster = ex.start()
    try:
        futures = client.map(guarded(run_spec), specs, pure=False)
        deadline = time.monotonic() + 120
        while not any(client.processing().values()) and time.monotonic() < deadline:
            time.sleep(0.05)
        pids = client.run(os.getpid)  # worker address -> pid
        busy = next(addr for addr, tasks in client.processing().items() if tasks)
        time.sleep(0.5)  # mid-run
        os.kill(pids[busy], signal.SIGKILL)
        outcomes = client.gather(futures)
        assert sorted(client.run(os.getpid).values()) != sorted(pids.values())  # the nanny started a new worker
    finally:
        client.close()
        cluster.close()
    from gid_pin.studies.sweep import summarize

    assert summarize(outcomes).outcomes == expected
    assert isinstance(distributed.__version__, str)


def test_an_unreachable_scheduler_is_one_line_within_the_timeout():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(GIDError, match=rf"--scheduler tcp://127.0.0.1:{port}: cannot reach the Dask scheduler") as e:
        DaskExecutor(f"tcp://127.0.0.1:{port}", timeout=2).map(run_spec, [])
    assert time.monotonic() - start < 60 and "\n" not in str(e.value)


def test_asking_for_dask_without_the_extra_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed raises ImportError
    with pytest.raises(GIDError, match=r"pip install 'gid_pin\[dask\]'"):
        make_executor("dask")


def _listening_sockets_of(pids: set[int]) -> set[tuple[str, int]]:
    inodes = set()
    for pid in pids:
        try:
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    out = set()
    for name, family in (("/proc/net/tcp", socket.AF_INET), ("/proc/net/tcp6", socket.AF_INET6)):
        for line in Path(name).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:
                addr, port = f[1].rsplit(":", 1)
                raw = bytes.fromhex(addr)
                raw = raw[::-1] if family == socket.AF_INET else b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
                out.add((socket.inet_ntop(family, raw), int(port, 16)))
    return out


def _children(pid: int) -> set[int]:
    kids = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            f = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(f[1]) == pid:
            child = int(stat.parent.name)
            kids |= {child} | _children(child)
    return kids


def test_the_local_cluster_listens_on_127_0_0_1_only(dask_client):
    socks = _listening_sockets_of({os.getpid(), *_children(os.getpid())})
    addrs = {dask_client.scheduler.address, *dask_client.scheduler_info()["workers"]}
    ports = {int(a.rsplit(":", 1)[1]) for a in addrs}
    assert ports <= {p for _, p in socks}  # the scheduler's and the workers' ports were found
    assert {a for a, _ in socks} == {"127.0.0.1"}, socks


def test_ctrl_c_cancels_the_futures_and_stops_the_cluster(tmp_path):
    cfg = tmp_path / "rp.yaml"
    cfg.write_text(RP_CONFIG.read_text())
    proc = subprocess.Popen([sys.executable, "-m", "gid_pin.cli", "sweep", "--urdf", str(RP_URDF), "--config", str(cfg),
                             "--executor", "dask", "--jobs", "2", "--samples", "4", "--horizon", "30",
                             "--out", str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)  # fmt: skip
    workers: set[int] = set()
    deadline = time.monotonic() + 180
    while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
        workers = {p for p in _children(proc.pid) if b"distributed" in Path(f"/proc/{p}/cmdline").read_bytes()
                   or b"multiprocessing" in Path(f"/proc/{p}/cmdline").read_bytes()}  # fmt: skip
        time.sleep(0.2)
    assert workers, proc.communicate()
    time.sleep(3)  # the runs are under way
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "gid-sim: interrupted (Ctrl-C); nothing was half written"
    time.sleep(1)
    assert not [p for p in workers if Path(f"/proc/{p}").exists() and "Z" not in
                Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]]  # fmt: skip
    assert not (tmp_path / "out").exists()
