"""Render the MJCF screen model to a PNG, headless (MuJoCo's EGL or OSMesa back end).

    MUJOCO_GL=egl python analysis/render_screen.py --out docs/screen.png [--x2-mm 20] [--set K=V ...]

The relative displacement x2 is set statically so that the picture shows panels of both kinds:
stretched ones straight, slack ones drawn by MuJoCo as catenaries. The model is the screen's MJCF
with its scene (floor, lights, cameras: ``build(params, scene=True)``), for any screen model; the
displacements are its coordinates x1 and x2 (the other coordinates at rest).
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from vffs_mj.files import write_atomic  # noqa: E402
from vffs_mj.mj.model import build  # noqa: E402
from vffs_mj.params import load  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="screen.png", help="PNG to write")
    parser.add_argument("--x2-mm", type=float, default=20.0, help="relative displacement shown [mm]")
    parser.add_argument("--x1-mm", type=float, default=0.0, help="main-frame displacement shown [mm]")
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE")
    parser.add_argument("--camera", default="overview")
    parser.add_argument("--size", default="640x480", help="WIDTHxHEIGHT in pixels (at most 640x480)")
    parser.add_argument("--quick", action="store_true", help="a 160x120 picture (smoke test)")
    args = parser.parse_args(argv)
    if args.quick:
        args.size = "160x120"
    width, height = (int(v) for v in args.size.lower().split("x"))
    screen = build(load(overrides=args.overrides), scene=True)
    data = mujoco.MjData(screen.model)
    q = np.zeros(screen.screen.m)  # the screen's coordinates: x1 and x2 shown, the others at rest
    q[screen.screen.main] = args.x1_mm * 1e-3
    q[screen.screen.relative] = args.x2_mm * 1e-3
    data.qpos[:] = screen.qpos_of(q)[0]
    mujoco.mj_forward(screen.model, data)
    with mujoco.Renderer(screen.model, height, width) as renderer:
        renderer.update_scene(data, camera=args.camera)
        pixels = renderer.render()
    import matplotlib

    matplotlib.use("Agg")  # a script that writes a file: the non-interactive back end
    import matplotlib.pyplot as plt

    write_atomic(args.out, lambda tmp: plt.imsave(tmp, pixels, format="png"))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
