"""The hostile-user matrix (issue "Hostile input"): bad URDFs, configs, options, signals, full disks, API misuse.

Each CLI case runs ``gid-sim`` in a directory that already holds a previous run, and asserts:
the exit code, exactly one line on stderr starting with ``gid-sim: error:``, no traceback,
nothing new written anywhere under the test's directory, and the previous run byte for byte
untouched.  The signal and file-size cases run gid-sim as a real process.
"""

from __future__ import annotations

import errno
import json
import os
import re
import resource
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, RP_CONFIG, RP_URDF

from gid_pin import limits
from gid_pin.cli import main
from gid_pin.errors import ExpressionError, GIDError, ParameterError

RP_TEXT = RP_URDF.read_text()
SECRET = "root:$6$s3cr3tHashThatMustNotLeak:19000:0:99999:7:::"


# ------------------------------------------------------------------ the harness
def snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else b"<dir>") for p in sorted(root.rglob("*"))}


@pytest.fixture()
def arena(tmp_path, monkeypatch):
    """tmp_path as the working directory, with inputs and a previous run in prev/ (and runs/rp/)."""
    monkeypatch.chdir(tmp_path)
    urdf = tmp_path / "rp.urdf"
    urdf.write_text(RP_TEXT)
    data = yaml.safe_load(RP_CONFIG.read_text())
    data["simulation"]["duration"] = 0.05
    cfg = tmp_path / "rp.yaml"
    cfg.write_text(yaml.safe_dump(data))
    for d in (tmp_path / "prev", tmp_path / "runs" / "rp"):
        d.mkdir(parents=True)
        (d / "summary.json").write_text(json.dumps({"urdf": str(urdf.resolve()), "config": str(cfg.resolve())}))
        (d / "trajectory.csv").write_text("t\n0.0\n")
    return tmp_path


def write(arena: Path, name: str, text: str | bytes) -> Path:
    p = arena / "inputs" / name
    p.parent.mkdir(parents=True, exist_ok=True)
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    return p


def attack(arena: Path, capsys, argv: list[str], code: int = 2, match: str | None = None) -> str:
    before = snapshot(arena)
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's usage errors exit from parse_args
        rc = exc.code
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert rc == code, (rc, err)
    assert len(lines) == 1, err
    assert re.match(r"gid-sim( [a-z]+)?: error: ", lines[0]), err  # argparse names the subcommand
    assert "Traceback" not in err + out
    assert SECRET not in err + out and "s3cr3t" not in err + out
    if match is not None:
        assert re.search(match, lines[0]), lines[0]
    assert snapshot(arena) == before, "something was written"
    return lines[0]


def rp_args(arena: Path, urdf: Path | None = None, cfg: Path | None = None, *extra) -> list:
    return ["--urdf", urdf or arena / "rp.urdf", "--config", cfg or arena / "rp.yaml", "--out", arena / "prev", *extra]


def config_with(arena: Path, **sections) -> Path:
    data = yaml.safe_load((arena / "rp.yaml").read_text())
    for dotted, value in sections.items():
        sec, key = dotted.split("__")
        data.setdefault(sec, {})[key] = value
    return write(arena, "case.yaml", yaml.safe_dump(data))


def config_text(arena: Path, text: str) -> Path:
    return write(arena, "case.yaml", text)


# ------------------------------------------------------------------ URDF
ARM1_INERTIA = '<inertia ixx="1" ixy="0" ixz="0" iyy="30" iyz="0" izz="30"/>'
THETA_LIMIT = '<limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="10"/>'
URDF_CASES = {
    "iyy_nan": ({ARM1_INERTIA: ARM1_INERTIA.replace('iyy="30"', 'iyy="nan"')}, r"link 'arm1'.*iyy= a finite"),
    "izz_text": ({ARM1_INERTIA: ARM1_INERTIA.replace('izz="30"', 'izz="abc"')}, r"link 'arm1'.*izz= a finite"),
    "mass_nan": ({'<mass value="10.5"/>': '<mass value="nan"/>'}, r"link 'arm1': <mass>"),
    "mass_text": ({'<mass value="10.5"/>': '<mass value="heavy"/>'}, r"link 'arm1': <mass>"),
    "mass_negative": ({'<mass value="10.5"/>': '<mass value="-1"/>'}, r"link 'arm1': expected a mass >= 0"),
    "negative_moment": ({ARM1_INERTIA: ARM1_INERTIA.replace('ixx="1"', 'ixx="-0.5"')}, r"not positive semi-definite"),
    "triangle": ({ARM1_INERTIA: ARM1_INERTIA.replace('ixx="1"', 'ixx="70"')}, r"triangle inequality"),
    "lower_above_upper": ({THETA_LIMIT: THETA_LIMIT.replace('lower="-6.283185307179586"', 'lower="7"')},
                          r"joint 'theta': expected <limit lower> <= upper"),
    "effort_negative": ({THETA_LIMIT: THETA_LIMIT.replace('effort="1000"', 'effort="-5"')}, r"<limit effort> >= 0"),
    "velocity_inf": ({THETA_LIMIT: THETA_LIMIT.replace('velocity="10"', 'velocity="inf"')}, r"velocity= a finite"),
    "axis_zero": ({'<axis xyz="0 -1 0"/>': '<axis xyz="0 0 0"/>'}, r"joint 'theta': expected a non-zero <axis"),
    "axis_nan": ({'<axis xyz="0 -1 0"/>': '<axis xyz="0 nan 0"/>'}, r"joint 'theta': <axis>"),
    "origin_short": ({'<origin xyz="1 0 0" rpy="0 0 0"/>': '<origin xyz="1 0" rpy="0 0 0"/>'}, r"3 finite numbers"),
    "duplicate_link": ({'<link name="arm2">': '<link name="arm1">'}, r"two links are named 'arm1'"),
    "duplicate_joint": ({'<joint name="d" type="prismatic">': '<joint name="theta" type="prismatic">'},
                        r"two joints are named 'theta'"),
    "missing_child": ({'<child link="arm2"/>': '<child link="arm9"/>'}, r"joint 'd': its child 'arm9' is not a link"),
    "loop": ({'<child link="arm2"/>': '<child link="arm1"/>'}, r"child of two joints"),
    "two_roots": ({'<link name="world"/>': '<link name="world"/><link name="stray"/>'}, r"expected one root link"),
    "bad_type": ({'type="prismatic"': 'type="telescopic"'}, r"joint 'd': expected a type of"),
    "floating": ({'type="revolute"': 'type="floating"'}, r"floating base"),
    "mimic": ({'<axis xyz="1 0 0"/>': '<axis xyz="1 0 0"/><mimic joint="theta"/>'}, r"mimics 'theta'"),
    "not_xml": ({"<robot": "<<robot"}, r"not well-formed XML"),
    "not_robot": ({'<robot name="rp_arm">': '<robout name="rp_arm">', "</robot>": "</robout>"}, r"<robot> root"),
    "massless": ({'<mass value="7"/>': '<mass value="0"/>', 'ixx="0.5" ixy="0" ixz="0" iyy="15" iyz="0" izz="15"':
                  'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'}, r"joint 'd' moves no mass"),
}


@pytest.mark.parametrize("case", URDF_CASES)
def test_a_broken_urdf_is_refused_naming_the_link_or_joint(arena, capsys, case):
    edits, match = URDF_CASES[case]
    text = RP_TEXT
    for a, b in edits.items():
        assert a in text, a
        text = text.replace(a, b)
    attack(arena, capsys, rp_args(arena, write(arena, "bad.urdf", text)), 2, match)


def test_a_missing_urdf(arena, capsys):
    attack(arena, capsys, rp_args(arena, arena / "nope.urdf"), 2, r"nope.urdf: no such file")


def test_a_urdf_that_is_a_directory(arena, capsys):
    (arena / "dir.urdf").mkdir()
    attack(arena, capsys, rp_args(arena, arena / "dir.urdf"), 2, r"no such file")


def test_an_oversized_urdf(arena, capsys):
    big = write(arena, "big.urdf", "")
    os.truncate(big, limits.MAX_URDF_BYTES + 1)  # sparse: the size is refused before a byte is parsed
    attack(arena, capsys, rp_args(arena, big), 2, r"at most \d+ are accepted \(limits.MAX_URDF_BYTES\)")


def test_a_urdf_of_too_many_links(arena, capsys):
    links = "".join(f'<link name="l{i}"/><joint name="j{i}" type="fixed"><parent link="l{i - 1}"/>'
                    f'<child link="l{i}"/></joint>' for i in range(1, limits.MAX_URDF_LINKS + 1))  # fmt: skip
    text = f'<robot name="r"><link name="l0"/>{links}</robot>'
    attack(arena, capsys, rp_args(arena, write(arena, "long.urdf", text)), 2, r"limits.MAX_URDF_LINKS")


def test_an_entity_bomb_is_not_expanded(arena):
    """Neither lxml (resolve_entities=False) nor urdfdom expands the entities: the arm loads, at once."""
    from gid_pin import load_urdf

    bomb = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
            '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>')
    text = bomb + RP_TEXT.split("?>", 1)[1].replace('<link name="world"/>', '<link name="world">&d;&d;&d;</link>')
    start = time.perf_counter()
    robot = load_urdf(write(arena, "bomb.urdf", text))
    assert robot.joint_names == ["theta", "d"]
    assert time.perf_counter() - start < 30  # a generous bound: 10^6 expansions per use would take far longer


MESH_VISUAL = '<visual><geometry><mesh filename="{}"/></geometry></visual></link>\n\n  <joint name="d"'


@pytest.mark.parametrize("filename, match", [
    ("package://" + "../" * 40 + "etc/passwd", r"resolves outside the URDF's directory"),
    ("/etc/passwd", r"resolves outside"),
    ("meshes/missing.stl", r"mesh 'meshes/missing.stl' cannot be found"),
])  # fmt: skip
def test_a_mesh_outside_or_missing_is_refused_before_the_run(arena, capsys, filename, match):
    text = RP_TEXT.replace('</link>\n\n  <joint name="d"', MESH_VISUAL.format(filename), 1)
    urdf = write(arena, "mesh.urdf", text)
    attack(arena, capsys, rp_args(arena, urdf, None, "--html", arena / "prev" / "play.html"), 2, match)


def test_a_mesh_outside_loads_with_the_explicit_flag(arena, capsys):
    outside = arena / "elsewhere" / "part.stl"
    outside.parent.mkdir()
    outside.write_text("solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\n"
                       "endloop\nendfacet\nendsolid s\n")  # fmt: skip
    text = RP_TEXT.replace('</link>\n\n  <joint name="d"', MESH_VISUAL.format(outside), 1)
    urdf = write(arena, "a/b/c/d/mesh.urdf", text)  # deeper than the 4 ancestors package:// resolves in
    html = arena / "out" / "play.html"
    argv = ["--urdf", urdf, "--config", arena / "rp.yaml", "--out", arena / "out", "--html", html, "--quiet",
            "--no-plots"]  # fmt: skip
    assert main([str(a) for a in argv]) == 2  # refused without the flag
    capsys.readouterr()
    assert main([str(a) for a in [*argv, "--allow-mesh-outside"]]) == 0
    assert html.is_file()


#: a mesh that must never reach an output: a marker in its text, and vertices whose bytes are looked for too
LEAK_MARK = "gid_pin_secret_mesh_7f3a"
LEAK_VERTEX = (0.123456, 0.654321, 0.777777)
SECRET_OBJ = f"# {LEAK_MARK}\nv {' '.join(map(str, LEAK_VERTEX))}\nv 0.2 0.1 0.0\nv 0.0 0.3 0.1\nf 1 2 3\n"


def _flatten(obj) -> bytes:
    """Every string and byte string inside a decoded msgpack value (meshcat's commands), concatenated."""
    import umsgpack

    if isinstance(obj, dict):
        return b"".join(_flatten(k) + _flatten(v) for k, v in obj.items())
    if isinstance(obj, (list, tuple)):
        return b"".join(_flatten(v) for v in obj)
    if isinstance(obj, str):
        return obj.encode()
    if isinstance(obj, (bytes, bytearray)):
        return bytes(obj)
    if isinstance(obj, umsgpack.Ext):
        return bytes(obj.data)
    return b""


def carried(data: bytes) -> bytes:
    """What a file carries: its bytes, each base64 string in it decoded, and the msgpack content of each."""
    import base64

    import umsgpack

    out = [data]
    for blob in re.findall(rb'"([A-Za-z0-9+/=]{16,})"', data):
        try:
            raw = base64.b64decode(blob, validate=True)
        except ValueError:  # a string of the page's script, not a command
            continue
        out.append(raw)
        try:
            out.append(_flatten(umsgpack.unpackb(raw)))
        except Exception:  # noqa: BLE001 - not a msgpack value: its bytes are searched as they are
            pass
    return b"".join(out)


def leaks(data: bytes) -> bool:
    import struct

    text = carried(data)
    return any(m in text for m in (LEAK_MARK.encode(), struct.pack("<3f", *LEAK_VERTEX),
                                   struct.pack("<3d", *LEAK_VERTEX), b"0.654321"))  # fmt: skip


@pytest.mark.parametrize("depth", [1, 2])
@pytest.mark.parametrize("kind", ["absolute", "relative", "package"])
def test_a_shallow_urdf_cannot_read_a_mesh_from_beside_its_root(capsys, monkeypatch, depth, kind):
    """A URDF one or two levels below a temporary root, at most three below /: the directories above it are no
    package, so a mesh beside the root (by absolute path, by ../, by package://x/../) reaches no output."""
    import shutil
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="gidleak", dir="/tmp"))
    beside = Path(tempfile.mkdtemp(prefix="gidsecret", dir="/tmp"))
    try:
        secret = beside / "secret.obj"
        secret.write_text(SECRET_OBJ)
        here = root if depth == 1 else root / "a"
        here.mkdir(exist_ok=True)
        rel = os.path.relpath(secret, here)
        assert rel.startswith("..")
        filename = {"absolute": str(secret), "relative": rel, "package": f"package://x/{rel}"}[kind]
        urdf = here / "arm.urdf"
        urdf.write_text(RP_TEXT.replace('</link>\n\n  <joint name="d"', MESH_VISUAL.format(filename), 1))
        data = yaml.safe_load(RP_CONFIG.read_text())
        data["simulation"]["duration"] = 0.05
        cfg = root / "rp.yaml"
        cfg.write_text(yaml.safe_dump(data))
        monkeypatch.chdir(root)
        rc = main(["--urdf", str(urdf), "--config", str(cfg), "--out", str(root / "out"), "--html",
                   str(root / "play.html"), "--quiet", "--no-plots"])  # fmt: skip
        out, err = capsys.readouterr()
        assert rc == 2 and re.search("resolves outside|cannot be found", err), (rc, err)
        assert not leaks((out + err).encode())
        for f in root.rglob("*"):
            if f.is_file() and f != urdf:
                assert not leaks(f.read_bytes()), f
    finally:
        shutil.rmtree(root, ignore_errors=True)
        shutil.rmtree(beside, ignore_errors=True)


def test_the_leak_check_sees_a_mesh_in_an_html_playback(arena, capsys):
    """The check above can fail: the same secret mesh, allowed explicitly, is found in the HTML it writes."""
    secret = arena / "elsewhere" / "secret.obj"
    secret.parent.mkdir()
    secret.write_text(SECRET_OBJ)
    urdf = write(arena, "a/b/c/d/mesh.urdf", RP_TEXT.replace('</link>\n\n  <joint name="d"',
                                                              MESH_VISUAL.format(secret), 1))  # fmt: skip
    html = arena / "play.html"
    assert main(["--urdf", str(urdf), "--config", str(arena / "rp.yaml"), "--out", str(arena / "out"), "--html",
                 str(html), "--quiet", "--no-plots", "--allow-mesh-outside"]) == 0  # fmt: skip
    assert leaks(html.read_bytes())


# ------------------------------------------------------------------ config
CONFIG_CASES = {
    "duplicate_key": ("controller:\n  Q: 60\n  Q: 0.001\n", r"Q: expected each key once \(line 3 repeats"),
    "alias_bomb": ("a: &a [1,1,1,1,1,1,1,1,1,1]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a,*a]\n"
                   "c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c,*c]\n"
                   "e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d,*d]\ncontroller: {Q: 60}\ninitial: {q: *e}\n",
                   r"limits.MAX_YAML_NODES"),
    "a_secret_file": (SECRET + "\n" + SECRET.replace("root", "daemon") + "\n",
                      r"case.yaml: (a key that is not a name|expected)"),
    "a_secret_key": (SECRET.replace(":", "-", 1) + ": 1\ncontroller: {Q: 60}\n", r"a key that is not a name"),
    "a_list": ("- 1\n- 2\n", r"expected a YAML mapping with sections"),
    "yaml_syntax": ("controller: [1, 2\n", r"valid YAML \(a parse error at line"),
    "unknown_section": ("controller: {Q: 60}\nrobots: {}\n", r"robots: expected a known section"),
    "unknown_key": ("controller: {Q: 60, Qx: 1}\n", r"controller.Qx: expected a known key"),
    "no_controller": ("simulation: {duration: 1}\n", r"controller: expected this section"),
    "deep_yaml": ("controller: {Q: 60}\ndesign: " + "[" * 5000 + "]" * 5000 + "\n", r"case.yaml: expected YAML nested"),
}


@pytest.mark.parametrize("case", CONFIG_CASES)
def test_a_hostile_config_text(arena, capsys, case):
    text, match = CONFIG_CASES[case]
    attack(arena, capsys, rp_args(arena, None, config_text(arena, text)), 2, match)


#: the sampled mode (the compensation and the plant's new cases act there)
SAMPLED = {"simulation__mode": "sampled"}
PUSH = {"link": "arm2", "force": [20, 0, 0], "start": 0.01, "duration": 0.01}

VALUE_CASES = {
    "a1_div0": ({"controller__a1": "1/0"}, r"controller.a1: .*division by zero"),
    "a1_overflow": ({"controller__a1": "10^400"}, r"controller.a1: .*overflow"),
    "a1_sqrt_neg": ({"controller__a1": "sqrt(-1)"}, r"controller.a1: .*outside the reals"),
    "a1_cube_root_neg": ({"controller__a1": "(-8)^(1/3)"}, r"controller.a1: .*outside the reals"),
    "q_log0": ({"initial__q": ["log(0)", 0]}, r"initial.q\[0\]: .*outside the reals"),
    "deep_expression": ({"initial__q": ["-" * 5000 + "1", 0]}, r"initial.q\[0\]: .*characters"),
    "nested_expression": ({"initial__q": ["(" * 100 + "1" + ")" * 100, 0]}, r"nested deeper than"),
    "power_tower": ({"reference__type": "expression", "reference__expressions": ["(t+1)^" * 300 + "t", "1"],
                     "reference__l": None}, r"reference.expressions\[0\]"),
    "long_expression": ({"reference__type": "expression", "reference__expressions": ["t+" * 1200 + "t", "1"],
                         "reference__l": None}, r"characters"),
    "type_list": ({"reference__type": ["a"]}, r"reference.type: expected one of"),
    "guard_list": ({"controller__guard": ["a"]}, r"controller.guard: expected one of"),
    "integrator_map": ({"simulation__integrator": {"a": 1}}, r"simulation.integrator: expected one of"),
    "mode_number": ({"simulation__mode": 3}, r"simulation.mode: expected one of"),
    "a1_negative": ({"controller__a1": -1}, r"controller.a1: expected a finite number > 0"),
    "a2_nan": ({"controller__a2": ".nan"}, r"controller.a2"),
    "Q_negative": ({"controller__Q": -1}, r"controller.Q: expected a number > 0"),
    "Q_not_pd": ({"controller__Q": [[1, 2], [2, 1]]}, r"controller.Q: expected a positive definite"),
    "Q_asymmetric": ({"controller__Q": [[1, 2], [0, 1]]}, r"controller.Q: expected a symmetric"),
    "Q_wrong_size": ({"controller__Q": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, r"controller.Q: expected a 2x2"),
    "p_half": ({"controller__p": 0.5}, r"controller.p: expected a finite number >= 1"),
    "beta_negative": ({"controller__beta": -1}, r"controller.beta: expected a finite number >= 0"),
    "delta_zero": ({"controller__delta": 0}, r"controller.delta"),
    "duration_huge": ({"simulation__duration": 1e12}, r"simulation.duration: .*<= 1e\+06"),
    "duration_inf": ({"simulation__duration": float("inf")}, r"simulation.duration"),
    "duration_negative": ({"simulation__duration": -1}, r"simulation.duration"),
    "dt_tiny": ({"simulation__dt": 1e-300}, r"simulation.dt: expected a finite number >= 1e-07"),
    "dt_zero": ({"simulation__dt": 0}, r"simulation.dt"),
    "steps_limit": ({"simulation__duration": 1e6, "simulation__dt": 1e-3, "simulation__log_interval": 1.0},
                    r"limits.MAX_STEPS"),
    "rows_limit": ({"simulation__duration": 1e5, "simulation__dt": 1e-4, "simulation__log_interval": 1e-4},
                   r"limits.MAX_LOG_ROWS"),
    "rate_limit": ({"simulation__mode": "sampled", "simulation__duration": 1e6, "simulation__control_rate": 1e6,
                    "simulation__log_interval": 1.0}, r"limits.MAX_STEPS"),
    "locked_unknown": ({"robot__locked_joints": {"elbow": 0}}, r"robot.locked_joints: expected joints of"),
    "gravity_text": ({"robot__gravity": [0, 0, "x"]}, r"robot.gravity\[2\]"),
    "nonphysical_bad": ({"robot__nonphysical_inertia": "maybe"}, r"robot.nonphysical_inertia: expected one of"),
    "engine_list": ({"plant__engine": ["mujoco"]}, r"plant.engine: expected one of"),
    # compensation ("Model error")
    "compensation_unknown": ({**SAMPLED, "controller__compensation": "magic"}, r"controller.compensation: expected "
                             r"one of none, observer, coulomb, integral"),
    "compensation_twice": ({**SAMPLED, "controller__compensation": ["observer", "observer"]}, r"each mechanism once"),
    "compensation_none_and": ({**SAMPLED, "controller__compensation": ["none", "observer"]}, r"none alone"),
    "compensation_number": ({**SAMPLED, "controller__compensation": 3}, r"controller.compensation: expected"),
    "compensation_empty": ({**SAMPLED, "controller__compensation": []}, r"controller.compensation: expected"),
    "observer_gain_zero": ({**SAMPLED, "controller__observer_gain": 0}, r"controller.observer_gain: expected a "
                           r"number > 0 \[1/s\]"),
    "observer_gain_text": ({**SAMPLED, "controller__observer_gain": "fast"}, r"controller.observer_gain"),
    "observer_gain_nan": ({**SAMPLED, "controller__observer_gain": ".nan"}, r"controller.observer_gain"),
    "observer_filter_negative": ({**SAMPLED, "controller__observer_filter": -5}, r"controller.observer_filter"),
    "integral_gain_inf": ({**SAMPLED, "controller__integral_gain": ".inf"}, r"controller.integral_gain"),
    "model_friction_text": ({**SAMPLED, "controller__model_friction": "yes"}, r"controller.model_friction: expected "
                            r"true or false"),
    "coulomb_velocity_zero": ({**SAMPLED, "controller__coulomb_velocity": 0}, r"controller.coulomb_velocity"),
    # the plant's new cases
    "com_shift_negative": ({**SAMPLED, "plant__com_shift": -0.01}, r"plant.com_shift: expected a number >= 0"),
    "com_shift_text": ({**SAMPLED, "plant__com_shift": "far"}, r"plant.com_shift"),
    "push_not_mapping": ({**SAMPLED, "plant__push": "hard"}, r"plant.push: expected a mapping with link"),
    "push_missing_key": ({**SAMPLED, "plant__push": {"link": "arm2", "force": [1, 0, 0]}}, r"plant.push: expected"),
    "push_unknown_key": ({**SAMPLED, "plant__push": {**PUSH, "torque": 1}}, r"plant.push.torque: expected a key"),
    "push_force_short": ({**SAMPLED, "plant__push": {**PUSH, "force": [1, 2]}}, r"plant.push.force: expected a list "
                         r"of 3 numbers"),
    "push_force_nan": ({**SAMPLED, "plant__push": {**PUSH, "force": [".nan", 0, 0]}}, r"plant.push.force\[0\]"),
    "push_duration_negative": ({**SAMPLED, "plant__push": {**PUSH, "duration": -1}}, r"plant.push.duration"),
    "push_link_unknown": ({**SAMPLED, "plant__push": {**PUSH, "link": "arm9"}}, r"plant.push.link: expected a link"),
    "push_link_number": ({**SAMPLED, "plant__push": {**PUSH, "link": 3}}, r"plant.push.link: expected a URDF link"),
    "push_continuous": ({"plant__push": PUSH}, r"plant.push: expected simulation.mode: sampled"),
    "payload_at_negative": ({**SAMPLED, "plant__payload": {"link": "arm2", "mass": 1, "at": -1}},
                            r"plant.payload.at: expected a number >= 0"),
    "payload_at_continuous": ({"plant__payload": {"link": "arm2", "mass": 1, "at": 3}}, r"plant.payload.at: expected "
                              r"simulation.mode: sampled"),
    "rated_payload_negative": ({"robot__rated_payload": -3}, r"robot.rated_payload: expected a number > 0"),
    "rated_payload_text": ({"robot__rated_payload": "heavy"}, r"robot.rated_payload"),
    # package directories (issue "Hostile input, round 2")
    "package_dirs_text": ({"robot__package_dirs": "meshes"}, r"robot.package_dirs: expected a list of directories"),
    "package_dirs_missing": ({"robot__package_dirs": ["nowhere"]}, r"robot.package_dirs\[0\]: expected an existing "
                             r"directory"),
    "package_dirs_root": ({"robot__package_dirs": ["/"]}, r"robot.package_dirs\[0\]: expected a package's "
                          r"directory, not /"),
    "package_dirs_tmp": ({"robot__package_dirs": ["/tmp"]}, r"robot.package_dirs\[0\]: expected a package's"),
    "package_dirs_home": ({"robot__package_dirs": [str(Path.home())]}, r"robot.package_dirs\[0\]: expected a "
                          r"package's"),
}


@pytest.mark.parametrize("case", VALUE_CASES)
def test_a_hostile_config_value(arena, capsys, case):
    sections, match = VALUE_CASES[case]
    sections = {k: v for k, v in sections.items() if v is not None}
    cfg = config_with(arena, **sections)
    if "reference__type" in sections and sections["reference__type"] == "expression":
        data = yaml.safe_load(cfg.read_text())
        data["reference"].pop("l", None)
        cfg.write_text(yaml.safe_dump(data))
    attack(arena, capsys, rp_args(arena, None, cfg), 2, match)


@pytest.mark.parametrize("what", ["missing", "directory", "binary", "too_large"])
def test_a_config_file_that_is_not_one(arena, capsys, what):
    p = arena / "inputs" / "c.yaml"
    p.parent.mkdir()
    if what == "directory":
        p.mkdir()
    elif what == "binary":
        p.write_bytes(b"\xff\xfe\x00controller")
    elif what == "too_large":
        p.write_text("controller: {Q: 60}\n" + "#" * limits.MAX_CONFIG_BYTES)
    why = {"missing": "an existing YAML file", "directory": "an existing YAML file", "binary": "a UTF-8 text file",
           "too_large": r"a config of at most \d+ bytes \(limits.MAX_CONFIG_BYTES\)"}[what]
    attack(arena, capsys, rp_args(arena, None, p), 2, rf"c.yaml: expected {why}")


# ------------------------------------------------------------------ options of the CLI
def busy_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    return s


OPTION_CASES = {
    "t_span_reversed": (["--html", "{prev}/p.html", "--t-span", "10,0"], r"--t-span: expected finite times"),
    "t_span_text": (["--html", "{prev}/p.html", "--t-span", "a,b"], r"--t-span: expected START,END"),
    "t_span_past_end": (["--html", "{prev}/p.html", "--t-span", "0,100"], r"--t-span: expected END <="),
    "fps_inf": (["--html", "{prev}/p.html", "--fps", "inf"], r"--fps: expected a finite frame rate"),
    "fps_zero": (["--html", "{prev}/p.html", "--fps", "0"], r"--fps"),
    "fps_frames_limit": (["--html", "{prev}/p.html", "--fps", "1e7"], r"limits.MAX_FRAMES"),
    "html_dir": (["--html", "{arena}"], r"--html .*: expected a file name, got a directory"),
    "html_own_output": (["--html", "{prev}/trajectory.csv"], r"not one of the run's own outputs"),
    "html_no_dir": (["--html", "{arena}/nowhere/p.html"], r"expected a file in an existing directory"),
    "port_zero": (["--view", "--port", "0"], r"--port: expected a TCP port"),
    "port_high": (["--view", "--port", "70000"], r"--port: expected a TCP port"),
    "out_file": (["--out", "{arena}/rp.yaml"], r"--out .*: expected a directory, got an existing file"),
    "unknown_option": (["--turbo"], r"unrecognized arguments: --turbo \(see gid-sim --help\)"),
    "fps_text": (["--fps", "fast"], r"argument --fps: invalid float value"),
    "package_dir_missing": (["--package-dir", "{arena}/nowhere"], r"--package-dir .*: expected an existing "
                            r"directory"),
    "package_dir_root": (["--package-dir", "/"], r"--package-dir '/': expected a package's directory, not /"),
    "package_dir_tmp": (["--package-dir", "/tmp"], r"--package-dir '/tmp': expected a package's directory"),
    "package_dir_file": (["--package-dir", "{arena}/rp.yaml"], r"--package-dir .*: expected an existing directory"),
}


@pytest.mark.parametrize("case", OPTION_CASES)
def test_a_hostile_option(arena, capsys, case):
    extra, match = OPTION_CASES[case]
    extra = [e.format(arena=arena, prev=arena / "prev") for e in extra]
    argv = rp_args(arena)
    if "--out" in extra:
        argv = argv[:-2]
    attack(arena, capsys, [*argv, *extra], 2, match)


def test_a_busy_port_is_refused_before_the_run(arena, capsys):
    with busy_port() as s:
        port = s.getsockname()[1]
        attack(arena, capsys, [*rp_args(arena), "--view", "--port", port], 2, rf"--port {port}: expected a free port")


def test_out_under_proc_is_a_write_error_before_the_run(arena, capsys):
    attack(arena, capsys, [*rp_args(arena)[:-2], "--out", "/proc/gid_pin_x"], 3, r"cannot write /proc/gid_pin_x")


def test_a_run_directory_of_another_robot_is_not_overwritten_without_force(arena, capsys):
    other = write(arena, "other.urdf", RP_TEXT)
    attack(arena, capsys, rp_args(arena, other), 2, r"holds a run of another urdf \(rp.urdf\); pass --force")
    assert main([str(a) for a in [*rp_args(arena, other), "--force", "--quiet", "--no-plots"]]) == 0
    assert json.loads((arena / "prev" / "summary.json").read_text())["urdf"] == str(other.resolve())


def test_default_run_directories_of_two_robots_do_not_collide(arena, capsys):
    cfg = write(arena, "default.yaml", (arena / "rp.yaml").read_text())
    for name in ("rp", "other"):
        urdf = arena / "rp.urdf" if name == "rp" else write(arena, "other.urdf", RP_TEXT)
        assert main(["--urdf", str(urdf), "--config", str(cfg), "--quiet", "--no-plots"]) == 0
    assert (arena / "runs" / "default-rp" / "summary.json").is_file()
    assert (arena / "runs" / "default-other" / "summary.json").is_file()


SUBCOMMAND_CASES = {
    "sweep_horizon_inf": (["sweep", "--horizon", "inf"], r"--horizon: expected a finite time"),
    "sweep_jobs_negative": (["sweep", "--jobs", "-1"], r"--jobs: expected an integer >= 1"),
    "sweep_radii_text": (["sweep", "--radii", "a,b"], r"--radii: expected comma-separated numbers"),
    "sweep_samples_zero": (["sweep", "--samples", "0"], r"--samples: expected an integer >= 1"),
    "sweep_tol_nan": (["sweep", "--tol", "nan"], r"--tol: expected a finite number > 0"),
    "sweep_mass_one": (["sweep", "--mass-perturbation", "1.5"], r"--mass-perturbation: expected a number < 1"),
    "robustness_duration_inf": (["robustness", "--duration", "inf"], r"--duration: expected a time > 0"),
    "robustness_controllers": (["robustness", "--controllers", "magic"], r"--controllers: expected"),
    "robustness_cases": (["robustness", "--cases", "earthquake"], r"--cases: expected"),
    "robustness_jobs": (["robustness", "--jobs", "0"], r"--jobs: expected an integer >= 1"),
    "design_bad_config": (["design", "--set", "controller.a1=-1"], r"controller.a1"),
    "sweep_scheduler_alone": (["sweep", "--scheduler", "tcp://127.0.0.1:1"], r"--scheduler: only with --executor dask"),
    "sweep_executor_unknown": (["sweep", "--executor", "spark"], r"argument --executor: invalid choice"),
    "robustness_serial_and_dask": (["robustness", "--serial", "--executor", "dask"], r"--serial: contradicts"),
    "robustness_label_unknown": (["robustness", "--controllers", "gid+magic"], r"--controllers: expected"),
    "robustness_label_empty": (["robustness", "--controllers", "gid+"], r"--controllers: expected"),
    "robustness_label_type": (["robustness", "--controllers", "mpc+observer"], r"--controllers: expected"),
    "design_observer_gain": (["design", "--set", "simulation.mode=sampled", "--set", "controller.observer_gain=-1"],
                             r"controller.observer_gain"),
}


@pytest.mark.parametrize("case", SUBCOMMAND_CASES)
def test_a_hostile_subcommand_option(arena, capsys, case):
    extra, match = SUBCOMMAND_CASES[case]
    attack(arena, capsys, [extra[0], *rp_args(arena), *extra[1:]], 2, match)


@pytest.mark.parametrize("argv, match", [
    (["help", "nosuch"], r"help: expected a command"),
    (["--robot", "nosuch", "--config", "rp.yaml"], r"nosuch"),
    (["--urdf", "rp.urdf"], r"the following arguments are required: --config"),
    (["sweep", "--urdf", "rp.urdf", "--config", "rp.yaml", "--samples", "x"], r"invalid int value"),
])  # fmt: skip
def test_a_hostile_command_line(arena, capsys, argv, match):
    before = snapshot(arena)
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's usage errors exit from parse_args
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.splitlines()) == 1 and re.search(match, err), err
    assert snapshot(arena) == before


def test_help_lists_the_subcommands(capsys):
    assert main(["help"]) == 0
    text = capsys.readouterr().out
    for name in ("design", "sweep", "robustness", "robots", "view", "help"):
        assert re.search(rf"^  {name}\b", text, re.M), name
    assert main(["help", "sweep"]) == 0
    assert "--radii" in capsys.readouterr().out


# ------------------------------------------------------------------ view on a tampered run
def tampered_run(arena: Path, summary: object = None, csv: str | None = None) -> Path:
    d = arena / "tampered"
    d.mkdir()
    assert main(["--urdf", str(arena / "rp.urdf"), "--config", str(arena / "rp.yaml"), "--out", str(d), "--quiet",
                 "--no-plots"]) == 0  # fmt: skip
    if summary is not None:
        (d / "summary.json").write_text(summary if isinstance(summary, str) else json.dumps(summary))
    if csv is not None:
        (d / "trajectory.csv").write_text(csv)
    return d


def secret_file(arena: Path) -> Path:
    return write(arena, "shadow", SECRET + "\n")


VIEW_CASES = {
    "config_is_a_secret": (lambda a: {"urdf": str(a / "rp.urdf"), "config": str(secret_file(a))}, None,
                           r"its config"),
    "urdf_is_a_secret": (lambda a: {"urdf": str(secret_file(a)), "config": str(a / "rp.yaml")}, None,
                         r"not well-formed XML"),
    "summary_not_json": (lambda a: "{not json", None, r"summary.json: not valid JSON"),
    "summary_a_list": (lambda a: [1, 2], None, r"summary.json: expected"),
    "summary_no_config": (lambda a: {"urdf": str(a / "rp.urdf")}, None, r"expected the key 'config'"),
    "overrides_not_list": (lambda a: {"urdf": str(a / "rp.urdf"), "config": str(a / "rp.yaml"), "overrides": 3},
                           None, r"overrides"),
    "csv_text": (None, "t,q[theta]\nabc,def\n", r"trajectory.csv: expected a CSV of numbers"),
    "csv_nan": (None, "nan", r"trajectory.csv: expected finite q"),
    "csv_columns": (None, "t,x\n0,1\n", r"trajectory.csv: expected a column"),
    "csv_secret": (None, SECRET + "\n1\n", r"trajectory.csv"),
}


@pytest.mark.parametrize("case", VIEW_CASES)
def test_view_treats_its_run_as_untrusted(arena, capsys, case):
    make_summary, csv, match = VIEW_CASES[case]
    summary = make_summary(arena) if make_summary else None
    if csv == "nan":
        d = tampered_run(arena)
        lines = (d / "trajectory.csv").read_text().splitlines()
        row = lines[2].split(",")
        row[1] = "nan"
        lines[2] = ",".join(row)
        (d / "trajectory.csv").write_text("\n".join(lines) + "\n")
    else:
        d = tampered_run(arena, summary, csv)
    capsys.readouterr()
    attack(arena, capsys, ["view", d, "--html", arena / "view.html"], 2, match)


def test_view_refuses_to_write_over_the_runs_own_files(arena, capsys):
    d = tampered_run(arena)
    capsys.readouterr()
    attack(arena, capsys, ["view", d, "--html", d / "summary.json"], 2, r"not one of the run's own outputs")


# ------------------------------------------------------------------ signals, full disks: real processes
def gid_sim(args: list, **kw) -> subprocess.Popen:
    """gid-sim as a real process; a ResourceWarning is an error (a signal must cost one line, no more)."""
    return subprocess.Popen([sys.executable, "-W", "error::ResourceWarning", "-m", "gid_pin.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)  # fmt: skip


def long_config(arena: Path) -> Path:
    data = yaml.safe_load((arena / "rp.yaml").read_text())
    data["simulation"]["duration"] = 200.0
    return write(arena, "long.yaml", yaml.safe_dump(data))


def staging(arena: Path) -> list[Path]:
    return [p for p in arena.rglob("*") if p.name.endswith((".staging", ".old", ".tmp"))]


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_mid_run_leaves_the_previous_run_whole(arena, sig, code, word):
    before = snapshot(arena / "prev")
    cfg = long_config(arena)
    data = yaml.safe_load(cfg.read_text())
    (arena / "prev" / "summary.json").write_text(json.dumps({"urdf": str((arena / "rp.urdf").resolve()),
                                                             "config": str(cfg.resolve())}))  # fmt: skip
    before = snapshot(arena / "prev")
    assert data["simulation"]["duration"] == 200.0
    proc = gid_sim(rp_args(arena, None, cfg), cwd=arena)
    deadline = time.monotonic() + 120
    while not staging(arena) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)  # the staging directory exists from before the first step
    assert staging(arena), proc.communicate()
    time.sleep(0.5)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert err.splitlines() == [f"gid-sim: {word} ({'Ctrl-C' if code == 130 else 'SIGTERM'}); nothing was half "
                                "written"]  # fmt: skip
    assert snapshot(arena / "prev") == before
    assert staging(arena) == []


def test_a_sigterm_right_after_the_swap_leaves_no_old_run_behind_and_says_so(arena):
    """The old run is removed with the signals held back: a SIGTERM just after the new run appears cannot cut that
    removal (it left a hidden staging folder behind, 4 of 4 tries), and gid-sim says the new run is whole."""
    bulk = arena / "prev" / "bulk"  # the user's folder in the run directory: carried over, so the old run is big
    bulk.mkdir()
    for i in range(20_000):
        (bulk / f"{i}.txt").write_text("x")
    proc = gid_sim([*rp_args(arena), "--no-plots"], cwd=arena)
    summary = arena / "prev" / "summary.json"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if "status" in json.loads(summary.read_text()):  # the new run's summary: the swap happened
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.001)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=120)
    assert staging(arena) == [] and [p.name for p in arena.iterdir() if p.name.startswith(".")] == []
    assert "status" in json.loads(summary.read_text()) and len(list(bulk.iterdir())) == 20_000
    if proc.returncode == 143:
        assert err.splitlines() == [f"gid-sim: terminated (SIGTERM); the run in {arena / 'prev'} was already "
                                    "written whole"], err  # fmt: skip
    else:  # the signal came after gid-sim had finished
        assert proc.returncode == 0 and err == "", err


def test_a_staging_folder_a_killed_run_left_is_removed_by_the_next_run(arena, capsys):
    dead = arena / ".prev.99999999-abcd.staging"  # a pid no process has
    dead.mkdir()
    (dead / "summary.json").write_text("{}")
    old_style = arena / ".prev.k3j4h5g6.staging"  # an older gid_pin's name, without the pid, long unchanged
    old_style.mkdir()
    os.utime(old_style, (time.time() - 3600, time.time() - 3600))
    live = arena / ".prev.1-abcd.staging"  # pid 1 is alive: another run's, kept
    live.mkdir()
    assert main([str(a) for a in rp_args(arena, None, None, "--quiet", "--no-plots")]) == 0
    assert not dead.exists() and not old_style.exists() and live.is_dir()


def test_a_file_size_limit_is_exit_3_and_leaves_the_previous_run(arena):
    before = snapshot(arena / "prev")

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))

    proc = gid_sim(rp_args(arena), cwd=arena, preexec_fn=limit)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, err
    assert len(err.splitlines()) == 1 and err.startswith("gid-sim: error: cannot write"), err
    assert "File too large" in err
    assert snapshot(arena / "prev") == before
    assert staging(arena) == []


@pytest.fixture()
def tiny_disk(tmp_path):
    """A 64 KB tmpfs where the machine lets us mount one, else None."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)], capture_output=True)
    if ok.returncode != 0:
        yield None
        return
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_a_full_disk_is_exit_3_and_leaves_the_previous_run(arena, capsys, tiny_disk, monkeypatch):
    if tiny_disk is not None:  # a real ENOSPC
        out = tiny_disk / "run"
        out.mkdir()
        (out / "summary.json").write_text(json.dumps({"urdf": str((arena / "rp.urdf").resolve()),
                                                      "config": str((arena / "rp.yaml").resolve())}))  # fmt: skip
        (out / "trajectory.csv").write_text("t\n0.0\n")
        before = snapshot(out)
        rc = main([str(a) for a in [*rp_args(arena)[:-2], "--out", out, "--quiet"]])
        err = capsys.readouterr().err
        assert rc == 3, err
        assert len(err.splitlines()) == 1 and "No space left on device" in err, err
        assert snapshot(out) == before
        assert staging(tiny_disk) == []
        return
    import gid_pin.sim.output as results  # no mount here: the same OSError, injected

    def full(path, text):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(results, "atomic_write", full)
    attack(arena, capsys, rp_args(arena), 3, r"No space left on device")


# ------------------------------------------------------------------ the library's own arguments
def gid_params(**kw):
    from gid_pin import GIDParameters

    return GIDParameters(**{"Q": np.eye(2), **kw})


API_CASES = {
    "a1_negative": lambda rp: gid_params(a1=-1),
    "a2_nan": lambda rp: gid_params(a2=float("nan")),
    "Q_negative": lambda rp: gid_params(Q=-np.eye(2)),
    "Q_nan": lambda rp: gid_params(Q=np.full((2, 2), np.nan)),
    "Q_not_square": lambda rp: gid_params(Q=np.ones((2, 3))),
    "p_half": lambda rp: gid_params(p=0.5),
    "beta_negative": lambda rp: gid_params(beta=-1),
    "delta_minus_one": lambda rp: gid_params(delta=-1.0),
    "guard_unknown": lambda rp: gid_params(guard="shield"),
    "reading_list": lambda rp: gid_params(scaling=["p_power"]),
    "duration_inf": lambda rp: _options(duration=float("inf")),
    "duration_nan": lambda rp: _options(duration=float("nan")),
    "duration_negative": lambda rp: _options(duration=-1.0),
    "dt_zero": lambda rp: _options(dt=0.0),
    "dt_tiny": lambda rp: _options(dt=1e-300),
    "integrator_unknown": lambda rp: _options(integrator="euler"),
    "step_dt_inf": lambda rp: _stepped(rp).step(0.0, np.zeros(2), np.zeros(2), float("inf")),
    "step_t_nan": lambda rp: _stepped(rp).step(float("nan"), np.zeros(2), np.zeros(2), 1e-3),
    "reset_nan": lambda rp: _controller(rp).reset(0.0, np.array([np.nan, 0.0]), np.zeros(2)),
    "reset_inf_u": lambda rp: _controller(rp).reset(0.0, np.zeros(2), np.array([np.inf, 0.0])),
    "gravity_text": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, gravity=[0, 0, "x"]),
    "gravity_short": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, gravity=[0, -9.81]),
    "simulate_nan_q0": lambda rp: __import__("gid_pin").simulate(_controller(rp), np.array([np.nan, 1.0]),
                                                                  np.zeros(2), _options(duration=0.01)),
    "nonphysical_option": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, nonphysical_inertia="ignore"),
    "locked_joint_text": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, locked_joints={"d": "abc"}),
    "locked_joint_nan": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, locked_joints={"d": float("nan")}),
    "locked_joint_bool": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, locked_joints={"d": True}),
    "locked_joints_list": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, locked_joints=["d"]),
    "package_dir_root": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, package_dirs=["/"]),
    "package_dir_home": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, package_dirs=[Path.home()]),
    "package_dir_tmp": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, package_dirs=["/tmp"]),
    "package_dir_missing": lambda rp: __import__("gid_pin").load_urdf(RP_URDF, package_dirs=["/nowhere/at/all"]),
    "observer_gain_negative": lambda rp: __import__("gid_pin").MomentumObserver(rp, -1.0),
    "observer_gain_text": lambda rp: __import__("gid_pin").MomentumObserver(rp, "fast"),
    "observer_filter_nan": lambda rp: __import__("gid_pin").MomentumObserver(rp, 10.0, float("nan")),
    "integral_gain_zero": lambda rp: __import__("gid_pin").IntegralAction(rp, 0.0),
    "push_force_nan": lambda rp: __import__("gid_pin").Push("arm2", (float("nan"), 0.0, 0.0), 0.0, 1.0),
    "push_force_short": lambda rp: __import__("gid_pin").Push("arm2", (1.0, 0.0), 0.0, 1.0),
    "push_start_negative": lambda rp: __import__("gid_pin").Push("arm2", (1.0, 0.0, 0.0), -1.0, 1.0),
    "payload_at_negative": lambda rp: __import__("gid_pin").Payload("arm2", 1.0, at=-1.0),
    "payload_at_inf": lambda rp: __import__("gid_pin").Payload("arm2", 1.0, at=float("inf")),
    "com_shift_nan": lambda rp: __import__("gid_pin").PlantSpec(com_shift=float("nan")),
    "com_shift_negative": lambda rp: __import__("gid_pin").PlantSpec(com_shift=-0.01),
}


#: step() of every controller of the family with a state that is not finite: a ParameterError naming the argument
NONFINITE_STEPS = {
    f"{kind}_{arg}_{bad}": (kind, arg, bad)
    for kind in ("gid", "gid_numba", "gid_reference", "computed_torque", "pd_gravity", "gid_observer",
                 "computed_torque_observer")
    for arg in ("q", "u")
    for bad in ("nan", "inf")
}


def _family(rp, kind: str):
    from gid_pin import ComputedTorqueController, GIDController, PaperRPReference, PDGravityController

    ref = PaperRPReference(1.0)
    if kind.endswith("_observer"):  # a compensation around the controller: its step checks first
        from gid_pin import Compensated, MomentumObserver

        return Compensated(_family(rp, kind.removesuffix("_observer")), [MomentumObserver(rp, 50.0, 100.0)])
    if kind.startswith("gid"):
        impl = {"gid": "fast", "gid_numba": "numba", "gid_reference": "reference"}[kind]
        return GIDController(rp, ref, gid_params(), implementation=impl)
    cls = ComputedTorqueController if kind == "computed_torque" else PDGravityController
    return cls(rp, ref, 4.0, 4.0, None)


@pytest.mark.parametrize("case", NONFINITE_STEPS)
def test_a_state_that_is_not_finite_is_a_parameter_error_naming_it(rp_robot, case):
    kind, arg, bad = NONFINITE_STEPS[case]
    c = _family(rp_robot, kind)
    c.reset(0.0, np.zeros(2), np.zeros(2))
    state = {"q": np.array([0.1, 1.0]), "u": np.zeros(2)}
    state[arg][0] = float(bad)
    with pytest.raises(ParameterError, match=rf"^{arg}: expected 2 finite numbers") as exc:
        c.step(0.0, state["q"], state["u"], 1e-3)
    assert exc.value.key == arg and "\n" not in str(exc.value)
    assert np.isfinite(c.step(0.0, np.array([0.1, 1.0]), np.zeros(2), 1e-3)).all()  # nothing was updated


def _options(**kw):
    from gid_pin import SimulationOptions

    return SimulationOptions(**kw)


def _controller(rp):
    from gid_pin import GIDController, PaperRPReference

    return GIDController(rp, PaperRPReference(1.0), gid_params())


def _stepped(rp):
    c = _controller(rp)
    c.reset(0.0, np.zeros(2), np.zeros(2))
    return c


@pytest.mark.parametrize("case", API_CASES)
def test_the_library_refuses_nonsense_with_a_parameter_error(rp_robot, case):
    with pytest.raises(ParameterError) as exc:
        API_CASES[case](rp_robot)
    assert isinstance(exc.value, GIDError) and "\n" not in str(exc.value)


@pytest.mark.parametrize("text", ["1/0", "10^400", "sqrt(-1)", "(-8)^(1/3)", "log(0)", "exp(1000)*0+1/(t-t)"])
def test_an_expression_refuses_what_has_no_real_value(text):
    from gid_pin.reference.expression import Expression

    with pytest.raises(ExpressionError, match=r"cannot be evaluated at t = 0"):
        Expression(text)(0.0)


def test_a_power_tower_is_refused_at_once_not_after_its_memory_grows():
    from gid_pin.reference.expression import Expression

    start = time.perf_counter()
    with pytest.raises(ExpressionError):
        Expression("(t+1)^" * 300 + "t")
    assert time.perf_counter() - start < 30  # a generous bound: unguarded, this never returned


def test_the_documented_limits_are_in_the_config_reference():
    readme = (ROOT / "docs" / "config.md").read_text()
    for name in limits.__all__:
        if name.startswith(("MAX_", "MIN_")):
            assert name in readme, name


# ------------------------------------------------------------------ what a run reports
def test_initial_q_outside_the_limits_is_one_warning(arena, capsys):
    cfg = config_with(arena, initial__q=[0, 5])
    assert main([str(a) for a in [*rp_args(arena, None, cfg), "--quiet", "--no-plots", "--force"]]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("gid-sim: warning:"), err
    assert "joint 'd' starts at 5, outside its URDF limits [0, 3.5]" in err[0]


def test_a_run_that_fails_before_its_first_logged_row_reports_the_failure(arena, capsys):
    # the law as printed, sampled, started exactly on the reference: the watchdog stops it within a few ticks
    cfg = config_with(arena, controller__guard="none", controller__Q=60, initial__q=[0, 1],
                      initial__u=[1.6449340668482264, 0], simulation__mode="sampled")  # fmt: skip
    assert main([str(a) for a in [*rp_args(arena, None, cfg), "--no-plots", "--force"]]) == 1
    summ = json.loads((arena / "prev" / "summary.json").read_text())
    assert summ["status"] == "diverged" and "watchdog" in summ["message"]
    assert 0 < summ["final_time"] < 0.01  # before the first log interval (0.01 s)
    assert summ["final_error_norm"] > 0  # |e_q| where it failed, not the 0 of t = 0
    assert "(at the failure)" in capsys.readouterr().out


def test_the_printed_wall_time_is_the_runs_and_the_compile_is_apart(arena, capsys):
    assert main([str(a) for a in [*rp_args(arena), "--no-plots", "--force"]]) == 0
    summ = json.loads((arena / "prev" / "summary.json").read_text())
    assert summ["compile_time_s"] >= 0 and summ["wall_time_s"] > 0
    assert re.search(r"s wall(, plus [\d.]+ s compiling the law once)?\)", capsys.readouterr().out)


def test_the_sweep_figure_draws_all_three_classes(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gid_pin.studies import sweep

    axes = []
    real = plt.subplots

    def spy(*a, **kw):
        fig, ax = real(*a, **kw)
        axes.append(ax)
        return fig, ax

    monkeypatch.setattr(plt, "subplots", spy)
    fractions = {"converged": [1.0, 0.5], "not_converged": [0.0, 0.25], "diverged": [0.0, 0.25]}
    result = type("Result", (), {"radii": [0.5, 1.0], "fractions": fractions, "analytic_e_u_gamma": 0.3})()
    sweep.plot(result, tmp_path / "s.png")
    assert (tmp_path / "s.png").is_file()
    labels = {line.get_label() for line in axes[0].get_lines()}
    assert {"converged", "not converged", "diverged"} <= labels


def test_a_read_only_place_is_exit_3_before_the_run(arena, capsys, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k,ro", "tmpfs", str(ro)], capture_output=True).returncode:
        ro.chmod(0o555)  # no mount here: a directory without write permission
        if os.access(ro, os.W_OK):  # root ignores permissions: nothing to test with
            pytest.skip("no read-only mount and root ignores permissions")
    try:
        attack(arena, capsys, [*rp_args(arena)[:-2], "--out", ro / "run"], 3, r"cannot write .*ro/run: .* not writable")
    finally:
        subprocess.run(["umount", "-l", str(ro)], capture_output=True)
