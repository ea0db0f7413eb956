"""Mesh stage: loading, face normals, the vertex-normal methods and their fallback."""
import math
import re

import numpy as np
import pytest
import trimesh

import shade
from shade.errors import ShadeError
from shade.geometry import face_normals, vertex_normals
from conftest import MESHES

# A "roof": two faces meeting at the ridge v0-v1, one steep and small, one shallow and large.
ROOF_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 1], [0, -3, 1]], float)
ROOF_F = np.array([[0, 1, 2], [1, 0, 3]])


def test_face_normal_is_ccw_cross_product():
    Nf, cross = face_normals(np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0.0]]), np.array([[0, 1, 2]]))
    assert Nf[0] == pytest.approx([0, 0, 1])
    assert cross[0] == pytest.approx([0, 0, 6])
    Nf, _ = face_normals(np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2.0]]), np.array([[0, 1, 2]]))
    assert (Nf == 0).all()  # zero area: zero normal


def test_mean_area_and_angle_normals_by_hand():
    n1 = np.array([0, -1, 1]) / math.sqrt(2)  # (v1-v0) x (v2-v0) = (1,0,0) x (0,1,1) = (0,-1,1)
    n2 = np.array([0, 1, 3]) / math.sqrt(10)  # (v0-v1) x (v3-v1) = (-1,0,0) x (-1,-3,1) = (0,1,3)
    unit = lambda v: v / np.linalg.norm(v)  # noqa: E731
    mean = vertex_normals(ROOF_V, ROOF_F, "mean")
    assert mean[0] == pytest.approx(unit(n1 + n2))
    assert mean[2] == pytest.approx(n1) and mean[3] == pytest.approx(n2)
    area = vertex_normals(ROOF_V, ROOF_F, "area")
    assert area[0] == pytest.approx(unit(np.array([0, -1, 1]) + np.array([0, 1, 3])))
    # corner angles at v0: face 1 between (1,0,0) and (0,1,1) = 90 deg; face 2 between (1,0,0), (0,-3,1) = 90 deg
    # at v1: face 1 between (-1,0,0), (-1,1,1): acos(1/sqrt3); face 2 between (-1,0,0), (-1,-3,1): acos(1/sqrt11)
    angle = vertex_normals(ROOF_V, ROOF_F, "angle")
    assert angle[0] == pytest.approx(unit(n1 + n2))
    a1, a2 = math.acos(1 / math.sqrt(3)), math.acos(1 / math.sqrt(11))
    assert angle[1] == pytest.approx(unit(a1 * n1 + a2 * n2))
    assert not np.allclose(angle[1], mean[1])
    assert not np.allclose(area[0], mean[0])


def test_cancelling_normals_fall_back_to_a_face_normal():
    # The same triangle twice with opposite winding: every sum is zero.
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 1]])
    for method in ("mean", "area", "angle"):
        assert vertex_normals(V, F, method) == pytest.approx(np.tile([0, 0, 1.0], (3, 1)))


def test_file_normals_are_read_and_required():
    m = shade.load_mesh(MESHES / "sphere_coarse.obj", normals="file")
    exact = m.vertices / np.linalg.norm(m.vertices, axis=1, keepdims=True)
    assert np.abs(m.vertex_normals - exact).max() < 1e-5
    # on the knot's diagonal-split grid the mean of facet normals is not the exact surface normal
    stored = shade.load_mesh(MESHES / "knot.obj", normals="file")
    mean = shade.load_mesh(MESHES / "knot.obj")
    assert np.abs(stored.vertex_normals - mean.vertex_normals).max() > 1e-3
    # the one check, where it can fire: a file, a shape or a trimesh object without stored normals
    cube = trimesh.creation.box()
    for source, name in ((MESHES / "cube.obj", str(MESHES / "cube.obj")), (cube, "mesh")):
        with pytest.raises(ShadeError) as e:
            shade.load_mesh(source, normals="file")
        assert str(e.value) == f"{name} stores no vertex normals; use --normals mean, area or angle"


def test_load_errors_say_what_is_wrong(tmp_path):
    with pytest.raises(ShadeError, match="mesh file not found: .*nope.obj"):
        shade.load_mesh(tmp_path / "nope.obj")
    with pytest.raises(ShadeError, match="is a folder"):
        shade.load_mesh(tmp_path)
    points = tmp_path / "points.obj"
    points.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(ShadeError, match="has no triangle faces"):
        shade.load_mesh(points)
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nv 1 1 0\nf 1 3 4\nf 1 2 3\n")
    with pytest.raises(ShadeError, match=r"nan.obj: 1 vertex has NaN or infinite coordinates \(first: vertex 2\); repair the mesh before rendering$"):
        shade.load_mesh(nan)
    inf = tmp_path / "inf.obj"
    inf.write_text("v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ShadeError, match=r"inf.obj: 1 vertex has NaN or infinite coordinates \(first: vertex 2\); repair the mesh before rendering$"):
        shade.load_mesh(inf)
    with pytest.raises(ShadeError, match=r"^mesh: 1 vertex has NaN or infinite coordinates \(first: vertex 2\); repair the mesh before rendering$"):
        shade.load_mesh(trimesh.Trimesh([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False))
    with pytest.raises(ShadeError, match="unknown normals method 'smooth'"):
        shade.load_mesh(MESHES / "cube.obj", normals="smooth")


def test_a_soup_gets_merged_vertices_and_the_callers_trimesh_is_untouched():
    tris = trimesh.creation.icosphere(1).triangles.reshape(-1, 3)
    soup = trimesh.Trimesh(tris, np.arange(len(tris)).reshape(-1, 3), process=False)
    m = shade.load_mesh(soup)
    assert len(soup.vertices) == 240 and len(m.vertices) == 42


def test_prepared_mesh_takes_other_normals():
    mean = shade.load_mesh(MESHES / "knot.obj")
    area = shade.load_mesh(mean, normals="area")
    assert area.normals == "area" and not np.allclose(area.vertex_normals, mean.vertex_normals)
    a = shade.render(mean, size=(40, 30), normals="area")
    b = shade.render(MESHES / "knot.obj", size=(40, 30), normals="area")
    assert a.color.tobytes() == b.color.tobytes()
    with pytest.raises(ShadeError, match="need the mesh file"):
        shade.load_mesh(mean, normals="file")


def test_scene_geometries_are_all_loaded_with_their_transforms():
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), transform=trimesh.transformations.translation_matrix([5, 0, 0]))
    scene.add_geometry(trimesh.creation.box())
    m = shade.load_mesh(scene)
    assert len(m.faces) == 24
    assert m.bounds[1][0] == pytest.approx(5.5) and m.bounds[0][0] == pytest.approx(-0.5)


def test_sample_meshes_are_closed_and_outward():
    for name in ("sphere_coarse", "sphere_fine", "torus", "cube", "knot"):
        tm = trimesh.load(MESHES / f"{name}.obj", force="mesh")
        assert tm.is_watertight and tm.volume > 0, name


@pytest.mark.parametrize("spec, faces", [("sphere", 1280), ("sphere:0", 20), ("sphere:2", 320), ("torus", 1024),
                                         ("torus:8,4", 64), ("cube", 12)])
def test_built_in_shapes_are_closed_outward_and_exact(spec, faces):
    m = shade.load_mesh(spec, normals="mean")
    tm = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert len(m.faces) == faces and tm.is_watertight and tm.volume > 0
    if spec.startswith("sphere"):
        assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1.0, atol=1e-15)  # on the exact surface
        exact = shade.load_mesh(spec, normals="file")
        assert np.allclose(exact.vertex_normals, m.vertices, atol=1e-15)  # radial normals
    if spec.startswith("torus"):  # distance r = 0.4 from the core circle of radius 1
        rho = np.hypot(m.vertices[:, 0], m.vertices[:, 1])
        assert np.allclose(np.hypot(rho - 1.0, m.vertices[:, 2]), 0.4, atol=1e-15)


def test_built_in_shape_specs_levels_and_errors(tmp_path, monkeypatch):
    from shade.loaders import stem
    from shade.shapes import scaled

    assert stem("torus:32,16") == "torus-32-16" and stem("sphere") == "sphere" and stem("a/b.obj") == "b"
    assert scaled("sphere:3", 0.25) == "sphere:2" and scaled("sphere:3", 16) == "sphere:5"
    assert scaled("torus:32,16", 0.25) == "torus:16,8" and scaled("cube", 0.25) is None
    assert scaled("sphere:0", 0.25) is None
    for spec, usage in [("sphere:x", "sphere:K (K = 0..9 subdivisions)"), ("sphere:10", "sphere:K (K = 0..9 "
                        "subdivisions)"), ("torus:2,8", "torus:NU,NV (each 3 or more)"),
                        ("cube:3", "cube (no parameters)")]:
        with pytest.raises(ShadeError, match=f"^bad built-in shape '{spec}'; use {re.escape(usage)}$"):
            shade.load_mesh(spec)
    monkeypatch.chdir(tmp_path)  # a file of that name wins over the shape
    (tmp_path / "sphere").write_bytes(trimesh.creation.box().export(file_type="stl"))
    with pytest.raises(ShadeError, match="^cannot read mesh sphere: "):
        shade.load_mesh("sphere")  # no extension: trimesh cannot tell the format, but it is the file


def test_crease_splits_a_cube_into_flat_faces():
    cube = shade.load_mesh("cube")
    hard = cube.with_crease(30)
    assert len(cube.vertices) == 8 and len(hard.vertices) == 24  # each corner once per face direction
    assert np.array_equal(hard.vertex_normals[hard.faces], np.repeat(hard.face_normals[:, None], 3, axis=1))
    assert np.array_equal(hard.vertices[hard.faces], cube.vertices[cube.faces])  # the same triangles
    cam = shade.Camera(azimuth=35, elevation=25)
    kw = dict(size=(48, 36), camera=cam, viewer="infinite")
    flat = shade.render(cube, mode="flat", **kw).color
    for mode in ("gouraud", "phong"):  # with one normal per face, every method is flat shading
        assert np.allclose(shade.render(cube, mode=mode, crease=30, **kw).color, flat, atol=1e-6)
        assert np.abs(shade.render(cube, mode=mode, **kw).color - flat).max() > 0.05


def test_crease_on_the_roof_by_hand():
    """The roof's faces meet at the ridge v0-v1 at the angle between their normals."""
    roof = shade.Mesh(ROOF_V, ROOF_F, *(lambda N: (N, vertex_normals(ROOF_V, ROOF_F)))(face_normals(ROOF_V, ROOF_F)[0]))
    n0, n1 = roof.face_normals
    angle = math.degrees(math.acos(np.dot(n0, n1)))
    soft = roof.with_crease(angle + 1)
    assert len(soft.vertices) == 4 and np.allclose(soft.vertex_normals, roof.vertex_normals, atol=1e-15)
    hard = roof.with_crease(angle - 1)
    assert len(hard.vertices) == 6  # v0 and v1 split, one copy per face
    assert np.allclose(hard.vertex_normals[hard.faces[0]], n0, atol=1e-15)
    assert np.allclose(hard.vertex_normals[hard.faces[1]], n1, atol=1e-15)


def test_crease_keeps_a_smooth_mesh_as_it_is_and_chunks_change_nothing():
    from shade.geometry import crease_normals

    sphere = shade.load_mesh("sphere:3")
    same = sphere.with_crease(60)  # neighbouring faces of an icosphere meet at about 10 degrees
    assert np.array_equal(same.faces, sphere.faces) and np.array_equal(same.vertex_normals, sphere.vertex_normals)
    knot = shade.load_mesh(MESHES / "knot.obj", normals="angle")
    assert np.array_equal(crease_normals(knot.vertices, knot.faces, 20, "angle"),
                          crease_normals(knot.vertices, knot.faces, 20, "angle", chunk=1000))
    with pytest.raises(ShadeError, match="^--crease recomputes the vertex normals; it does not apply to --normals file$"):
        shade.load_mesh("sphere:1", normals="file").with_crease(30)
    with pytest.raises(ShadeError, match="^crease angle must be from 0 to 180 degrees, got 200$"):
        sphere.with_crease(200)
