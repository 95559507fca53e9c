"""replay.html: the scene's commands against the run (paper's closed-form kinematics as the
oracle), then the page itself in headless Chromium: the arm, its motion and the path are drawn."""

from __future__ import annotations

import base64
import os
import re
import subprocess
import sys
from importlib.util import find_spec
from pathlib import Path

import meshcat
import meshcat.path
import numpy as np
import pytest
import umsgpack
from conftest import (
    ELBOW_HELD,
    PRRR_URDF,
    Q_START,
    changed_pixels,
    lowest_corner,
    meshcat_command,
    paper_fk,
    screenshot,
)
from meshcat.transformations import quaternion_from_matrix
from PIL import Image
from pinocchio.visualize import MeshcatVisualizer

from prrr_pin.app import replay
from prrr_pin.app.outputs import replay_run
from prrr_pin.app.packing import packb
from prrr_pin.app.replay import (
    FPS,
    READY_FLAG,
    CommandLog,
    ReplayRun,
    frame_steps,
    load_scene,
    node_name,
    quaternions,
    write_html,
)
from prrr_pin.config import parse_config
from prrr_pin.experiment import build

ROOT_NODE = "/meshcat/short_run"  # node_name("short run")
VISUALS = ("world_0", "carriage_0", "link1_0", "link2_0", "link3_0", "ee_0")


def short_run(label: str = "short run", K: float = 10.0) -> ReplayRun:
    """3 s of the paper's circle (about half of it) with the drift-corrected QP."""
    config = parse_config(
        {
            "robot": {"urdf": str(PRRR_URDF), "q0": Q_START.tolist()},
            "ik": {"method": "drift_qp", "K": K},
            "trajectory": {"type": "paper_circle", "dt": 0.002, "duration": 3.0},
        },
        "test",
    )
    exp = build(config)
    return replay_run(label, exp, exp.run())


@pytest.fixture(scope="module")
def run() -> ReplayRun:
    return short_run()


@pytest.fixture(scope="module")
def page_file(run: ReplayRun, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    write_html(path, [run], "short run")
    return path


def commands(page_file: Path) -> list[dict]:
    """The meshcat commands a page applies, decoded."""
    text = page_file.read_text()
    block = text[text.index("const commands = [") :]
    packed = re.findall(r'^"([A-Za-z0-9+/=]+)",?$', block, re.MULTILINE)
    return [umsgpack.unpackb(base64.b64decode(p)) for p in packed]


def decoded(log: CommandLog) -> list[dict]:
    """The commands a log kept, packed and decoded as the page's viewer receives them."""
    return [umsgpack.unpackb(packb(command)) for command in log.commands]


def line_points(command: dict) -> np.ndarray:
    array = command["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    return np.frombuffer(array.data, dtype=np.float32).reshape(-1, 3)


def test_frame_steps_sample_at_30_fps_and_keep_the_last_sample() -> None:
    t = np.arange(1001) * 0.001  # 1 s at 1 kHz
    steps = frame_steps(t)
    assert steps[0] == 0 and steps[-1] == 1000 and len(steps) == 31
    np.testing.assert_allclose(np.diff(t[steps]), 1 / FPS, atol=0.001)
    assert list(frame_steps(np.array([0.0]))) == [0]


def test_node_names_have_no_separators() -> None:
    assert node_name("short run") == "short_run"
    assert node_name("a/b c") == "a_b_c"
    assert node_name("") == "run"


def test_page_draws_robot_paths_and_frame_marker(run: ReplayRun, page_file: Path) -> None:
    cmds = commands(page_file)
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    for name in VISUALS:
        assert f"{ROOT_NODE}/robot/visuals/{name}" in objects
    assert not [p for p in objects if "/collisions/" in p]  # visuals only
    rec = run.recording
    desired = line_points(objects[f"{ROOT_NODE}/desired"])
    actual = line_points(objects[f"{ROOT_NODE}/actual"])
    assert len(desired) == len(actual) == len(rec.t)  # 1501 samples, under the 2000 cap
    # the paper's plane is the URDF's x-z plane: y stays 0
    np.testing.assert_allclose(desired[:, [0, 2]], rec.x_des, atol=1e-6)
    np.testing.assert_allclose(desired[:, 1], 0.0, atol=1e-6)
    # the trace is the forward kinematics of the recorded q (ERRATA eq. 14, not Pinocchio)
    fk = np.array([paper_fk(q) for q in rec.q])
    np.testing.assert_allclose(actual[:, [0, 2]], fk, atol=1e-5)
    assert f"{ROOT_NODE}/ee_frame" in objects


def test_each_task_that_is_a_point_draws_its_paths(tmp_path: Path) -> None:
    """A second frame-position task (the elbow link2 held at its start height) gets its own
    desired and actual lines, named by its index; its desired line is the actual one less its
    recorded error: the start height, held."""
    exp = build(parse_config(ELBOW_HELD, "test"))
    run = replay_run("two points", exp, exp.run())
    page = tmp_path / "replay.html"
    write_html(page, [run], "two points")
    objects = {c["path"]: c for c in commands(page) if c["type"] == "set_object"}
    root = "/meshcat/two_points"
    assert {f"{root}/desired", f"{root}/actual", f"{root}/desired_1", f"{root}/actual_1"} <= set(
        objects)
    held = line_points(objects[f"{root}/desired_1"])
    start = exp.robot.frame_pose(exp.q0, exp.robot.frame_id("link2"))[2, 3]
    np.testing.assert_allclose(held[:, 2], start, atol=1e-6)
    moved = line_points(objects[f"{root}/actual_1"])
    assert np.abs(moved[:, 2] - start).max() > 1e-4  # the soft task yields to the hand's


def test_animation_plays_the_run_at_real_time_speed(run: ReplayRun, page_file: Path) -> None:
    (anim,) = [c for c in commands(page_file) if c["type"] == "set_animation"]
    assert anim["options"]["play"] is True
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert {f"{ROOT_NODE}/robot/visuals/{n}" for n in VISUALS} <= set(clips)
    rec, steps = run.recording, frame_steps(run.recording.t)
    ee = {track["name"]: track for track in clips[f"{ROOT_NODE}/ee_frame"]["tracks"]}
    assert clips[f"{ROOT_NODE}/ee_frame"]["fps"] == FPS
    times, positions, turns = (floats(ee[name][key]) for name, key in (
        (".position", "times"), (".position", "values"), (".quaternion", "values")))
    np.testing.assert_array_equal(times, np.arange(len(steps)))
    assert times[-1] / FPS == pytest.approx(rec.t[-1], abs=1 / FPS)  # real time
    positions, turns = positions.reshape(-1, 3), turns.reshape(-1, 4)
    for frame in (0, len(steps) // 2, len(steps) - 1):
        # float32, as three.js keeps track values: 1e-7 of the arm's reach
        np.testing.assert_allclose(positions[frame, [0, 2]], paper_fk(rec.q[steps[frame]]),
                                   atol=1e-6)
        # the quaternion of the marker's pose, as meshcat computes it for one matrix
        pose = run.robot.frame_pose(rec.q[steps[frame]], run.frame_id)
        w, x, y, z = quaternion_from_matrix(pose)
        np.testing.assert_allclose(turns[frame], [x, y, z, w], atol=1e-6)


class Recorder:
    """Stands in for meshcat's viewer under Pinocchio's MeshcatVisualizer: ``poses[path]`` is
    the transform last set on the node at ``path``."""

    def __init__(self, path: meshcat.path.Path, poses: dict[str, np.ndarray]):
        self.path, self.poses = path, poses

    def __getitem__(self, name: str) -> Recorder:
        return Recorder(self.path.append(name), self.poses)

    def set_transform(self, matrix: np.ndarray) -> None:
        self.poses[self.path.lower()] = np.array(matrix, dtype=float)


@pytest.mark.parametrize("at_a_time", [None, 7])  # the frames' poses in one piece, and by 7
def test_the_arm_moves_as_pinocchios_visualizer_places_it(at_a_time, monkeypatch) -> None:
    """Every visual's track, at sampled frames, is the pose Pinocchio's MeshcatVisualizer
    sets for that sample's q (one visual given a mesh scale, which that pose carries and the
    tracks leave to the first pose: a scaled matrix gives meshcat the same quaternion); the
    poses from the core's loop."""
    if at_a_time is not None:
        monkeypatch.setattr(replay, "POSE_FRAMES", at_a_time)
    run = short_run()
    visual = run.robot.visual_model()
    visual.geometryObjects[2].meshScale = np.array([2.0, 1.0, 0.5])
    log = CommandLog()
    load_scene(meshcat.Visualizer(window=log), [run])
    (anim,) = [c for c in decoded(log) if c["type"] == "set_animation"]
    tracks = {a["path"]: {t["name"]: floats(t["values"]) for t in a["clip"]["tracks"]}
              for a in anim["animations"]}
    vis = meshcat.Visualizer(window=CommandLog())
    viz = MeshcatVisualizer(run.robot.model, None, visual)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName="short_run/robot")
    poses: dict[str, np.ndarray] = {}
    viz.viewer = Recorder(vis.path, poses)
    steps = frame_steps(run.recording.t)
    for frame in (0, len(steps) // 3, len(steps) - 1):
        viz.display(run.recording.q[steps[frame]])
        assert {f"{ROOT_NODE}/robot/visuals/{name}" for name in VISUALS} == set(poses)
        for path, pose in poses.items():
            x, y, z, w = tracks[path][".quaternion"].reshape(-1, 4)[frame]
            np.testing.assert_allclose(tracks[path][".position"].reshape(-1, 3)[frame],
                                       pose[:3, 3], atol=1e-6)
            np.testing.assert_allclose([w, x, y, z], quaternion_from_matrix(pose), atol=1e-6)


@pytest.mark.skipif(find_spec("viser") is not None, reason="viser is installed")
def test_the_replay_takes_pinocchios_meshcat_visualizer_without_trimesh() -> None:
    """Pinocchio's viser visualizer, unusable without viser, would import trimesh for nothing;
    trimesh is still importable after."""
    code = ("import sys; import prrr_pin.app.replay; held = 'trimesh' in sys.modules; "
            "import trimesh; print(held, 'trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["False", "True"]


def test_a_command_is_written_into_the_page_a_slice_at_a_time(run, page_file, tmp_path,
                                                              monkeypatch) -> None:
    """Base64 of whole 3-byte groups, slice after slice, is the command's base64: the page's
    commands decode to those of the command encoded in one piece (meshcat's uuids aside: a
    page drawn again draws new ones)."""
    monkeypatch.setattr(replay, "_BASE64_SLICE", 3 * 5)
    sliced = tmp_path / "sliced.html"
    write_html(sliced, [run], "short run")
    assert _without_uuids(commands(sliced)) == _without_uuids(commands(page_file))


def _without_uuids(value: object) -> object:
    uuid = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")
    if isinstance(value, dict):
        return {k: _without_uuids(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_without_uuids(v) for v in value]
    return "uuid" if isinstance(value, str) and uuid.match(value) else value


def floats(packed: umsgpack.Ext) -> np.ndarray:
    """A track's array as the page's msgpack decoder reads it: ext type 0x17, Float32Array."""
    assert packed.type == 0x17
    return np.frombuffer(packed.data, dtype=np.float32)


def test_quaternions_are_meshcats_for_rotations_and_a_scaled_mesh() -> None:
    rng = np.random.default_rng(3)
    M = np.tile(np.eye(4), (40, 1, 1))
    for k in range(40):
        Q = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        M[k, :3, :3] = Q * np.sign(np.linalg.det(Q))  # a rotation
    M[::3, :3, :3] *= np.array([0.5, 2.0, 1.0])  # a mesh scale in the transform
    got = quaternions(M)
    for k in range(40):
        w, x, y, z = quaternion_from_matrix(M[k])
        np.testing.assert_allclose(got[k], [x, y, z, w], atol=1e-12)


def test_loop_repeats_the_animation_without_end(run: ReplayRun) -> None:
    log = CommandLog()
    load_scene(meshcat.Visualizer(window=log), [run], loop=True)
    (anim,) = [c for c in decoded(log) if c["type"] == "set_animation"]
    assert anim["options"] == {"play": True, "repetitions": np.inf}


def test_page_is_standalone_and_small(page_file: Path) -> None:
    text = page_file.read_text()
    assert "<script src" not in text and "http" not in text.split("<script>")[0]
    assert f"window.{READY_FLAG} = true" in text
    assert page_file.stat().st_size < 1.5e6  # meshcat's viewer (0.85 MB) and the scene


def test_second_run_is_drawn_as_a_translucent_arm(run: ReplayRun, tmp_path: Path) -> None:
    other = short_run("open loop", K=0.0)
    path = tmp_path / "both.html"
    write_html(path, [run, other], "both")
    objects = {c["path"]: c for c in commands(path) if c["type"] == "set_object"}
    first = objects[f"{ROOT_NODE}/robot/visuals/link1_0"]["object"]["materials"][0]
    second = objects["/meshcat/open_loop/robot/visuals/link1_0"]["object"]["materials"][0]
    assert not first["transparent"] and first["opacity"] == 1.0
    assert second["transparent"] and second["opacity"] == pytest.approx(0.35)
    assert "/meshcat/open_loop/actual" in objects and "/meshcat/open_loop/desired" in objects


# -- in the browser ------------------------------------------------------------------------
# Thresholds: a third of what this scene measured at 800x600, the same in repeated runs (arm
# 14871 changed pixels, start against end 11425, the desired path, a 1-pixel line, 743): far
# above the zero of an object that is not drawn, far below what a drawn one gives.
ARM_PIXELS, MOTION_PIXELS, PATH_PIXELS = 4900, 3800, 240


@pytest.fixture()
def page(browser, page_file: Path):
    page = browser.new_page(viewport={"width": 800, "height": 600})
    page.goto(page_file.as_uri())
    page.wait_for_function(f"window.{READY_FLAG} === true", timeout=30_000)
    page.evaluate("viewer.animator.pause(); viewer.animator.seek(0)")
    yield page
    page.close()


def test_empty_scene_is_rendered_not_blank(page) -> None:
    """Without WebGL the page never sets its flag (the viewer throws); with it, the scene
    without our objects still shows meshcat's gradient background and grid."""
    meshcat_command(page, "/meshcat", "visible", False)
    empty = screenshot(page)
    assert empty.std() > 10.0
    assert len(np.unique(empty.reshape(-1, 3), axis=0)) > 100


def test_arm_is_drawn(page) -> None:
    with_arm = screenshot(page)
    if os.environ.get("PRRR_PIN_SCREENSHOTS"):  # the README's picture comes from here
        Image.fromarray(with_arm.astype(np.uint8)).save(os.environ["PRRR_PIN_SCREENSHOTS"])
    meshcat_command(page, f"{ROOT_NODE}/robot", "visible", False)
    assert changed_pixels(with_arm, screenshot(page)) > ARM_PIXELS


def test_start_and_end_of_the_motion_differ(run: ReplayRun, page) -> None:
    start = screenshot(page)
    page.evaluate(f"viewer.animator.seek({run.recording.t[-1]})")
    assert changed_pixels(start, screenshot(page)) > MOTION_PIXELS


def test_desired_path_is_drawn(page) -> None:
    for node in ("robot", "actual", "ee_frame"):  # the desired path alone remains
        meshcat_command(page, f"{ROOT_NODE}/{node}", "visible", False)
    with_path = screenshot(page)
    meshcat_command(page, f"{ROOT_NODE}/desired", "visible", False)
    assert changed_pixels(with_path, screenshot(page)) > PATH_PIXELS


def test_a_collision_run_draws_its_obstacles_and_the_closest_pairs_segment(tmp_path) -> None:
    """A start through a floor: the floor is drawn, and the segment between the closest pair's
    witness points runs, frame by frame, from the lowest corner of the links (planar
    kinematics) straight down to the floor: its length that corner's depth."""
    floor = -1.4
    config = parse_config({
        "robot": {"urdf": str(PRRR_URDF), "q0": [0.0, -1.4, 0.0, 0.0]},
        "ik": {"method": "drift_qp"},
        "limits": [{"type": "velocity"}, {"type": "collision", "obstacles": [
            {"type": "halfspace", "offset": floor, "name": "floor"}]}],
        "trajectory": {"type": "paper_circle", "dt": 0.002, "duration": 1.0},
    }, "test")
    exp = build(config)
    run = replay_run("through the floor", exp, exp.run())
    page = tmp_path / "replay.html"
    write_html(page, [run], "through the floor")
    cmds = commands(page)
    root = "/meshcat/through_the_floor"
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert {f"{root}/obstacles/floor", f"{root}/closest_pair"} <= objects
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    tracks = {t["name"]: floats(t["values"]) for t in clips[f"{root}/closest_pair"]["tracks"]}
    middle, scale = tracks[".position"].reshape(-1, 3), tracks[".scale"].reshape(-1, 3)
    steps = frame_steps(run.recording.t)
    for frame, k in enumerate(steps):
        depth = min(lowest_corner(run.recording.q[k], link) for link in (1, 2, 3)) - floor
        assert scale[frame, 1] == pytest.approx(abs(depth), abs=1e-6)
        np.testing.assert_allclose(middle[frame, 2], floor + 0.5 * depth, atol=1e-6)
