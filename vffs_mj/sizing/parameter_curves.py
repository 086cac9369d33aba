"""Continuation in a design parameter at a fixed frequency, as a result that writes and plots."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..exact.continuation import ContinuationResult, continue_parameter
from ..errors import SimulationError
from ..files import write_table
from ..params import Params
from ..protocol import Result
from ..results import Curve

__all__ = ["ParameterCurve", "parameter_curve"]


@dataclass(frozen=True)
class ParameterCurve(Result):
    """The exact periodic orbit at a fixed frequency continued in one parameter.

    A result of the protocol of :mod:`vffs_mj.protocol`, whose table, files and figure are its
    curve's (:class:`~vffs_mj.exact.continuation.ContinuationResult`): ``write(out)`` makes
    ``continuation.csv``, ``bifurcations.csv`` and ``continuation.png``. Made by
    :func:`parameter_curve`; each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    params : Params
        The screen; ``key`` is varied, everything else is kept.
    key : str
        The dotted parameter key, e.g. ``panels.slack``; its values are in SI units.
    omega : float
        Excitation frequency [rad/s].
    curve : ContinuationResult
        The continued curve (possibly partial, see ``complete`` and ``message``).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> pc = vf.parameter_curve(vf.Params.preset("paper"), "panels.slack", 0.0, 0.03, 100.0)
    >>> pc.complete, len(pc.curve.value)  # doctest: +SKIP
    """

    params: Params
    key: str
    omega: float
    curve: ContinuationResult

    CSV_NAME = ContinuationResult.CSV_NAME
    PNG_NAME = ContinuationResult.PNG_NAME

    @property
    def complete(self) -> bool:
        """Whether the continuation reached ``stop`` (the curve's ``complete``)."""
        return self.curve.complete

    @property
    def message(self) -> str:
        """Why the continuation stopped early ("" when complete)."""
        return self.curve.message

    def as_curve(self) -> Curve:
        """The curve as a :class:`~vffs_mj.results.Curve` of method ``periodic`` (in curve order)."""
        return self.curve.as_curve()

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``continuation.csv``: the key's, then those of ``sweep.csv``."""
        return self.curve.table_columns()

    def table_rows(self) -> list[dict]:
        """Rows of ``continuation.csv``: the key's column (SI), then the columns of ``sweep.csv``."""
        return self.curve.table_rows()

    def rows(self) -> list[dict]:
        """The same as :meth:`table_rows`."""
        return self.table_rows()

    def bifurcation_rows(self) -> list[dict]:
        """Rows of ``bifurcations.csv``; the parameter's value in the last column."""
        return self.curve.bifurcation_rows()

    def bifurcations_to_csv(self, path: str | Path) -> Path:
        """Write ``bifurcations.csv`` to ``path``; returns the path."""
        return write_table(path, self.curve.bifurcation_columns(), self.bifurcation_rows())

    def other_files(self, out: Path) -> list[Path]:
        """``bifurcations.csv``, as the curve writes it."""
        return self.curve.other_files(out)

    def summary(self) -> str:
        """The curve's summary: the range, the orbits, each event, why it stopped if it did."""
        return self.curve.summary()

    def summary_text(self) -> str:
        """The same as :meth:`summary` (its former name)."""
        return self.summary()

    def plot(self, ax=None):
        """B1 and B2 against the parameter, unstable parts dashed, folds marked; returns the figure."""
        return self.curve.plot(ax=ax)

    def __repr__(self) -> str:
        return f"<ParameterCurve in {self.key} at w = {self.omega:g} rad/s: {len(self.curve.value)} orbits>"


def parameter_curve(params: Params, key: str, start: float, stop: float, omega: float) -> ParameterCurve:
    """Continue the exact periodic orbit at ``omega`` [rad/s] in ``key`` from ``start`` to ``stop``.

    A continuation that cannot proceed does not raise: the result holds the curve traced so far
    with ``complete=False`` and the reason in ``message`` (see :func:`vffs_mj.exact.continuation.continue_parameter`).

    Parameters
    ----------
    params : Params
        The screen; every value but ``key`` stays fixed.
    key : str
        Any dotted key that :meth:`Params.replace` accepts with a float value, e.g.
        ``panels.slack``, ``panels.k3``, ``screen.k2x``.
    start, stop : float
        Range of the parameter [SI units of the key]; the curve starts at ``start``.
    omega : float
        Excitation frequency [rad/s].

    Returns
    -------
    ParameterCurve
        The curve, complete or as far as it was traced.

    Raises
    ------
    ParamError
        For an unknown key, a value it does not accept, or ``start == stop``.
    SimulationError
        Only when the continuation fails before it has a curve to return.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> pc = vf.parameter_curve(vf.Params.preset("paper"), "panels.slack", 0.0, 0.03, 100.0)
    >>> fig = pc.plot()
    """
    try:
        curve = continue_parameter(params, key, float(start), float(stop), float(omega))
    except SimulationError as exc:
        partial = getattr(exc, "partial", None)
        if partial is None:
            raise
        curve = partial
    return ParameterCurve(params=params, key=key, omega=float(omega), curve=curve)
