"""One flip-flow screen panel (Section II of the paper): material, kinematics, spectra, MuJoCo model, studies."""

from .kinematics import ALWAYS_SLACK, ALWAYS_STRETCHED, STRETCHED_AND_SLACK, regime, relative_motion, tension_value
from .material import Material, from_shore
from .model import (PANEL_SCENE_XML, PANEL_XML, Drive, Panel, PanelRun, build_panel_model, build_panel_spec,
                    fit_stiffness, initial_qpos, simulate_panel)
from .spectral import Spectrum, harmonic_psd, sinusoid_peak_psd, welch_psd
from .studies import PAPER_OMEGA, PeakRow, SpectrumStudy, StiffnessStudy, spectrum_study, stiffness_study

__all__ = [
    "ALWAYS_SLACK", "ALWAYS_STRETCHED", "STRETCHED_AND_SLACK", "regime", "relative_motion", "tension_value",
    "Material", "from_shore",
    "PANEL_XML", "PANEL_SCENE_XML", "Panel", "Drive", "PanelRun", "build_panel_spec", "build_panel_model",
    "initial_qpos", "simulate_panel", "fit_stiffness",
    "Spectrum", "welch_psd", "harmonic_psd", "sinusoid_peak_psd",
    "PAPER_OMEGA", "PeakRow", "SpectrumStudy", "StiffnessStudy", "spectrum_study", "stiffness_study",
]
