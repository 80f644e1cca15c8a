"""Pictures of the generated MuJoCo model for docs/validation.md.

Run: ``MUJOCO_GL=egl .venv/bin/python scripts/validation_pictures.py docs/validation``.
Writes ``wheel-render.png`` (MuJoCo's offscreen renderer, one Mecanum wheel close up),
``train-render.png`` (the whole four-mecanum-trailer model) and ``train-top.png`` (a top
view drawn with Matplotlib from the compiled model's geoms, which needs no OpenGL).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco

from mecatrail.model.presets import preset
from mecatrail.validation.engine import compile_model
from mecatrail.validation.figures import top_view


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/validation")
    out.mkdir(parents=True, exist_ok=True)
    pm = compile_model(preset("four-mecanum-trailer").train)
    model = pm.model
    data = mujoco.MjData(model)
    data.qpos[2] = model.body_pos[pm.body_id("C")][2]
    mujoco.mj_forward(model, data)
    top_view(pm, out / "train-top.png")
    renderer = mujoco.Renderer(model, 480, 640)
    camera = mujoco.MjvCamera()
    hub = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "hub_phi1")
    for name, target, distance, azimuth, elevation in (
        ("wheel-render.png", data.xpos[hub], 0.25, -60.0, -20.0),
        ("train-render.png", [-0.1, 0.0, 0.05], 1.0, 135.0, -35.0),
    ):
        camera.lookat[:] = target
        camera.distance, camera.azimuth, camera.elevation = distance, azimuth, elevation
        renderer.update_scene(data, camera)
        plt.imsave(out / name, renderer.render())
        print(f"wrote {out / name}")


if __name__ == "__main__":
    main()
