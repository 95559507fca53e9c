"""What a sweep carries to workers that share no disk: the files a config names and the
meshes its URDF names, mirrored under a worker's own folder so that the names resolve there
(a point's config placed once its base's sections are)."""

from __future__ import annotations

from pathlib import Path

from conftest import ROOT

from prrr_pin.app.bundle import Bundle, files_read, meshes_of, paths_in, sections_moved
from prrr_pin.config import config_of, load_config, parse_config, read_yaml

URDF = """<robot name="two">
  <link name="a"><visual><geometry><mesh filename="meshes/a.stl"/></geometry></visual></link>
  <link name="b"><visual><geometry><mesh filename="package://arm/meshes/b.stl"/></geometry>
  </visual><collision><geometry><mesh filename="{absolute}"/></geometry></collision></link>
  <link name="c"><visual><geometry><mesh filename="meshes/missing.stl"/></geometry></visual>
  </link>
</robot>
"""


def arm(tmp_path: Path) -> Path:
    """arm/urdf/arm.urdf naming meshes/a.stl, package://arm/meshes/b.stl (found from its
    folder up), an absolute file and a missing one."""
    (tmp_path / "arm" / "urdf" / "meshes").mkdir(parents=True)
    (tmp_path / "arm" / "meshes").mkdir()
    (tmp_path / "arm" / "urdf" / "meshes" / "a.stl").write_bytes(b"a")
    (tmp_path / "arm" / "meshes" / "b.stl").write_bytes(b"b")
    (tmp_path / "elsewhere.stl").write_bytes(b"c")
    urdf = tmp_path / "arm" / "urdf" / "arm.urdf"
    urdf.write_text(URDF.format(absolute=tmp_path / "elsewhere.stl"))
    return urdf


def test_a_urdf_s_relative_and_package_meshes_are_carried(tmp_path) -> None:
    urdf = arm(tmp_path)
    assert meshes_of(urdf) == [(tmp_path / "arm" / "urdf" / "meshes" / "a.stl").resolve(),
                               (tmp_path / "arm" / "meshes" / "b.stl").resolve()]


def test_a_config_s_files_are_its_urdf_and_meshes(tmp_path) -> None:
    urdf = arm(tmp_path)
    config, _ = load_config(ROOT / "configs" / "drift_corrected.yaml",
                            {"robot.urdf": str(urdf)})
    assert paths_in(config) == [urdf]
    assert files_read(config) == [urdf, *meshes_of(urdf)]


def test_unpacked_files_mirror_the_client_s_paths_and_the_config_reads_them(tmp_path) -> None:
    config, _ = load_config(ROOT / "configs" / "drift_corrected.yaml")
    bundle = Bundle.of(files_read(config))
    root = bundle.unpacked(tmp_path / "worker")
    placed = bundle.placed(config, root)
    urdf = placed.robot.urdf
    assert urdf == root / (ROOT / "urdf" / "prrr.urdf").relative_to("/")
    assert urdf.read_bytes() == (ROOT / "urdf" / "prrr.urdf").read_bytes()
    assert placed.model_copy(update={"robot": config.robot}) == config  # nothing else moved
    dumped = config.model_dump()
    dumped["robot"]["urdf"] = urdf
    assert placed == parse_config(dumped, "moved")  # the config the moved file would give
    assert bundle.unpacked(tmp_path / "worker") == root  # once per digest
    changed = Bundle({str(ROOT / "urdf" / "prrr.urdf"): b"<robot/>"})
    assert changed.digest != bundle.digest


def test_a_points_sections_shared_with_its_base_are_taken_placed(tmp_path) -> None:
    """A sweep's point shares the sections its settings leave alone with its base's config:
    those are taken as the base's were placed, the others placed anew; the same config as
    placed whole, a setting in the section with the URDF or in another."""
    path = ROOT / "configs" / "drift_corrected.yaml"
    data, _ = read_yaml(path)
    base = config_of(data, path)
    bundle = Bundle.of(files_read(base))
    root = bundle.unpacked(tmp_path / "worker")
    known = sections_moved(base, bundle.placed(base, root))
    for settings in ({"ik.wt": 5.0}, {"robot.q0": [0.1, 0.5, -1.0, 0.8]}):
        point = config_of(data, path, settings, base=base)
        placed = bundle.placed(point, root, known)
        assert placed == bundle.placed(point, root)
        assert placed.robot.urdf.is_relative_to(root)
        assert (placed.robot is known[id(base.robot)]) is ("robot.q0" not in settings)
