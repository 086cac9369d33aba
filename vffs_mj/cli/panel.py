"""The panel's commands: ``vffs material`` and ``vffs panel spectrum|stiffness`` (Section II)."""

from __future__ import annotations

import math

from ..panel import material
from ..panel.accelerometer import DEFAULT_BANDWIDTH_HZ
from ..panel.spectral import FS_HZ, NPERSEG
from ..errors import ParamError
from .options import (add_out_option, add_params_options, one_number, params_from, parse_frequency, parse_list,
                      prepare_dir)

__all__ = ["register", "MIN_DURATION_S"]

MIN_DURATION_S = NPERSEG / FS_HZ
"""Shortest record: one Welch window of 4096 samples at 2000 Hz, 2.048 s."""


def _common_sim_args(args):
    # At least four periods in the shortest record (2.048 s) for the force plot: f >= 2 Hz.
    freq = one_number(args.freq_hz, "--freq-hz", 2.0, 100.0)
    dur = one_number(args.duration_s, "--duration-s", MIN_DURATION_S, 3600.0)
    tr = one_number(args.transient_s, "--transient-s", 0.5, 600.0)
    return 2 * math.pi * freq, dur, tr


def _cmd_material(args) -> int:
    h = one_number(args.shore, "--shore", *material.SHORE_A_RANGE)
    print(material.from_shore(h).describe())
    return 0


def _panel_of(args):
    """The Table 1 panel with the damping of the parameters' ``[panels]`` (``--set panels.loss_factor=...``)."""
    from ..panel.model import Panel  # mujoco, once the arguments are checked

    return Panel.of(params_from(args))


def _cmd_spectrum(args) -> int:
    slacks = parse_list(args.slack_mm, "--slack-mm", -100.0, 100.0)
    amps = parse_list(args.amplitude_mm, "--amplitude-mm", 0.0, 50.0, open_lo=True)
    omega, dur, tr = _common_sim_args(args)
    params_from(args)
    out = prepare_dir(args.out)
    from ..panel.studies import spectrum_study  # mujoco, once the arguments are checked
    study = spectrum_study([e * 1e-3 for e in slacks], [a * 1e-3 for a in amps], omega, dur, tr,
                           panel=_panel_of(args), progress=not args.quiet)
    study.write(out)
    print(study.summary(), end="")
    if not args.quiet:
        print(f"wrote {out / 'panel_peaks.csv'} and panel_spectrum.png")
    return 0


def _cmd_stiffness(args) -> int:
    omega, dur, tr = _common_sim_args(args)
    params_from(args)
    out = prepare_dir(args.out)
    from ..panel.studies import stiffness_study  # mujoco, once the arguments are checked
    study = stiffness_study(omega, dur, tr, panel=_panel_of(args))
    study.write(out)
    print(study.summary(), end="")
    return 0


def _cmd_operating(args) -> int:
    params = params_from(args)
    omega = parse_frequency(args.omega)
    dur = one_number(args.duration_s, "--duration-s", MIN_DURATION_S, 3600.0)
    tr = one_number(args.transient_s, "--transient-s", 0.5, 600.0)
    from ..panel.accelerometer import check_bandwidth

    bandwidth = check_bandwidth(one_number(args.bandwidth_hz, "--bandwidth-hz", 1e-9, FS_HZ / 2))
    if params.panels.count == 0:
        raise ParamError("panels.count = 0: a screen without panels has no panel to drive")
    out = prepare_dir(args.out)
    from ..panel.studies import operating  # mujoco, once the arguments are checked

    result = operating(params, omega, duration=dur, transient=tr, bandwidth_hz=bandwidth)
    written = result.write(out)
    print(result.summary(), end="")
    if not args.quiet:
        for path in written:
            print(f"wrote {path}")
    return 0


def _cmd_panel_alone(args) -> int:
    raise ParamError("vffs panel needs a study: 'vffs panel spectrum' (force spectra, Fig. 4-5) or "
                     "'vffs panel stiffness' (the panel's stiffness, Fig. 6); see 'vffs panel --help'")


def _add_sim_options(p, command: str) -> None:
    p.add_argument("--freq-hz", default="12", help="excitation frequency [Hz] (default 12)")
    p.add_argument("--duration-s", default="10.24",
                   help="steady-state record kept [s], at least 2.048 (one 4096-sample Welch "
                        "window at 2000 Hz); default 10.24 (9 windows)")
    p.add_argument("--transient-s", default="2.0",
                   help="simulated time discarded first [s], at least 0.5 (the amplitude ramp)")
    add_params_options(p)
    add_out_option(p, command)


def register(sub) -> None:
    """Add ``material`` and ``panel`` to the ``vffs`` sub-commands."""
    p = sub.add_parser(
        "material", help="polyurethane constants from Shore A hardness (eq. 1-4)",
        description="Young's modulus (eq. 3), shear modulus and Mooney-Rivlin C10, C01 (eq. 2, 4) "
                    "of a polyurethane of given Shore A hardness (30-100).")
    p.add_argument("--shore", required=True, help="Shore A hardness, 30-100 (Table 1: 89)")
    p.set_defaults(func=_cmd_material)

    p = sub.add_parser(
        "panel", help="MuJoCo model of one screen panel: force spectra and stiffness (Fig. 4-6)",
        description="Simulate one polyurethane screen panel (mjcf/panel) between a fixed and a "
                    "moving beam and analyse the force at the fixed end.")
    panel_sub = p.add_subparsers(dest="panel_command", metavar="spectrum|stiffness|operating")
    p.set_defaults(func=_cmd_panel_alone)
    s = panel_sub.add_parser(
        "spectrum", help="force time series and Welch PSD for slack/amplitude cases (Fig. 4, 5)",
        description="Run every combination of --slack-mm and --amplitude-mm; write force and PSD "
                    "CSVs, panel_spectrum.png and panel_peaks.csv into --out; print the table. The "
                    "psd_f1, psd_f2, psd_f3 columns are the force's power spectral density at 1, 2 and 3 "
                    "times the excitation frequency [N^2/Hz].")
    s.add_argument("--slack-mm", default="-6,-3,0,3,6",
                   help="slack lengths e [mm], comma list (negative: pre-stretched)")
    s.add_argument("--amplitude-mm", default="6", help="relative amplitudes A2 [mm], comma list")
    _add_sim_options(s, "panel-spectrum")
    s.add_argument("--quiet", action="store_true", help="print only the table (no progress bar); warnings still go to stderr")
    s.set_defaults(func=_cmd_spectrum)
    s = panel_sub.add_parser(
        "stiffness", help="force against displacement, e = -6 mm, A2 = 6 mm (Fig. 6)",
        description="Identify the panel's tensile stiffness as the least-squares slope of the "
                    "fixed-end force against the moving end's displacement; prints "
                    "'stiffness: <value> N/m' (usable as --set panels.stiffness=<value>).")
    _add_sim_options(s, "panel-stiffness")
    s.add_argument("--quiet", action="store_true", help="print only the stiffness line")
    s.set_defaults(func=_cmd_stiffness)
    s = panel_sub.add_parser(
        "operating", help="each panel driven by its own stretch at the screen's operating point; the worst reported",
        description="Drive the panel of Section II (mjcf/panel), once for each of the screen's panels, with that "
                    "panel's own stretch on the screen's exact periodic orbit at --omega (its first 15 harmonics; "
                    "the stable orbit of largest B2; the paper's screen: the relative motion x2(t)), with the "
                    "panel's slack. Panels whose drives are one motion shifted in time are simulated once. Prints "
                    "the worst panel's peak and rms acceleration of its mid-span node in g and its largest force "
                    "at the clamp, then the mid-span acceleration's statistics over the record (rms; the median, "
                    "95th percentile and largest of the per-period peaks; their 95 %% intervals) at 100, 300 and "
                    "--bandwidth-hz and unfiltered; writes panel_operating_summary.csv (those statistics, one row "
                    "per bandwidth: bandwidth_hz,mid_acc_rms_g,mid_acc_p50_g,mid_acc_p95_g,mid_acc_max_g,...), "
                    "panel_operating.csv (the worst panel: time_s,x2_mm,force_N,mid_acc_g), "
                    "panel_operating_psd.csv, panels_operating.csv (every panel's peak and rms mid-span "
                    "acceleration and peak force) and panel_operating.png. The panel's damping is "
                    "panels.loss_factor at panels.loss_reference_hz (Kelvin-Voigt).")
    s.add_argument("--omega", required=True, metavar="W", help="the screen's operating frequency [rad/s]")
    add_params_options(s)
    s.add_argument("--duration-s", default="10.24", help="record kept [s], at least 2.048 (default 10.24)")
    s.add_argument("--transient-s", default="2.0", help="simulated time discarded first [s], at least 0.5")
    s.add_argument("--bandwidth-hz", default=f"{DEFAULT_BANDWIDTH_HZ:g}",
                   help=f"the accelerometer channel's bandwidth [Hz], up to {FS_HZ / 2:g} (the 2000 Hz sampling's "
                        f"Nyquist frequency); default {DEFAULT_BANDWIDTH_HZ:g}, 0.45 of the sampling rate (a "
                        "delta-sigma module's alias-free band)")
    add_out_option(s, "panel-operating")
    s.add_argument("--quiet", action="store_true", help="print only the result and its statistics")
    s.set_defaults(func=_cmd_operating)
