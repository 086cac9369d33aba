"""The result of a fit: fitted values with their uncertainty, the fitted curve, and its files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..files import write_data_atomic, write_table
from ..params import Params, to_toml
from ..protocol import Result
from .measured import MeasuredCurve
from ..params import unit_of

__all__ = ["FitResult", "FIT_COLUMNS", "FIT_PARAM_COLUMNS"]

FIT_COLUMNS = ("omega_rad_s", "direction", "B1_mm", "B2_mm", "B1_fit_mm", "B2_fit_mm", "B1_residual_mm",
               "B2_residual_mm", "branch_jump")
"""Columns of ``fit.csv``: measured and fitted amplitudes, residual = fit - measured, and whether the
model's sweep fell back to the other stable branch at the point (see :func:`model_amplitudes`)."""

FIT_PARAM_COLUMNS = ("key", "value", "stderr", "ci95_low", "ci95_high", "start", "lower", "upper", "unit")
"""First columns of ``fit_params.csv`` (SI units, named in ``unit``); ``corr_<key>`` columns follow,
then ``converged`` (false for a fit cut short by Ctrl-C: the best parameters so far)."""


@dataclass(frozen=True)
class FitResult(Result):
    """Parameters fitted to a measured curve, with their uncertainty and the fitted curve.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is the measured and fitted
    curves (:data:`FIT_COLUMNS`); ``write(out)`` makes ``fit.csv``, ``fit.toml`` (the fitted
    parameters, for ``--config``), ``fit_params.csv`` and ``fit.png``. Made by
    :func:`~vffs_mj.calibration.fitting.fit`; each parameter is kept as the attribute of the same
    name.

    Parameters
    ----------
    keys : tuple of str
        Fitted parameters (dotted keys of :func:`~vffs_mj.calibration.model.fit_keys`).
    values, stderr, ci_low, ci_high : ndarray
        Fitted values, standard errors and 95 % intervals [SI units of their keys].
    start, lower, upper : ndarray
        Start and bounds of each parameter [SI units of their keys].
    correlation : ndarray (n, n)
        Correlation matrix of the estimates.
    params : Params
        The start's parameters with the fitted values.
    data : MeasuredCurve
        The measured points the fit was made to.
    B1_fit, B2_fit : ndarray
        The fitted model's amplitudes at the measured points [m].
    jump : ndarray of bool
        Points where the model's sweep jumped to the other stable branch.
    measure : str
        ``pp`` (half peak-to-peak) or ``h1`` (first harmonic).
    rms : float
        Residual standard deviation s = sqrt(S / (2m - n)) [m].
    noise : float
        Noise of the data estimated from its second differences [m] (see
        :mod:`vffs_mj.calibration.fitting`).
    minima : int
        Distinct local minima among the starts tried.
    starts : int
        Starts tried.
    evaluations : int
        Model curves computed (residual and Jacobian columns).
    seconds : float
        Wall time of the fit [s].
    warnings : tuple of str
        Parameters the data cannot separate, and other doubts.
    converged : bool
        False for a fit cut short by Ctrl-C: ``values`` are the best evaluated so far, without
        standard errors, intervals or correlations (NaN).

    Examples
    --------
    >>> import vffs_mj as vf
    >>> data = vf.read_measured("measured.csv")  # doctest: +SKIP
    >>> result = vf.fit(data, vf.Params.preset("paper"), ["panels.slack", "panels.k3"])  # doctest: +SKIP
    >>> result.value("panels.slack")  # [m]  # doctest: +SKIP
    """

    keys: tuple
    values: np.ndarray
    stderr: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    start: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    correlation: np.ndarray
    params: Params
    data: MeasuredCurve
    B1_fit: np.ndarray
    B2_fit: np.ndarray
    jump: np.ndarray
    measure: str
    rms: float
    noise: float
    minima: int
    starts: int
    evaluations: int
    seconds: float
    warnings: tuple = field(default_factory=tuple)
    converged: bool = True

    CSV_NAME = "fit.csv"
    PNG_NAME = "fit.png"

    def value(self, key: str) -> float:
        """The fitted value of ``key``."""
        return float(self.values[self.keys.index(key)])

    def rows(self) -> list[dict]:
        """Rows of ``fit.csv`` (:data:`FIT_COLUMNS`), in millimetres."""
        d = self.data
        return [{"omega_rad_s": f"{d.omega[i]:.6f}", "direction": str(d.direction[i]),
                 "B1_mm": d.B1[i] * 1e3, "B2_mm": d.B2[i] * 1e3,
                 "B1_fit_mm": self.B1_fit[i] * 1e3, "B2_fit_mm": self.B2_fit[i] * 1e3,
                 "B1_residual_mm": (self.B1_fit[i] - d.B1[i]) * 1e3,
                 "B2_residual_mm": (self.B2_fit[i] - d.B2[i]) * 1e3, "branch_jump": bool(self.jump[i])}
                for i in range(len(d))]

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``fit.csv`` (:data:`FIT_COLUMNS`)."""
        return FIT_COLUMNS

    def param_rows(self) -> list[dict]:
        """Rows of ``fit_params.csv`` (:data:`FIT_PARAM_COLUMNS` and the correlations)."""
        rows = []
        for k, key in enumerate(self.keys):
            row = {"key": key, "value": self.values[k], "stderr": self.stderr[k], "ci95_low": self.ci_low[k],
                   "ci95_high": self.ci_high[k], "start": self.start[k], "lower": self.lower[k],
                   "upper": self.upper[k], "unit": unit_of(key)}
            row.update({f"corr_{other}": self.correlation[k, j] for j, other in enumerate(self.keys)})
            row["converged"] = str(self.converged).lower()
            rows.append(row)
        return rows

    def params_to_csv(self, path: str | Path) -> Path:
        """Write ``fit_params.csv``: each value, its standard error, 95 % interval and correlations."""
        return write_table(path, list(FIT_PARAM_COLUMNS) + [f"corr_{k}" for k in self.keys] + ["converged"],
                           self.param_rows())

    def to_toml(self) -> str:
        """The fitted parameters as TOML that ``--config`` reads back."""
        head = "" if self.converged else "# interrupted: the best parameters so far, the fit had not converged\n"
        return head + to_toml(self.params)

    def summary(self) -> str:
        """The fitted values, standard errors, intervals and correlations (:meth:`table`)."""
        return self.table()

    def __repr__(self) -> str:
        """One line: what was fitted, on how many points, how well."""
        fitted = ", ".join(f"{k} = {v:.4g}" for k, v in zip(self.keys, self.values))
        return (f"<FitResult on {len(self.data)} points: {fitted}; s = {self.rms * 1e3:.3g} mm"
                + ("" if self.converged else ", not converged") + ">")

    def table(self) -> str:
        """The fitted values, standard errors, intervals and correlations as a text table."""
        lines = [f"{'parameter':<18} {'value':>12} {'std. error':>11} {'95 % interval':>27} {'start':>11}  unit"]
        for k, key in enumerate(self.keys):
            lines.append(f"{key:<18} {self.values[k]:12.5g} {self.stderr[k]:11.3g} "
                         f"{'[' + format(self.ci_low[k], '.5g') + ', ' + format(self.ci_high[k], '.5g') + ']':>27} "
                         f"{self.start[k]:11.4g}  {unit_of(key)}")
        if len(self.keys) > 1:
            lines.append("correlation:")
            short = [k.split(".")[1] for k in self.keys]
            lines.append(" " * 18 + "".join(f"{s:>10}" for s in short))
            for k, s in enumerate(short):
                lines.append(f"{s:<18}" + "".join(f"{c:10.3f}" for c in self.correlation[k]))
        lines.append(f"{len(self.data)} points ({self.data.method or 'no method column'}), measure "
                     f"{'half peak-to-peak' if self.measure == 'pp' else 'first harmonic'}; residual "
                     f"s = sqrt(sum r^2 / (amplitudes - parameters)) = {self.rms * 1e3:.4g} mm, noise from the "
                     f"data ~ {self.noise * 1e3:.3g} mm; "
                     f"{self.starts} start(s), {self.minima} distinct minimum(s); {self.evaluations} curves "
                     f"in {self.seconds:.2f} s")
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """B1 and B2 against w (measured markers, fitted lines) and their residuals below.

        Parameters
        ----------
        ax : sequence of four matplotlib Axes, optional
            (B1, B2, B1 residual, B2 residual); a new 2 x 2 figure when omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting import new_axes

        fig, axes = new_axes(ax, 2, 2, figsize=(10, 6), sharex="col",
                             gridspec_kw={"height_ratios": [3, 1]}) if ax is None else new_axes(ax, 2, 2)
        d = self.data
        styles = {"up": dict(marker="^", color="tab:blue"), "down": dict(marker="v", color="tab:orange")}
        for col, (name, meas, fitted) in enumerate((("B1", d.B1, self.B1_fit), ("B2", d.B2, self.B2_fit))):
            top, bottom = axes[col], axes[2 + col]
            for direction in ("up", "down"):
                sel = np.flatnonzero(d.direction == direction)
                if not len(sel):
                    continue
                sel = sel[np.argsort(d.omega[sel])]
                st = styles[direction]
                top.plot(d.omega[sel], meas[sel] * 1e3, ls="none", ms=4, mfc="none", label=f"measured, {direction}", **st)
                top.plot(d.omega[sel], fitted[sel] * 1e3, "-", color=st["color"], lw=1.2, label=f"fit, {direction}")
                bottom.plot(d.omega[sel], (fitted[sel] - meas[sel]) * 1e3, ls="none", ms=3, **st)
            if name == "B2" and self.params.panels.count:
                top.axhline(self.params.panels.slack * 1e3, color="gray", ls=":", lw=1, label="slack e")
            bottom.axhline(0.0, color="k", lw=0.8)
            top.set_ylabel(f"${name[0]}_{name[1]}$ [mm]")
            bottom.set_ylabel("fit - measured [mm]")
            bottom.set_xlabel("excitation frequency $\\omega$ [rad/s]")
            top.grid(alpha=0.3)
            bottom.grid(alpha=0.3)
            top.legend(fontsize=8, loc="upper left")
        fitted_text = ", ".join(f"{k.split('.')[1]} = {v:.4g}" + (f" {unit_of(k)}" if unit_of(k) not in ("", "-") else "")
                                for k, v in zip(self.keys, self.values))
        fig.suptitle(f"fit on {len(d)} points: {fitted_text}", fontsize=9)
        return fig

    def other_files(self, out: Path) -> list[Path]:
        """``fit.toml`` (:meth:`to_toml`) and ``fit_params.csv`` (:meth:`params_to_csv`)."""
        return [write_data_atomic(out / "fit.toml", self.to_toml()), self.params_to_csv(out / "fit_params.csv")]
