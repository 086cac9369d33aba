"""The result of a particle bed on the screen (:mod:`vffs_mj.particles.screen`): what a designer reads.

Every mean is taken over the measured window: whole periods after the bed's own settling
(:data:`~vffs_mj.particles.result.SETTLE_PERIODS`, or half the run when it is shorter than twice
that). Places along the deck are the panels' spans (panel 1 at the feed end); "feed", "centre" and
"discharge" are panel 1, the two middle panels, and the last panel.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..protocol import Result
from .screen import DISCHARGED, LOST, PASSED, SPILLED, ScreenBed, passage_probability
from .throw import G

__all__ = ["ScreenBedResult", "SCREEN_SUMMARY_COLUMNS", "SCREEN_BED_COLUMNS", "ALONG_COLUMNS"]

SCREEN_BED_COLUMNS = ("time_s", "bed_mass_kg", "particles", "transport_velocity_m_s", "in_flight",
                      "deck_force_along_N", "deck_force_normal_N", "u1_mm", "w1_mm", "u2_mm", "w2_mm",
                      "passed_kg", "discharged_kg")
"""``bed.csv`` of the screen's bed, one row per sample: the mass and the number of particles in play,
their mean speed along the deck (on the deck), the fraction touching nothing, the bed's force on
the screen (along the deck towards the discharge, and normal to it, away from the deck), the frames'
displacements at their centres of mass (u along the deck, w normal to it; 1 the main frame, 2 the
floating one), and the mass passed through the panels and over the discharge end so far."""

ALONG_COLUMNS = ("panel", "x_m", "transport_velocity_m_s", "flight_fraction", "mean_height_mm", "bed_depth_mm",
                 "bed_mass_kg", "throw_index", "mid_acc_h1_g", "passed_kg", "screening_efficiency")
"""``bed_along.csv``, one row per panel from the feed end: its mid-span's place along the deck
from the deck's centre, the bed's mean speed along the deck there, the fraction of time its
particles touch nothing, their lowest points' mean height above the panel's mid-span node and
the bed's top above it, the bed's mean mass over the panel, the panel's throw index (its mid-span's
normal acceleration at the drive's frequency over g cos(alpha)) and that acceleration [g], the
mass of fines passed through the panel, and the cumulative screening efficiency up to its end
(fines passed so far over the fines that left the screen)."""

SCREEN_SUMMARY_COLUMNS = (
    "deck", "engine", "omega_rad_s", "feed_rate_t_h", "duration_s", "warmup_s", "timestep_s", "sizes_mm",
    "fractions", "density_kg_m3", "friction", "restitution", "contact_time_s", "start",
    "bed_mass_kg", "particles", "transport_velocity_m_s", "flight_fraction", "residence_time_s",
    "measured_residence_time_s",
    "throw_index_feed", "throw_index_centre", "throw_index_discharge", "deck_throw_index",
    "flight_fraction_feed", "flight_fraction_centre", "flight_fraction_discharge",
    "mean_height_mm", "bed_depth_mm",
    "u1_mm", "w1_mm", "u2_mm", "w2_mm", "u1_empty_mm", "w1_empty_mm", "u2_empty_mm", "w2_empty_mm",
    "a1_normal_g", "a2_normal_g", "a1_normal_empty_g", "a2_normal_empty_g",
    "mid_acc_rms_g", "mid_acc_p95_g", "mid_acc_rms_empty_g", "mid_acc_p95_empty_g",
    "mean_deck_force_normal_N", "bed_weight_normal_N", "deck_force_normal_h1_N", "deck_force_along_h1_N",
    "load_mass_kg", "load_damping_N_s_m", "load_mass_along_kg", "load_damping_along_N_s_m",
    "start_bed_kg", "fed_kg", "discharged_kg", "passed_kg", "spilled_kg", "lost_particles", "passage_probability",
    "screening_efficiency",
)
"""``bed_summary.csv`` of the screen's bed, one row (units in the names; the module docstring's window):

- the case: the frequency, the feed rate over the panel's width [t/h], the run's length, its
  warm-up of the empty screen before the bed, the time step, the size classes and their mass
  fractions (``;``-separated), the contact and the start (``full``/``empty``);
- the bed: its mean mass and number of particles in play; its mean speed along the deck (positive
  towards the discharge) and fraction of time in flight; the residence time, the deck's length over
  that speed, and the measured one (feed to discharge of the particles fed in the run, NaN if none
  left); the panels' throw index at the feed, centre and discharge (``bed_along.csv``) and the
  frames' (their mean normal motion's acceleration at the drive's frequency over g cos(alpha));
  the flight fractions there; the particles' mean height above the panels' mid-spans and the bed's
  depth;
- the frames: the first-harmonic amplitudes of u1, w1, u2, w2 with the bed and without it (the
  empty screen marched on from the same state), and the normal accelerations at the drive's
  frequency [g]; the panels' mid-span acceleration through the accelerometer channel (rms and 95th
  percentile of the per-period peaks, the panel with the largest rms) with and without the bed;
- the load: the bed's mean normal force on the screen against its weight normal to the deck, the
  first harmonics of its normal and along force, and the equivalent added mass and damping that
  give that first harmonic on the frames' mean motion (normal and along; ``load.*`` of the 2-DOF
  screen and the exact solvers);
- the mass balance and the screening: the start's bed, the mass fed in the run, discharged, passed
  through the panels, spilled over the feed end [kg], particles lost below the deck, Gaudin's passage probability per contact of the
  finest class, and the screening efficiency (fines passed over the fines that left)."""


def _h1(t: np.ndarray, x: np.ndarray, omega: float) -> complex:
    """The complex first harmonic X of x(t) = Re(X e^(i w t)) over whole periods of even samples."""
    return complex(2.0 * np.mean(x * np.exp(-1j * omega * t)))


@dataclass(frozen=True, eq=False)
class ScreenBedResult(Result):
    """A particle bed on the planar screen's deck and panels (:func:`vffs_mj.bed` with ``deck="screen"``).

    Writes ``bed.csv`` (:data:`SCREEN_BED_COLUMNS`), ``bed_summary.csv``
    (:data:`SCREEN_SUMMARY_COLUMNS`), ``bed_along.csv`` (:data:`ALONG_COLUMNS`) and ``bed.png``.

    Parameters
    ----------
    params : Params
        The screen (flexible panels).
    bed : ScreenBed
        The material fed and its contact (:class:`~vffs_mj.particles.screen.ScreenBed`).
    run, empty : ScreenBedRun
        The run with the bed and the empty screen's over the same time (None if not run).
    warmup : float
        The empty screen's warm-up before the bed [s].
    settle : int
        Periods left out of the means.
    """

    params: object
    bed: ScreenBed
    run: object
    empty: object
    warmup: float
    settle: int

    CSV_NAME = "bed.csv"
    PNG_NAME = "bed.png"
    SUMMARY_NAME = "bed_summary.csv"
    ALONG_NAME = "bed_along.csv"

    # -- windows
    @property
    def omega(self) -> float:
        """The drive's frequency [rad/s]."""
        return self.run.omega

    @property
    def _spp(self) -> int:
        return self.run.steps_per_period // self.run.stride

    def _rows(self, run) -> slice:
        """The window's samples: whole periods after the settling."""
        per = self._spp
        whole = len(run.time) // per
        return slice(self.settle * per, whole * per)

    def _steps(self, run) -> slice:
        n = run.steps_per_period
        whole = len(run.frames) // n
        return slice(self.settle * n, whole * n)

    @property
    def length(self) -> float:
        """The deck's length [m]."""
        return self.params.planar.deck_length

    @property
    def _cos(self) -> float:
        return math.cos(self.params.planar.deck_angle)

    def _edges(self) -> np.ndarray:
        from ..planar.model import beams

        return np.asarray(beams(self.params), dtype=float)

    def _on_deck(self, run, rows) -> np.ndarray:
        x = run.xz[rows, :, 0]
        return np.isfinite(x) & (x >= -self.length / 2) & (x <= self.length / 2)

    # -- the bed
    def transport_velocity(self, lo=-math.inf, hi=math.inf) -> float:
        """The mean speed along the deck of the particles in play between ``lo`` and ``hi`` (along the
        deck from its centre) over the window [m/s]."""
        r = self._rows(self.run)
        x, v = self.run.xz[r, :, 0], self.run.vxz[r, :, 0]
        sel = self._on_deck(self.run, r) & (x >= lo) & (x < hi)
        return float(np.mean(v[sel])) if np.any(sel) else math.nan

    def flight_fraction(self, lo=-math.inf, hi=math.inf) -> float:
        """The fraction of (particle, sample) in play between ``lo`` and ``hi`` that touch nothing."""
        r = self._rows(self.run)
        x = self.run.xz[r, :, 0]
        sel = self._on_deck(self.run, r) & (x >= lo) & (x < hi)
        return float(1.0 - np.mean(self.run.contact[r][sel])) if np.any(sel) else math.nan

    def _heights(self, lo, hi, k) -> tuple[float, float, float]:
        """Mean height of the lowest points above panel k's mid-span node, mean depth of the bed's top
        above it [m], and the mean mass over the span [kg]."""
        r = self._rows(self.run)
        x, z = self.run.xz[r, :, 0], self.run.xz[r, :, 1]
        d = self.run.diameters[None, :]
        sel = np.isfinite(x) & (x >= lo) & (x < hi)
        surf = self.run.surface[r, k][:, None]
        low = np.where(sel, z - d / 2 - surf, np.nan)
        top = np.where(sel, z + d / 2 - surf, -np.inf).max(axis=1)
        has = np.any(sel, axis=1)
        mass = float(np.mean(np.sum(np.where(sel, self.run.masses[None, :], 0.0), axis=1)))
        mean_low = float(np.nanmean(low)) if np.any(sel) else math.nan
        return mean_low, float(np.mean(top[has])) if np.any(has) else math.nan, mass

    def _mid_normal_acc(self, run) -> np.ndarray:
        """(steps - 2, P): each mid-span node's normal acceleration over the window [m/s^2]."""
        s = self._steps(run)
        z = ((run.mid[s] - run.deck_origin) @ run.deck_rotation)[:, :, 2]
        return (z[2:] - 2 * z[1:-1] + z[:-2]) / run.dt ** 2

    def panel_throw_index(self) -> np.ndarray:
        """(P,): each panel's mid-span normal acceleration at w (first harmonic) over g cos(alpha)."""
        a = self._mid_normal_acc(self.run)
        n = self.run.steps_per_period
        whole = (len(a) // n) * n
        t = np.arange(whole) * self.run.dt
        return np.array([abs(_h1(t, a[:whole, k], self.omega)) for k in range(a.shape[1])]) / (G * self._cos)

    def frame_harmonics(self, run) -> dict:
        """First-harmonic amplitudes of u1, w1, u2, w2 over the window [m] (complex)."""
        s = self._steps(run)
        f = run.frames[s]
        t = np.arange(len(f)) * run.dt
        return {name: _h1(t, f[:, j], self.omega) for name, j in (("u1", 0), ("w1", 1), ("u2", 3), ("w2", 4))}

    def _mid_stats(self, run):
        """The accelerometer channel's statistics of the panel with the largest rms over the window, or
        None for a window shorter than the statistics' blocks."""
        from ..mj.flexible import _mid_statistics
        from ..panel.accelerometer import BATCHES, DEFAULT_BANDWIDTH_HZ

        s = self._steps(run)
        if (s.stop - s.start) // run.steps_per_period < BATCHES + 1:
            return None

        class _Rec:
            mid = run.mid[self._steps(run)]

        stats, _ = _mid_statistics(_Rec, run.dt, self.omega, DEFAULT_BANDWIDTH_HZ)
        return stats

    def equivalent_load(self) -> dict:
        """The added mass [kg] and damping [N s/m] that give the bed's first-harmonic force on the frames'
        mean motion, normal and along: F = (w^2 m - i w c) X for x = (x1 + x2) / 2 at the centres."""
        r = self._rows(self.run)
        rows = np.arange(len(self.run.time))[r]
        steps = (rows + 1) * self.run.stride - 1
        t = self.run.time[r]
        out = {}
        for name, j, col in (("normal", 1, 1), ("along", 0, 0)):
            x = 0.5 * (self.run.frames[steps, j] + self.run.frames[steps, j + 3])
            X, F = _h1(t, x, self.omega), _h1(t, self.run.force[r, col], self.omega)
            ratio = F / X if abs(X) > 0 else complex(math.nan, math.nan)
            out[name] = (ratio.real / self.omega ** 2, -ratio.imag / self.omega)
        return out

    def _masses(self, code) -> float:
        return float(np.sum(self.run.masses[self.run.exit == code]))

    def along_rows(self) -> list[dict]:
        """The rows of ``bed_along.csv`` (:data:`ALONG_COLUMNS`)."""
        return [dict(r) for r in self._along]

    @functools.cached_property
    def _along(self) -> list[dict]:
        edges = self._edges()
        kv = self.panel_throw_index()
        run = self.run
        fines = run.diameters < self.run_panel.slot_width
        left_fines = fines & np.isin(run.exit, (PASSED, DISCHARGED))
        total = float(np.sum(run.masses[left_fines]))
        rows, passed_so_far = [], 0.0
        for k in range(len(edges) - 1):
            lo, hi = edges[k], edges[k + 1]
            low, top, mass = self._heights(lo, hi, k)
            through = (run.exit == PASSED) & (run.left_x >= lo) & (run.left_x < hi)
            passed = float(np.sum(run.masses[through]))
            passed_so_far += passed
            rows.append({"panel": k + 1, "x_m": float(run.panel_x[k]), "transport_velocity_m_s":
                         self.transport_velocity(lo, hi), "flight_fraction": self.flight_fraction(lo, hi),
                         "mean_height_mm": 1e3 * low, "bed_depth_mm": 1e3 * top, "bed_mass_kg": mass,
                         "throw_index": float(kv[k]), "mid_acc_h1_g": float(kv[k] * self._cos),
                         "passed_kg": passed, "screening_efficiency": passed_so_far / total if total > 0 else math.nan})
        return rows

    @property
    def run_panel(self):
        """The :class:`~vffs_mj.panel.model.Panel` every panel of the run is (its slots, its width)."""
        from ..screens.flexible import flexible_panel

        return flexible_panel(self.params)

    def summary_row(self) -> dict:
        """The one row of ``bed_summary.csv`` (:data:`SCREEN_SUMMARY_COLUMNS`)."""
        return dict(self._summary)

    @functools.cached_property
    def _summary(self) -> dict:
        run, bed, w = self.run, self.bed, self.omega
        edges = self._edges()
        P = len(edges) - 1
        along = self.along_rows()
        r = self._rows(run)
        v = self.transport_velocity()
        fed = (run.released >= 0) & np.isfinite(run.released)
        gone = fed & (run.exit == DISCHARGED)
        panel = self.run_panel
        fines = run.diameters < panel.slot_width
        left_fines = fines & np.isin(run.exit, (PASSED, DISCHARGED))
        fines_left = float(np.sum(run.masses[left_fines]))
        fines_passed = float(np.sum(run.masses[fines & (run.exit == PASSED)]))
        H = self.frame_harmonics(run)
        E = self.frame_harmonics(self.empty) if self.empty is not None else None
        mid = self._mid_stats(run)
        mid_e = self._mid_stats(self.empty) if self.empty is not None else None
        load = self.equivalent_load()
        t = run.time[r]
        x_mean = 0.5 * (H["w1"] + H["w2"])
        centre = [P // 2 - 1, P // 2] if P % 2 == 0 else [P // 2]
        heights = [self._heights(edges[k], edges[k + 1], k) for k in range(P)]

        def nanmean(values):
            vals = [x for x in values if math.isfinite(x)]
            return float(np.mean(vals)) if vals else math.nan

        def amp(D, name):
            return 1e3 * abs(D[name]) if D is not None else math.nan

        return {
            "deck": "screen", "engine": "mujoco", "omega_rad_s": w, "feed_rate_t_h": bed.feed_rate * 3.6,
            "duration_s": float(run.time[-1]), "warmup_s": self.warmup, "timestep_s": run.dt,
            "sizes_mm": ";".join(f"{1e3 * d:g}" for d in bed.sizes), "fractions": ";".join(f"{f:g}" for f in bed.fractions),
            "density_kg_m3": bed.density, "friction": bed.friction, "restitution": bed.restitution,
            "contact_time_s": bed.contact_time, "start": bed.start,
            "bed_mass_kg": float(np.mean(run.bed_mass[r])),
            "particles": float(np.mean(np.sum(np.isfinite(run.xz[r, :, 0]), axis=1))),
            "transport_velocity_m_s": v, "flight_fraction": self.flight_fraction(),
            "residence_time_s": self.length / v if v > 0 else math.inf,
            "measured_residence_time_s": float(np.mean(run.left[gone] - run.released[gone])) if np.any(gone) else math.nan,
            "throw_index_feed": along[0]["throw_index"],
            "throw_index_centre": float(np.mean([along[k]["throw_index"] for k in centre])),
            "throw_index_discharge": along[-1]["throw_index"],
            "deck_throw_index": abs(x_mean) * w * w / (G * self._cos),
            "flight_fraction_feed": along[0]["flight_fraction"],
            "flight_fraction_centre": self.flight_fraction(edges[centre[0]], edges[centre[-1] + 1]),
            "flight_fraction_discharge": along[-1]["flight_fraction"],
            "mean_height_mm": 1e3 * nanmean([h[0] for h in heights]),
            "bed_depth_mm": 1e3 * nanmean([h[1] for h in heights]),
            "u1_mm": amp(H, "u1"), "w1_mm": amp(H, "w1"), "u2_mm": amp(H, "u2"), "w2_mm": amp(H, "w2"),
            "u1_empty_mm": amp(E, "u1"), "w1_empty_mm": amp(E, "w1"), "u2_empty_mm": amp(E, "u2"),
            "w2_empty_mm": amp(E, "w2"),
            "a1_normal_g": amp(H, "w1") * 1e-3 * w * w / G, "a2_normal_g": amp(H, "w2") * 1e-3 * w * w / G,
            "a1_normal_empty_g": amp(E, "w1") * 1e-3 * w * w / G, "a2_normal_empty_g": amp(E, "w2") * 1e-3 * w * w / G,
            "mid_acc_rms_g": mid.rms if mid else math.nan, "mid_acc_p95_g": mid.p95 if mid else math.nan,
            "mid_acc_rms_empty_g": mid_e.rms if mid_e else math.nan, "mid_acc_p95_empty_g": mid_e.p95 if mid_e else math.nan,
            "mean_deck_force_normal_N": -float(np.mean(run.force[r, 1])),
            "bed_weight_normal_N": float(np.mean(run.bed_mass[r])) * G * self._cos,
            "deck_force_normal_h1_N": abs(_h1(t, run.force[r, 1], w)),
            "deck_force_along_h1_N": abs(_h1(t, run.force[r, 0], w)),
            "load_mass_kg": load["normal"][0], "load_damping_N_s_m": load["normal"][1],
            "load_mass_along_kg": load["along"][0], "load_damping_along_N_s_m": load["along"][1],
            "start_bed_kg": float(np.sum(run.masses[run.released == -np.inf])),
            "fed_kg": float(np.sum(run.masses[run.released >= 0])),
            "discharged_kg": self._masses(DISCHARGED), "passed_kg": self._masses(PASSED),
            "spilled_kg": self._masses(SPILLED), "lost_particles": int(np.sum(run.exit == LOST)),
            "passage_probability": passage_probability(min(bed.sizes), panel.slot_width, panel.slot_length,
                                                       panel.slot_pitch_across, panel.slot_pitch_along),
            "screening_efficiency": fines_passed / fines_left if fines_left > 0 else math.nan,
        }

    # -- the protocol
    def table_columns(self):
        """The columns of ``bed.csv`` (:data:`SCREEN_BED_COLUMNS`)."""
        return SCREEN_BED_COLUMNS

    def table_rows(self):
        """``bed.csv``: one row per sample."""
        run = self.run
        rows = np.arange(len(run.time))
        steps = (rows + 1) * run.stride - 1
        x, v = run.xz[:, :, 0], run.vxz[:, :, 0]
        on = np.isfinite(x) & (np.abs(x) <= self.length / 2)
        n_on = np.maximum(on.sum(axis=1), 1)
        vel = np.where(on, v, 0.0).sum(axis=1) / n_on
        play = np.isfinite(x)
        flight = 1.0 - (run.contact & play).sum(axis=1) / np.maximum(play.sum(axis=1), 1)
        out = []
        for i in rows:
            t = run.time[i]
            done = np.isfinite(run.left) & (run.left <= t + 1e-12)
            f = run.frames[steps[i]]
            out.append({"time_s": float(t), "bed_mass_kg": float(run.bed_mass[i]), "particles": int(play[i].sum()),
                        "transport_velocity_m_s": float(vel[i]) if on[i].any() else math.nan,
                        "in_flight": float(flight[i]) if play[i].any() else math.nan,
                        "deck_force_along_N": float(run.force[i, 0]), "deck_force_normal_N": float(run.force[i, 1]),
                        "u1_mm": 1e3 * f[0], "w1_mm": 1e3 * f[1], "u2_mm": 1e3 * f[3], "w2_mm": 1e3 * f[4],
                        "passed_kg": float(np.sum(run.masses[done & (run.exit == PASSED)])),
                        "discharged_kg": float(np.sum(run.masses[done & (run.exit == DISCHARGED)]))})
        return out

    def other_files(self, out):
        """``bed_summary.csv`` and ``bed_along.csv`` beside ``bed.csv``."""
        from ..files import write_table

        return [write_table(out / self.SUMMARY_NAME, SCREEN_SUMMARY_COLUMNS, [self.summary_row()]),
                write_table(out / self.ALONG_NAME, ALONG_COLUMNS, self.along_rows())]

    def summary(self) -> str:
        """The bed, the panels, the frames and the screening in four lines."""
        s = self.summary_row()
        lines = [
            f"bed on the screen at {self.omega:g} rad/s, {s['feed_rate_t_h']:g} t/h over the panel's width: "
            f"{s['bed_mass_kg']:.1f} kg on the deck ({s['particles']:.0f} particles), transport "
            f"{s['transport_velocity_m_s']:.3f} m/s (residence {s['residence_time_s']:.1f} s), in flight "
            f"{s['flight_fraction']:.2f} of the time",
            f"panels' throw index: feed {s['throw_index_feed']:.1f}, centre {s['throw_index_centre']:.1f}, discharge "
            f"{s['throw_index_discharge']:.1f} (frames {s['deck_throw_index']:.2f}); mid-span " + (
                f"{s['mid_acc_rms_g']:.0f} g rms with the bed, {s['mid_acc_rms_empty_g']:.0f} g empty"
                if math.isfinite(s["mid_acc_rms_g"]) else "acceleration: the window is too short for its statistics "
                "(9 periods)"),
            f"frames: w1 {s['w1_mm']:.3f} mm (empty {s['w1_empty_mm']:.3f}), w2 {s['w2_mm']:.3f} mm (empty "
            f"{s['w2_empty_mm']:.3f}); the load as {s['load_mass_kg']:.1f} kg and {s['load_damping_N_s_m']:.0f} N s/m",
            f"screening: {s['passed_kg']:.2f} kg through the panels, {s['discharged_kg']:.2f} kg discharged, efficiency "
            f"{s['screening_efficiency']:.3f}; {s['lost_particles']} particle(s) lost below the deck",
        ]
        if self.run.interrupted:
            lines.append("interrupted: the means are over the part that ran")
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        return (f"<ScreenBedResult bed on the screen, mujoco, w = {self.omega:g} rad/s, {len(self.run.diameters)} "
                f"particles in the pool, {len(self.run.time)} samples over {self.run.time[-1]:.3g} s>")

    def plot(self, ax=None):
        """The deck at the last sample with its particles by size, the bed along the deck, the frames
        with and without the bed, and the screening efficiency along the deck."""
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(2, 2, figsize=(12, 7), layout="constrained")
        else:
            fig = np.atleast_1d(ax).ravel()[0].figure
        a, b, c, d = np.atleast_1d(ax).ravel()[:4]
        run = self.run
        i = len(run.time) - 1
        for k in range(len(run.panel_x)):
            pts = run.links[i][self._link_panel == k]
            a.plot(pts[:, 0], 1e3 * pts[:, 1], color="C1", lw=1.5)
        x, z = run.xz[i, :, 0], run.xz[i, :, 1]
        on = np.isfinite(x)
        sizes = run.diameters[on]
        sc = a.scatter(x[on], 1e3 * z[on], s=(sizes * 1e3) ** 2 * 1.2, c=1e3 * sizes, cmap="viridis", lw=0)
        fig.colorbar(sc, ax=a, label="diameter [mm]")
        a.set_xlabel("along the deck from its centre [m]")
        a.set_ylabel("normal to the deck [mm]")
        a.set_title(f"t = {run.time[i]:.2f} s: the panels and the bed (the normal axis in mm)", fontsize=9)
        rows = self.along_rows()
        xs = [r["x_m"] for r in rows]
        b.plot(xs, [r["transport_velocity_m_s"] for r in rows], "o-", label="transport velocity [m/s]")
        b.plot(xs, [r["flight_fraction"] for r in rows], "s-", label="flight fraction [-]")
        b2 = b.twinx()
        b2.bar(xs, [r["bed_mass_kg"] for r in rows], width=0.2, alpha=0.25, color="C2", label="bed mass [kg]")
        b2.set_ylabel("bed mass over the panel [kg]")
        b.set_xlabel("along the deck [m]")
        b.legend(fontsize=8, loc="upper left")
        b.grid(alpha=0.3)
        b.set_title("the bed along the deck (panel by panel)", fontsize=9)
        s = self.summary_row()
        names = ["u1", "w1", "u2", "w2"]
        pos = np.arange(len(names))
        c.bar(pos - 0.2, [s[f"{n}_empty_mm"] for n in names], width=0.4, label="empty")
        c.bar(pos + 0.2, [s[f"{n}_mm"] for n in names], width=0.4, label=f"with the bed ({s['bed_mass_kg']:.1f} kg)")
        c.set_xticks(pos, ["main along", "main normal", "floating along", "floating normal"])
        c.set_ylabel("first-harmonic amplitude [mm]")
        c.legend(fontsize=8)
        c.set_title(f"the frames at {self.omega:g} rad/s", fontsize=9)
        d.plot(xs, [r["screening_efficiency"] for r in rows], "o-", color="C3")
        d.set_xlabel("along the deck [m]")
        d.set_ylabel("cumulative screening efficiency [-]")
        d.set_ylim(0, 1.05)
        d.grid(alpha=0.3)
        d.set_title(f"fines < {1e3 * self.run_panel.slot_width:g} mm through the panels (Gaudin's passage per contact)",
                    fontsize=9)
        return fig

    @property
    def _link_panel(self) -> np.ndarray:
        n = self.run.links.shape[1] // len(self.run.panel_x)
        return np.repeat(np.arange(len(self.run.panel_x)), n)
