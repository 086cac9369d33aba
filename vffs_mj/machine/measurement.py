"""From accelerometer records to amplitude-frequency curves: the paper's test pipeline (Section IV.A, Fig. 8).

The paper's test measured the two frames with accelerometers at their centroids while a frequency
converter swept the motor, and integrated the accelerations twice to displacements. Here the
same is done to a CSV record: only ``time_s`` and the accelerometers' channels are needed
(``rotor_speed_rad_s`` is used where present; every other column, the true displacements among
them, is ignored). A screen names its channels (:meth:`vffs_mj.screens.Screen.accelerometers`):
the paper's screen ``a1`` and ``a3``, the frames' accelerations along the deck at their centroids;
the planar screen also one per measuring point, frame and direction (``feed_main_along``, ...,
``discharge_floating_normal``). Each channel is a linear function of the coordinates, so the
coordinates' displacements follow from the channels' by least squares; a record must hold enough
channels to fix them (the planar screen: its measuring points, or its coordinates' own rows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

from ..errors import ParamError
from ..files import read_csv_rows
from ..params import Params
from ..physics import G
from ..protocol import Result
from ..results import CSV_COLUMNS, Curve, SweepResult

__all__ = ["G", "MIN_ROWS", "AccelerationRecord", "MeasureSettings", "Measurement", "read_accelerations",
           "integrate_twice", "estimate_speed", "measure", "channel_columns"]

MIN_ROWS = 200
"""Fewest samples a record must have."""


def channel_columns(screen) -> tuple[str, ...]:
    """The CSV columns of a screen's accelerometer channels, in g (``a1_g``, ``a3_g``, ``feed_main_along_g``, ...)."""
    return tuple(f"{name}_g" for name, _ in screen.accelerometers())


@dataclass(frozen=True)
class AccelerationRecord:
    """Accelerometer channels against time.

    Made by :func:`read_accelerations` (or directly, from arrays); each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    time : ndarray
        Time [s], strictly increasing.
    a1 : ndarray, optional
        Acceleration of the main frame x1'' along the deck at its centroid [m/s^2].
    a3 : ndarray, optional
        Acceleration of the floating frame x3'' [m/s^2] (x3 = x1 - x2).
    speed : ndarray or None
        Rotor speed [rad/s] when the record has it.
    source : str
        Where it came from (for messages).
    channels : dict, optional
        More channels by name (:meth:`vffs_mj.screens.Screen.accelerometers`) [m/s^2]; ``a1`` and
        ``a3`` join them.

    Examples
    --------
    >>> import numpy as np
    >>> import vffs_mj as vf
    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> a1 = 9.0 * np.sin(100.0 * t)  # [m/s^2]
    >>> record = vf.AccelerationRecord(time=t, a1=a1, a3=2.0 * a1, source="synthetic")
    """

    time: np.ndarray
    a1: np.ndarray | None = None
    a3: np.ndarray | None = None
    speed: np.ndarray | None = None
    source: str = ""
    channels: dict | None = None

    def __post_init__(self):
        where = f"'{self.source}': " if self.source else "record: "
        try:
            t = np.asarray(self.time, dtype=float)
        except (TypeError, ValueError):
            raise ParamError(f"{where}time must be numbers [s]") from None
        if t.ndim != 1 or len(t) < MIN_ROWS:
            raise ParamError(f"{where}{t.size} samples, need at least {MIN_ROWS} (a 1-D time [s])")
        if not np.all(np.isfinite(t)):
            raise ParamError(f"{where}time has a value that is not a finite number")
        if np.any(np.diff(t) <= 0):
            i = int(np.nonzero(np.diff(t) <= 0)[0][0])
            raise ParamError(f"{where}time must increase (sample {i + 1}: {t[i]:g} then {t[i + 1]:g} s)")
        named = dict(self.channels or {})
        named.update({k: getattr(self, k) for k in ("a1", "a3", "speed") if getattr(self, k) is not None})
        if not any(k != "speed" for k in named):
            raise ParamError(f"{where}no accelerometer channel (a1, a3 or channels)")
        for name, values in named.items():
            try:
                v = np.asarray(values, dtype=float)
            except (TypeError, ValueError):
                raise ParamError(f"{where}channel {name} must be numbers") from None
            if v.shape != t.shape:
                raise ParamError(f"{where}channel {name} has {v.size} samples, time has {t.size}")
            if not np.all(np.isfinite(v)):
                raise ParamError(f"{where}channel {name} has a value that is not a finite number")

    def all_channels(self) -> dict:
        """Every channel by name [m/s^2]: ``channels`` with ``a1`` and ``a3``."""
        out = dict(self.channels or {})
        for name in ("a1", "a3"):
            if getattr(self, name) is not None:
                out[name] = np.asarray(getattr(self, name), dtype=float)
        return out


def read_accelerations(path: str | Path, params=None) -> AccelerationRecord:
    """Read ``time_s``, the accelerometer channels and, if present, ``rotor_speed_rad_s``.

    The channels are the screen's (:meth:`vffs_mj.screens.Screen.accelerometers`; default the
    paper's, ``a1_g``/``a3_g`` or ``a1_m_s2``/``a3_m_s2``); every other column (true displacements
    among them) is ignored.

    Parameters
    ----------
    path : str or Path
        A CSV file with a header row, e.g. the ``runup.csv`` that ``vffs runup`` writes.
    params : Params or Screen, optional
        The screen whose channels to read (default: the paper's).

    Returns
    -------
    AccelerationRecord
        The accelerations in m/s^2 (columns in g are multiplied by the standard gravity), the
        rotor speed where the file has it, ``source`` the path.

    Raises
    ------
    ParamError
        One line for a missing or unreadable file, a missing column, too few rows, a value that is
        not a finite number, or a time column that does not increase.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> record = vf.read_accelerations("runup.csv")  # doctest: +SKIP
    >>> m = vf.measure(record)  # doctest: +SKIP
    """
    path = Path(path)
    rows = read_csv_rows(path)
    if not rows:
        raise ParamError(f"'{path}' is empty: expected a CSV with time_s, a1_g and a3_g")
    header = [h.strip() for h in rows[0]]
    index = {name: i for i, name in enumerate(header)}
    if "time_s" not in index:
        raise ParamError(f"'{path}': no column time_s (columns: {', '.join(header[:8])})")
    from ..screens import as_screen

    screen = as_screen(params if params is not None else Params())
    wanted = [name for name, _ in screen.accelerometers()]
    unit = None
    for suffix, scale in (("_g", G), ("_m_s2", 1.0)):
        if any(f"{c}{suffix}" in index for c in wanted):
            unit = (suffix, scale)
            break
    present = [c for c in wanted if unit is not None and f"{c}{unit[0]}" in index]
    rows_of = dict(screen.accelerometers())
    if unit is None or not present or np.linalg.matrix_rank(np.array([rows_of[c] for c in present])) < screen.m:
        need = _fixing_channels(screen)
        has = f"; it has {', '.join(c + unit[0] for c in present)}" if unit is not None and present else ""
        raise ParamError(f"'{path}': needs the columns {_and(c + '_g' for c in need)} "
                         f"(or {_and(c + '_m_s2' for c in need)}) to fix the {screen.title}'s "
                         f"{screen.m} coordinates{has}")
    data = rows[1:]
    if len(data) < MIN_ROWS:
        raise ParamError(f"'{path}': {len(data)} rows, need at least {MIN_ROWS}")
    names = ["time_s", *(f"{c}{unit[0]}" for c in present)] + (["rotor_speed_rad_s"] if "rotor_speed_rad_s" in index
                                                              else [])
    cols = {}
    for name in names:
        j = index[name]
        values = np.empty(len(data))
        for i, row in enumerate(data):
            try:
                values[i] = float(row[j])
            except (ValueError, IndexError):
                cell = row[j] if j < len(row) else ""
                raise ParamError(f"'{path}' line {i + 2}, column {name}: {cell!r} is not a number") from None
            if not math.isfinite(values[i]):
                raise ParamError(f"'{path}' line {i + 2}, column {name}: {row[j]!r} is not a finite number")
        cols[name] = values
    t = cols["time_s"]
    if np.any(np.diff(t) <= 0):
        i = int(np.nonzero(np.diff(t) <= 0)[0][0])
        raise ParamError(f"'{path}' line {i + 3}: time_s must increase ({t[i]:g} then {t[i + 1]:g})")
    channels = {c: cols[f"{c}{unit[0]}"] * unit[1] for c in present}
    return AccelerationRecord(time=t, a1=channels.pop("a1", None), a3=channels.pop("a3", None),
                              speed=cols.get("rotor_speed_rad_s"), source=str(path), channels=channels or None)


def _fixing_channels(screen) -> list[str]:
    """The first of the screen's accelerometer channels, in its order, that together fix its coordinates."""
    chosen, rows = [], []
    for name, row in screen.accelerometers():
        if np.linalg.matrix_rank(np.array(rows + [row])) > len(rows):
            chosen.append(name)
            rows.append(row)
        if len(rows) == screen.m:
            break
    return chosen


def _and(names) -> str:
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


@dataclass(frozen=True)
class MeasureSettings:
    """How accelerations become amplitudes.

    Parameters
    ----------
    highpass_hz : float
        Corner of the 4th-order Butterworth high-pass (zero phase) applied to the acceleration and
        after each integration, which removes the sensor offset and the drift of integration [Hz].
    lowpass_factor : float
        Low-pass corner as a multiple of the highest speed (removes noise above the harmonics).
    revolutions : int
        Revolutions per analysis window.
    harmonics : int
        Harmonics of the rotor speed fitted in each window (the panels make x2 non-sinusoidal).
    bin_width : float
        Width of the speed bins the windows are averaged into [rad/s].
    edge_periods : float
        Samples closer to the record's ends than this many periods of the high-pass corner are not
        used where the record starts or ends in motion: there the filter's start-up (the record
        cut mid-oscillation) distorts the displacement (a sine cut at a random phase: 7 % error
        2-4 periods from the end, 0.2 % at 4-6). An end at rest (the first or last second quieter
        than 1 % of the largest acceleration, as a run-up's start) is kept.
    """

    highpass_hz: float = 1.0
    lowpass_factor: float = 6.0
    revolutions: int = 3
    harmonics: int = 4
    bin_width: float = 1.0
    edge_periods: float = 4.0


def _uniform(rec: AccelerationRecord):
    """(t, channels, speed, dt) on a uniform clock (the record's own where it is uniform)."""
    t = rec.time
    dt = float(np.median(np.diff(t)))
    channels = rec.all_channels()
    if np.allclose(np.diff(t), dt, rtol=1e-3):
        return t, channels, rec.speed, dt
    tu = np.arange(t[0], t[-1], dt)
    interp = lambda y: None if y is None else np.interp(tu, t, y)  # noqa: E731
    return tu, {k: interp(v) for k, v in channels.items()}, interp(rec.speed), dt


def integrate_twice(a: np.ndarray, dt: float, highpass_hz: float, lowpass_hz: float | None = None) -> np.ndarray:
    """Displacement from acceleration: high-pass, integrate, high-pass, integrate, high-pass.

    The high-pass (4th-order Butterworth, forward and backward so without phase shift) removes a
    sensor offset and the drift that each integration (trapezoidal rule) adds; ``lowpass_hz``
    optionally removes noise far above the signal first.
    """
    fs = 1.0 / dt
    hp = signal.butter(4, highpass_hz, "highpass", fs=fs, output="sos")
    # Pad by three time constants of the high-pass, so that its start-up at the record's ends
    # (odd extension) has died out inside the padding.
    pad = min(len(a) - 1, int(3 * fs / highpass_hz))
    y = a - np.mean(a)
    if lowpass_hz is not None and lowpass_hz < 0.45 * fs:
        y = signal.sosfiltfilt(signal.butter(4, lowpass_hz, "lowpass", fs=fs, output="sos"), y, padlen=pad, padtype="even")
    y = signal.sosfiltfilt(hp, y, padlen=pad, padtype="even")
    for _ in range(2):
        y = np.concatenate([[0.0], np.cumsum(0.5 * dt * (y[1:] + y[:-1]))])
        y = signal.sosfiltfilt(hp, y, padlen=pad, padtype="even")
    return y


def estimate_speed(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Speed and phase of the excitation from the upward zero crossings of a displacement.

    A Schmitt trigger (thresholds +-0.2 of the local RMS) counts one cycle per upward crossing, so
    noise cannot add crossings; the phase is 2 pi per cycle, linear in time between crossings,
    and the speed its derivative (smoothed over three cycles).

    Returns
    -------
    speed, phase : ndarray
        [rad/s] and [rad] at the times ``t`` (NaN before the first and after the last crossing).
    """
    n = len(x)
    win = max(3, n // 200)
    rms = np.sqrt(np.convolve(x * x, np.ones(win) / win, mode="same"))
    hi, lo = 0.2 * rms, -0.2 * rms
    crossings = []
    armed = False
    for i in range(1, n):
        if x[i] < lo[i]:
            armed = True
        elif armed and x[i] > hi[i]:
            # Refine: the last sign change before the upper threshold.
            j = i
            while j > 0 and x[j - 1] > 0:
                j -= 1
            if j > 0:
                crossings.append(t[j - 1] + (t[j] - t[j - 1]) * (-x[j - 1]) / (x[j] - x[j - 1]))
            armed = False
    tc = np.asarray(crossings)
    if len(tc) < 5:
        raise ParamError("cannot estimate the speed: fewer than 5 oscillation cycles in the record")
    cycles = np.arange(len(tc))
    phase = np.interp(t, tc, 2 * np.pi * cycles, left=np.nan, right=np.nan)
    # Speed over three cycles, centred.
    w = np.full(len(tc), np.nan)
    w[1:-1] = 2 * np.pi * 2 / (tc[2:] - tc[:-2])
    w[0], w[-1] = w[1], w[-2]
    speed = np.interp(t, tc, w, left=np.nan, right=np.nan)
    return speed, phase


@dataclass(frozen=True)
class Measurement(Result):
    """The curves recovered from a record, with the exact steady curve of its parameters beside them.

    A result of the protocol of :mod:`vffs_mj.protocol`: its table is the measured rows of
    ``sweep.csv`` (the columns of :data:`vffs_mj.results.CSV_COLUMNS`); ``write(out)`` makes
    ``sweep.csv`` and ``sweep.png``. Made by :func:`measure`; each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    sweep : SweepResult
        One curve, method ``measured``, direction ``up`` or ``down`` (how the speed went).
    reference : Curve
        The exact periodic curve (:func:`vffs_mj.exact.curves.steady_curve`) of
        ``sweep.params`` over the same speeds, for the plot.
    speed_source : str
        ``column`` (``rotor_speed_rad_s``) or ``estimated`` (zero crossings).
    """

    sweep: SweepResult
    reference: Curve
    speed_source: str

    @property
    def curve(self) -> Curve:
        """The measured curve (``method="measured"``), ``sweep``'s only one."""
        return self.sweep.curves[0]

    CSV_NAME = "sweep.csv"
    PNG_NAME = "sweep.png"
    PNG_DPI = 120

    def table_columns(self) -> tuple[str, ...]:
        """The columns of ``sweep.csv`` (:data:`vffs_mj.results.CSV_COLUMNS`)."""
        return CSV_COLUMNS

    def table_rows(self) -> list[dict]:
        """The measured rows of ``sweep.csv``."""
        return self.sweep.rows()

    def summary(self) -> str:
        """The measured range and the peaks of B1 and B2 (:meth:`summary_lines`)."""
        return "".join(line + "\n" for line in self.summary_lines())

    def __repr__(self) -> str:
        """One line: the points, their range, how the speed was found."""
        c = self.curve
        if not len(c.omega):
            return "<Measurement: no points>"
        return (f"<Measurement: {len(c.omega)} points {c.direction}, {c.omega.min():.4g}-{c.omega.max():.4g} rad/s, "
                f"speed {self.speed_source}>")

    def plot(self, ax=None):
        """The measured points over the exact steady curve, Fig. 11 style; returns the figure."""
        both = SweepResult(params=self.sweep.params, curves=(self.reference, self.curve))
        return both.plot(ax=ax, title=f"measured from accelerations (speed: {self.speed_source})")

    def summary_lines(self) -> list[str]:
        """The measured range and every resonance peak of B1 and B2 (a largest value at the end of
        the range, which is not a peak, marked ``*``)."""
        c = self.curve
        parts = []
        for name in ("B1", "B2"):
            peaks = [f"{v * 1e3:.3f} mm at {w:.1f} rad/s{'' if peak else '*'}" for v, w, peak in c.listed_peaks(name)]
            parts.append(f"{name} peak{'s' if len(peaks) > 1 else ''} " + ", ".join(peaks))
        lines = [f"measured {len(c.omega)} points from {c.omega.min():.1f} to {c.omega.max():.1f} rad/s "
                 f"({c.direction}, speed {self.speed_source}); " + "; ".join(parts)]
        if any("*" in p for p in parts):
            lines.append("* not a peak: the largest value, at the end of the measured range")
        return lines


def _window_fit(t, phase, x, harmonics):
    """Least-squares fit of mean, trend and harmonics of the phase; half peak-to-peak of the periodic part."""
    tc = t - t.mean()
    cols = [np.ones_like(t), tc]
    for h in range(1, harmonics + 1):
        cols += [np.cos(h * phase), np.sin(h * phase)]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    grid = np.linspace(0, 2 * np.pi, 181)
    periodic = sum(coef[2 * h] * np.cos(h * grid) + coef[2 * h + 1] * np.sin(h * grid)
                   for h in range(1, harmonics + 1))
    return 0.5 * float(np.ptp(periodic))


def measure(record: AccelerationRecord, params=None,
            settings: MeasureSettings | None = None) -> Measurement:
    """Amplitude-frequency curves B1(w), B2(w) from a screen's accelerometers.

    Parameters
    ----------
    record : AccelerationRecord
        The accelerometer channels (and the rotor speed, if recorded) against time.
    params : Params or Screen, optional
        The screen the channels are on (which coordinates they see) and of the reference curve in
        the plot (default: the paper's screen).
    settings : MeasureSettings, optional
        Filters, windows and speed bins; default ``MeasureSettings()``.

    Returns
    -------
    Measurement
        The measured curve (direction ``up`` or ``down``, as the speed went), the exact steady
        curve of ``params`` over the same speeds, and how the speed was found.

    Raises
    ------
    ParamError
        For a record too short for the high-pass's settling, with channels that do not fix the
        screen's coordinates, or with too few whole revolutions above twice the high-pass corner.

    Notes
    -----
    Each channel is integrated twice to a displacement (:func:`integrate_twice`) and the
    coordinates are the least-squares solution of the channels' rows (the paper's screen: x1 from
    a1, x2 = x1 - x3 from a1 - a3, eq. 5); over windows of a few revolutions the displacement is
    fitted by a mean, a trend and the first harmonics of the rotor's phase, and the half
    peak-to-peak of the fitted periodic part is the amplitude at the window's mean speed. The
    windows are averaged in speed bins. Speeds below twice the high-pass corner are dropped
    (the filter would take amplitude off them).

    This is the paper's test pipeline (Section IV.A, Fig. 8): accelerometers at the frames'
    centroids, the accelerations integrated twice to displacements.

    Examples
    --------
    >>> import vffs_mj as vf
    >>> p = vf.Params.preset("paper")
    >>> run = vf.run_up(p, to_omega=98.6)
    >>> run.to_csv("runup.csv")  # doctest: +SKIP
    >>> m = vf.measure(vf.read_accelerations("runup.csv"), p)  # doctest: +SKIP
    """
    from ..screens import as_screen

    settings = settings or MeasureSettings()
    screen = as_screen(params if params is not None else Params())
    params = screen.params
    t, channels, speed, dt = _uniform(record)
    rows = dict(screen.accelerometers())
    unknown = [c for c in channels if c not in rows]
    if unknown:
        raise ParamError(f"'{record.source}': channel {unknown[0]!r} is not one of the {screen.title}'s "
                         f"({', '.join(rows)})")
    if not channels:
        raise ParamError(f"'{record.source}': no accelerometer channel")
    names = list(channels)
    R = np.array([rows[c] for c in names])
    if np.linalg.matrix_rank(R) < screen.m:
        raise ParamError(f"'{record.source}': the channels {', '.join(names)} do not fix the {screen.title}'s "
                         f"{screen.m} coordinates; record more of {', '.join(rows)}")
    w_top = float(np.nanmax(speed)) if speed is not None else 0.5 * math.pi / dt / settings.lowpass_factor
    lowpass = settings.lowpass_factor * max(w_top, 1.0) / (2 * math.pi)
    disp = np.column_stack([integrate_twice(channels[c], dt, settings.highpass_hz, lowpass) for c in names])
    q = np.linalg.lstsq(R, disp.T, rcond=None)[0].T
    x1, x2 = q[:, screen.main], q[:, screen.relative]
    edge = settings.edge_periods / settings.highpass_hz
    acc = np.column_stack([channels[c] for c in names])
    peak = max(float(np.max(np.abs(acc - acc.mean(axis=0)))), 1e-300)

    def at_rest(sel):
        return bool(np.all(np.ptp(acc[sel], axis=0) < 0.02 * peak))

    head = t <= t[0] + 1.0
    tail = t >= t[-1] - 1.0
    inner = ((t >= t[0] + edge) | at_rest(head)) & ((t <= t[-1] - edge) | at_rest(tail))
    if np.count_nonzero(inner) < MIN_ROWS // 2:
        raise ParamError(f"'{record.source}': the record is too short: {t[-1] - t[0]:.3g} s, need more than "
                         f"{2 * edge:.3g} s (the high-pass's settling at both ends is dropped)")
    if speed is not None:
        source = "column"
        phase = np.concatenate([[0.0], np.cumsum(0.5 * dt * (speed[1:] + speed[:-1]))])
    else:
        source = "estimated"
        x3 = x1 - x2
        # The floating frame moves most: its crossings are the clearest.
        speed, phase = np.full(len(t), np.nan), np.full(len(t), np.nan)
        speed[inner], phase[inner] = estimate_speed(t[inner], (x3 if np.std(x3) > np.std(x1) else x1)[inner])
    w_min = 2 * (2 * math.pi * settings.highpass_hz)
    ok = np.isfinite(phase) & np.isfinite(speed) & inner
    rev = np.full(len(t), -1, dtype=np.int64)
    rev[ok] = np.floor(np.abs(phase[ok]) / (2 * np.pi)).astype(np.int64)
    omega, B1, B2 = [], [], []
    # Windows of `revolutions` whole revolutions, one revolution apart.
    first = {}
    for i in np.nonzero(ok)[0]:
        first.setdefault(int(rev[i]), i)
    for k in sorted(first):
        end_rev = k + settings.revolutions
        if end_rev not in first:
            continue
        sel = np.arange(first[k], first[end_rev])
        sel = sel[ok[sel]]
        if len(sel) < 8 * settings.harmonics:
            continue
        w = float(np.mean(speed[sel]))
        span = phase[sel[-1]] - phase[sel[0]]
        if w < w_min or span < 2 * np.pi * settings.revolutions * 0.9:
            continue
        omega.append(w)
        B1.append(_window_fit(t[sel], phase[sel], x1[sel], settings.harmonics))
        B2.append(_window_fit(t[sel], phase[sel], x2[sel], settings.harmonics))
    if len(omega) < 2:
        raise ParamError(f"'{record.source}': too few whole revolutions above {w_min:.1f} rad/s to measure a curve")
    omega, B1, B2 = (np.asarray(v) for v in (omega, B1, B2))
    bins = np.floor(omega / settings.bin_width).astype(np.int64)
    keys = np.unique(bins)
    wb = np.array([omega[bins == b].mean() for b in keys])
    b1 = np.array([B1[bins == b].mean() for b in keys])
    b2 = np.array([B2[bins == b].mean() for b in keys])
    direction = "up" if np.nanmean(np.diff(speed[ok])) >= 0 else "down"
    order = np.argsort(wb) if direction == "up" else np.argsort(wb)[::-1]
    nan = np.full(len(wb), np.nan)
    curve = Curve(method="measured", direction=direction, omega=wb[order], B1=b1[order], B2=b2[order],
                  beta1=nan, beta2=nan)
    from ..exact.curves import steady_curve

    reference = steady_curve(params, max(wb.min(), 1.0), wb.max())
    return Measurement(sweep=SweepResult(params=params, curves=(curve,)), reference=reference, speed_source=source)
