"""Errors of vffs-mj: every layer may raise and catch these (the CLI turns them into one line)."""

from __future__ import annotations

import warnings

__all__ = ["VffsError", "ParamError", "SimulationError", "Interrupted", "VffsWarning", "warn"]


class VffsError(Exception):
    """Base class of the errors that vffs-mj raises on purpose."""


class ParamError(VffsError, ValueError):
    """A parameter, configuration file, option or override that cannot be accepted.

    The message is one line that names the offending key, value or file and says what is allowed.
    The command line prints it as ``vffs: error: <message>`` and exits with status 2.

    A message about one argument of a library function starts with that argument's name, e.g.
    ``samples = 0: must be >= 1``. The name is also in ``parameter``. The library never names a
    command-line flag; the command line puts its flag (``--samples``) in place of the name
    (:func:`vffs_mj.cli.options.cli_message`).

    Parameters
    ----------
    message : str
        The one-line message.
    parameter : str, optional
        Name of the library argument or dotted parameter key the message is about; kept as the
        attribute ``parameter`` (None when the message is not about one argument).
    """

    def __init__(self, message: str = "", parameter: str | None = None):
        super().__init__(message)
        self.parameter = parameter


class SimulationError(VffsError, RuntimeError):
    """A time integration that failed: NaN or infinity, or a MuJoCo warning.

    The command line prints it as ``vffs: simulation failed: <message>`` and exits with status 1.
    """


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a computation that stopped its workers cleanly and kept what had finished.

    A KeyboardInterrupt, so that code which does not know it still stops. ``partial`` holds the
    result computed so far (e.g. a :class:`~vffs_mj.results.SweepResult` with the finished points,
    the point cut short flagged ``converged=False``), or None when nothing had finished.
    The command line writes it and exits with status 130.

    Parameters
    ----------
    partial : object, optional
        The result computed so far, kept as the attribute ``partial``; None when nothing had
        finished.
    """

    def __init__(self, partial=None):
        super().__init__("interrupted")
        self.partial = partial


class VffsWarning(UserWarning):
    """A result that is computed but doubtful.

    Points not converged, a likely unit slip, an option without effect. The command line prints
    it as ``vffs: warning: <message>`` on stderr, also with ``--quiet``.
    """


def warn(message: str) -> None:
    """Issue a :class:`VffsWarning` (one line: what, the value, what it likely means)."""
    warnings.warn(message, VffsWarning, stacklevel=2)
