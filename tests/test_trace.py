"""shade trace: the traced numbers against hand-worked formulas and against the renderer's pixels."""
import json
import math

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

import shade
from shade.kernels.clip import CLIPPED
from shade.render import prepare
from shade.views.trace import trace, trace_triangle
from shade_cli.main import cli

XY = ((1.2, 0.7), (7.6, 3.1), (2.9, 6.4))
I = (0.2, 0.9, 0.5)


def plane(xy, values):
    """The linear function through (x_i, y_i, v_i): what bilinear interpolation of a triangle is."""
    A = np.column_stack([np.asarray(xy), np.ones(3)])
    return np.linalg.solve(A, np.asarray(values, float))


def inside(xy, x, y):
    """Pixel centre (x, y) strictly inside the triangle (none of these lie on an edge)."""
    (x0, y0), (x1, y1), (x2, y2) = xy
    e = [(x1 - x0) * (y - y0) - (y1 - y0) * (x - x0), (x2 - x1) * (y - y1) - (y2 - y1) * (x - x1),
         (x0 - x2) * (y - y2) - (y0 - y2) * (x - x2)]
    return all(v > 0 for v in e) or all(v < 0 for v in e)


def test_gouraud_trace_of_a_screen_triangle_matches_the_lecture_formulas():
    t = trace_triangle(XY, intensities=I)
    assert t.size == (9, 8)
    # coverage: exactly the pixel centres inside the triangle, each once
    want = {(x, y) for x in range(9) for y in range(8) if inside(XY, x + 0.5, y + 0.5)}
    got = [tuple(p) for p in t.xy()]
    assert len(got) == len(set(got)) == len(want) == 16 and set(got) == want
    # edge table: y range, x at the first scan-line centre, dx/dy, I and dI/dy, by hand
    assert [(int(e[3]), int(e[4]), int(e[1]), int(e[2])) for e in t.edges] == [(0, 2, 1, 6), (0, 1, 1, 3), (1, 2, 3, 6)]
    for e in t.edges:
        (xt, yt), (xb, yb) = XY[int(e[3])], XY[int(e[4])]
        dxdy = (xb - xt) / (yb - yt)
        assert e[6] == pytest.approx(dxdy, rel=1e-14)
        assert e[5] == pytest.approx(xt + (e[1] + 0.5 - yt) * dxdy, rel=1e-14)
        dIdy = (I[int(e[4])] - I[int(e[3])]) / (yb - yt)
        assert e[11 + 3] == pytest.approx(dIdy, rel=1e-13)
        assert e[11] == pytest.approx(I[int(e[3])] + (e[1] + 0.5 - yt) * dIdy, rel=1e-13)
    # spans: I4 and I5 are the plane's values on the edges; every Ip the plane's value at the centre
    a, b, c = plane(XY, I)
    for s in t.spans:
        yc = s[0] + 0.5
        assert s[11] == pytest.approx(a * s[3] + b * yc + c, abs=1e-12)
        assert s[14] == pytest.approx(a * s[4] + b * yc + c, abs=1e-12)
    Ip = a * (t.pixels[:, 1] + 0.5) + b * (t.pixels[:, 0] + 0.5) + c
    assert np.allclose(t.pixels[:, 5], Ip, atol=1e-12, rtol=0)
    assert np.allclose(t.rgb()[:, 0], Ip, atol=1e-7, rtol=0)  # the float32 colour buffer
    assert np.array_equal(t.pixels[:, 5], t.pixels[:, 6]) and np.array_equal(t.pixels[:, 5], t.pixels[:, 7])


def test_flat_trace_gives_every_pixel_the_mean_intensity():
    t = trace_triangle(XY, intensities=I, mode="flat")
    assert len(t.pixels) == 16
    assert np.all(t.rgb() == np.float32(np.mean(I)))


def test_phong_trace_renormalises_the_interpolated_normal():
    N = ((0.0, 0.0, 1.0), (0.6, 0.0, 0.8), (0.0, 0.6, 0.8))
    t = trace_triangle(XY, normals=N)
    assert t.mode == "phong" and len(t.pixels) == 16
    Np, unit = t.pixels[:, 5:8], t.pixels[:, 11:14]
    for c in range(3):  # each interpolated component is the plane through the vertex components
        a, b, d = plane(XY, [n[c] for n in N])
        want = a * (t.pixels[:, 1] + 0.5) + b * (t.pixels[:, 0] + 0.5) + d
        assert np.allclose(Np[:, c], want, atol=1e-12, rtol=0)
    assert np.allclose(np.linalg.norm(unit, axis=1), 1.0, atol=1e-15)
    assert np.allclose(unit, Np / np.linalg.norm(Np, axis=1, keepdims=True), atol=1e-15)
    assert (np.linalg.norm(Np, axis=1) < 1 - 1e-3).mean() > 0.9  # renormalising changes most pixels
    # I = ka Ia + kd max(N.L, 0) + ks max(V.R, 0)^ns with the defaults, V = (0, 0, 1), L toward (-1, 1, 1)
    L = np.array([-1.0, 1.0, 1.0]) / math.sqrt(3)
    NL = unit @ L
    R = 2 * NL[:, None] * unit - L
    want = 0.8 * 0.2 + 0.8 * np.maximum(NL, 0) + 0.5 * np.where(NL > 0, np.maximum(R[:, 2], 0) ** 32, 0)
    assert np.allclose(t.rgb()[:, 0], np.minimum(want, 1), atol=1e-6)


@pytest.mark.parametrize("interp", ["perspective", "screen"])
@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_traced_pixels_are_the_rendered_pixels(mode, interp):
    img = shade.render("sphere:1", mode=mode, size=(64, 48), interp=interp)
    faces = np.unique(img.face[img.mask])
    assert len(faces) > 20
    for f in faces[:: len(faces) // 6]:
        t = trace("sphere:1", int(f), mode=mode, size=(64, 48), interp=interp)
        x, y = t.xy().T
        visible = img.face[y, x] == f
        assert visible.sum() == (img.face == f).sum()  # every pixel the face wins is in its trace
        assert np.array_equal(t.rgb()[visible], img.color[y[visible], x[visible]])  # bit for bit
        assert np.array_equal(t.pixels[visible, 3].astype(np.float32), img.depth[y[visible], x[visible]])


@pytest.mark.parametrize("mode, colours, names", [
    ("gouraud", False, ("r", "g", "b", "sr", "sg", "sb", "u", "v")),
    ("phong", False, ("Nx", "Ny", "Nz", "Px", "Py", "Pz", "u", "v")),
    ("phong", True, ("Nx", "Ny", "Nz", "Px", "Py", "Pz", "kdr", "kdg", "kdb", "u", "v"))])
def test_a_textured_or_coloured_face_is_traced_with_its_attributes_named(mode, colours, names):
    import dataclasses

    from conftest import MESHES

    mesh = shade.load_mesh(MESHES / "checker_cube.obj")
    if colours:
        mesh = dataclasses.replace(mesh, vertex_kd=np.ascontiguousarray(mesh.vertices + 0.5))
    img = shade.render(mesh, mode=mode, size=(64, 48))
    f = int(np.bincount(img.face[img.mask]).argmax())
    t = trace(mesh, f, mode=mode, size=(64, 48))
    assert t.attrs == names and t.screen.shape[1] == 4 + len(names)
    x, y = t.xy().T
    assert len(t.pixels) == (img.face == f).sum() > 100 and (img.face[y, x] == f).all()
    assert np.array_equal(t.rgb(), img.color[y, x])  # bit for bit, the texture and the colours included
    assert set(t.as_dict()["scanlines"][0]["a4"]) == set(names)


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_a_clipped_polygon_is_traced_with_its_general_edge_table(mode):
    floor = trimesh.Trimesh([[-4, 0, 4], [4, 0, 4], [4, 0, -4], [-4, 0, -4]], [[0, 1, 2], [0, 2, 3]], process=False)
    camera = shade.Camera(eye=(0.3, 1.0, 3.0), target=(0.0, 0.0, -2.0), near=0.5, far=20.0)
    f = prepare(floor, mode=mode, size=(80, 60), camera=camera)
    assert list(f.setup.status) == [CLIPPED, CLIPPED]  # the floor runs under the camera, through the near plane
    img = shade.render(floor, mode=mode, size=(80, 60), camera=camera)
    for face in (0, 1):
        t = trace(floor, face, mode=mode, size=(80, 60), camera=camera)
        assert len(t.vertex_ids) > 3 and len(t.edges) > 3  # the near plane cut a corner off
        assert f"into a {len(t.vertex_ids)}-gon, whose vertices the clipper numbers from 4 on" in t.title
        assert min(t.vertex_ids) >= 4
        x, y = t.xy().T
        assert (img.face[y, x] == face).all() and len(t.pixels) == (img.face == face).sum() > 1000
        assert np.array_equal(t.rgb(), img.color[y, x])


def test_perspective_trace_shows_what_is_interpolated_and_it_checks_out_by_hand():
    t = trace("sphere:1", 22, mode="gouraud", size=(64, 48))
    d = t.as_dict()
    assert t.interp == "perspective" and len(t.pixels) == 26
    for v in d["vertices"]:  # a/w and q = 1/w at the vertices; a = (a/w) / q
        assert v["a"]["r"] == v["a_w"]["r"] / v["q"] and 0 < v["q"] < 1
    for line in d["scanlines"]:
        x4, x5, q4, q5 = line["x4"], line["x5"], line["q4"], line["q5"]
        assert q5 == pytest.approx(q4 + (x5 - x4) * line["dq_dx"], rel=1e-15)
        for p in line["pixels"]:  # the perspective-correct formula from the span ends alone
            s = (p["xp"] - x4) / (x5 - x4)
            qp = q4 + s * (q5 - q4)
            aw = line["a4_w"]["r"] + s * (line["a5_w"]["r"] - line["a4_w"]["r"])
            assert p["t"] == p["xp"] - x4 and p["q"] == pytest.approx(qp, rel=1e-13)
            assert p["a"]["r"] == pytest.approx(aw / qp, rel=1e-12)
            lecture = line["a4"]["r"] + s * (line["a5"]["r"] - line["a4"]["r"])  # screen-space would differ
            if 0.2 < s < 0.8:
                assert abs(p["a"]["r"] - lecture) > 1e-5
    text = t.table()
    assert "1/wp = 1/w4 + t (1/w5 - 1/w4)/(x5 - x4), Ip/wp likewise, and Ip = (Ip/wp) / (1/wp)" in text
    assert "  y 22 (yc 22.5): edges e4=1 e5=0  x4 36.1417  x5 39.2797  pixels 36..38  1/w4 0.183877  1/w5 0.18092  " \
           "I4/w4 0.0896174  I5/w5 0.0614485  (I4 0.487377  I5 0.339645)" in text
    assert "      x 36 (xp 36.5): t 0.358296  z 0.449252  1/wp 0.183539  Ip 0.470749" in text


def test_a_sliver_between_pixel_centres_shows_its_empty_spans():
    t = trace_triangle(((2.6, 0.2), (2.9, 0.3), (2.7, 5.9)), intensities=(0.1, 0.5, 0.9))
    assert len(t.pixels) == 0 and len(t.spans) == 6  # scan-lines 0..5 crossed, no pixel centre in any span
    assert all(s[3] < s[4] and s[5] >= s[6] for s in t.spans)
    text = t.table()
    assert "  y 0 (yc 0.5): edges e4=0 e5=2  x4 2.60526  x5 2.89286  no pixel centre in [x4, x5)" in text
    assert text.endswith("0 pixels on 0 scan-lines")


def test_json_and_csv_carry_every_bit():
    t = trace_triangle(XY, intensities=I)
    d = json.loads(t.to_json())
    pix = [p for line in d["scanlines"] for p in line["pixels"]]
    assert len(pix) == 16 and [p["a"]["r"] for p in pix] == list(t.pixels[:, 5])
    assert [e["dx_dy"] for e in d["edges"]] == list(t.edges[:, 6])
    rows = t.to_csv().strip().split("\n")
    assert len(rows) == 17 and rows[0].startswith("y,x,xp,x4,x5,t,z,q4,q5,qp,r4_w,g4_w,b4_w,r5_w")
    assert [float(r.split(",")[rows[0].split(",").index("rp")]) for r in rows[1:]] == list(t.pixels[:, 5])


def test_the_picture_shows_each_covered_pixel_in_its_colour():
    t = trace_triangle(XY, intensities=I)
    Z = 20
    pic = t.picture(zoom=Z)
    x0, y0 = 0, 0  # floor(min x) - 1 and floor(min y) - 1, clamped to the image
    assert pic.shape == (Z + (8 - y0) * Z + 1, Z + (9 - x0) * Z + 1, 3)  # a margin of one cell for the numbers
    rgb8 = np.floor(t.rgb().astype(np.float64) * 255 + 0.5).astype(np.uint8)
    for (x, y), c in zip(t.xy(), rgb8):
        assert (pic[Z + (y - y0) * Z + 4, Z + (x - x0) * Z + 15] == c).all()  # in the cell, off the dot and lines
    for sp in t.spans:  # each span's ends marked on its scan-line centre: x4 red, x5 blue
        Y = round(Z + (sp[0] + 0.5) * Z)
        for xe, ink in ((sp[3], (230, 40, 40)), (sp[4], (60, 120, 255))):
            X = Z + xe * Z
            assert any((pic[Y, int(X) + d] == ink).all() for d in (-1, 0, 1)), (sp[0], xe)
    yellow = (pic == (255, 200, 0)).all(axis=-1)  # the edges, drawn through the vertices
    for x, y in XY:
        assert yellow[round(Z + y * Z) - 1:round(Z + y * Z) + 2, round(Z + x * Z) - 1:round(Z + x * Z) + 2].any()
    empty = (0, 7)  # a pixel no span reaches: background, its centre dot grey
    assert (pic[Z + empty[1] * Z + 4, Z + empty[0] * Z + 15] == (40, 40, 46)).all()
    assert (pic[Z + empty[1] * Z + Z // 2, Z + empty[0] * Z + Z // 2] == (150, 150, 160)).all()


def test_face_and_triangle_errors_say_what_to_fix():
    with pytest.raises(shade.ShadeError, match=r"^face must be a face index from 0 to 79 \(sphere-1 has 80 faces\), "
                       r"got 80$"):
        trace("sphere:1", 80, size=(64, 48))
    with pytest.raises(shade.ShadeError, match="^the triangle has zero area on screen; nothing to trace: move its "
                                               "vertices$"):
        trace_triangle(((1, 1), (2, 2), (3, 3)), intensities=I)
    with pytest.raises(shade.ShadeError, match=r"^intensities must lie in \[0, 1\] \(the vertex stage clamps them\), "
                                               r"got 0,2,0$"):
        trace_triangle(XY, intensities=(0, 2, 0))
    with pytest.raises(shade.ShadeError, match="^phong interpolates normals"):
        trace_triangle(XY, intensities=I, mode="phong")


def run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_cli_prints_the_table_and_writes_the_picture(tmp_path):
    r = run("trace", "--xy", "1.2,0.7,7.6,3.1,2.9,6.4", "--I", "0.2,0.9,0.5", "--png", str(tmp_path / "t.png"))
    assert r.exit_code == 0
    assert "y 2 (yc 2.5): edges e4=0 e5=1  x4 1.73684  x5 6  pixels 2..5  I4 0.294737  I5 0.725" in r.stdout
    assert "      x 3 (xp 3.5): t 1.76316  z 0.5  Ip 0.472685" in r.stdout
    assert r.stdout.rstrip().endswith("16 pixels on 5 scan-lines")
    assert (tmp_path / "t.png").stat().st_size > 0
    r = run("trace", "sphere:1", "--face", "22", "--mode", "phong", "--size", "64x48", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["face"] == 22


@pytest.mark.parametrize("args, message", [
    (["trace", "sphere:1"], "Error: which face? add --face N (the index of a face of MESH)"),
    (["trace"], "Error: give MESH --face N, or a screen triangle with --xy x0,y0,x1,y1,x2,y2"),
    (["trace", "--xy", "1,1,5,1,1,5"], "Error: give the vertex intensities (--I I0,I1,I2) or the normals "
                                       "(--N three times)"),
    (["trace", "--xy", "1,1,5,1,1,5", "--N", "0,0,1", "--N", "0,0,1"],
     "Error: Invalid value for '--N': give --N three times, one per vertex (got 2)"),
    (["trace", "--xy", "1,1,5,1,1,5", "--I", "0,1,0", "--eye", "0,0,3"],
     "Error: --eye applies to a face of a MESH, not to an --xy triangle (which has no camera)"),
    (["trace", "--xy", "1,1,5,1,1,5", "--I", "0,1,0", "--ks", "0"],
     "Error: --ks has no effect on given intensities (--I); give normals (--N) to light the triangle"),
    (["trace", "--xy", "1,1,5,1,1,5", "--I", "0,1,0", "--png", "t.jpg"], "Error: Invalid value for '--png': 't.jpg' "
                                                                          "must end in .png"),
    (["trace", "sphere:1", "--face", "3", "--xy", "1,1,5,1,1,5"], "Error: give MESH --face N, or a triangle with "
                                                                    "--xy, not both"),
])
def test_cli_usage_errors(args, message):
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 2
    assert r.stderr.startswith(message)


def test_a_screen_triangle_has_no_camera_for_a_headlight():
    with pytest.raises(shade.ShadeError, match="^a headlight needs a camera to follow"):
        trace_triangle(XY, normals=((0, 0, 1),) * 3, lights=[shade.Headlight()])
