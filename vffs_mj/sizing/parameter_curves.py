"""Continuation in a design parameter at a fixed frequency, as a result that writes and plots."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exact.continuation import ContinuationResult, continue_parameter
from ..errors import SimulationError
from ..files import write_plot, write_table
from ..params import Params
from ..results import BIFURCATION_COLUMNS, CSV_COLUMNS, Curve, bifurcation_row, curve_rows

__all__ = ["ParameterCurve", "parameter_curve"]


@dataclass(frozen=True)
class ParameterCurve:
    """The exact periodic orbit at a fixed frequency continued in one parameter.

    Attributes
    ----------
    params : Params
        The screen; ``key`` is varied, everything else is kept.
    key : str
        The dotted parameter key, e.g. ``panels.slack``; its values are in SI units.
    omega : float
        Excitation frequency [rad/s].
    curve : ContinuationResult
        The continued curve (possibly partial, see ``complete`` and ``message``).
    """

    params: Params
    key: str
    omega: float
    curve: ContinuationResult

    @property
    def complete(self) -> bool:
        return self.curve.complete

    @property
    def message(self) -> str:
        return self.curve.message

    def as_curve(self) -> Curve:
        c = self.curve
        return Curve(method="periodic", direction="", omega=c.omega, B1=c.B1, B2=c.B2, beta1=c.beta1, beta2=c.beta2,
                     B1_h1=c.B1_h1, B2_h1=c.B2_h1, stable=c.stable, max_multiplier=c.max_multiplier)

    def rows(self) -> list[dict]:
        """Rows of ``continuation.csv``: the key's column (SI), then the columns of ``sweep.csv``."""
        return [{self.key: f"{v:.9g}", **row} for v, row in zip(self.curve.value, curve_rows(self.as_curve()))]

    def to_csv(self, path: str | Path) -> Path:
        return write_table(path, (self.key, *CSV_COLUMNS), self.rows())

    def bifurcation_rows(self) -> list[dict]:
        return [{**bifurcation_row("periodic", b), self.key: f"{b.value:.9g}"} for b in self.curve.bifurcations]

    def bifurcations_to_csv(self, path: str | Path) -> Path:
        return write_table(path, (*BIFURCATION_COLUMNS, self.key), self.bifurcation_rows())

    def summary_text(self) -> str:
        c = self.curve
        lines = [f"{self.key} from {c.value[0]:.6g} to {c.value[-1]:.6g} at w = {self.omega:g} rad/s: "
                 f"{len(c.value)} orbits, {int(np.sum(c.stable))} stable"]
        for b in c.bifurcations:
            lines.append(f"  {b.type:<18} {self.key} = {b.value:.6g}  B2 = {b.B2 * 1e3:.4g} mm"
                         + ("  (stability changes)" if b.stability_change else ""))
        if not c.complete:
            lines.append(f"  incomplete: {c.message}")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """B1 and B2 against the parameter, unstable parts dashed, folds marked; returns the figure."""
        from ..plotting import plot_parameter_curve

        return plot_parameter_curve(self, axes=ax)

    def write(self, out: str | Path) -> list[Path]:
        """``continuation.csv``, ``bifurcations.csv`` and ``continuation.png`` in ``out``."""
        out = Path(out)
        png = write_plot(self, out / "continuation.png")
        return [self.to_csv(out / "continuation.csv"), self.bifurcations_to_csv(out / "bifurcations.csv"), png]


def parameter_curve(params: Params, key: str, start: float, stop: float, omega: float) -> ParameterCurve:
    """Continue the exact periodic orbit at ``omega`` [rad/s] in ``key`` from ``start`` to ``stop``.

    A continuation that cannot proceed does not raise: the result holds the curve traced so far
    with ``complete=False`` and the reason in ``message`` (see :func:`vffs_mj.exact.continuation.continue_parameter`).
    """
    try:
        curve = continue_parameter(params, key, float(start), float(stop), float(omega))
    except SimulationError as exc:
        partial = getattr(exc, "partial", None)
        if partial is None:
            raise
        curve = partial
    return ParameterCurve(params=params, key=key, omega=float(omega), curve=curve)
