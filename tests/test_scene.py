"""meshcat scene of a run: frames, geometry, meshes, the offline HTML (and in a real browser)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from browser import ANIMATION_LOADED, Page, colour_fraction, seek
from conftest import RP_CONFIG, RP_URDF

import gid_pin as gp
from gid_pin.cli import main
from gid_pin.viz.scene import RecordingWindow, check_meshes, playback_frames, visual_model

#: the RP arm's colours in urdf/rp.urdf (sRGB 0..255): the blue arm and the orange slider
BLUE, ORANGE = (38, 89, 217), (242, 128, 26)


def greenish(pixels: np.ndarray) -> float:
    """Fraction of clearly green pixels (the ghost's colour; the sky, the grid and the arm are not)."""
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return float(((g > r + 40) & (g > b + 20)).mean())


def test_frames_subsample_a_long_run_and_cover_all_of_it():
    t = np.arange(0.0, 1000.0 + 1e-9, 0.01)  # 1000 s logged at 100 Hz
    f = playback_frames(t, fps=30)
    assert len(f.rows) == 30001 and f.times[-1] == pytest.approx(1000.0)
    assert t[f.rows[-1]] == pytest.approx(1000.0) and np.all(np.diff(f.rows) > 0)
    assert np.max(np.abs(t[f.rows] - f.times)) <= 0.005 + 1e-12  # nearest logged row
    part = playback_frames(t, fps=10, t_span=(100.0, 200.0))
    assert part.times[0] == 100.0 and part.times[-1] == pytest.approx(200.0) and len(part.rows) == 1001


@pytest.mark.parametrize("span", [(5.0, 1.0), (-1.0, 2.0), (0.0, 20.0)])
def test_a_bad_time_span_is_refused(span):
    with pytest.raises(gp.GIDError, match="time span"):
        playback_frames(np.linspace(0, 10, 11), 30, span)


def test_rp_arm_has_visual_geometry_for_both_links(rp_robot):
    geom = visual_model(rp_robot)
    parents = {rp_robot.model.names[o.parentJoint] for o in geom.geometryObjects}
    assert parents == {"theta", "d"}  # the rotating arm and the sliding link


def test_panda_meshes_resolve_through_package_dirs_with_fingers_locked():
    robot = gp.load_urdf(gp.find_robot("panda").urdf, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    geom = visual_model(robot)
    assert geom.ngeoms == 11 and all(o.meshPath.endswith(".dae") for o in geom.geometryObjects)


def test_every_example_robot_data_arm_finds_its_meshes_inside_its_package():
    """The confinement (package directories only: example-robot-data's own) still lets every shipped arm load."""
    from gid_pin.dynamics.robots import load_with_locks, robot_names

    checked = 0
    for name in robot_names():
        with warnings.catch_warnings():  # the hands' inertias (nonphysical_inertia: warn)
            warnings.simplefilter("ignore")
            robot, _, _ = load_with_locks(gp.find_robot(name).urdf, nonphysical_inertia="warn")
        check_meshes(robot)
        checked += 1
    assert checked == len(robot_names()) >= 30


@pytest.mark.parametrize("style", ["package.xml", "named_directory"])
@pytest.mark.parametrize("how", ["package", "relative"])
def test_a_ros_style_package_loads_its_meshes(tmp_path, style, how):
    """A URDF in pkg/urdf/ with its meshes in pkg/meshes/: package://pkg/meshes/part.stl or ../meshes/part.stl; pkg is
    a package with its package.xml, or where the user names it (a directory's name alone is not enough)."""
    pkg = tmp_path / "ws" / "my_arm"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    if style == "package.xml":
        (pkg / "package.xml").write_text("<package format='3'><name>my_arm</name></package>")
    (pkg / "meshes" / "part.stl").write_text("solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                             "vertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid s\n")
    name = "package://my_arm/meshes/part.stl" if how == "package" else "../meshes/part.stl"
    text = RP_URDF.read_text().replace('</link>\n\n  <joint name="d"', '<visual><geometry><mesh filename="'
                                       f'{name}"/></geometry></visual></link>\n\n  <joint name="d"', 1)
    urdf = pkg / "urdf" / "arm.urdf"
    urdf.write_text(text)
    robot = gp.load_urdf(urdf)
    if style == "named_directory":  # no package.xml: no package at all, whatever a package:// URI names
        with pytest.raises(gp.URDFError, match="resolves outside .*--package-dir" if how == "relative" else
                           "cannot be found"):  # fmt: skip
            check_meshes(robot)
        robot = gp.load_urdf(urdf, package_dirs=[pkg])  # the user names it
    geom = visual_model(robot)
    meshes = [o.meshPath for o in geom.geometryObjects if o.meshPath.endswith("part.stl")]
    assert meshes and Path(meshes[0]).resolve() == (pkg / "meshes" / "part.stl").resolve()


def test_a_mesh_that_is_not_a_mesh_is_refused_with_the_loaders_reason_not_its_content(tmp_path):
    (tmp_path / "bad.stl").write_bytes(b"root:secret-text-of-some-file\x00\x01")
    text = RP_URDF.read_text().replace('</link>\n\n  <joint name="d"', '<visual><geometry><mesh filename="bad.stl"'
                                       '/></geometry></visual></link>\n\n  <joint name="d"', 1)
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(text)
    with pytest.raises(gp.URDFError) as exc:
        visual_model(gp.load_urdf(urdf))
    msg = str(exc.value)
    assert "Could not load resource" in msg and "bad.stl" in msg and "ValueError" in msg, msg
    assert "secret" not in msg and "\n" not in msg


def test_a_missing_mesh_is_named(tmp_path):
    src = gp.find_robot("ur5").urdf
    bad = tmp_path / "ur5_bad.urdf"
    text = src.read_text()
    first = re.search(r'<mesh filename="([^"]+)"', text).group(1)
    bad.write_text(text.replace(first, first.replace(".dae", "_nowhere.dae").replace(".stl", "_nowhere.stl"), 1))
    robot = gp.load_urdf(bad)
    with pytest.raises(gp.URDFError, match="_nowhere") as err:
        check_meshes(robot)
    assert "cannot be found" in str(err.value) and "\n" not in str(err.value)
    assert f"the URDF's directory {tmp_path.resolve()}" in str(err.value) and "--package-dir DIR" in str(err.value)


def test_recording_window_keeps_commands_in_order():
    import meshcat

    win = RecordingWindow()
    vis = meshcat.Visualizer(window=win)
    vis["a"].set_transform(np.eye(4))
    vis["a"].delete()
    assert len(win.commands) == 2 and b"set_transform" in win.commands[0] and b"delete" in win.commands[1]


@pytest.fixture(scope="module")
def rp_html(tmp_path_factory):
    """What a user types: gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml --html rp.html (4 s of it).

    With the paper's law as printed, as the README's pictures: the colour thresholds below were
    measured on its framing (the camera frames the swept space, which the law decides)."""
    tmp = tmp_path_factory.mktemp("html")
    path = tmp / "rp.html"
    argv = ["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--html", str(path), "--out", str(tmp / "run"),
            "--set", "simulation.duration=4", "--set", "controller.guard=none", "--set", "controller.Q=60",
            "--no-plots", "--quiet"]  # fmt: skip
    assert main(argv) == 0
    return path


def test_html_is_self_contained(rp_html):
    text = rp_html.read_text()
    assert "MeshCat.Viewer" in text and "<script src" not in text  # the viewer is inlined
    assert not re.search(r"(src|href)=\"https?://", text)  # nothing to fetch from a network


def rp_drawn(shot: np.ndarray) -> bool:
    """The RP arm, its slider and the reference ghost are all on the picture."""
    return colour_fraction(shot, ORANGE) > 5e-4 and colour_fraction(shot, BLUE) > 2e-3 and greenish(shot) > 1e-3


def test_html_plays_the_arm_in_chromium_from_file_url(rp_html, tmp_path):
    """From file://: the scene is drawn, and two animation times (seeked, not waited for) differ."""
    with Page(rp_html.as_uri()) as page:
        page.wait_for(ANIMATION_LOADED, "the recorded animation to load")
        seek(page, 0.1)
        early = page.screenshot_until(rp_drawn, "the arm at t = 0.1 s", tmp_path / "early.png")
        seek(page, 3.5)

        def moved(shot):
            return rp_drawn(shot) and np.any(np.abs(early - shot) > 30, axis=-1).mean() > 0.005

        late = page.screenshot_until(moved, "the arm to move by t = 3.5 s", tmp_path / "late.png")
    for shot in (early, late):
        assert colour_fraction(shot, ORANGE) > 5e-4  # the slider is drawn
        assert colour_fraction(shot, BLUE) > 2e-3  # the arm is drawn
        assert greenish(shot) > 1e-3  # the reference ghost is drawn (measured 4e-3)
    changed = np.any(np.abs(early - late) > 30, axis=-1).mean()
    assert changed > 0.005, f"the two animation times look the same ({changed:.4f} of pixels differ)"


def test_panda_meshes_and_ghost_render_in_chromium(tmp_path):
    """Collada meshes through package:// and the ghost (drawn from Pinocchio's triangles) reach the page."""
    path = tmp_path / "panda.html"
    argv = ["--robot", "panda", "--config", str(RP_CONFIG.parent / "panda.yaml"), "--html", str(path),
            "--out", str(tmp_path / "run"), "--set", "simulation.duration=0.5", "--no-plots", "--quiet"]  # fmt: skip
    assert main(argv) == 0
    with Page(path.as_uri()) as page:
        page.wait_for(ANIMATION_LOADED, "the recorded animation to load")

        def drawn(shot):
            return colour_fraction(shot, (235, 235, 235), tol=20) > 1e-3 and greenish(shot) > 2e-3

        shot = page.screenshot_until(drawn, "the Panda and its ghost", tmp_path / "panda.png")
    white = colour_fraction(shot, (235, 235, 235), tol=20)  # the Panda's white links (measured 3e-3, now 4e-2)
    assert white > 1e-3, f"no Panda mesh drawn ({white:.4f} white)"
    assert greenish(shot) > 2e-3, f"no reference ghost drawn ({greenish(shot):.4f} green)"  # measured 1e-2
    # the camera frames the arm: its height (white links and green ghost, below meshcat's controls bar) is most of
    # the picture's (measured 0.26 when the camera orbited the base from 2.4 x (|centre| + radius); now 0.77)
    r, g, b = (shot[20:, :, i].astype(int) for i in range(3))
    arm = np.all(np.abs(shot[20:].astype(int) - 235) <= 20, axis=-1) | ((g > r + 40) & (g > b + 20))
    rows = np.flatnonzero(arm.sum(axis=1) >= 5)
    height = (rows.max() - rows.min()) / shot.shape[0]
    assert height > 0.5, f"the arm is {height:.2f} of the picture's height"
