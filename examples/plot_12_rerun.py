"""
A rerun recording of a sweep, and the viewer made headless
==========================================================

``vf.log_sweep`` writes a `rerun <https://rerun.io>`_ recording of a sweep, with a default
layout (blueprint): the screen moving in 3D from the compiled MJCF (frames, springs, exciter,
the panels as capsules coloured by tension), the displacements and forces of the MuJoCo sweep,
and the amplitude-frequency curves. The frequency is the recording's ``omega_mrad_s`` timeline
(in mrad/s: rerun's plots want an integer sequence or a time on their x axis), and the motion of
each sweep point is spread between its frequency and the next, so scrubbing the frequency plays
the screen's motion there. ``vffs view sweep.rrd`` opens it in the viewer.

The first figure is what the file holds, read back with ``rerun.chunk.RrdReader``: the curves
from the recording plotted with matplotlib. The second is the viewer with the recording's own
layout. By default it is the screenshot kept in the repository, ``docs/rerun.png``: the native
viewer's ``--screenshot-to`` run under Xvfb with a software renderer on ``results/sweep.rrd``
of ``make demo`` (the whole 300-point sweep with every method, so not the small recording made
here), made on 13 December 2026 (commit 7da21b1) when the layout was last changed.
A live one can be made headless while the example runs, from this recording: rerun's web viewer,
served by ``rerun --serve-web`` on 127.0.0.1, in Debian's chromium without a display (Playwright,
software WebGL). With ``VFFS_GALLERY_LIVE_RERUN=1`` in the environment the example does that;
it is off by default because software rendering makes it slow, 10-25 s on a 2-core machine. The
site's build turns it on where chromium is installed (``docs/conf.py``), so the second figure's
title says which picture this page shows.
"""

# %%
# Record a sweep
# --------------
# A MuJoCo up-sweep of the paper's screen over 60-120 rad/s (13 points) and the analytic curve,
# in one ``SweepResult``; ``vffs sweep --method all --rrd sweep.rrd`` records the full grid
# (300 points) with every method. Everything goes into a temporary folder.
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa
import rerun_cli
from rerun.chunk import RrdReader

import vffs_mj as vf

params = vf.Params.preset("paper")
grid = np.linspace(60.0, 120.0, 13)
engine = vf.sweep(params, grid, method="mujoco", direction="up")
analytic = vf.sweep(params, grid, method="analytic")
result = vf.SweepResult(params=params, curves=analytic.curves + engine.curves)

folder = Path(tempfile.mkdtemp())
rrd = vf.log_sweep(result, folder / "sweep.rrd")
print(f"{rrd.name}: {rrd.stat().st_size / 1e6:.2f} MB")

# %%
# What the recording holds
# ------------------------
# Each entity's chunks as Arrow record batches: the 3D screen under ``/screen``, the signals
# under ``/signals``, the curves under ``/curves/B1`` and ``/curves/B2``.
batches = {}
for chunk in RrdReader(rrd).stream().to_chunks():
    batches.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
for entity, parts in sorted(batches.items()):
    print(f"{entity:40s} {sum(b.num_rows for b in parts):6d} rows")


def column(entity, name):
    """One column of an entity, flattened to a float array."""
    out = []
    for b in batches[entity]:
        if name in b.schema.names:
            col = b.column(name)
            while pa.types.is_list(col.type) or pa.types.is_large_list(col.type):
                col = col.flatten()
            out.append(np.asarray(col.to_numpy(zero_copy_only=False), dtype=float))
    return np.concatenate(out)


fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
for ax, q in zip(axes, ("B1", "B2")):
    for entity in sorted(e for e in batches if e.startswith(f"/curves/{q}/")):
        w = column(entity, "omega_mrad_s") / 1e3
        y = column(entity, "Scalars:scalars")
        style = {"marker": "^", "ls": "none", "ms": 5} if "mujoco" in entity else {"lw": 1.2}
        ax.plot(w, y, label=entity.removeprefix(f"/curves/{q}/"), **style)
    ax.set_xlabel(r"excitation frequency $\omega$ [rad/s] (timeline omega_mrad_s / 1000)")
    ax.set_ylabel(f"{q} [mm]")
    ax.set_title(f"/curves/{q}/... read back from sweep.rrd", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)

# %%
# The viewer, headless
# --------------------
# ``viewer_screenshot`` starts the rerun binary that ships with the ``rerun-sdk`` wheel to serve
# the web viewer and the recording on 127.0.0.1, loads the viewer in chromium
# (``/usr/bin/chromium`` from Debian, driven by Playwright) with software WebGL (SwiftShader),
# takes a screenshot once every view has been drawn, and stops the browser and the server. It
# runs only with ``VFFS_GALLERY_LIVE_RERUN=1``, and where it fails the stored picture is shown.


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def viewer_screenshot(rrd, size=(1280, 720), timeout=25.0):
    """PNG bytes of rerun's web viewer showing ``rrd``, or None."""
    from playwright.sync_api import sync_playwright

    browser_exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser_exe is None:
        print("no chromium on this machine")
        return None
    web, grpc = free_port(), free_port()
    server = subprocess.Popen(
        [str(Path(rerun_cli.__file__).parent / "rerun"), "--serve-web", "--bind", "127.0.0.1",
         "--web-viewer-port", str(web), "--port", str(grpc), str(rrd)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = (f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
           "&renderer=webgl")
    png = None
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=browser_exe, headless=True,
                                         args=["--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
            try:
                page = browser.new_page(viewport={"width": size[0], "height": size[1]})
                start = time.monotonic()
                while True:  # the server needs a moment before it answers
                    try:
                        page.goto(url)
                        break
                    except Exception:
                        if time.monotonic() - start > 5.0:
                            raise
                        time.sleep(0.2)
                while time.monotonic() - start < timeout:
                    page.wait_for_timeout(300)
                    shot = page.screenshot()
                    # The loading screen is a few kB, the welcome screen about 25 kB, the viewer
                    # with every view drawn about 200 kB (PNG, 1280 x 720).
                    if len(shot) > 150_000:
                        png = shot
                        break
            finally:
                browser.close()
    finally:
        server.terminate()
        server.wait(timeout=10)
    return png


png, how = None, ""
if os.environ.get("VFFS_GALLERY_LIVE_RERUN") == "1":
    started = time.monotonic()
    try:
        png = viewer_screenshot(rrd)
        how = f"rerun's web viewer in headless chromium, rendered in {time.monotonic() - started:.1f} s"
    except Exception as error:  # noqa: BLE001  (no Playwright, a browser that would not start, ...)
        print(f"headless screenshot failed: {error!r}")
if png is not None:
    (folder / "viewer.png").write_bytes(png)
    image = plt.imread(folder / "viewer.png")
else:
    # The repository's docs/ beside the package (a source checkout, as the gallery is built from).
    image = plt.imread(Path(vf.__file__).resolve().parents[1] / "docs" / "rerun.png")
    how = "docs/rerun.png, the native viewer under Xvfb (2026-12-13)"
print(how)
fig2, ax = plt.subplots(figsize=(12.8, 7.2), layout="constrained")
ax.imshow(image)
ax.set_axis_off()
ax.set_title(f"the sweep recording in the rerun viewer ({how})", fontsize=10)
shutil.rmtree(folder)
plt.show()

# sphinx_gallery_thumbnail_number = 2
