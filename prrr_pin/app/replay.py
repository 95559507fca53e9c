"""Browser replay with meshcat: the robot's URDF visuals (a free-flyer base moving with them),
the desired path, the end effector's (or the centre of mass's) actual trace and a frame marker
at the end effector, animated at real-time speed; with a collision limit, its obstacles and the
segment between the closest pair's witness points; with contacts, where each frame is held.

One scene serves two viewers: :func:`write_html` keeps meshcat's commands and writes them into a
standalone page that opens from disk; :func:`show` sends them to a running meshcat server
(:mod:`prrr_pin.app.server`). Either page has meshcat's animation controls (play, pause, scrub).
"""

from __future__ import annotations

import base64
import html
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path
from typing import Any, BinaryIO

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import zmq

from ..errors import PrrrPinError
from ..robot import Robot
from ..schema import AXES
from ..step.limits.collision import Body, CollisionLimit
from ..step.loop import chunks
from ..step.paths import PosesAlong, poses_along, task_paths
from ..step.recording import Recording
from ..step.state import KinematicState
from .packing import Float32Buffer, packb, pieces
from .results import write_whole
from .shown import evenly

FPS = 30  #: animation frames per second of motion
MAX_PATH_POINTS = 2000  #: points of each drawn path line
TRACE_COLORS = (0xE67E22, 0x8E44AD, 0x16A085, 0xC0392B)  #: actual trace of run 0, 1, ...
DESIRED_COLOR = 0x222222
GHOST_OPACITY = 0.35  #: robots after the first one are drawn translucent
OBSTACLE_COLOR, OBSTACLE_OPACITY = 0x7F8C8D, 0.55
CLOSEST_COLOR = 0xE74C3C  #: the closest pair's segment
CONTACT_COLOR, CONTACT_RADIUS = 0xC0392B, 0.025  #: a held frame's marker, a sphere [m]
PLANE_SIZE, PLANE_OPACITY = 1.5, 0.2  #: [m] the side of the square drawn for a half-space
FOV_DEG = 75.0  #: vertical field of view of meshcat's default camera
#: frames whose joints' 4x4 poses are made at a time (0.6 MB on the PRRR, 5 MB on Talos)
POSE_FRAMES = 1024
READY_FLAG = "replayReady"  #: ``window.replayReady`` is true once the page has run every command


def _meshcat_visualizer() -> type:
    """Pinocchio's MeshcatVisualizer. Its package imports every visualizer it has, and the viser
    one imports trimesh (0.4 s) before it looks for viser: where viser is missing, that
    visualizer cannot work either way, and trimesh is held back for the import."""
    held = "trimesh" not in sys.modules and find_spec("viser") is None
    if held:
        sys.modules["trimesh"] = None  # type: ignore[assignment]  # `import trimesh` fails
    try:
        from pinocchio.visualize import MeshcatVisualizer
    finally:
        if held:
            del sys.modules["trimesh"]
    return MeshcatVisualizer


MeshcatVisualizer = _meshcat_visualizer()


class ReplayError(PrrrPinError, RuntimeError):
    """A scene that cannot be sent or written; the message is one line for the user."""


@dataclass
class ReplayRun:
    """One recorded run to show: its label, its robot and its arrays."""

    label: str
    robot: Robot
    recording: Recording
    frame_id: int  #: the frame marked
    collision: CollisionLimit | None = None  #: its obstacles and closest pair are drawn

    @property
    def task_axes(self) -> set[str]:
        """The world axes of its tasks that are points (the camera looks across them)."""
        return {AXES[i] for view, _ in self.recording.tasks for i in view.axes}


def frame_steps(t: np.ndarray, fps: float = FPS) -> np.ndarray:
    """Indices into ``t`` [s] of the samples shown at ``fps`` frames per second, the last
    sample always included."""
    times = np.arange(0.0, t[-1] - t[0], 1.0 / fps) + t[0]
    steps = np.minimum(np.searchsorted(t, times - 1e-9), len(t) - 1)
    return np.unique(np.append(steps, len(t) - 1))


def node_name(label: str) -> str:
    """A meshcat path element for a run label (no slashes, no spaces)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", label) or "run"


class CommandLog:
    """Stands in for meshcat's viewer window: keeps each command, lowered, instead of sending
    (packed as the page is written: :func:`~prrr_pin.app.packing.pieces`)."""

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, command: object) -> None:
        self.commands.append(command.lower())  # type: ignore[attr-defined]


class _ServerWindow:
    """meshcat's viewer window for a server that is known to run: each request times out
    instead of hanging (meshcat's own window waits forever for a server that is gone)."""

    def __init__(self, zmq_url: str, timeout_s: float):
        self._socket = zmq.Context.instance().socket(zmq.REQ)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.setsockopt(zmq.RCVTIMEO, int(timeout_s * 1000))
        self._socket.setsockopt(zmq.SNDTIMEO, int(timeout_s * 1000))
        self._socket.connect(zmq_url)
        self.zmq_url = zmq_url

    def send(self, command: object) -> None:
        data = command.lower()  # type: ignore[attr-defined]
        try:
            self._socket.send_multipart(
                [data["type"].encode(), data["path"].encode(), packb(data)]
            )
            self._socket.recv()
        except zmq.Again:
            raise ReplayError(f"meshcat server at {self.zmq_url} does not answer") from None

    def close(self) -> None:
        self._socket.close()


def _line(points: np.ndarray, color: int) -> mg.Line:
    geometry = mg.PointsGeometry(points.T.astype(np.float32))
    return mg.Line(geometry, mg.LineBasicMaterial(color=color))


def _view_direction(task_axes: set[str]) -> np.ndarray:
    """Unit vector from the scene's centre towards the camera: normal to a planar task's plane
    (tilted up a little so the floor grid reads), an oblique view otherwise."""
    free = [a for a in ("x", "y", "z") if a not in task_axes]
    if len(free) == 1:
        normal = -np.eye(3)[("x", "y", "z").index(free[0])]
        tilt = np.array([0.0, -0.4, 0.0]) if free == ["z"] else np.array([0.0, 0.0, 0.4])
        u = normal + tilt
    else:
        u = np.array([1.0, -1.2, 0.8])
    return u / np.linalg.norm(u)


def _set_camera(vis: meshcat.Visualizer, points: np.ndarray, task_axes: set[str]) -> None:
    """Frame the bounding box of ``points`` (n, 3) [m] in meshcat's default camera.

    meshcat 0.3.2's orbit controls always look at the world origin (Pinocchio's camera setters
    fail against it), so the scene, its grid and its axes move to put the box's centre there.
    The camera's position is a property of ``/Cameras/default/rotated/<object>``, whose frame is
    meshcat's world turned y-up: world (x, y, z) is (x, -z, y) there."""
    low, high = points.min(axis=0), points.max(axis=0)
    radius = max(float(np.max(high - low)) / 2.0, 0.25)
    shift = np.eye(4)
    shift[:3, 3] = -(low + high) / 2.0
    for node in ("", "/Grid", "/Axes"):  # "" is /meshcat, the root of everything drawn
        (vis[node] if node else vis).set_transform(shift)
    distance = 1.2 * radius / np.tan(np.radians(FOV_DEG / 2)) + 0.5  # fits with a margin
    u = _view_direction(task_axes) * distance
    vis["/Cameras/default/rotated/<object>"].set_property("position", [u[0], u[2], -u[1]])


@dataclass
class _DrawnRun:
    root: str  #: the run's node under /meshcat
    #: (frames, 7) world pose of each animated node, by its path, one frame per shown sample
    #: (:func:`pose_tracks`)
    poses: dict[str, np.ndarray]
    #: (n, 3) what the camera must frame: paths, the joint origins' box and obstacles' centres [m]
    points: np.ndarray
    #: (frames, 3) the scale of the nodes that have one, by path
    scales: dict[str, np.ndarray] = field(default_factory=dict)


def _material(opacity: float = OBSTACLE_OPACITY) -> mg.MeshLambertMaterial:
    return mg.MeshLambertMaterial(color=OBSTACLE_COLOR, opacity=opacity, transparent=True)


def _along_y_to_z(pose: np.ndarray) -> np.ndarray:
    """``pose`` with meshcat's cylinder axis (y) turned onto the shape's own z."""
    turn = np.eye(4)
    turn[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    return pose @ turn


def _draw_obstacle(vis: meshcat.Visualizer, node: str, body: Body) -> None:
    """An obstacle of the scene as meshcat draws it, at its pose: a half-space as a square of
    its plane (PLANE_SIZE across, about its point nearest the world's origin), a convex body
    as its hull."""
    p, pose = body.parameters, body.placement
    if body.kind == "sphere":
        vis[node].set_object(mg.Sphere(p[0]), _material())
    elif body.kind == "box":
        vis[node].set_object(mg.Box(p), _material())
    elif body.kind in ("cylinder", "capsule"):
        vis[node].set_object(mg.Cylinder(p[1], p[0]), _material())
        if body.kind == "capsule":
            for end, z in (("top", 0.5 * p[1]), ("bottom", -0.5 * p[1])):
                shift = np.eye(4)
                shift[2, 3] = z
                vis[f"{node}_{end}"].set_object(mg.Sphere(p[0]), _material())
                vis[f"{node}_{end}"].set_transform(pose @ shift)
        pose = _along_y_to_z(pose)
    elif body.kind == "halfspace":
        n = p[:3]
        vis[node].set_object(mg.Box([PLANE_SIZE, PLANE_SIZE, 0.002]), _material(PLANE_OPACITY))
        pose = np.eye(4)
        pose[:3, :3] = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), n).matrix()
        pose[:3, 3] = p[3] * n
    else:  # convex: its hull
        from scipy.spatial import ConvexHull

        points = p.reshape(-1, 3)
        hull = ConvexHull(points)
        vis[node].set_object(mg.TriangularMeshGeometry(points, hull.simplices), _material())
    vis[node].set_transform(pose)


def _closest_segment(run: ReplayRun, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """((F, 4, 4) poses, (F, 3) scales) of a unit cylinder along y drawn from the closest
    pair's witness point on a to the one on b at the shown samples ``steps``."""
    assert run.collision is not None
    state = KinematicState(run.robot)
    poses, scales = np.tile(np.eye(4), (len(steps), 1, 1)), np.ones((len(steps), 3))
    y = np.array([0.0, 1.0, 0.0])
    for f, k in enumerate(steps):
        d, p_a, p_b, _ = run.collision.witnesses(state.update(run.recording.q[k]))
        r = int(np.argmin(d))
        gap = p_b[r] - p_a[r]
        length = float(np.linalg.norm(gap))
        if length > 1e-9:
            poses[f, :3, :3] = pin.Quaternion.FromTwoVectors(y, gap / length).matrix()
        poses[f, :3, 3] = 0.5 * (p_a[r] + p_b[r])
        scales[f, 1] = max(length, 1e-6)
    return poses, scales


def _rgb(color: int) -> list[float]:
    return [((color >> shift) & 0xFF) / 255 for shift in (16, 8, 0)]


def _draw_run(vis: meshcat.Visualizer, i: int, run: ReplayRun) -> _DrawnRun:
    """Run ``i``'s robot at its start, its paths and its frame marker."""
    root, rec = node_name(run.label), run.recording
    trace_color = TRACE_COLORS[i % len(TRACE_COLORS)]
    visual = run.robot.visual_model()
    viz = MeshcatVisualizer(run.robot.model, None, visual)
    viz.initViewer(viewer=vis)
    ghost = None if i == 0 else [*_rgb(trace_color), GHOST_OPACITY]
    viz.loadViewerModel(rootNodeName=f"{root}/robot", visual_color=ghost)
    viz.display(rec.q[0])
    along = poses_along(run.robot)
    paths = task_paths(rec, along, evenly(len(rec.t), MAX_PATH_POINTS))
    for n, path in enumerate(paths):  # the first task's lines are "desired" and "actual"
        name = "" if n == 0 else f"_{path.index}"
        vis[f"{root}/desired{name}"].set_object(_line(path.desired, DESIRED_COLOR))
        vis[f"{root}/actual{name}"].set_object(_line(path.actual, trace_color))
    vis[f"{root}/ee_frame"].set_object(mg.triad(0.15))
    vis[f"{root}/ee_frame"].set_transform(run.robot.frame_pose(rec.q[0], run.frame_id))
    names = [vis.path.append(viz.getViewerNodeName(g, pin.GeometryType.VISUAL)).lower()
             for g in visual.geometryObjects]
    visuals, marker, joint_box = _poses(run, visual, frame_steps(rec.t), along)
    poses = dict(zip(names, visuals, strict=True))
    poses[vis.path.append(f"{root}/ee_frame").lower()] = marker
    lines = [line for path in paths for line in (path.actual, path.desired)]
    scales, framed = {}, [*lines, joint_box]
    if rec.contacts is not None:  # where each held frame is held: its place at the start
        for name in rec.contacts.contact_frames:
            held = f"{root}/contacts/{node_name(str(name))}"
            vis[held].set_object(mg.Sphere(CONTACT_RADIUS),
                                 mg.MeshLambertMaterial(color=CONTACT_COLOR))
            vis[held].set_transform(run.robot.frame_pose(rec.q[0],
                                                         run.robot.frame_id(str(name))))
    if run.collision is not None:
        for body in run.collision.obstacles():
            _draw_obstacle(vis, f"{root}/obstacles/{node_name(body.name)}", body)
            if body.kind != "halfspace":  # the camera frames the bodies of the scene too
                framed.append(body.placement[None, :3, 3])
        segment = f"{root}/closest_pair"
        vis[segment].set_object(mg.Cylinder(1.0, 0.006),
                                mg.MeshLambertMaterial(color=CLOSEST_COLOR))
        path = vis.path.append(segment).lower()
        segments, scales[path] = _closest_segment(run, frame_steps(rec.t))
        poses[path] = pose_tracks(segments)
    return _DrawnRun(root, poses, np.vstack(framed), scales)


def _poses(
    run: ReplayRun, visual: pin.GeometryModel, steps: np.ndarray, along: PosesAlong
) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """World poses at the recorded samples ``steps`` (F of them), one forward kinematics each
    (``along``), :data:`POSE_FRAMES` at a time (a long run's frames are never all 4x4
    matrices):
    (F, 7) tracks (:func:`pose_tracks`) of each of the G visuals, its joint's pose times its
    own placement (the rotation and position Pinocchio's MeshcatVisualizer.display sets: the
    tracks carry no scale, the mesh scale set with the first pose stays); (F, 7) of the task
    frame; (2, 3) the corners of the box of the joint origins [m] (what the camera frames)."""
    q = run.recording.q
    visuals = [np.empty((len(steps), 7), np.float32) for _ in visual.geometryObjects]
    marker = np.empty((len(steps), 7), np.float32)
    corners = []
    for frames in chunks(len(steps), POSE_FRAMES):
        joints, frame, _ = along(q[steps[frames]], run.frame_id)
        for g, geometry in enumerate(visual.geometryObjects):
            visuals[g][frames] = pose_tracks(joints[:, geometry.parentJoint]
                                             @ geometry.placement.homogeneous)
        marker[frames] = pose_tracks(frame)
        origins = joints[:, :, :3, 3].reshape(-1, 3)
        corners += [origins.min(axis=0), origins.max(axis=0)]
    box = np.array(corners)
    return visuals, marker, np.array([box.min(axis=0), box.max(axis=0)])


def pose_tracks(M: np.ndarray) -> np.ndarray:
    """(F, 7) float32 rows [x, y, z, qx, qy, qz, qw] of (F, 4, 4) transforms: the position and
    :func:`quaternions` tracks, as three.js keeps them (a tenth of the matrices' memory)."""
    out = np.empty((len(M), 7), np.float32)
    out[:, :3] = M[:, :3, 3]
    out[:, 3:] = quaternions(M)
    return out


def quaternions(M: np.ndarray) -> np.ndarray:
    """(F, 4) quaternions [x, y, z, w] of (F, 4, 4) transforms, as meshcat's
    ``quaternion_from_matrix`` gives them one at a time: the eigenvector of its K matrix with
    the largest eigenvalue, w >= 0 (so a scaled mesh's matrix is handled as meshcat handles it)."""
    m00, m01, m02 = M[:, 0, 0], M[:, 0, 1], M[:, 0, 2]
    m10, m11, m12 = M[:, 1, 0], M[:, 1, 1], M[:, 1, 2]
    m20, m21, m22 = M[:, 2, 0], M[:, 2, 1], M[:, 2, 2]
    K = np.zeros((len(M), 4, 4))
    K[:, 0, 0], K[:, 1, 1], K[:, 2, 2] = m00 - m11 - m22, m11 - m00 - m22, m22 - m00 - m11
    K[:, 3, 3] = m00 + m11 + m22
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = m01 + m10, m02 + m20, m12 + m21
    K[:, 3, 0], K[:, 3, 1], K[:, 3, 2] = m21 - m12, m02 - m20, m10 - m01
    w, V = np.linalg.eigh(K / 3.0)  # the lower triangle, as meshcat reads it
    q = V[np.arange(len(M)), :, np.argmax(w, axis=1)][:, [3, 0, 1, 2]]  # (w, x, y, z)
    q[q[:, 0] < 0.0] *= -1.0
    return q[:, [1, 2, 3, 0]]


def _track(name: str, kind: str, values: np.ndarray) -> dict[str, object]:
    """A three.js keyframe track of one value per frame, as flat float32 arrays (what
    three.js keeps anyway): one packed buffer each, where meshcat's Animation packs a
    dictionary per key (0.5 ms a frame for the PRRR's seven nodes); the floats are copied
    only as the page is written."""
    return {"name": f".{name}", "type": kind,
            "times": Float32Buffer(np.arange(len(values), dtype=np.float32)),
            "values": Float32Buffer(values)}


class _Animation:
    """The runs' animation as meshcat's set_animation command takes it: per node, a clip of
    position and quaternion tracks, frame k at k / FPS seconds."""

    def __init__(self, poses: dict[str, np.ndarray], scales: dict[str, np.ndarray]):
        self.poses = poses  #: (frames, 7) per node path (:func:`pose_tracks`)
        self.scales = scales  #: (frames, 3) per node path that has a scale track

    def lower(self) -> list[dict[str, object]]:
        clips = []
        for path, pose in self.poses.items():
            tracks = [_track("position", "vector3", pose[:, :3]),
                      _track("quaternion", "quaternion", pose[:, 3:])]
            if path in self.scales:
                tracks.append(_track("scale", "vector3", self.scales[path]))
            clips.append({"path": path, "clip": {"fps": FPS, "name": "default",
                                                 "tracks": tracks}})
        return clips


def _animation(drawn: list[_DrawnRun]) -> _Animation:
    """The runs' animation, frame k at k / FPS seconds; a run that ends first holds its last
    pose."""
    frames = max(len(M) for d in drawn for M in d.poses.values())

    def held(M: np.ndarray) -> np.ndarray:
        if len(M) == frames:
            return M
        return np.concatenate([M, np.repeat(M[-1:], frames - len(M), axis=0)])

    return _Animation({path: held(M) for d in drawn for path, M in d.poses.items()},
                      {path: held(S) for d in drawn for path, S in d.scales.items()})


def load_scene(vis: meshcat.Visualizer, runs: Sequence[ReplayRun], loop: bool = False) -> None:
    """Draw the runs into ``vis`` and give it their animation, which starts playing at once
    (once, or over and over with ``loop``).

    Per run, under ``/meshcat/<label>/``: ``robot`` (Pinocchio's MeshcatVisualizer of the URDF
    visuals; translucent after the first run), ``desired`` and ``actual`` path lines of each
    task that is a point on world axes (``desired_<i>`` for task i after the first),
    ``ee_frame``, a triad at the marked frame, and with a collision limit ``obstacles/<name>``
    and ``closest_pair``, the segment between the closest pair's witness points (meshcat's
    scene controls hide either)."""
    drawn = [_draw_run(vis, i, run) for i, run in enumerate(runs)]
    task_axes = set().union(*(run.task_axes for run in runs))
    _set_camera(vis, np.vstack([d.points for d in drawn]), task_axes)
    vis.set_animation(_animation(drawn), play=True, repetitions=np.inf if loop else 1)


def show(zmq_url: str, runs: Sequence[ReplayRun], loop: bool, timeout_s: float = 10.0) -> None:
    """Send the scene of ``runs`` to the meshcat server at ``zmq_url``."""
    window = _ServerWindow(zmq_url, timeout_s)
    try:
        load_scene(meshcat.Visualizer(window=window), runs, loop)
    finally:
        window.close()


def write_html(path: str | Path, runs: Sequence[ReplayRun], title: str) -> int:
    """Write the scene of ``runs`` as one standalone HTML page; returns its size [bytes].

    The page sets ``window.replayReady`` after it has applied every command, so a test (or a
    script) can tell when the scene is complete."""
    log = CommandLog()
    load_scene(meshcat.Visualizer(window=log), runs)
    path = Path(path)
    write_whole(path, lambda f: _page(f, title, runs, log.commands))
    return path.stat().st_size


def _legend(runs: Sequence[ReplayRun]) -> str:
    rows = [f'<span style="color:#{DESIRED_COLOR:06x}">&#9473;</span> desired path']
    for i, run in enumerate(runs):
        color = TRACE_COLORS[i % len(TRACE_COLORS)]
        robot = "" if i == 0 else " (translucent arm)"
        path = next((view for view, _ in run.recording.tasks if view.axes), None)
        traced = "centre-of-mass trace" if path is not None and path.com else "end-effector trace"
        rows.append(
            f'<span style="color:#{color:06x}">&#9473;</span>'
            f" {html.escape(run.label)}: {traced}{robot}"
        )
    if any(run.recording.contacts is not None for run in runs):
        rows.append(f'<span style="color:#{CONTACT_COLOR:06x}">&#9679;</span> held frames')
    if any(run.collision is not None for run in runs):
        rows.append(f'<span style="color:#{CLOSEST_COLOR:06x}">&#9473;</span> closest pair '
                    f'(obstacles grey)')
    return "<br>".join(rows)


def _page(out: BinaryIO, title: str, runs: Sequence[ReplayRun],
          commands: list[dict[str, Any]]) -> None:
    """The page into ``out``, each command packed and base64-encoded as it is written, a
    slice at a time (a long run's animation is tens of MB: never a copy of it whole)."""
    viewer_js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text()
    head, tail = _PAGE.format(title=html.escape(title), legend=_legend(runs),
                              viewer_js=viewer_js, ready=READY_FLAG).split(_COMMANDS)
    out.write(head.encode())
    for i, command in enumerate(commands):
        out.write(b'"')
        _write_base64(out, pieces(command))
        out.write(b'",\n' if i < len(commands) - 1 else b'"')
    out.write(tail.encode())


_BASE64_SLICE = 3 << 18  #: bytes of a command encoded at a time (768 KiB, a multiple of 3)


def _write_base64(out: BinaryIO, data: Iterable[bytes | memoryview]) -> None:
    """The base64 of the pieces ``data`` together, encoded whole 3-byte groups at a time (so
    no padding inside), at most :data:`_BASE64_SLICE` bytes at once."""
    pending = bytearray()
    for piece in data:
        pending += piece
        while len(pending) >= _BASE64_SLICE:
            out.write(base64.b64encode(pending[:_BASE64_SLICE]))
            del pending[:_BASE64_SLICE]
    out.write(base64.b64encode(pending))


_COMMANDS = "@COMMANDS@"  #: where the page's commands go
_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#caption {{ position: absolute; left: 8px; top: 8px; padding: 6px 10px; font: 13px sans-serif;
  background: rgba(255, 255, 255, 0.85); border-radius: 4px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="caption"><b>{title}</b><br>{legend}</div>
<script>{viewer_js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
const commands = [
@COMMANDS@
];
for (const c of commands) {{
  viewer.handle_command_bytearray(Uint8Array.from(atob(c), ch => ch.charCodeAt(0)));
}}
window.{ready} = true;
</script>
</body>
</html>
"""
