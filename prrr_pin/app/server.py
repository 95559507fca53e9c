"""A meshcat server on loopback only, in a process of its own.

meshcat 0.3.2's bridge binds its ZMQ side to 127.0.0.1 but its HTTP and websocket side to every
interface; :class:`LoopbackBridge` binds that side to 127.0.0.1 too. ``python -m
prrr_pin.app.server [--port N]`` prints ``zmq_url=...`` and ``web_url=...`` once both listen (or
``error=...`` and exits 2), and exits when the process that started it is gone.
:class:`MeshcatServer` starts that process, reads the two addresses with a timeout and always
ends the process it started.
"""

from __future__ import annotations

import argparse
import functools
import os
import select
import subprocess
import sys
import threading
import time
from types import TracebackType

from ..errors import PrrrPinError

HOST = "127.0.0.1"


class ServerError(PrrrPinError, RuntimeError):
    """The meshcat server did not start; the message is one line for the user."""


class MeshcatServer:
    """``with MeshcatServer(port) as server:`` a running server at ``server.zmq_url`` and
    ``server.web_url``; ``port=None`` picks free ports (from 7000 for HTTP, 6000 for ZMQ)."""

    def __init__(self, port: int | None = None, timeout_s: float = 20.0):
        self.port, self.timeout_s = port, timeout_s
        self.zmq_url = self.web_url = ""
        self._process: subprocess.Popen[bytes] | None = None

    def __enter__(self) -> MeshcatServer:
        command = [sys.executable, "-m", "prrr_pin.app.server"]
        if self.port is not None:
            command += ["--port", str(self.port)]
        # a session of its own: a Ctrl-C in the terminal reaches us, and we end the server
        self._process = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        try:
            fields = self._read_addresses()
        except BaseException:
            self.stop()
            raise
        self.zmq_url, self.web_url = fields["zmq_url"], fields["web_url"]
        return self

    def _read_addresses(self) -> dict[str, str]:
        assert self._process is not None and self._process.stdout is not None
        stdout, text, fields = self._process.stdout.fileno(), b"", {}
        deadline = time.monotonic() + self.timeout_s
        while "zmq_url" not in fields or "web_url" not in fields:
            remaining = deadline - time.monotonic()
            ready, _, _ = select.select([stdout], [], [], max(remaining, 0.0))
            if not ready:
                raise ServerError(f"meshcat server gave no address within {self.timeout_s:g} s")
            chunk = os.read(stdout, 4096)
            if not chunk:
                raise ServerError("meshcat server stopped before it listened")
            *lines, text = (text + chunk).split(b"\n")
            for line in lines:
                key, _, value = line.decode().strip().partition("=")
                if key == "error":
                    raise ServerError(value)
                fields[key] = value
        return fields

    def alive(self) -> bool:
        return self._process is not None and self._process.poll() is None

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    def stop(self) -> None:
        """End the server process (SIGTERM, then SIGKILL after 5 s)."""
        if self._process is None:
            return
        if self._process.poll() is None:
            self._process.terminate()
            try:
                self._process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
        if self._process.stdout is not None:
            self._process.stdout.close()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.stop()


def _bridge_class() -> type:
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):
        """meshcat's bridge with its HTTP and websocket side on loopback only."""

        def make_app(self):  # tornado.web.Application
            app = super().make_app()
            app.listen = functools.partial(app.listen, address=HOST)
            return app

    return LoopbackBridge


def main(argv: list[str] | None = None) -> int:
    args_parser = argparse.ArgumentParser(description="meshcat server on 127.0.0.1")
    args_parser.add_argument("--port", type=int, help="HTTP port (default: the first free one)")
    args = args_parser.parse_args(argv)
    try:
        bridge = _bridge_class()(host=HOST, port=args.port)
    except OSError as exc:
        print(f"error=port {args.port} on {HOST} is not free ({exc.strerror})", flush=True)
        return 2
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    threading.Thread(target=_exit_with_parent, args=(os.getppid(),), daemon=True).start()
    bridge.run()
    return 0


def _exit_with_parent(parent: int, period_s: float = 0.2) -> None:
    """End this server when the command that started it is gone, even killed outright (its
    children are then handed to another parent)."""
    while os.getppid() == parent:
        time.sleep(period_s)
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
