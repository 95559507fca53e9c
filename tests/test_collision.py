"""The collision limit: coal's distances and witness points against closed forms of the PRRR's
planar kinematics and, for meshes and the Panda's hulls, against trimesh on yourdfpy's link
poses; each row against finite differences of its pair's distance; the broadphase against no
broadphase; the shipped collision runs kept at the safety distance that the same runs without
the limit go through; a start in penetration that moves out; one-line errors for bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import trimesh
from conftest import LINKS, PRRR_URDF, Q_START, ROOT, lowest_corner, paper_fk, random_prrr_q
from oracles import load_robot

import prrr_pin
from prrr_pin.config import load_config, parse_config
from prrr_pin.errors import ConfigError, InputError
from prrr_pin.experiment import build
from prrr_pin.step.limits.collision import (
    Body,
    CapsuleObstacle,
    CollisionLimit,
    CylinderObstacle,
    HalfspaceObstacle,
    MeshObstacle,
    SphereObstacle,
    clearance,
    obstacle_body,
    robot_bodies,
)
from prrr_pin.step.state import KinematicState

FLOOR = -1.4  # [m] a floor the links go through on the paper's circle without the limit
VMAX = np.array([0.5, 1.0, 1.0, 1.0])  # the PRRR's speed limits [m/s, rad/s]


@pytest.fixture(scope="module")
def floor_limit(prrr) -> CollisionLimit:
    bodies = robot_bodies(prrr)
    floor = obstacle_body(HalfspaceObstacle(type="halfspace", offset=FLOOR), 0)
    return CollisionLimit([*bodies, floor], [(i, len(bodies)) for i in (1, 2, 3)], VMAX, 0.1,
                          0.02, 0.5)


def test_the_prrr_collides_as_its_three_bars_and_its_carriage(prrr) -> None:
    bodies = robot_bodies(prrr)
    assert [(b.kind, b.joint) for b in bodies] == [("box", 1), ("box", 2), ("box", 3), ("box", 4)]
    np.testing.assert_allclose(bodies[1].parameters, [1.0, 0.05, 0.05])


def test_distances_to_a_floor_are_the_lowest_corners_height(prrr, floor_limit) -> None:
    state, rng = KinematicState(prrr), np.random.default_rng(1)
    for _ in range(30):
        q = random_prrr_q(rng)
        state.update(q)
        d, p_a, p_b, n = floor_limit.witnesses(state)
        expected = [lowest_corner(q, link) - FLOOR for link in (1, 2, 3)]
        np.testing.assert_allclose(d, expected, atol=1e-9)
        np.testing.assert_allclose(p_a[:, 2] - p_b[:, 2], d, atol=1e-9)  # straight down
        np.testing.assert_allclose(n, np.tile([0.0, 0.0, -1.0], (3, 1)), atol=1e-9)


def test_distance_between_the_hand_and_a_ball_is_the_centres_less_the_radii(prrr) -> None:
    tip = np.eye(4)
    tip[0, 3] = LINKS[2]  # the hand, at the end of link3 (joint 4)
    hand = Body("hand", "sphere", np.array([0.05]), 4, tip)
    ball = obstacle_body(SphereObstacle(type="sphere", radius=0.1, position=(1.2, 0.0, -0.4)), 0)
    limit = CollisionLimit([hand, ball], [(0, 1)], VMAX, 0.1, 0.02, 0.5)
    state, rng = KinematicState(prrr), np.random.default_rng(2)
    for _ in range(20):
        q = random_prrr_q(rng)
        state.update(q)
        d, p_a, p_b, n = limit.witnesses(state)
        hand_xz, ball_xz = paper_fk(q), np.array([1.2, -0.4])
        gap = np.linalg.norm(ball_xz - hand_xz)
        np.testing.assert_allclose(d[0], gap - 0.15, atol=1e-8)
        unit = (ball_xz - hand_xz) / gap
        np.testing.assert_allclose(n[0][[0, 2]], unit, atol=1e-8)
        np.testing.assert_allclose(p_a[0][[0, 2]], hand_xz + 0.05 * unit, atol=1e-8)
        np.testing.assert_allclose(p_b[0][[0, 2]], ball_xz - 0.1 * unit, atol=1e-8)


def test_each_row_is_its_pairs_distance_rate(prrr) -> None:
    """n^T (J_b - J_a) qd against the central difference of coal's distance along qd, for
    boxes against a floor, a ball and a tilted box."""
    bodies = robot_bodies(prrr)
    scene = [obstacle_body(HalfspaceObstacle(type="halfspace", offset=FLOOR), 0),
             obstacle_body(SphereObstacle(type="sphere", radius=0.2, position=(1.0, 0, -0.8)), 1),
             obstacle_body(prrr_pin.step.limits.collision.BoxObstacle(
                 type="box", size=(0.3, 0.3, 0.3), position=(0.5, 0, -1.0), rpy=(0, 0.3, 0)), 2)]
    pairs = [(i, len(bodies) + k) for i in (1, 2, 3) for k in range(3)]
    limit = CollisionLimit([*bodies, *scene], pairs, VMAX, 10.0, 0.02, 0.5)  # every pair near
    state, rng, h = KinematicState(prrr), np.random.default_rng(3), 1e-6
    for _ in range(20):
        q, qd = random_prrr_q(rng), rng.normal(size=4)
        state.update(q)
        C, _, high = limit.rows(state, np.zeros(4), 0.001)
        C = C[0::2]  # the witness rows (the odd ones hold the last call's witnesses)
        state.update(q + h * qd)
        ahead = limit.witnesses(state)[0]
        state.update(q - h * qd)
        behind = limit.witnesses(state)[0]
        np.testing.assert_allclose(C @ qd, (ahead - behind) / (2 * h), atol=1e-6)
        assert np.all(np.isinf(high))


def test_a_pair_beyond_the_influence_distance_has_a_free_row(prrr, floor_limit) -> None:
    state = KinematicState(prrr)
    state.update(np.array([0.0, 1.0, 0.0, 0.0]))  # the arm raised: every link far above
    C, low, high = floor_limit.rows(state, np.zeros(4), 0.001)
    assert np.all(C == 0.0) and np.all(np.isneginf(low)) and np.all(np.isposinf(high))


def floor_run(limit: bool, q0: list[float] | None = None, duration: float = 6.283185307179586):
    limits = [{"type": "velocity"}, {"type": "position"}]
    if limit:
        limits.append({"type": "collision", "influence": 0.1, "safety": 0.02, "gain": 0.5,
                       "obstacles": [{"type": "halfspace", "offset": FLOOR, "name": "floor"}]})
    config = parse_config({
        "robot": {"urdf": str(PRRR_URDF), "q0": q0 or Q_START.tolist()},
        "ik": {"method": "drift_qp", "K": 10.0, "wt": 300.0},
        "objective": [{"type": "kinetic"}, {"type": "potential", "wp": 0.5}],
        "limits": limits,
        "trajectory": {"type": "paper_circle", "dt": 0.001, "duration": duration},
    }, "test")
    return build(config).simulate()


def least_height(q: np.ndarray) -> np.ndarray:
    """(steps,) the lowest corner of the three links above the floor [m]."""
    return np.array([min(lowest_corner(qk, link) for link in (1, 2, 3)) for qk in q]) - FLOOR


def test_the_limit_keeps_the_paper_circle_off_a_floor_it_otherwise_goes_through() -> None:
    free, kept = floor_run(limit=False), floor_run(limit=True)
    assert least_height(free.q).min() < -0.2  # without the limit the links go 0.25 m through
    assert np.all(kept.status == 0)
    # d_s = 20 mm, met to the measured 0.02 mm margin of one step's linearisation (it held
    # 20.016 mm at the least with both ends of a bar held, 5.5 mm with the witness alone)
    assert least_height(kept.q).min() > 0.02 - 2e-5


def test_a_start_in_penetration_moves_out() -> None:
    # the arm straight down at 80 deg: links 2 and 3 through the floor
    run = floor_run(limit=True, q0=[0.0, -1.4, 0.0, 0.0], duration=1.0)
    heights = least_height(run.q)
    assert heights[0] < 0.0 and heights[-1] > heights[0]
    assert np.all(np.diff(heights) > -1e-4)  # never deeper than the witness switching allows


@pytest.mark.parametrize("entry, message", [
    ({"safety": 0.2, "influence": 0.1}, "safety 0.2 must be below influence 0.1"),
    ({"obstacles": [{"type": "cone"}]}, "limits[2].obstacles[0].type: Input tag 'cone'"),
    ({"obstacles": [], "self_collision": False}, "nothing to keep apart"),
    ({"links": ["link9"], "obstacles": [{"type": "sphere", "radius": 0.1}]},
     "limits[2].links: "),
])
def test_bad_entries_are_one_line_naming_the_key(entry: dict, message: str) -> None:
    data = {"robot": {"urdf": str(PRRR_URDF)}, "ik": {"method": "qp"},
            "limits": [{"type": "velocity"}, {"type": "position"}, {"type": "collision", **entry}],
            "trajectory": {"type": "paper_circle", "duration": 0.1}}
    with pytest.raises(ConfigError) as caught:
        build(parse_config(data, "test"))
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_analytic_refuses_the_collision_limit() -> None:
    data = {"robot": {"urdf": str(PRRR_URDF)}, "ik": {"method": "analytic"},
            "limits": [{"type": "velocity"}, {"type": "collision",
                                              "obstacles": [{"type": "sphere", "radius": 0.1}]}],
            "trajectory": {"type": "paper_circle", "duration": 0.1}}
    with pytest.raises(ConfigError, match="collision"):
        build(parse_config(data, "test"))


def test_the_safety_distance_is_below_the_influence_distance() -> None:
    with pytest.raises(InputError, match="safety"):
        CollisionLimit([], [], VMAX, 0.1, 0.1, 0.5)


def test_self_collision_pairs_the_bodies_that_are_not_neighbours() -> None:
    data = {"robot": {"urdf": str(PRRR_URDF)}, "ik": {"method": "qp"},
            "limits": [{"type": "velocity"}, {"type": "collision", "self_collision": True}],
            "trajectory": {"type": "paper_circle", "duration": 0.1}}
    limit = build(parse_config(data, "test")).limits.limits[-1]
    assert limit.pair_names() == ["carriage_0 - link2_0", "carriage_0 - link3_0",
                                  "link1_0 - link3_0"]
    assert limit.n_rows == 6  # two a pair


def test_distance_between_the_hand_and_a_capsule_is_to_its_segment_less_the_radii(prrr) -> None:
    tip = np.eye(4)
    tip[0, 3] = LINKS[2]
    hand = Body("hand", "sphere", np.array([0.05]), 4, tip)
    # its axis turned from z onto x by a pitch of 90 deg: the segment x in [0.75, 1.25], z -0.5
    bar = obstacle_body(CapsuleObstacle(type="capsule", radius=0.1, length=0.5,
                                        position=(1.0, 0.0, -0.5), rpy=(0.0, np.pi / 2, 0.0)), 0)
    limit = CollisionLimit([hand, bar], [(0, 1)], VMAX, 0.1, 0.02, 0.5)
    state, rng = KinematicState(prrr), np.random.default_rng(4)
    for _ in range(20):
        q = random_prrr_q(rng)
        state.update(q)
        hand_xz = paper_fk(q)
        nearest = np.array([np.clip(hand_xz[0], 0.75, 1.25), -0.5])
        expected = np.linalg.norm(hand_xz - nearest) - 0.15
        np.testing.assert_allclose(limit.witnesses(state)[0][0], expected, atol=1e-8)


def test_distance_between_the_hand_and_a_cylinder_is_to_its_side_or_its_end(prrr) -> None:
    """A ball on the hand against a cylinder across the arm's plane: the distance from the
    ball's centre to the solid cylinder (its side, its end's disc or their rim), less the
    ball's radius, with the hand beside the side and beyond the ends."""
    tip = np.eye(4)
    tip[0, 3] = LINKS[2]
    hand = Body("hand", "sphere", np.array([0.05]), 4, tip)
    radius, length, centre = 0.1, 0.6, np.array([1.0, 0.0, -0.5])
    # its axis turned from z onto x by a pitch of 90 deg: x in [0.7, 1.3]
    post = obstacle_body(CylinderObstacle(type="cylinder", radius=radius, length=length,
                                          position=tuple(centre), rpy=(0.0, np.pi / 2, 0.0)), 0)
    limit = CollisionLimit([hand, post], [(0, 1)], VMAX, 0.1, 0.02, 0.5)
    state, rng, beside, beyond = KinematicState(prrr), np.random.default_rng(8), 0, 0
    for _ in range(60):
        q = random_prrr_q(rng)
        state.update(q)
        x, z = paper_fk(q)
        along, across = abs(x - centre[0]), abs(z - centre[2])  # the axis is x
        out_along, out_across = max(along - length / 2, 0.0), max(across - radius, 0.0)
        if out_along == out_across == 0.0:
            continue  # the ball's centre inside
        beside += out_along == 0.0
        beyond += out_along > 0.0
        d, p_a, p_b, n = limit.witnesses(state)
        assert d[0] == pytest.approx(np.hypot(out_along, out_across) - 0.05, abs=1e-8)
        np.testing.assert_allclose(p_b[0] - p_a[0], d[0] * n[0], atol=1e-8)
    assert beside > 5 and beyond > 5


def test_a_tilted_half_space_is_as_far_as_each_shapes_lowest_point() -> None:
    """The Panda's hulls at yourdfpy's link poses, and a ball, a box, a capsule and a cylinder
    on its hand, against a tilted half-space: each distance is the least height over the plane
    of the shape's vertices, or its closed form, the witness on the plane below the shape's."""
    panda = load_robot("panda")
    hulls = [b for b in robot_bodies(panda.model) if b.kind == "convex" and b.joint]
    hand = next(b for b in hulls if b.link == "panda_hand")
    assert panda.model.model.names[hand.joint] == "panda_joint7"
    at = np.eye(4)
    at[:3, :3] = pin.rpy.rpyToMatrix(0.4, -0.3, 0.2)
    at[:3, 3] = [0.02, -0.03, 0.15]
    shapes = [Body(kind, kind, np.array(p), hand.joint, at) for kind, p in
              [("sphere", [0.04]), ("box", [0.1, 0.06, 0.04]), ("capsule", [0.03, 0.12]),
               ("cylinder", [0.03, 0.12])]]
    normal = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    floor = obstacle_body(HalfspaceObstacle(type="halfspace", normal=tuple(normal),
                                            offset=0.05), 0)
    bodies = [*hulls, *shapes, floor]
    limit = CollisionLimit(bodies, [(i, len(bodies) - 1) for i in range(len(bodies) - 1)],
                           np.ones(panda.model.nv), 0.1, 0.02, 0.5)
    rng, state = np.random.default_rng(9), KinematicState(panda.model)
    for _ in range(5):
        q = panda.random_q(rng)
        state.update(q)
        panda.urdf.update_cfg(panda.cfg(q))
        d, p_a, p_b, n = limit.witnesses(state)
        expected = []
        for body in hulls:
            origin = panda.urdf.link_map[body.link].collisions[0].origin
            pose = panda.urdf.get_transform(body.link) @ (np.eye(4) if origin is None
                                                          else origin)
            points = body.parameters.reshape(-1, 3) @ pose[:3, :3].T + pose[:3, 3]
            expected.append((points @ normal).min())
        pose = panda.urdf.get_transform("panda_link7") @ at  # the hand's joint's link
        R, c = pose[:3, :3], pose[:3, 3]
        u = R.T @ normal  # the normal in the shapes' frame
        ends = [c + R[:, 2] * 0.06, c - R[:, 2] * 0.06]
        expected += [normal @ c - 0.04, normal @ c - np.abs(u) @ [0.05, 0.03, 0.02],
                     min(normal @ e for e in ends) - 0.03,
                     min(normal @ e for e in ends) - 0.03 * np.linalg.norm(u[:2])]
        expected = np.array(expected) - 0.05
        np.testing.assert_allclose(d, expected, atol=1e-9)
        np.testing.assert_allclose(p_a @ normal - 0.05, d, atol=1e-9)  # on the shape, lowest
        np.testing.assert_allclose(p_a - p_b, d[:, None] * normal, atol=1e-9)
        np.testing.assert_allclose(n, np.tile(-normal, (len(d), 1)), atol=1e-12)


def hull_distance(points: np.ndarray, pose: np.ndarray, centre: np.ndarray) -> float:
    """trimesh's distance [m] from ``centre`` to the convex hull of ``points`` (n, 3) placed at
    ``pose`` (4, 4), negative inside."""
    hull = trimesh.convex.convex_hull(points)
    hull.apply_transform(pose)
    return -float(trimesh.proximity.signed_distance(hull, centre[None])[0])


def test_the_pandas_hulls_are_as_far_from_a_ball_as_trimesh_finds() -> None:
    """Each link's hull (coal, qhull) at yourdfpy's link pose against a ball: coal's distance
    is trimesh's distance from the ball's centre to the hull of the same vertices, less the
    radius, on sampled configurations."""
    panda = load_robot("panda")
    bodies = [b for b in robot_bodies(panda.model) if b.kind == "convex" and b.joint]
    rng, state = np.random.default_rng(5), KinematicState(panda.model)
    for _ in range(4):
        q = panda.random_q(rng)
        state.update(q)
        panda.urdf.update_cfg(panda.cfg(q))
        centre = rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 1.0])
        ball = obstacle_body(SphereObstacle(type="sphere", radius=0.05,
                                            position=tuple(centre)), 0)
        limit = CollisionLimit([*bodies, ball], [(i, len(bodies)) for i in range(len(bodies))],
                               np.ones(panda.model.nv), 0.1, 0.02, 0.5)
        d = limit.witnesses(state)[0]
        for body, got in zip(bodies, d, strict=True):
            link = panda.urdf.link_map[body.link]
            origin = link.collisions[0].origin
            pose = panda.urdf.get_transform(body.link) @ (np.eye(4) if origin is None
                                                          else origin)
            expected = hull_distance(body.parameters.reshape(-1, 3), pose, centre) - 0.05
            assert got == pytest.approx(expected, abs=1e-5), body.name


def test_a_mesh_obstacle_is_kept_apart_as_its_hull(prrr) -> None:
    """A mesh file (the Panda's link 5, twice its size, turned and placed) against a ball on
    the PRRR's hand: coal's distance is trimesh's to the hull of the file's vertices."""
    mesh = Path(load_robot("panda").model.urdf).parents[1] / "meshes" / "collision" / "link5.stl"
    obstacle = MeshObstacle(type="mesh", file=mesh, scale=(2.0, 2.0, 2.0),
                            position=(1.2, 0.0, -0.6), rpy=(0.3, -0.2, 0.5))
    body = obstacle_body(obstacle, 0)
    assert body.kind == "convex"
    tip = np.eye(4)
    tip[0, 3] = LINKS[2]
    hand = Body("hand", "sphere", np.array([0.05]), 4, tip)
    limit = CollisionLimit([hand, body], [(0, 1)], VMAX, 0.1, 0.02, 0.5)
    vertices = 2.0 * trimesh.load(mesh, force="mesh").vertices
    state, rng = KinematicState(prrr), np.random.default_rng(6)
    for _ in range(10):
        q = random_prrr_q(rng)
        state.update(q)
        x, z = paper_fk(q)
        expected = hull_distance(vertices, body.placement, np.array([x, 0.0, z])) - 0.05
        assert limit.witnesses(state)[0][0] == pytest.approx(expected, abs=1e-5)


def test_the_broadphase_changes_no_row() -> None:
    """Along a random walk of the Panda among panda_box.yaml's obstacles, its pairs with the
    SRDF's skipped: the rows with the broadphase are those without it, the same rows bounded
    and the bounds equal, the rows to 1e-5 (where a pair's nearest features are parallel its
    witness points are a set, and the query's start, older for a pair the broadphase
    skipped, picks one)."""
    exp = build(load_config(ROOT / "configs" / "panda_box.yaml")[0])
    ours = exp.collision
    theirs = build(load_config(ROOT / "configs" / "panda_box.yaml")[0]).collision
    theirs.broadphase = False
    state, rng = KinematicState(exp.robot), np.random.default_rng(7)
    q, zero = exp.q0.copy(), np.zeros(exp.robot.nv)
    bounded = 0
    for _ in range(300):
        q = q + rng.normal(scale=0.02, size=q.size)
        state.update(q)
        C, low, _ = ours.rows(state, zero, 0.002)
        C_all, low_all, _ = theirs.rows(state, zero, 0.002)
        np.testing.assert_array_equal(np.isfinite(low), np.isfinite(low_all))
        np.testing.assert_allclose(C, C_all, atol=1e-5)
        np.testing.assert_allclose(low, low_all, atol=1e-9)
        bounded += int(np.isfinite(low).sum())
    assert bounded > 300  # the walk brought pairs within the influence distance


def shipped_with_and_without(name: str):
    """A shipped collision experiment's recording, its clearance, and the same pairs' least
    distance along the run without the limit."""
    config = load_config(ROOT / "configs" / f"{name}.yaml")[0]
    exp = build(config)
    rec = exp.run()
    data = config.model_dump(mode="json")
    data["limits"] = [entry for entry in data["limits"] if entry["type"] != "collision"]
    free = build(parse_config(data, name)).simulate()
    return exp, rec, clearance(exp.collision, exp.robot, free.q)


@pytest.mark.parametrize("name", ["floor_circle", "panda_box", "panda_self"])
def test_the_shipped_collision_runs_keep_the_safety_distance_the_free_runs_go_through(
        name: str) -> None:
    """Every recorded sample at d_s or above to the measured margin of one step's
    linearisation (0.012 mm at most on these runs; 2e-5 m allowed); without the limit the
    same path puts a pair in penetration."""
    exp, rec, free = shipped_with_and_without(name)
    near = rec.clearance
    assert np.all(rec.status == 0)
    assert near.least_distance.min() > exp.collision.safety - 2e-5
    assert free.least_distance.min() < 0.0
    # the recorded least distance is each sample's least over the pairs, at the recorded q
    state = KinematicState(exp.robot)
    for k in np.linspace(0, rec.n_steps, 7).astype(int):
        d = exp.collision.witnesses(state.update(rec.q[k]))[0]
        assert near.least_distance[k] == pytest.approx(d.min(), abs=1e-9)
        assert near.closest_pair[k] == int(np.argmin(d))


def test_the_pandas_self_pairs_skip_its_srdfs_and_neighbours() -> None:
    exp = build(load_config(ROOT / "configs" / "panda_self.yaml")[0])
    robot, names = exp.robot, exp.collision.pair_names()
    links = {b.name: b.link for b in exp.collision.bodies}
    for pair in names:
        a, b = pair.split(" - ")
        assert frozenset((links[a], links[b])) not in robot.disabled_collisions
    assert "panda_link0_0 - panda_link5_0" in names
    assert "panda_link0_0 - panda_link1_0" not in names  # a joint and its parent
    assert "panda_link5_0 - panda_link7_0" not in names  # the SRDF's
    assert frozenset(("panda_link5", "panda_link7")) in robot.disabled_collisions


def test_an_srdf_given_for_a_urdf_removes_its_pairs(tmp_path: Path) -> None:
    srdf = tmp_path / "prrr.srdf"
    srdf.write_text('<robot name="prrr"><disable_collisions link1="link1" link2="link3" '
                    'reason="Never"/></robot>')
    data = {"robot": {"urdf": str(PRRR_URDF), "srdf": str(srdf)}, "ik": {"method": "qp"},
            "limits": [{"type": "velocity"}, {"type": "collision", "self_collision": True}],
            "trajectory": {"type": "paper_circle", "duration": 0.1}}
    limit = build(parse_config(data, "test")).collision
    assert limit.pair_names() == ["carriage_0 - link2_0", "carriage_0 - link3_0"]


def test_files_are_read_relative_to_the_experiment_file(tmp_path: Path) -> None:
    mesh = Path(load_robot("panda").model.urdf).parents[1] / "meshes" / "collision" / "link5.stl"
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "part.stl").write_bytes(mesh.read_bytes())
    (tmp_path / "prrr.srdf").write_text('<robot name="prrr"/>')
    (tmp_path / "run.yaml").write_text(f"""
robot: {{urdf: {PRRR_URDF}, srdf: prrr.srdf}}
ik: {{method: qp}}
limits:
  - {{type: velocity}}
  - {{type: collision, obstacles: [{{type: mesh, file: meshes/part.stl, position: [2, 0, 0]}}]}}
trajectory: {{type: paper_circle, duration: 0.1}}
""")
    config = load_config(tmp_path / "run.yaml")[0]
    assert config.robot.srdf == tmp_path / "prrr.srdf"
    assert config.limits[1].obstacles[0].file == tmp_path / "meshes" / "part.stl"
    assert build(config).collision.obstacles()[0].kind == "convex"
