"""How far shade's Phong picture lies from llvmpipe's (benchmarks/gl_reference.py, the same GLSL
model, float32 colour readback), on the pixels both cover:

    python benchmarks/gl_agree.py

Prints, per scene, the pixels compared and the largest, 99.9th-percentile and median absolute
difference. Never part of the tests (it needs EGL llvmpipe and moderngl: pip install '.[bench]').
"""
import sys
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import gl_reference as gl  # noqa: E402

import shade  # noqa: E402
from shade.camera import Camera, resolve  # noqa: E402
from shade.lighting import DEFAULT_MATERIAL, default_lights  # noqa: E402

BUNNY = HERE.parent.parent / "shared" / "meshes" / "stanford-bunny.obj"


def main(size=(512, 512)) -> None:
    ok, note = gl.available(threads=2)
    if not ok:
        sys.exit(f"llvmpipe not available: {note}")
    scenes = [("icosphere-5", shade.load_mesh(trimesh.creation.icosphere(subdivisions=5)))]
    if BUNNY.exists():
        scenes.append(("stanford-bunny", shade.load_mesh(BUNNY)))
    m = DEFAULT_MATERIAL
    for name, mesh in scenes:
        view = resolve(Camera(), mesh.bounds, *size)
        light = default_lights(view)[0]
        L = -np.asarray(light.direction) / np.linalg.norm(light.direction)
        r = gl.GLRenderer(*size, color="rgba32f")
        try:
            ref = r.render(mesh.vertices, mesh.faces, mesh.vertex_normals, view.clip_from_world, view.eye, L,
                           m.ka, m.kd, m.ks, m.ns, (0.2, 0.2, 0.2))
        finally:
            r.release()
        image = shade.render(mesh, mode="phong", size=size)
        both = image.mask & (ref.sum(axis=2) > 0)
        d = np.abs(image.color[both] - ref[both])
        print(f"{name} {size[0]}x{size[1]}: {int(both.sum())} pixels, |shade - llvmpipe| max {d.max():.2g}, "
              f"99.9th percentile {np.quantile(d, 0.999):.2g}, median {np.median(d):.2g}")


if __name__ == "__main__":
    main()
