"""Shared fixtures: the PRRR model and oracles that share no code with prrr_pin."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from prrr_pin.robot import Robot

ROOT = Path(__file__).resolve().parents[1]
PRRR_URDF = ROOT / "urdf" / "prrr.urdf"
LINKS = (1.0, 0.8, 0.6)  # l1, l2, l3 [m], README parameter table
Q_START = np.array([0.0, 0.5, -1.0, 0.8])
#: an experiment of two point tasks: the PRRR's hand on the paper's circle, its elbow (link2)
#: held at its start height by a soft task
ELBOW_HELD = {
    "robot": {"urdf": str(PRRR_URDF), "q0": Q_START.tolist()},
    "tasks": [{"type": "frame_position", "frame": "ee", "axes": ["x", "z"]},
              {"type": "frame_position", "frame": "link2", "axes": ["z"],
               "reference": "start", "weight": 10.0}],
    "ik": {"method": "drift_qp", "K": 10.0},
    "trajectory": {"type": "paper_circle", "dt": 0.002, "duration": 1.0},
}


@pytest.fixture(scope="session")
def prrr() -> Robot:
    return Robot.from_urdf(PRRR_URDF)


@pytest.fixture(scope="module", params=["prrr", "ur5", "panda", "solo12"])
def robot(request):
    """The PRRR, the UR5, the Panda and Solo12 (a free-flyer base), each with its yourdfpy
    oracle (tests/oracles.py)."""
    from oracles import load_robot  # oracles imports this module

    return load_robot(request.param)


def paper_fk(q: np.ndarray) -> np.ndarray:
    """ERRATA eq. 14: end-effector (x, y) of the PRRR; y is the URDF's z."""
    l1, l2, l3 = LINKS
    a1, a12, a123 = np.cumsum(q[1:])
    return np.array([
        q[0] + l1 * np.cos(a1) + l2 * np.cos(a12) + l3 * np.cos(a123),
        l1 * np.sin(a1) + l2 * np.sin(a12) + l3 * np.sin(a123),
    ])


HALF = 0.025  # the PRRR's links are bars 5 cm square


def lowest_corner(q: np.ndarray, link: int) -> float:
    """The least height [m] of link ``link`` (1 to 3) of the PRRR, from its planar kinematics:
    each link a bar from its joint along the angle q1 + ... + qi (x-z plane), 5 cm across."""
    origin, angle = np.array([q[0], 0.0]), 0.0
    for i in range(link):
        angle += q[i + 1]
        if i < link - 1:
            origin = origin + LINKS[i] * np.array([np.cos(angle), np.sin(angle)])
    along, across = np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle),
                                                                         np.cos(angle)])
    return min((origin + s * along + w * across)[1]
               for s in (0.0, LINKS[link - 1]) for w in (-HALF, HALF))


def paper_jacobian(q: np.ndarray) -> np.ndarray:
    """ERRATA eq. 15 with the indices corrected."""
    l1, l2, l3 = LINKS
    a1, a12, a123 = np.cumsum(q[1:])
    s1, s12, s123 = np.sin([a1, a12, a123])
    c1, c12, c123 = np.cos([a1, a12, a123])
    return np.array([
        [1.0, -l1 * s1 - l2 * s12 - l3 * s123, -l2 * s12 - l3 * s123, -l3 * s123],
        [0.0, l1 * c1 + l2 * c12 + l3 * c123, l2 * c12 + l3 * c123, l3 * c123],
    ])


def random_prrr_q(rng: np.random.Generator) -> np.ndarray:
    return np.r_[rng.uniform(-2.0, 2.0), rng.uniform(-2.5, 2.5, 3)]


# CI runs the property tests on hypothesis's fixed example sequence, so a red CI reproduces;
# locally every run draws new examples.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


# -- headless Chromium for the replay tests ------------------------------------------------
CHROMIUM = Path("/usr/bin/chromium")  # Debian's package; .ci/run installs it
# software WebGL, headless, and no connection attempts to Google's hosts (a closed network)
CHROMIUM_FLAGS = [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
]


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium (Playwright). Skipped where chromium is absent, unless
    PRRR_PIN_BROWSER_TESTS=required (CI), where its absence fails the tests."""
    if not CHROMIUM.exists():
        message = f"{CHROMIUM} not found (Debian: apt-get install chromium)"
        if os.environ.get("PRRR_PIN_BROWSER_TESTS") == "required":
            pytest.fail(message)
        pytest.skip(message)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_FLAGS
        )
        yield chromium
        chromium.close()


def screenshot(page) -> np.ndarray:
    """(600, 800, 3) RGB pixels of the page, after two animation frames (one full render)."""
    from io import BytesIO

    from PIL import Image

    page.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    return np.asarray(Image.open(BytesIO(page.screenshot())).convert("RGB")).astype(int)


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    """Pixels whose colour differs by more than 30 (of 255) in some channel."""
    return int(np.sum(np.abs(a - b).max(axis=2) > 30))


def meshcat_command(page, path: str, prop: str, value) -> None:
    """Apply one meshcat set_property command in the page and let it render."""
    page.evaluate(
        "([path, prop, value]) => viewer.handle_command("
        "{type: 'set_property', path: path, property: prop, value: value})",
        [path, prop, value],
    )


def listening_addresses(pid: int) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets process ``pid`` listens on, read from /proc."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        target = os.readlink(fd)
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # 0A: LISTEN
                address, port = local.split(":")
                raw = bytes.fromhex(address)
                if table == "tcp":
                    ip = ".".join(str(b) for b in raw[::-1])  # little-endian IPv4
                else:
                    words = [raw[i:i + 4][::-1].hex() for i in range(0, 16, 4)]
                    ip = ":".join(w[j:j + 4] for w in words for j in (0, 4))
                found.append((ip, int(port, 16)))
    return found
