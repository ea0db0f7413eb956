"""Make the README's pictures with shade itself: python docs/make_pictures.py"""
from pathlib import Path

import imageio.v3 as iio
import numpy as np

import shade

HERE = Path(__file__).resolve().parent
MESHES = HERE.parent / "meshes"


def row(mesh, size, **kw):
    return np.hstack([shade.render(mesh, mode=m, size=size, **kw).to_uint8() for m in ("flat", "gouraud", "phong")])


def main() -> None:
    grid = np.vstack([
        row(MESHES / "sphere_coarse.obj", (200, 150), camera=shade.Camera(eye=(1.5, 1.1, 3.2))),
        row(MESHES / "knot.obj", (200, 150), camera=shade.Camera(eye=(0, 0, 10.5))),
    ])
    iio.imwrite(HERE / "modes.png", grid, extension=".png")
    print(HERE / "modes.png")


if __name__ == "__main__":
    main()
