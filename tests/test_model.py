"""The model layer against oracles that share no code with it: the paper's closed forms,
finite differences, and yourdfpy's kinematics and inertial data."""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy
from conftest import PRRR_URDF, Q_START, paper_fk, paper_jacobian, random_prrr_q

from prrr_pin.model import ModelError, RobotModel

G0 = 9.81
RNG_SEEDS = range(8)


def yourdf_cfg(urdf: yourdfpy.URDF, q: np.ndarray) -> dict[str, float]:
    return dict(zip(urdf.actuated_joint_names, q, strict=True))


def link_poses(urdf: yourdfpy.URDF, q: np.ndarray) -> dict[str, np.ndarray]:
    """World pose (4x4) of each link with inertia, by yourdfpy."""
    urdf.update_cfg(yourdf_cfg(urdf, q))
    return {
        name: urdf.get_transform(name, urdf.base_link)
        for name, link in urdf.link_map.items()
        if link.inertial is not None and link.inertial.mass > 0
    }


def potential_energy(urdf: yourdfpy.URDF, q: np.ndarray) -> float:
    """U(q) = sum m g0 h_c, centres of mass placed by yourdfpy."""
    total = 0.0
    for name, pose in link_poses(urdf, q).items():
        inertial = urdf.link_map[name].inertial
        com = pose @ inertial.origin
        total += inertial.mass * G0 * com[2, 3]
    return total


def kinetic_energy(
    urdf: yourdfpy.URDF, q: np.ndarray, qdot: np.ndarray, h: float = 1e-6
) -> float:
    """sum 1/2 m |v_c|^2 + 1/2 w^T I w, link velocities by central differences of yourdfpy FK."""
    plus, minus = link_poses(urdf, q + h * qdot), link_poses(urdf, q - h * qdot)
    now = link_poses(urdf, q)
    total = 0.0
    for name, pose in now.items():
        inertial = urdf.link_map[name].inertial
        com_p, com_m = plus[name] @ inertial.origin, minus[name] @ inertial.origin
        v = (com_p[:3, 3] - com_m[:3, 3]) / (2 * h)
        dR = (com_p[:3, :3] - com_m[:3, :3]) / (2 * h)
        R = (pose @ inertial.origin)[:3, :3]
        skew = dR @ R.T
        w = 0.5 * np.array(
            [skew[2, 1] - skew[1, 2], skew[0, 2] - skew[2, 0], skew[1, 0] - skew[0, 1]]
        )
        I_world = R @ inertial.inertia @ R.T
        total += 0.5 * inertial.mass * v @ v + 0.5 * w @ I_world @ w
    return total


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_kinematics_match_the_paper_closed_form(prrr: RobotModel, seed: int) -> None:
    q = random_prrr_q(np.random.default_rng(seed))
    terms = prrr.compute_terms(q)
    np.testing.assert_allclose(terms.x, paper_fk(q), atol=1e-12)
    np.testing.assert_allclose(terms.J, paper_jacobian(q), atol=1e-12)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_jacobian_matches_finite_differences(prrr: RobotModel, seed: int) -> None:
    rng = np.random.default_rng(seed)
    q = random_prrr_q(rng)
    J = prrr.compute_terms(q).J.copy()
    h = 1e-6
    fd = np.column_stack([
        (prrr.frame_position(q + h * e) - prrr.frame_position(q - h * e)) / (2 * h)
        for e in np.eye(prrr.nv)
    ])
    np.testing.assert_allclose(J, fd, atol=1e-8)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_forward_kinematics_matches_yourdfpy(prrr: RobotModel, prrr_yourdf, seed: int) -> None:
    q = random_prrr_q(np.random.default_rng(seed))
    prrr_yourdf.update_cfg(yourdf_cfg(prrr_yourdf, q))
    ee = prrr_yourdf.get_transform("ee", prrr_yourdf.base_link)[:3, 3]
    np.testing.assert_allclose(prrr.frame_position(q), ee[[0, 2]], atol=1e-12)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_mass_matrix_matches_link_kinetic_energies(prrr: RobotModel, prrr_yourdf, seed) -> None:
    q = random_prrr_q(np.random.default_rng(seed))
    D = prrr.compute_terms(q).D.copy()
    n = prrr.nv
    E = np.eye(n)
    T = np.array([kinetic_energy(prrr_yourdf, q, E[i]) for i in range(n)])
    oracle = np.diag(2 * T)
    for i in range(n):
        for j in range(i + 1, n):
            oracle[i, j] = oracle[j, i] = kinetic_energy(prrr_yourdf, q, E[i] + E[j]) - T[i] - T[j]
    np.testing.assert_allclose(D, oracle, atol=1e-6)
    np.testing.assert_array_equal(D, D.T)
    assert np.linalg.eigvalsh(D)[0] > 0


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_gravity_is_the_gradient_of_potential_energy(prrr: RobotModel, prrr_yourdf, seed) -> None:
    q = random_prrr_q(np.random.default_rng(seed))
    g = prrr.compute_terms(q).g.copy()
    h = 1e-6
    fd = np.array([
        (potential_energy(prrr_yourdf, q + h * e) - potential_energy(prrr_yourdf, q - h * e))
        / (2 * h)
        for e in np.eye(prrr.nv)
    ])
    np.testing.assert_allclose(g, fd, atol=1e-6)
    assert g[0] == pytest.approx(0.0, abs=1e-12)  # the carriage slides horizontally


def test_terms_do_not_alias_between_calls(prrr: RobotModel) -> None:
    first = prrr.compute_terms(Q_START)
    kept = [first.x, first.J, first.D, first.g]
    copies = [a.copy() for a in kept]
    prrr.compute_terms(Q_START + 0.3)
    prrr.frame_position(Q_START - 0.2)
    for a, b in zip(kept, copies, strict=True):
        np.testing.assert_array_equal(a, b)


def test_urdf_limits_are_read(prrr: RobotModel) -> None:
    np.testing.assert_array_equal(prrr.velocity_limit, [0.5, 1.0, 1.0, 1.0])
    lim = prrr.position_limits
    np.testing.assert_array_equal(lim.q_index, [0, 1, 2, 3])
    np.testing.assert_array_equal(lim.lower, [-3.0, -3.1, -2.6, -2.6])
    np.testing.assert_array_equal(lim.upper, [3.0, 3.1, 2.6, 2.6])
    assert prrr.within_limits(Q_START)
    assert not prrr.within_limits(np.array([0.0, 0.0, 2.7, 0.0]))
    assert prrr.joint_names == ["q0", "q1", "q2", "q3"]


def test_integrate_adds_velocity_times_dt(prrr: RobotModel) -> None:
    qdot = np.array([0.1, -0.2, 0.3, -0.4])
    np.testing.assert_allclose(prrr.integrate(Q_START, qdot, 0.01), Q_START + 0.01 * qdot)


def test_task_axes_select_rows(prrr: RobotModel) -> None:
    full = RobotModel.from_urdf(PRRR_URDF, "ee", ["x", "y", "z"]).compute_terms(Q_START)
    swapped = RobotModel.from_urdf(PRRR_URDF, "ee", ["z", "x"]).compute_terms(Q_START)
    np.testing.assert_array_equal(swapped.J, full.J[[2, 0]])
    np.testing.assert_array_equal(swapped.x, full.x[[2, 0]])


def test_unknown_frame_lists_the_frames() -> None:
    with pytest.raises(ModelError, match=r"no frame 'tip'.*ee"):
        RobotModel.from_urdf(PRRR_URDF, "tip", ["x", "z"])


def test_missing_urdf_names_the_file(tmp_path) -> None:
    with pytest.raises(ModelError, match=r"nope\.urdf"):
        RobotModel.from_urdf(tmp_path / "nope.urdf", "ee", ["x"])


def test_broken_urdf_names_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ModelError, match=r"bad\.urdf"):
        RobotModel.from_urdf(bad, "a", ["x"])


@pytest.mark.parametrize("axes", [["w"], [], ["x", "x"]])
def test_bad_task_axes(axes: list[str]) -> None:
    with pytest.raises(ModelError, match="task_axes"):
        RobotModel.from_urdf(PRRR_URDF, "ee", axes)
