"""
The MJCF screen, rendered headless
==================================

The screen of the paper's Fig. 7 as a MuJoCo model (``mjcf/screen/``): the main frame (dark) and
the floating frame (light) are slider bodies along the screen surface, joined by the shear
springs (k2x, c2x) and standing on the isolation springs (k1x, c1x); the exciter (red) drives
the main frame; the flip-flow panels (orange) are spatial tendons between the beams of the two
frames, each slack up to its length L0 + e and pulling with its stiffness beyond it: the
two-value ``springlength="0 L0+e"`` of a MuJoCo tendon is exactly eq. (10) of the paper.

The model is exported with the paper's parameters applied (``vf.export_xml``, the file
``python -m mujoco.viewer --mjcf FILE`` opens), compiled, set statically to a relative
displacement x2 = 20 mm and rendered offscreen by MuJoCo (EGL, no display). In the picture half
the panels are stretched straight and the others, whose beams moved towards each other, hang as
catenaries. The second figure is eq. (10) itself, from the compiled model's tendons against the
formula.
"""

# %%
# Export, compile, pose
# ---------------------
# MuJoCo picks its OpenGL back end when it is first imported: ``MUJOCO_GL=egl`` (or ``osmesa``)
# renders without a display, so it is set before anything imports mujoco.
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import mujoco
import numpy as np

import vffs_mj as vf

params = vf.Params.preset("paper")
with tempfile.TemporaryDirectory() as folder:
    xml = vf.export_xml(params, Path(folder) / "screen.xml", scene=True)  # with floor, lights, camera
    screen = vf.build(params, xml)
print(f"{screen.model.nbody} bodies, {screen.model.njnt} joints, {len(screen.panels)} panel tendons, "
      f"{screen.model.nu} actuator")

x2 = 0.020
data = mujoco.MjData(screen.model)
data.qpos[screen.qpos_x2] = x2
mujoco.mj_forward(screen.model, data)
forces = screen.panel_forces(data)  # from the tendons' lengths MuJoCo computed
print("panel tensions at x2 = 20 mm [N]:", np.round(forces, 1))

# %%
# Render offscreen
# ----------------
try:
    with mujoco.Renderer(screen.model, 480, 640) as renderer:
        renderer.update_scene(data, camera="overview")
        pixels = renderer.render()
    how = f"MuJoCo {mujoco.__version__}, rendered offscreen ({os.environ['MUJOCO_GL']})"
except Exception as error:  # noqa: BLE001  (no EGL/OSMesa here: the picture kept in the repository)
    print(f"offscreen rendering failed: {error!r}")
    pixels = plt.imread(Path(vf.__file__).resolve().parents[1] / "docs" / "screen.png")
    how = "the stored docs/screen.png (analysis/render_screen.py)"
fig, ax = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
ax.imshow(pixels)
ax.set_title(f"the MJCF screen at x2 = 20 mm: {how}", fontsize=9)
ax.set_axis_off()

# %%
# The panels' law, eq. (10)
# -------------------------
# The sum of the tendons' tensions against x2, from the compiled model, and eq. (10):
# k3 (x2 - e) above the slack, k3 (x2 + e) below -e, nothing in between (``vf.panel_force``;
# half the panels pull at a time, so k3 = count / 2 x one panel's stiffness).
x2s = np.linspace(-0.03, 0.03, 241)
lengths = []
for qpos in screen.qpos_of(np.column_stack([np.zeros_like(x2s), x2s])):  # x1 = 0, x2
    data.qpos[:] = qpos
    mujoco.mj_fwdPosition(screen.model, data)  # the tendons' lengths at that pose
    lengths.append(data.ten_length.copy())
tension = screen.panel_forces(np.array(lengths))  # (n, 8) [N], never negative
# Alternate panels pull for x2 > e and for x2 < -e: their resultant on x2, with its sign.
resultant = tension[:, 1::2].sum(axis=1) - tension[:, 0::2].sum(axis=1)
fig2, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
ax.plot(x2s * 1e3, resultant / 1e3, lw=3, alpha=0.5, label="MJCF tendons (compiled model)")
ax.plot(x2s * 1e3, vf.panel_force(x2s, params.panels.k3, params.panels.slack) / 1e3, "k--", lw=1,
        label="eq. (10)")
ax.axvspan(-params.panels.slack * 1e3, params.panels.slack * 1e3, color="0.9", label="slack band |x2| < e")
ax.set_xlabel("relative displacement x2 [mm]")
ax.set_ylabel("panel force [kN]")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
plt.show()
