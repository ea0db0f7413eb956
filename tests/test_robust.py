"""Awkward inputs: every one gives a correct picture or one clear error line (the robustness issue).

Each case builds its file in tmp_path, so none of this needs ../shared."""
import os
import struct

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh

import shade
from shade import ShadeError

from conftest import run, write_obj

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
SPHERE = trimesh.creation.icosphere(2)


def error_line(*args):
    """Run the CLI, expect exit 1 and exactly one `Error: ...` line; return it."""
    r = run(*args)
    lines = r.stderr.splitlines()
    assert r.exit_code == 1 and len(lines) == 1 and lines[0].startswith("Error: "), r.output
    assert "Traceback" not in r.output and r.stdout == ""
    return lines[0]


# ---- files --------------------------------------------------------------------------------------

def test_files_that_are_not_meshes_get_one_clear_line(tmp_path):
    (tmp_path / "empty.obj").write_text("")
    (tmp_path / "words.obj").write_text("hello world\nthis is not a mesh\n")
    (tmp_path / "model.xyz123").write_text(TRI)
    (tmp_path / "cloud.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    (tmp_path / "past.obj").write_text(TRI + "f 1 2 9\n")
    (tmp_path / "folder.obj").mkdir()
    t = str(tmp_path)
    cases = {
        "nope.obj": f"Error: mesh file not found: {t}/nope.obj",
        "folder.obj": f"Error: {t}/folder.obj is a folder, not a mesh file",
        "empty.obj": f"Error: {t}/empty.obj is empty (0 bytes); shade renders triangle meshes",
        "words.obj": f"Error: {t}/words.obj has no triangle faces (empty, truncated, or a point cloud?); "
                     "shade renders triangle meshes",
        "cloud.obj": f"Error: {t}/cloud.obj has no triangle faces (empty, truncated, or a point cloud?); "
                     "shade renders triangle meshes",
        "model.xyz123": f"Error: cannot read mesh {t}/model.xyz123: file_type 'xyz123' not supported",
        "past.obj": f"Error: cannot read mesh {t}/past.obj: a face refers to a vertex the file does not have "
                    "(index 8 is out of bounds for axis 0 with size 3)",
    }
    for name, message in cases.items():
        assert error_line("render", tmp_path / name, "-o", tmp_path / "x.png") == message
    assert not (tmp_path / "x.png").exists()


def test_unreadable_file(tmp_path, monkeypatch):
    path = tmp_path / "secret.obj"
    path.write_text(TRI)
    path.chmod(0)
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # root reads any file: make the check fail as for a user
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, mode: False if os.fspath(p) == str(path) else real(p, mode))
    assert error_line("render", path, "-o", tmp_path / "x.png") == \
        f"Error: cannot read mesh {path}: permission denied"


def test_truncated_binary_files(tmp_path):
    SPHERE.export(tmp_path / "s.stl")
    data = (tmp_path / "s.stl").read_bytes()
    (tmp_path / "cut.stl").write_bytes(data[:len(data) // 2])
    n = len(SPHERE.faces)
    assert error_line("render", tmp_path / "cut.stl") == (
        f"Error: cannot read mesh {tmp_path}/cut.stl: a binary STL whose header counts {n} triangles "
        f"({84 + 50 * n} bytes) but the file has {len(data) // 2} bytes (truncated or corrupt)")
    SPHERE.export(tmp_path / "s.ply")
    data = (tmp_path / "s.ply").read_bytes()
    (tmp_path / "cut.ply").write_bytes(data[:len(data) // 2])
    assert error_line("render", tmp_path / "cut.ply") == \
        f"Error: cannot read mesh {tmp_path}/cut.ply: PLY is unexpected length!"
    # the whole files are fine, and a binary STL is welded into shared vertices
    m = shade.load_mesh(tmp_path / "s.stl")
    assert len(m.faces) == n and len(m.vertices) == len(SPHERE.vertices)


def test_utf16_and_crlf_text_render_like_plain_text(tmp_path):
    body = "".join("v %.17g %.17g %.17g\n" % tuple(v) for v in SPHERE.vertices) + \
           "".join("f %d %d %d\n" % tuple(f + 1) for f in SPHERE.faces)
    (tmp_path / "plain.obj").write_text(body)
    (tmp_path / "utf16.obj").write_bytes(body.encode("utf-16"))
    (tmp_path / "crlf.obj").write_bytes(body.replace("\n", "\r\n").encode())
    images = [shade.render(tmp_path / n, size=(64, 48)) for n in ("plain.obj", "utf16.obj", "crlf.obj")]
    assert images[0].mask.sum() > 400
    for img in images[1:]:
        assert img.color.tobytes() == images[0].color.tobytes()


def test_quads_and_polygons_are_fan_triangulated(tmp_path):
    path = tmp_path / "q.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\nf 1 2 3 4\nf 2 5 3\n")
    m = shade.load_mesh(path)
    assert m.faces.tolist() == [[0, 1, 2], [2, 3, 0], [1, 4, 2]]  # a fan from the quad's first vertex
    img = shade.render(m, size=(80, 60), camera=shade.Camera(eye=(1, 0.5, 4), target=(1, 0.5, 0)))
    # the square and the triangle beside it: every pixel drawn once (they share an edge)
    assert img.mask.sum() > 500 and img.fragments.max() == 1


def test_missing_material_and_texture_render_plain_and_say_so_only_with_v(tmp_path):
    (tmp_path / "a.obj").write_text("mtllib nothere.mtl\nusemtl red\n" + TRI)
    (tmp_path / "t.mtl").write_text("newmtl m\nKd 1 0 0\nmap_Kd nothere.png\n")
    (tmp_path / "b.obj").write_text("mtllib t.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                    "vt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    plain = shade.render(tri_file(tmp_path), size=(40, 30))
    red = shade.render(tri_file(tmp_path), size=(40, 30), material=shade.Material(kd=(1, 0, 0)))
    for name, note, want in (("a.obj", "unable to load materials from: nothere.mtl", plain),
                             ("b.obj", "failed to load image", red)):  # b's material loads, its texture not
        assert note in shade.load_mesh(tmp_path / name).notes
        r = run("render", tmp_path / name, "--size", "40x30", "-o", tmp_path / "o.png")
        assert r.exit_code == 0 and r.stderr == ""
        r = run("render", tmp_path / name, "--size", "40x30", "-o", tmp_path / "o.png", "-v")
        assert r.exit_code == 0 and f"note: {tmp_path / name}: {note} (rendered without it)" in r.stderr
        assert (iio.imread(tmp_path / "o.png") == want.to_uint8()).all()


def tri_file(tmp_path):
    (tmp_path / "tri.obj").write_text(TRI)
    return tmp_path / "tri.obj"


def test_glb_scene_renders_every_mesh_with_its_node_transform(tmp_path):
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), transform=trimesh.transformations.translation_matrix([-3, 0, 0]))
    mirror = np.diag([-1.0, 1, 1, 1])  # a mirroring node: winding must be flipped to keep CCW = front
    mirror[0, 3] = 3
    scene.add_geometry(trimesh.creation.icosphere(2), transform=mirror)
    scene.export(tmp_path / "s.glb")
    m = shade.load_mesh(tmp_path / "s.glb")
    assert len(m.faces) == 12 + 320
    assert m.bounds[0][0] == pytest.approx(-3.5) and m.bounds[1][0] == pytest.approx(4.0)
    centroids = m.vertices[m.faces].mean(axis=1)
    centre = np.where(centroids[:, :1] < 0, [-3, 0, 0], [3, 0, 0])
    assert (np.einsum("ij,ij->i", m.face_normals, centroids - centre) > 0).all()  # all outward
    img = shade.render(m, size=(120, 60), camera=shade.Camera(eye=(0, 0, 12), target=(0, 0, 0)))
    left, right = img.mask[:, :60].sum(), img.mask[:, 60:].sum()
    assert left > 50 and right > 100


# ---- geometry -----------------------------------------------------------------------------------

def test_scale_does_not_matter_from_1e_minus_30_to_1e30(tmp_path):
    images = []
    for scale in (1e-30, 1.0, 1e30):
        write_obj(tmp_path / "s.obj", SPHERE.vertices * scale, SPHERE.faces)
        m = shade.load_mesh(tmp_path / "s.obj")
        assert len(m.vertices) == len(SPHERE.vertices) and m.diagnostics["zero_area_faces"] == 0
        images.append(shade.render(m, size=(64, 48)))
    assert images[0].color.tobytes() == images[2].color.tobytes()  # powers of ten apart, same picture
    assert (images[0].mask == images[1].mask).mean() > 0.99
    assert np.abs(images[0].color - images[1].color).max() < 2 / 255
    write_obj(tmp_path / "big.obj", SPHERE.vertices * 1e120, SPHERE.faces)
    assert "shade handles up to 1e+100: scale the mesh down" in error_line("render", tmp_path / "big.obj")
    write_obj(tmp_path / "small.obj", SPHERE.vertices * 1e-120, SPHERE.faces)
    assert "shade handles sizes from 1e-100: scale the mesh up" in error_line("render", tmp_path / "small.obj")


def test_degenerate_duplicate_and_non_manifold_faces_are_counted_and_skipped(tmp_path):
    path = tmp_path / "d.obj"
    # a square of two triangles, one triangle twice, a collinear face, one with a repeated vertex,
    # and a fin on the diagonal (three faces on one edge)
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 0.5 0.5 1\n"
                    "f 1 2 3\nf 1 3 4\nf 1 3 4\nf 1 2 5\nf 2 2 3\nf 1 3 6\n")
    m = shade.load_mesh(path)
    d = m.diagnostics
    assert d["zero_area_faces"] == 2 and d["duplicate_faces"] == 1 and d["non_manifold_edges"] == 1
    img = shade.render(m, size=(60, 60), camera=shade.Camera(eye=(0.2, 0.9, 3), target=(0.5, 0.5, 0)))
    assert img.stats["degenerate"] == 2  # (seen from straight above, the fin would be a third)
    r = run("render", path, "--size", "40x30", "-o", tmp_path / "o.png", "-v")
    assert "6 faces: 2 of zero area, 1 duplicates; edges:" in r.stderr and "1 non-manifold" in r.stderr


def test_duplicate_vertices_are_welded_exactly(tmp_path):
    tris = SPHERE.triangles.reshape(-1, 3)
    write_obj(tmp_path / "soup.obj", tris, np.arange(len(tris)).reshape(-1, 3))
    m = shade.load_mesh(tmp_path / "soup.obj")
    assert len(m.vertices) == len(SPHERE.vertices)
    assert m.diagnostics["boundary_edges"] == 0  # closed again
    # -0.0 and 0.0 are one position; a position that differs in the last bit is another
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-0.0, 0, 0], [0, 1, 0], [np.nextafter(1, 2), 0, 0]])
    m = shade.load_mesh(trimesh.Trimesh(V, [[0, 1, 2], [3, 5, 4]], process=False))
    assert len(m.vertices) == 4 and m.faces.tolist() == [[0, 1, 2], [0, 3, 2]]


def test_mixed_winding_warns_and_suggests_two_sided(tmp_path):
    faces = SPHERE.faces.copy()
    faces[::2] = faces[::2, ::-1]
    write_obj(tmp_path / "w.obj", SPHERE.vertices, faces)
    r = run("render", tmp_path / "w.obj", "--size", "40x30", "-o", tmp_path / "o.png")
    n = shade.load_mesh(tmp_path / "w.obj").diagnostics["inconsistent_edges"]
    assert r.exit_code == 0 and n > 100
    assert r.stderr == (f"warning: {tmp_path / 'w.obj'}: {n} edges join faces of opposite winding, so some faces "
                        "are lit from behind; --two-sided lights both sides\n")
    r = run("render", tmp_path / "w.obj", "--size", "40x30", "-o", tmp_path / "o.png", "--two-sided")
    assert r.exit_code == 0 and r.stderr == ""
    # a consistently wound mesh gets no warning
    write_obj(tmp_path / "ok.obj", SPHERE.vertices, SPHERE.faces)
    assert run("render", tmp_path / "ok.obj", "--size", "40x30", "-o", tmp_path / "o.png").stderr == ""


def test_empty_images_say_why(tmp_path):
    write_obj(tmp_path / "line.obj", [[0, 0, 0], [1, 1, 1], [2, 2, 2]], [[0, 1, 2]])
    r = run("render", tmp_path / "line.obj", "--size", "40x30", "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == \
        "warning: the image is empty: every face has zero area (all vertices on a line or a point?)\n"
    write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    r = run("render", tmp_path / "tri.obj", "--eye", "0,0,5", "--target", "0,0,10", "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and r.stderr == ("warning: the image is empty: 1 faces lie outside the view and 0 were "
                                             "culled; check --eye, --target, --near and --far\n")
    assert (iio.imread(tmp_path / "o.png") == 0).all()


def test_single_triangle_camera_on_a_vertex_and_inside_the_mesh(tmp_path):
    tri = write_obj(tmp_path / "tri.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    img = shade.render(tri, size=(64, 48))
    assert 300 < img.mask.sum() and (img.fragments <= 1).all()
    # the eye exactly on a vertex of a mesh, looking along the surface and into it
    sphere = shade.load_mesh(SPHERE)
    for target in ((0, 0, 0), tuple(SPHERE.vertices[5] * 2)):
        img = shade.render(sphere, size=(64, 48), camera=shade.Camera(eye=tuple(SPHERE.vertices[0]), target=target))
        assert np.isfinite(img.color).all() and np.isfinite(img.depth[img.mask]).all()
        assert (img.depth[~img.mask] == np.inf).all()


# ---- options ------------------------------------------------------------------------------------

def test_size_cap_names_the_memory_and_the_override(tmp_path):
    tri = tri_file(tmp_path)
    assert error_line("render", tri, "--size", "9000x9000", "-o", tmp_path / "o.png") == (
        "Error: size 9000x9000 (81000000 pixels) needs about 1.9 GiB of buffers, over the cap of 64000000 "
        "pixels; raise the cap (--max-pixels, or max_pixels=) to render it anyway")
    assert "over the cap of 1000 pixels" in error_line("render", tri, "--size", "40x30", "--max-pixels", "1000")
    r = run("render", tri, "--size", "40x30", "--max-pixels", "1200", "-o", tmp_path / "o.png")
    assert r.exit_code == 0 and iio.imread(tmp_path / "o.png").shape == (30, 40, 3)


def test_nan_material_values_are_refused():
    for kw, message in ((dict(kd=(np.nan, 0, 0)), "kd"), (dict(ns=-1.0), "ns"), (dict(ks=(-1, 0, 0)), "ks"),
                        (dict(ns=np.nan), "ns")):
        with pytest.raises(ShadeError, match=message):
            shade.render(shade.load_mesh(SPHERE), size=(8, 8), material=shade.Material(**kw))


# ---- output safety ------------------------------------------------------------------------------

@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_failed_write_keeps_the_old_file_and_leaves_nothing_behind(tmp_path, monkeypatch, failure):
    out = tmp_path / "o.png"
    out.write_bytes(b"the good old image")
    img = shade.render(shade.load_mesh(SPHERE), size=(16, 12))

    def half_written(f, *args, **kw):
        f.write(b"\x89PNG half")
        raise failure

    monkeypatch.setattr(iio, "imwrite", half_written)
    with pytest.raises(ShadeError if isinstance(failure, OSError) else KeyboardInterrupt) as info:
        img.save(out)
    if isinstance(failure, OSError):
        assert str(info.value) == f"cannot write {out}: No space left on device"
    assert out.read_bytes() == b"the good old image"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.png"]


def test_binary_stl_header_check_accepts_exact_files(tmp_path):
    # a hand-written one-triangle binary STL whose header says 1 triangle
    body = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    (tmp_path / "one.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 1) + body)
    assert len(shade.load_mesh(tmp_path / "one.stl").faces) == 1
