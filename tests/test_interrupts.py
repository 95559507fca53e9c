"""The command line's stop signals, seen from a process of their own."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

#: a command whose SIGINT lands inside an ``exec`` of a string, as it does when Ctrl-C comes
#: while dataclasses or namedtuple build their methods during the imports
INTERRUPTED_EXEC = """\
import sys
from prrr_pin import interrupts

def main() -> int:
    try:
        with interrupts.stopping():
            exec("import os, signal\\nos.kill(os.getpid(), signal.SIGINT)\\nwhile True: pass")
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return interrupts.exit_code()
    return 0

sys.exit(main())
"""


def test_a_stop_inside_an_exec_of_a_string_exits_128_plus_the_signal(tmp_path: Path) -> None:
    """Under ``python -m``, CPython ends a process by SIGINT (-2) when its last ``exec`` of a
    string was left by a KeyboardInterrupt, even one caught; the handled stop exits 130."""
    (tmp_path / "stop_in_exec.py").write_text(INTERRUPTED_EXEC)
    proc = subprocess.run([sys.executable, "-m", "stop_in_exec"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert (proc.returncode, proc.stderr) == (130, "stopped\n")
