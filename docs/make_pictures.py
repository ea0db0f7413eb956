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
    views()
    gl_lecture()


def views() -> None:
    """One small example of each view (the commands in the README make the same pictures)."""
    from shade.views.compare import compare
    from shade.views.error import error_maps, heatmap, profile
    from shade.views.overlay import overlay
    from shade.views.trace import trace_triangle

    # shade compare sphere:2 --levels 0.25,1 --size 150x112 --fov 24
    out = compare("sphere:2", levels=(0.25, 1), size=(150, 112), camera=shade.Camera(fov=24))
    print(out.save(HERE / "compare.png")[0])
    # shade trace --xy 1.2,0.7,7.6,3.1,2.9,6.4 --I 0.2,0.9,0.5 --png docs/trace.png --zoom 32
    print(trace_triangle(((1.2, 0.7), (7.6, 3.1), (2.9, 6.4)), intensities=(0.2, 0.9, 0.5)).save_png(
        HERE / "trace.png", zoom=32))
    # shade error --levels 1,2,3 --size 160x120 --profile 48 -o docs/error.png
    maps = error_maps(levels=(1, 2, 3), size=(160, 120))
    print(heatmap(maps).save(HERE / "error.png"))
    print(profile(maps, 48).save(HERE / "error_profile.png"))
    # shade render sphere:1 --size 200x150 --fov 24 --overlay edges (and --overlay normals)
    pics = []
    for kind in ("edges", "normals"):
        mesh = shade.load_mesh("sphere:1")
        image = shade.render(mesh, size=(200, 150), camera=shade.Camera(fov=24))
        pics.append(overlay(image, mesh, kind).to_uint8())
    iio.imwrite(HERE / "overlay.png", np.hstack(pics), extension=".png")
    print(HERE / "overlay.png")
    # shade render meshes/room.obj --mode M --eye 0,0,3.4 --target 0,0,0 --fov 40 --ssaa 2 --size 200x150
    #   --light point:0,0.8,0.6 --light headlight:0.3      (M = gouraud, phong)
    room = dict(size=(200, 150), ssaa=2, camera=shade.Camera(eye=(0, 0, 3.4), target=(0, 0, 0), fov=40),
                lights=[shade.PointLight((0, 0.8, 0.6)), shade.Headlight(Il=(0.3, 0.3, 0.3))])
    iio.imwrite(HERE / "materials.png", np.hstack([shade.render(MESHES / "room.obj", mode=m, **room).to_uint8()
                                                    for m in ("gouraud", "phong")]), extension=".png")
    print(HERE / "materials.png")
    # shade render meshes/checker_cube.obj --mode M --fit 0.05 --size 160x120
    iio.imwrite(HERE / "textures.png", np.hstack([shade.render(MESHES / "checker_cube.obj", mode=m, size=(160, 120),
                                                               camera=shade.Camera(fit=0.05)).to_uint8()
                                                  for m in ("flat", "gouraud", "phong")]), extension=".png")
    print(HERE / "textures.png")


def gl_lecture() -> None:
    """docs/lecture.py, an unmodified OpenGL program, under --mode flat, gouraud and phong."""
    import tempfile

    from shade.gl.run import run

    with tempfile.TemporaryDirectory() as tmp:
        frames = [iio.imread(run(str(HERE / "lecture.py"), output=str(Path(tmp) / f"{m}.png"), size=(240, 150), mode=m))
                  for m in ("flat", "gouraud", "phong")]
    iio.imwrite(HERE / "gl.png", np.hstack(frames), extension=".png")
    print(HERE / "gl.png")


if __name__ == "__main__":
    main()
