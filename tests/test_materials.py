"""Materials from the file (OBJ/MTL, glTF PBR), vertex and face colours as kd, and CLI overrides."""
import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

import shade
from shade.loaders import _surface
from shade_cli.main import cli
from conftest import SHARED, needs_shared

# two squares side by side in the plane z = 0, facing +z; the left one "a", the right one "b"
OBJ = """mtllib two.mtl
v -2 -1 0
v 0 -1 0
v 0 1 0
v -2 1 0
v 2 -1 0
v 2 1 0
usemtl a
f 1 2 3
f 1 3 4
usemtl b
f 2 5 6
f 2 6 3
"""
MTL = """newmtl a
Ka 0.5 0.25 0
Kd 0.8 0.1 0.1
Ks 0.3 0.3 0.3
Ns 10
illum 2
newmtl b
Ka 0 0 0.5
Kd 0.1 0.1 0.9
Ks 0.7 0.7 0.7
Ns 4
illum 1
"""
HEAD_ON = dict(camera=shade.Camera(eye=(0, 0, 6), target=(0, 0, 0), near=1, far=10), viewer="infinite",
               lights=[shade.DirectionalLight(direction=(0, 0, -1))], ambient=0.5, size=(40, 20))


@pytest.fixture
def two(tmp_path):
    (tmp_path / "two.obj").write_text(OBJ)
    (tmp_path / "two.mtl").write_text(MTL)
    return tmp_path / "two.obj"


def expected(ka, kd, ks):
    """N = L = V = R = z: I = ka Ia + kd + ks (V.R = 1, so 1^ns = 1), clamped."""
    return np.minimum(np.asarray(ka) * 0.5 + np.asarray(kd) + np.asarray(ks), 1)


def test_obj_mtl_materials_per_face(two):
    mesh = shade.load_mesh(two)
    left = mesh.vertices[mesh.faces].mean(axis=1)[:, 0] < 0
    (ia,), (ib,) = np.unique(mesh.face_material[left]), np.unique(mesh.face_material[~left])
    a, b = mesh.materials[ia], mesh.materials[ib]
    assert (a.ka, a.kd, a.ks, a.ns) == ((0.5, 0.25, 0.0), (0.8, 0.1, 0.1), (0.3, 0.3, 0.3), 10.0)
    assert (b.ka, b.kd, b.ks, b.ns) == ((0.0, 0.0, 0.5), (0.1, 0.1, 0.9), (0.0, 0.0, 0.0), 4.0)  # illum 1: no highlight
    assert ia != ib and left.sum() == 2
    assert len(mesh.vertices) == 8  # the two vertices on the border are split: one per material
    for mode in ("flat", "gouraud", "phong"):
        img = shade.render(mesh, mode=mode, **HEAD_ON)
        assert np.allclose(img.color[10, 10], expected(a.ka, a.kd, a.ks), atol=1e-6), mode
        assert np.allclose(img.color[10, 30], expected(b.ka, b.kd, b.ks), atol=1e-6), mode


def test_a_multi_material_obj_is_read_as_one_named_part_per_material(two):
    from shade import loaders

    parts = loaders.parts_of(loaders.read(str(two))[0])
    assert all(isinstance(p, loaders.Part) for p in parts) and len(parts) == 2
    a, b = sorted(parts, key=lambda p: p.vertices[:, 0].min())  # the left square, then the right
    assert a.vertices[a.faces].mean(axis=1)[:, 0].max() < 0 < b.vertices[b.faces].mean(axis=1)[:, 0].min()
    assert (a.material.kd, b.material.kd) == ((0.8, 0.1, 0.1), (0.1, 0.1, 0.9))
    for p in parts:  # each part's own 4 vertices (the border shared by both) and 2 faces; nothing else stored
        assert p.vertices.shape == (4, 3) and p.faces.shape == (2, 3) and p.normals is None and p.kd is None
        assert p.uv is None
    joined = loaders.load(two)  # the parts joined: a face's material is its part's
    assert (joined.name, joined.path, len(joined.vertices), len(joined.materials)) == ("two", str(two), 8, 2)
    left = joined.vertices[joined.faces].mean(axis=1)[:, 0] < 0
    assert [joined.materials[k].kd for k in joined.face_material] == [(0.8, 0.1, 0.1) if x else (0.1, 0.1, 0.9)
                                                                       for x in left]


def test_options_override_the_file_field_by_field(two):
    img = shade.render(two, mode="phong", material=shade.Material(ks=(0, 0, 0)), **HEAD_ON)
    assert np.allclose(img.color[10, 10], expected((0.5, 0.25, 0), (0.8, 0.1, 0.1), 0), atol=1e-6)  # file ka, kd
    img = shade.render(two, mode="flat", material=shade.Material(kd=0.2, ka=0, ks=0), **HEAD_ON)
    assert np.allclose(img.color[10, 10], 0.2, atol=1e-6) and np.allclose(img.color[10, 30], 0.2, atol=1e-6)
    r = CliRunner().invoke(cli, ["render", str(two), "--size", "40x20", "--eye", "0,0,6", "--target", "0,0,0",
                                 "--viewer", "infinite", "--light", "dir:0,0,-1", "--ambient", "0.5", "--ka", "0",
                                 "--ks", "0", "-o", str(two.parent / "o.npy")])
    assert r.exit_code == 0, r.output
    out = np.load(two.parent / "o.npy")
    assert np.allclose(out[10, 10], (0.8, 0.1, 0.1), atol=1e-6) and np.allclose(out[10, 30], (0.1, 0.1, 0.9), atol=1e-6)


def test_vertex_colours_are_kd_interpolated_like_the_method_says(tmp_path):
    V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    C = np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]], np.uint8)
    tm = trimesh.Trimesh(V, [[0, 1, 2], [0, 2, 3]], vertex_colors=C, process=False)
    tm.export(tmp_path / "c.ply")
    mesh = shade.load_mesh(tmp_path / "c.ply")
    assert np.array_equal(mesh.vertex_kd, C[:, :3] / 255.0)
    kw = dict(HEAD_ON, material=shade.Material(ka=0, ks=0), size=(41, 41))  # I = kd
    g = shade.render(mesh, mode="gouraud", **kw)
    p = shade.render(mesh, mode="phong", **kw)
    f = shade.render(mesh, mode="flat", **kw)
    m = g.mask
    assert m.sum() > 300
    assert np.allclose(p.color[m], g.color[m], atol=1e-6)  # a plane: kd interpolated the same way in both
    assert np.allclose(f.color[g.face == 0], C[:3, :3].mean(axis=0) / 255, atol=1e-6)  # flat: kd at the centroid
    corner = g.color[m][np.argmax(g.color[m][:, 0] - g.color[m][:, 1] - g.color[m][:, 2])]
    assert corner[0] > 0.9 and corner[1] < 0.1  # next to the red vertex
    grey = shade.render(mesh, mode="phong", **dict(kw, material=shade.Material(ka=0, ks=0, kd=0.5)))
    assert np.allclose(grey.color[m], 0.5, atol=1e-6)  # --kd replaces the colours


def test_face_colours_are_kd_per_face():
    V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    tm = trimesh.Trimesh(V, [[0, 1, 2], [0, 2, 3]], face_colors=[[255, 0, 0, 255], [0, 0, 255, 255]], process=False)
    mesh = shade.load_mesh(tm)
    assert len(mesh.vertices) == 6  # the shared diagonal is split: one colour per side
    img = shade.render(mesh, mode="phong", **dict(HEAD_ON, material=shade.Material(ka=0, ks=0), size=(41, 41)))
    assert np.allclose(img.color[img.face == 0], (1, 0, 0), atol=1e-6)
    assert np.allclose(img.color[img.face == 1], (0, 0, 1), atol=1e-6)


def test_gltf_pbr_is_mapped_to_phong_as_documented():
    tm = trimesh.creation.box()
    tm.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[0.8, 0.4, 0.2, 1.0], metallicFactor=0.25, roughnessFactor=0.5))
    m, colours, uv = _surface(tm)
    base = np.array([0.8, 0.4, 0.2])
    assert colours is None and uv is None and m.texture is None
    assert np.allclose(m.kd, base * (1 - 0.25 / 2)) and np.allclose(m.ka, m.kd)
    assert np.allclose(m.ks, 0.04 * 0.75 + base * 0.25)
    assert m.ns == pytest.approx(2 / 0.5 ** 4 - 2)
    tm.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[0.8, 0.4, 0.2, 1.0]))  # glTF's defaults: metallic = roughness = 1
    m, _, _ = _surface(tm)
    assert np.allclose(m.kd, base / 2) and np.allclose(m.ks, base) and m.ns == 1.0


def test_negative_obj_indices_in_several_objects(tmp_path):
    """trimesh 5 misreads relative indices when a file has several objects; shade rewrites them."""
    (tmp_path / "n.obj").write_text("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                                    "o b\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf -3/ -2 -1\n")
    mesh = shade.load_mesh(tmp_path / "n.obj")
    assert len(mesh.faces) == 2
    assert np.array_equal(np.sort(mesh.vertices[mesh.faces[1]][:, 0]), [5, 5, 6])


@needs_shared
def test_the_cornell_box_has_its_coloured_walls():
    mesh = shade.load_mesh(SHARED / "cornell_box.obj")
    assert len(mesh.faces) == 36 and np.allclose(mesh.bounds, [[0, 0, 0], [556, 548.8, 559.2]])
    kds = {m.kd for m in mesh.materials}
    assert {(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 1.0, 1.0)} <= kds
    img = shade.render(mesh, size=(80, 60), camera=shade.Camera(eye=(278, 273, -800), target=(278, 273, 0), fov=39),
                       lights=[shade.PointLight((278, 540, 279))])
    left, right = img.color[30, 14], img.color[30, 66]  # x = 552 (red) is on the left, seen from -z
    assert left[0] > 0.3 and left[1] == left[2] == 0
    assert right[1] > 0.3 and right[0] == right[2] == 0


def test_the_sample_room_has_its_mtl_colours():
    from conftest import MESHES

    mesh = shade.load_mesh(MESHES / "room.obj")
    assert sorted(m.kd for m in mesh.materials) == sorted([(0.75, 0.75, 0.75), (0.65, 0.06, 0.05),
                                                          (0.12, 0.45, 0.09), (0.7, 0.7, 0.7)])
    img = shade.render(mesh, size=(80, 60), camera=shade.Camera(eye=(0, 0, 3.4), target=(0, 0, 0), fov=40),
                       lights=[shade.PointLight((0, 0.8, 0.6))], material=shade.Material(ka=0))
    left, right = img.color[30, 8], img.color[30, 72]
    assert left[0] > 4 * left[1] and right[1] > 3 * right[0]  # red on the left, green on the right


def test_a_material_boundary_on_a_curved_surface_leaves_no_seam(tmp_path):
    """Vertices are split where materials meet, but normals (and creases, and the diagnostics) go by
    position: two identical materials on the halves of a sphere render as one."""
    s = trimesh.creation.icosphere(3)
    left = s.triangles_center[:, 0] < 0
    (tmp_path / "two.mtl").write_text("newmtl a\nKd 0.8 0.8 0.8\nnewmtl b\nKd 0.8 0.8 0.8\n")
    lines = ["mtllib two.mtl"] + [f"v {x!r} {y!r} {z!r}" for x, y, z in s.vertices.tolist()]
    for name, sel in (("a", left), ("b", ~left)):
        lines += [f"usemtl {name}"] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in s.faces[sel]]
    (tmp_path / "two.obj").write_text("\n".join(lines) + "\n")
    two = shade.load_mesh(tmp_path / "two.obj")
    one = shade.load_mesh(trimesh.Trimesh(s.vertices, s.faces, process=False))
    assert len(two.vertices) > len(one.vertices)  # split along the boundary
    assert two.diagnostics["boundary_edges"] == 0  # but still one closed surface
    kw = dict(size=(80, 60), material=shade.Material(ka=0.8, kd=0.8, ks=0.5, ns=32))
    for mode in ("gouraud", "phong"):
        assert np.array_equal(shade.render(two, mode=mode, **kw).color, shade.render(one, mode=mode, **kw).color)
    def by_position(m):  # every copy of a position carries the same normal
        table = {}
        for p, n in zip(m.vertices.tolist(), m.vertex_normals.tolist()):
            assert np.allclose(table.setdefault(tuple(p), n), n, atol=1e-15)
        return table

    for a, b in [(two.with_normals(k), one.with_normals(k)) for k in ("area", "angle")] + [
            (two.with_crease(20), one.with_crease(20))]:
        ta, tb = by_position(a), by_position(b)
        assert ta.keys() == tb.keys() and all(np.allclose(ta[k], tb[k], atol=1e-15) for k in ta)


def test_mtl_dissolve_is_the_alpha_of_a_transparent_image(two, tmp_path):
    (two.parent / "two.mtl").write_text(MTL.replace("illum 2\n", "illum 2\nd 0.25\n").replace(
        "illum 1\n", "illum 1\nTr 1\n"))  # a: a quarter opaque; b: Tr is not read (exporters disagree)
    mesh = shade.load_mesh(two)
    left = mesh.vertices[mesh.faces].mean(axis=1)[:, 0] < 0
    assert mesh.materials[mesh.face_material[left][0]].d == 0.25 and mesh.materials[mesh.face_material[~left][0]].d is None
    img = shade.render(mesh, mode="phong", **HEAD_ON)
    opaque = shade.render(two.parent / "two.obj", mode="phong", **dict(HEAD_ON, background=(0, 0, 0)))
    assert np.array_equal(img.color, opaque.color)  # drawn opaque: nothing shows through
    rgba = img.encoded(transparent=True)
    assert np.allclose(rgba[10, 10, 3], 0.25) and rgba[10, 30, 3] == 1.0
    assert np.allclose(rgba[10, 10, :3], img.color[10, 10])  # the straight colour is the surface's
    img.save(tmp_path / "t.png", transparent=True)
    assert tuple(iio.imread(tmp_path / "t.png")[10, [10, 30], 3]) == (64, 255)
    big = shade.render(mesh, mode="phong", **dict(HEAD_ON, ssaa=2))
    assert np.allclose(big.alpha[10, 10], 0.25) and np.allclose(big.alpha[big.mask & ~(big.coverage < 1)].max(), 1.0)
