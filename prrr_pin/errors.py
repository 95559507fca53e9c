"""The root of prrr_pin's errors: input that cannot be used (a config, a robot, a results
folder, a replay, a server). Its message is one line for the user; the command prints it and
exits with EXIT_BAD_INPUT. And the command's other exit codes."""

from __future__ import annotations


class PrrrPinError(Exception):
    """Input prrr_pin cannot use; the message names the file, key or value."""


class ConfigError(PrrrPinError, ValueError):
    """A configuration that cannot be run; the message is one line for the user."""


class ModelError(PrrrPinError, ValueError):
    """A robot description that cannot be used: missing file, unknown frame or joint."""


class InputError(PrrrPinError, ValueError):
    """An argument of the Python API that cannot be used (a size, a sign, a name)."""


def first_line(exc: BaseException, default: str = "") -> str:
    """The first line of an exception's message (``default``, else its type's name, where it
    has none): what a one-line error quotes of a library's."""
    return (str(exc).strip().splitlines() or [default or type(exc).__name__])[0]


EXIT_BAD_INPUT = 2  #: input that cannot be used; nothing written, nothing lost
EXIT_FAILED_STEPS = 3  #: the run is written, but some step had no solution (FAILED)
#: Ctrl-C, SIGTERM or SIGHUP exit 128 + the signal's number (130, 143, 129); what was done
#: is written, marked interrupted (:mod:`prrr_pin.interrupts`)
