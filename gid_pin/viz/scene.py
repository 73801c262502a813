"""The arm and its reference as a meshcat scene: live, or recorded into one offline HTML file.

The URDF's visual geometry is loaded by Pinocchio (``buildGeomFromUrdf``) and drawn by
Pinocchio's ``MeshcatVisualizer``: the simulated arm in the URDF's colours, the
reference q_r(t) as a translucent ghost.  A run becomes a meshcat ``Animation``; for the
offline file the commands are recorded instead of sent (:class:`RecordingWindow`) and
written into an HTML page with meshcat's viewer JavaScript inlined, so it plays from
``file://`` with no server.
"""

from __future__ import annotations

import base64
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation
from meshcat.transformations import translation_matrix
from pinocchio.visualize import MeshcatVisualizer

from ..dynamics.model import RobotModel
from ..errors import GIDError, URDFError
from ..limits import echo
from ..sim.output import atomic_write

#: the reference ghost: RGBA
GHOST_COLOUR = (0.2, 0.8, 0.3, 0.35)
ARM_ROOT, GHOST_ROOT = "arm", "reference"
#: a task run's lines: the target path x_r (magenta) and the frame's trace x (cyan), RGB; the target point moves
PATH_COLOUR, TRACE_COLOUR = (0.85, 0.1, 0.75), (0.0, 0.75, 0.85)
PATH_ROOT = "task"
#: the camera stands this many of the swept space's radii from its centre (a sphere of that radius fills 0.86 of
#: the 75 degree field of view's height)
CAMERA_DISTANCE = 1.9


class RecordingWindow:
    """A stand-in for meshcat's ViewerWindow that keeps the commands (msgpack-encoded) instead of sending them."""

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command) -> None:
        self.commands.append(umsgpack.packb(command.lower()))


OUTSIDE_HINT = "name its package with --package-dir DIR (robot.package_dirs), or pass --allow-mesh-outside to load it"


def _inside(path: Path, roots: list[Path]) -> bool:
    real = path.resolve()
    return any(real.is_relative_to(r.resolve()) for r in roots)


def mesh_roots(urdf: Path, package_dirs: tuple[str, ...]) -> list[Path]:
    """The directories a mesh may be read from: the URDF's own (unless it is ``/`` or a home directory as a
    whole) and the package directories."""
    from ..dynamics.packages import too_wide

    own = urdf.resolve().parent
    return [*([] if too_wide(own) else [own]), *(Path(d) for d in package_dirs)]


def resolve_mesh(filename: str, urdf: Path, package_dirs: tuple[str, ...],
                 allow_outside: bool = False) -> tuple[Path | None, str]:  # fmt: skip
    """The file of a URDF mesh, and why not when it is None ("missing" or "outside").

    ``package://NAME/rest`` resolves in the package directories (as ``dir/NAME/rest`` or ``dir/rest``); a
    relative or ``file://`` path against the URDF's directory.  Unless ``allow_outside``, the file (symlinks
    followed) must lie inside :func:`mesh_roots`: ``package://../../etc/x`` is refused.
    """
    roots = mesh_roots(urdf, package_dirs)
    if filename.startswith("package://"):
        rel = filename[len("package://") :]
        cands = [c for d in package_dirs for c in (Path(d) / rel, Path(d) / rel.split("/", 1)[-1])]
    else:
        path = Path(filename[len("file://") :] if filename.startswith("file://") else filename)
        cands = [path if path.is_absolute() else urdf.parent / path]
    found = [c for c in cands if c.is_file()]
    if not found:
        return None, "missing"
    inside = [c for c in found if allow_outside or _inside(c, roots)]
    return (inside[0], "") if inside else (None, "outside")


def check_meshes(robot: RobotModel, allow_outside: bool = False) -> None:
    """Every visual mesh of the URDF is found inside the URDF's or the package directories.

    The error names the link and the mesh, never the file's content.
    """
    from ..dynamics.urdf_check import check_urdf

    urdf = Path(robot.source)
    with warnings.catch_warnings():  # the model loaded: its inertias were checked (and warned about) then
        warnings.simplefilter("ignore")
        links = check_urdf(urdf, nonphysical_inertia="warn").links
    for link in links:
        for visual in link.visuals:
            mesh = visual.geometry.mesh if visual.geometry is not None else None
            if mesh is None:
                continue
            name = mesh.filename or ""
            path, why = resolve_mesh(name, urdf, robot.package_dirs, allow_outside)
            shown = echo(name, 300, path=True)
            if path is None and why == "outside":
                raise URDFError(str(urdf), f"link {echo(link.name)}: mesh {shown} resolves outside the "
                                f"URDF's directory and the package directories; {OUTSIDE_HINT}")  # fmt: skip
            if path is None:
                where = ", ".join(robot.package_dirs) or "none"
                raise URDFError(str(urdf), f"link {echo(link.name)}: mesh {shown} cannot be found (searched: the "
                                f"URDF's directory {urdf.resolve().parent}, and the package directories {where}; "
                                "--package-dir DIR names another)")  # fmt: skip


def visual_model(robot: RobotModel) -> pin.GeometryModel:
    """The URDF's visual geometry attached to ``robot.model`` (a reduced model keeps its locked links)."""
    check_meshes(robot, robot.allow_mesh_outside)
    # Pinocchio resolves package://NAME/rest as dir/NAME/rest only, and a relative path against these directories
    # too: a package's own directory is searched from its parent, and the URDF's directory is one of them (what that
    # finds outside the mesh roots is refused below)
    roots = mesh_roots(Path(robot.source), robot.package_dirs)
    dirs = list(dict.fromkeys([*map(str, roots), *(str(Path(d).parent) for d in robot.package_dirs)]))
    try:
        geom = pin.buildGeomFromUrdf(robot.model, robot.source, pin.GeometryType.VISUAL, package_dirs=dirs)
    except (ValueError, RuntimeError) as exc:
        raise URDFError(robot.source, f"Pinocchio cannot load the visual geometry: {_reason(exc)}") from None
    if not robot.allow_mesh_outside:  # Pinocchio resolves on its own (ROS_PACKAGE_PATH too): check what it took
        for obj in geom.geometryObjects:
            if obj.meshPath and Path(obj.meshPath).is_file() and not _inside(Path(obj.meshPath), roots):
                raise URDFError(robot.source, f"geometry {echo(obj.name)}: Pinocchio resolved its mesh outside "
                                f"the URDF's directory and the package directories; {OUTSIDE_HINT}")  # fmt: skip
    return geom


def _reason(exc: Exception) -> str:
    """What an exception of Pinocchio's mesh loader says, without a file's content: its type and its message lines,
    each quoted only where it is short and plain (a path, a sentence), else described by its length.

    coal's errors read "From file: ... / in function: ... / at line: ... / message: <what> / <why> / Hint: ...":
    the lines from "message:" on, without the hint, are the reason."""
    lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
    at = next((i for i, ln in enumerate(lines) if ln.startswith("message:")), None)
    if at is not None:
        lines = [lines[at].removeprefix("message:").strip(), *lines[at + 1 :]]
        lines = [ln for ln in lines if not ln.startswith("Hint:")]
    said = "; ".join(echo(ln, 200, path=True) for ln in lines[:2]) or "no message"
    return f"{type(exc).__name__}: {said}"


@dataclass
class Frames:
    """The frames of a playback: times [s] and the indices of the logged rows they show."""

    times: np.ndarray
    rows: np.ndarray
    fps: float


def playback_frames(t: np.ndarray, fps: float = 30.0, t_span: tuple[float, float] | None = None) -> Frames:
    """Frame k shows the logged row nearest to t_start + k / fps: a long run is subsampled, never cut short."""
    if not fps > 0:
        raise GIDError(f"frame rate: expected a number > 0 [1/s], got {fps}")
    t = np.asarray(t, dtype=float)
    start, end = (float(t[0]), float(t[-1])) if t_span is None else (float(t_span[0]), float(t_span[1]))
    if not (end > start) or start < t[0] - 1e-9 or end > t[-1] + 1e-9:
        raise GIDError(f"time span: expected {t[0]:g} <= start < end <= {t[-1]:g} [s], got [{start:g}, {end:g}]")
    n = int(np.floor((end - start) * fps + 1e-9)) + 1
    times = start + np.arange(n) / fps
    rows = np.clip(np.searchsorted(t, times - 1e-12), 0, len(t) - 1)
    # nearest, not the next: compare with the previous row
    prev = np.clip(rows - 1, 0, len(t) - 1)
    rows = np.where(np.abs(t[prev] - times) <= np.abs(t[rows] - times), prev, rows)
    return Frames(times, rows, float(fps))


class ArmScene:
    """The simulated arm and its reference ghost in a meshcat visualizer (live, or recording)."""

    def __init__(self, robot: RobotModel, vis: meshcat.Visualizer, ghost: bool = True):
        self.robot, self.vis = robot, vis
        geom = visual_model(robot)
        self.arm = MeshcatVisualizer(robot.model, None, geom)
        self.arm.initViewer(viewer=vis)
        self.arm.loadViewerModel(rootNodeName=ARM_ROOT)
        self.ghost = None
        if ghost:
            ghost_geom = geom.copy()
            for obj in ghost_geom.geometryObjects:
                if obj.meshPath:
                    # drawn from the triangles Pinocchio loaded (already scaled), not from the file: a
                    # Collada file keeps its own opaque materials, the triangles take the ghost's colour
                    obj.meshPath = ""
                    obj.meshScale = np.ones(3)
            self.ghost = MeshcatVisualizer(robot.model, None, ghost_geom)
            self.ghost.initViewer(viewer=vis)
            self.ghost.loadViewerModel(rootNodeName=GHOST_ROOT, visual_color=list(GHOST_COLOUR))

    def frame_camera(self, configurations: list[np.ndarray], path: np.ndarray | None = None) -> None:
        """Point the camera at the space the arm sweeps (from the side, slightly above); with a task's ``path``
        (rows x 3 [m]), from across the plane the path spans most, so that it is not seen edge-on."""
        pts = []
        data = self.robot.model.createData()
        for q in configurations:
            pin.framesForwardKinematics(self.robot.model, data, q)
            pts += [f.translation.copy() for f in data.oMf]
        pts = np.array(pts)
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        radius = max(float(np.linalg.norm(pts - centre, axis=1).max()), 0.3)
        # meshcat's camera orbits, and looks at, the world's origin: move the scene (the arm, the ghost, the task's
        # lines under /meshcat; the grid, the axes and the lights) so that the swept space's centre is there, and
        # stand back so that a sphere of its radius fills most of the 75 degree field of view (R / sin(37.5 deg) =
        # 1.64 R)
        shift = translation_matrix(-centre)
        for node in ("/meshcat", "/Grid", "/Axes", "/Lights"):
            self.vis[node].set_transform(shift)
        distance = CAMERA_DISTANCE * radius
        look = np.array([0.35, -1.0, 0.45]) / np.linalg.norm([0.35, -1.0, 0.45])
        if path is not None and len(path) > 2:
            normal = np.linalg.svd(np.asarray(path) - np.mean(path, axis=0), full_matrices=False)[2][-1]
            normal = normal if normal @ look >= 0 else -normal  # the side nearer the default view
            look = normal + 0.5 * look
            look /= np.linalg.norm(look)
        eye = distance * look
        # the camera lives in a y-up frame: world (x, y, z) -> (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [eye[0], eye[2], -eye[1]])

    def display(self, q: np.ndarray, q_r: np.ndarray | None = None) -> None:
        """Place the arm at configuration q and the ghost at q_r (configurations, size nq)."""
        self.arm.display(q)
        if self.ghost is not None and q_r is not None:
            self.ghost.display(q_r)

    def draw_task(self, x_r: np.ndarray, x: np.ndarray) -> None:
        """A task run's lines: the target path x_r and the frame's trace x (rows x 3 [m]), and a sphere on the
        target point (moved by :meth:`animation` with ``targets``)."""
        import meshcat.geometry as g

        def colour(rgb):
            return int(rgb[0] * 255) << 16 | int(rgb[1] * 255) << 8 | int(rgb[2] * 255)

        for name, pts, rgb, size in (("path", x_r, PATH_COLOUR, 0.008), ("trace", x, TRACE_COLOUR, 0.005)):
            # points of a size in metres (a WebGL line is one pixel wide whatever its linewidth)
            xyz = np.ascontiguousarray(np.asarray(pts, dtype=np.float32).T)
            rgbs = np.ascontiguousarray(np.tile(np.asarray(rgb, dtype=np.float32)[:, None], (1, xyz.shape[1])))
            # meshcat's PointsMaterial colours each point from the geometry's own colours
            dots = g.Points(g.PointsGeometry(xyz, color=rgbs), g.PointsMaterial(size=size))
            self.vis[f"{PATH_ROOT}/{name}"].set_object(dots)
        self.vis[f"{PATH_ROOT}/target"].set_object(g.Sphere(0.012), g.MeshLambertMaterial(color=colour(PATH_COLOUR)))
        self.vis[f"{PATH_ROOT}/target"].set_transform(translation_matrix(x_r[0]))

    def animation(self, q: np.ndarray, q_r: np.ndarray | None, frames: Frames,
                  targets: np.ndarray | None = None) -> Animation:  # fmt: skip
        """A meshcat Animation of the rows ``frames.rows`` of joint coordinates q and q_r (size nv each; q_r None: no
        ghost), and of the target point ``targets`` (rows x 3 [m], a task run's x_r) where given."""
        anim = Animation(default_framerate=frames.fps)
        saved = self.arm.viewer, self.ghost.viewer if self.ghost else None
        try:
            for k, row in enumerate(frames.rows):
                with anim.at_frame(self.vis, k) as frame:
                    self.arm.viewer = frame
                    self.arm.display(self.robot.configuration(q[row]))
                    if targets is not None:
                        frame[f"{PATH_ROOT}/target"].set_transform(translation_matrix(targets[row]))
                    if self.ghost is not None and q_r is not None:
                        self.ghost.viewer = frame
                        self.ghost.display(self.robot.configuration(q_r[row]))
        finally:
            self.arm.viewer = saved[0]
            if self.ghost is not None:
                self.ghost.viewer = saved[1]
        return anim


def _viewer_js() -> str:
    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text()


HTML_TEMPLATE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = {commands};
function b64(s) {{
  var b = atob(s), a = new Uint8Array(b.length);
  for (var i = 0; i < b.length; i++) a[i] = b.charCodeAt(i);
  return a;
}}
for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(b64(commands[i]));
</script>
</body>
</html>
"""


def scene_html(commands: list[bytes], title: str = "gid_pin playback") -> str:
    """An HTML page that replays the recorded meshcat commands in order, with the viewer inlined."""
    encoded = "[" + ",".join(f'"{base64.b64encode(c).decode()}"' for c in commands) + "]"
    return HTML_TEMPLATE.format(title=title, js=_viewer_js(), commands=encoded)


def export_html(
    robot: RobotModel,
    t: np.ndarray,
    q: np.ndarray,
    q_r: np.ndarray,
    path: str | os.PathLike,
    fps: float = 30.0,
    t_span: tuple[float, float] | None = None,
    title: str = "gid_pin playback",
    task: tuple[np.ndarray, np.ndarray] | None = None,
) -> Frames:
    """Write one self-contained HTML file that plays the run (joint coordinates q, q_r per logged row t; q_r None:
    no ghost).  ``task``: a task run's (x_r, x), rows x 3 [m]: the path, the trace and the moving target are drawn.

    Returns the frames it holds.  The file is written whole (temporary name, then rename).
    """
    frames = playback_frames(t, fps, t_span)
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    scene = ArmScene(robot, vis, ghost=q_r is not None)
    scene.frame_camera([robot.configuration(q[r]) for r in frames.rows[:: max(1, len(frames.rows) // 50)]],
                       None if task is None else task[0])  # fmt: skip
    if task is not None:
        scene.draw_task(*task)
    first = frames.rows[0]
    scene.display(robot.configuration(q[first]), None if q_r is None else robot.configuration(q_r[first]))
    anim = scene.animation(q, q_r, frames, None if task is None else task[0])
    vis.set_animation(anim, play=True, repetitions=1000)
    atomic_write(Path(path), scene_html(window.commands, title))
    return frames


__all__ = ["ArmScene", "Frames", "RecordingWindow", "check_meshes", "export_html", "playback_frames", "scene_html",
           "visual_model"]  # fmt: skip
