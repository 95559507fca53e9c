"""The meshcat server process: loopback only, free ports for a second server, a clear error for
a port in use, and no process left behind."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest
from conftest import listening_addresses

from prrr_pin.app.server import MeshcatServer, ServerError


def gone(pid: int, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not Path(f"/proc/{pid}").exists():
            return True
        time.sleep(0.05)
    return False


def test_two_servers_listen_on_loopback_only_and_end_with_their_context() -> None:
    with MeshcatServer() as first, MeshcatServer() as second:
        assert first.web_url != second.web_url and first.zmq_url != second.zmq_url
        for server in (first, second):
            assert server.web_url.startswith("http://127.0.0.1:")
            assert server.zmq_url.startswith("tcp://127.0.0.1:")
            addresses = listening_addresses(server.pid)
            assert len(addresses) == 2  # HTTP/websocket and ZMQ
            assert {ip for ip, _ in addresses} == {"127.0.0.1"}
            http_port = int(server.web_url.split(":")[2].split("/")[0])
            assert http_port in {port for _, port in addresses}
        pids = (first.pid, second.pid)
    assert all(gone(pid) for pid in pids)


def test_a_port_in_use_is_a_clear_error() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ServerError, match=f"port {port} on 127.0.0.1 is not free"):
            MeshcatServer(port).__enter__()


def test_a_chosen_free_port_is_used() -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with MeshcatServer(port) as server:
        assert server.web_url == f"http://127.0.0.1:{port}/static/"
