"""Generate the sample meshes in this folder with trimesh: python meshes/make_meshes.py

  sphere_coarse.obj  icosphere, 1 subdivision (80 faces): the facets the lecture starts from
  sphere_fine.obj    icosphere, 4 subdivisions (5120 faces)
  torus.obj          torus R = 1, r = 0.35 (48 x 24 quads, 2304 faces)
  cube.obj           unit cube, 8 shared vertices (12 faces): smooth normals round its corners
  knot.obj           (2,3) torus knot tube (200 x 16 quads, 6400 faces)
  checker_cube.obj   unit cube with a texture (checker.png, map_Kd in checker_cube.mtl), each face
                     the whole image: a checkerboard of 8 x 8 squares with a red corner square
  room.obj + .mtl    a Cornell-style room: white floor, ceiling and back wall, red left and green
                     right walls (seen from +z), two white blocks; one material per part (MTL)

Every file stores the exact analytic vertex normals (`--normals file`) where the surface has
them (spheres, torus, knot); the cube stores none.
"""
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent


def _grid_faces(n_u: int, n_v: int) -> np.ndarray:
    """Triangles of a grid closed in both directions, vertex (i, j) at index i * n_v + j."""
    i, j = np.meshgrid(np.arange(n_u), np.arange(n_v), indexing="ij")
    a = i * n_v + j
    b = ((i + 1) % n_u) * n_v + j
    c = ((i + 1) % n_u) * n_v + (j + 1) % n_v
    d = i * n_v + (j + 1) % n_v
    return np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])


def tube(curve, n_u: int, n_v: int, radius: float) -> trimesh.Trimesh:
    """A tube of `radius` around a closed curve(phi), phi in [0, 2 pi); normals are exact."""
    phi = np.linspace(0, 2 * np.pi, n_u, endpoint=False)
    C = curve(phi)
    h = 1e-5
    T = (curve(phi + h) - curve(phi - h)) / (2 * h)
    T /= np.linalg.norm(T, axis=1, keepdims=True)
    N = np.cross(T, [0.0, 0.0, 1.0])  # T is never parallel to z for the curves used here
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    B = np.cross(T, N)
    theta = np.linspace(0, 2 * np.pi, n_v, endpoint=False)
    dirs = np.cos(theta)[None, :, None] * N[:, None, :] + np.sin(theta)[None, :, None] * B[:, None, :]
    V = (C[:, None, :] + radius * dirs).reshape(-1, 3)
    return _oriented(V, _grid_faces(n_u, n_v), dirs.reshape(-1, 3))


def _oriented(V, F, normals=None) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(V, F, vertex_normals=normals, process=False)
    if mesh.volume < 0:  # make CCW (front) face outward
        mesh = trimesh.Trimesh(V, F[:, ::-1], vertex_normals=normals, process=False)
    return mesh


def torus_knot(phi, p=2, q=3):
    r = np.cos(q * phi) + 2.0
    return np.stack([r * np.cos(p * phi), r * np.sin(p * phi), -np.sin(q * phi)], axis=-1)


def circle(phi):
    return np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=-1)


def main() -> None:
    meshes = {}
    for name, level in (("sphere_coarse", 1), ("sphere_fine", 4)):
        s = trimesh.creation.icosphere(subdivisions=level)
        meshes[name] = _oriented(s.vertices, s.faces, s.vertices / np.linalg.norm(s.vertices, axis=1, keepdims=True))
    meshes["torus"] = tube(circle, 48, 24, 0.35)
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    meshes["cube"] = _oriented(box.vertices, box.faces)
    meshes["knot"] = tube(torus_knot, 200, 16, 0.3)
    for name, mesh in meshes.items():
        has_normals = name != "cube"
        text = trimesh.exchange.obj.export_obj(mesh, include_normals=has_normals, include_texture=False,
                                               header=f"shade sample mesh {name} (meshes/make_meshes.py)",
                                               digits=6)
        (HERE / f"{name}.obj").write_text(text)
        print(f"{name}.obj: {len(mesh.faces)} faces, {len(mesh.vertices)} vertices, "
              f"watertight {mesh.is_watertight}")
    (HERE / "checker_cube.obj").write_text(checker_cube())
    (HERE / "checker_cube.mtl").write_text("# shade sample material (meshes/make_meshes.py)\nnewmtl checker\n"
                                           "Ka 1 1 1\nKd 1 1 1\nKs 0.3 0.3 0.3\nNs 32\nmap_Kd checker.png\n")
    import imageio.v3 as iio

    iio.imwrite(HERE / "checker.png", checker())
    print("checker_cube.obj + checker_cube.mtl + checker.png")
    (HERE / "room.obj").write_text(room())
    (HERE / "room.mtl").write_text(ROOM_MTL)
    print("room.obj + room.mtl")


ROOM_MTL = """# shade sample materials for room.obj (meshes/make_meshes.py)
newmtl white
Ka 0.6 0.6 0.6
Kd 0.75 0.75 0.75
Ks 0.1 0.1 0.1
Ns 16
illum 2

newmtl red
Ka 0.5 0.05 0.05
Kd 0.65 0.06 0.05
Ks 0 0 0
illum 1

newmtl green
Ka 0.1 0.4 0.1
Kd 0.12 0.45 0.09
Ks 0 0 0
illum 1

newmtl block
Ka 0.6 0.6 0.6
Kd 0.7 0.7 0.7
Ks 0.4 0.4 0.4
Ns 40
illum 2
"""


def checker(n: int = 8, px: int = 16) -> np.ndarray:
    """An n x n checkerboard of px-pixel squares, light and dark grey, the top-left square red."""
    i, j = np.meshgrid(np.arange(n * px) // px, np.arange(n * px) // px, indexing="ij")
    img = np.where(((i + j) % 2 == 0)[..., None], np.uint8(230), np.uint8(60)).repeat(3, axis=2)
    img[:px, :px] = (220, 40, 30)
    return img


def checker_cube() -> str:
    """checker_cube.obj: 6 faces of 4 vertices each, uv (0,0)..(1,1) on every face, CCW outward."""
    faces = [((1, 0, 0), (0, 0, -1)), ((-1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0)), ((0, -1, 0), (1, 0, 0)),
             ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (-1, 0, 0))]  # (normal, u direction)
    lines = ["# shade sample mesh checker_cube (meshes/make_meshes.py)", "mtllib checker_cube.mtl",
             "usemtl checker", "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    for k, (n, u) in enumerate(faces):
        n, u = np.array(n, float), np.array(u, float)
        v = np.cross(n, u)
        for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            p = 0.5 * (n + du * u + dv * v)
            lines.append(f"v {p[0]:g} {p[1]:g} {p[2]:g}")
        a = 4 * k
        lines.append(f"f {a + 1}/1 {a + 2}/2 {a + 3}/3 {a + 4}/4")
    return "\n".join(lines) + "\n"


def _quad(a, b, c, d):
    return [a, b, c, d]


def room() -> str:
    """room.obj: quads facing into the room (CCW seen from inside), boxes facing out; usemtl per part."""
    parts = {"white": [], "red": [], "green": [], "block": []}
    s = 2.0  # the room spans [-1, 1]^3 scaled by s/2, open at z = +1
    parts["white"] += [_quad((-1, -1, 1), (1, -1, 1), (1, -1, -1), (-1, -1, -1)),   # floor, up
                       _quad((-1, 1, -1), (1, 1, -1), (1, 1, 1), (-1, 1, 1)),       # ceiling, down
                       _quad((-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1))]   # back wall, +z
    parts["red"] += [_quad((-1, -1, 1), (-1, -1, -1), (-1, 1, -1), (-1, 1, 1))]     # left wall, +x
    parts["green"] += [_quad((1, -1, -1), (1, -1, 1), (1, 1, 1), (1, 1, -1))]       # right wall, -x
    for (cx, cz, h, w) in ((-0.35, -0.3, 1.2, 0.55), (0.4, 0.35, 0.6, 0.5)):
        box = trimesh.creation.box(extents=(w, h, w))
        box.apply_translation((cx, -1 + h / 2, cz))
        parts["block"] += [[tuple(box.vertices[i]) for i in f] for f in box.faces]
    lines = ["# shade sample mesh room (meshes/make_meshes.py)", "mtllib room.mtl"]
    count = 0
    for name, polys in parts.items():
        lines += [f"o {name}", f"usemtl {name}"]
        for poly in polys:
            lines += [f"v {x * s / 2:.6g} {y * s / 2:.6g} {z * s / 2:.6g}" for x, y, z in poly]
            lines.append("f " + " ".join(str(count + k + 1) for k in range(len(poly))))
            count += len(poly)
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
