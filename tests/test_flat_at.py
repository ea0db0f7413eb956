"""Where flat shading lights a triangle (Options.flat_at, --flat-at): at its centroid with Nf (the
default, the lecture's) or, as OpenGL's GL_FLAT, at its provoking vertex -- the last, v2 -- with
that vertex's own Nv and kd. Every expected value below is the DESIGN formula worked in numpy."""
import json

import numpy as np
import pytest

import shade
from shade.kernels import launch
from shade.kernels.lighting import shade_points
from shade.metadata import read
from shade.render import prepare
from shade.scene import load_scene
from shade.views.compare import compare
from shade.views.trace import trace, trace_triangle
from conftest import run, write_obj

V = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])  # CCW seen from +z: Nf = +z
NV = np.array([[0.0, -0.6, 0.8], [0.48, 0.6, 0.64], [0.0, 0.6, 0.8]])  # unit; N.L differ (and from Nf)
EYE = np.array([0.0, 0.0, 5.0])
CAM = shade.Camera(eye=tuple(EYE), target=(0.0, 0.0, 0.0), fov=35.0, near=1.0, far=10.0)
LIGHT = shade.DirectionalLight(direction=(-1.0, 1.0, -2.0), Il=(1.0, 0.9, 0.8))
MAT = shade.Material(ka=(0.3, 0.3, 0.3), kd=(0.6, 0.5, 0.4), ks=(0.4, 0.4, 0.4), ns=8.0)
Ia = 0.2
SIZE = (48, 48)


def lit(P, N, kd, split=False):
    """I = ka Ia + Il (kd max(N.L, 0) + ks max(V.R, 0)^ns), specular only where N.L > 0, R = 2 (N.L) N - L,
    V = normalize(eye - P), L = normalize(-direction); clamped (each part apart when split)."""
    N = np.asarray(N) / np.linalg.norm(N)
    L = -np.array(LIGHT.direction) / np.linalg.norm(LIGHT.direction)
    Vv = (EYE - P) / np.linalg.norm(EYE - P)
    NL = N @ L
    R = 2 * NL * N - L
    spec = np.array(MAT.ks) * max(Vv @ R, 0.0) ** MAT.ns if NL > 0 else np.zeros(3)
    Il = np.array(LIGHT.Il)
    first = np.array(MAT.ka) * Ia + Il * np.asarray(kd) * max(NL, 0.0)
    if split:
        return np.clip(first, 0, 1), np.clip(Il * spec, 0, 1)
    return np.clip(first + Il * spec, 0, 1)


def triangle(faces=((0, 1, 2),), vertex_kd=None, uv=None):
    F = np.array(faces, np.int64)
    return shade.Mesh(vertices=V.copy(), faces=F, face_normals=np.tile([0.0, 0.0, 1.0], (len(F), 1)),
                      vertex_normals=NV.copy(), vertex_kd=vertex_kd, uv=uv)


def draw(mesh, **kw):
    kw = dict(dict(mode="flat", size=SIZE, camera=CAM, lights=[LIGHT], material=MAT, ambient=Ia), **kw)
    return shade.render(mesh, **kw)


def only_colour(img):
    """The one colour of every covered pixel (flat: the face's)."""
    px = img.color[img.mask]
    assert len(px) > 200 and (px == px[0]).all()
    return px[0].astype(np.float64)


def test_vertex_is_the_last_vertex_lit_with_its_own_normal_and_centroid_the_face_normal():
    at_vertex = only_colour(draw(triangle(), flat_at="vertex"))
    at_centroid = only_colour(draw(triangle(), flat_at="centroid"))
    assert np.allclose(at_vertex, lit(V[2], NV[2], MAT.kd), atol=1e-6, rtol=0)
    assert np.allclose(at_centroid, lit(V.mean(axis=0), (0, 0, 1), MAT.kd), atol=1e-6, rtol=0)
    assert np.abs(at_vertex - at_centroid).min() > 0.05  # the two really differ here
    # the provoking vertex is the face's third index, whichever vertex that is
    for faces, v in (((1, 2, 0),), 0), (((2, 0, 1),), 1):
        assert np.allclose(only_colour(draw(triangle(faces), flat_at="vertex")), lit(V[v], NV[v], MAT.kd),
                           atol=1e-6, rtol=0)


def test_the_default_is_the_centroid_and_unchanged():
    mesh = shade.load_mesh("sphere:1")
    a = shade.render(mesh, mode="flat", size=(40, 30))
    b = shade.render(mesh, mode="flat", size=(40, 30), flat_at="centroid")
    assert shade.Options().flat_at == "centroid" and a.color.tobytes() == b.color.tobytes()
    # the centroid's colours are the model at the centroid with Nf (float64, shade_points), to the float32
    # lighting's tolerance (test_reference.PHONG_ATOL)
    f = prepare(mesh, shade.Options(mode="flat", size=(40, 30)))
    mat = f.lighting.materials
    want = np.empty((len(mesh.faces), 3))
    launch(shade_points, 1, np.ascontiguousarray(mesh.vertices[mesh.faces].mean(axis=1)), mesh.face_normals, mat.fkd,
           mat.fmat, *f.lighting, want)
    assert np.abs(want - f.face_rgb).max() <= 2.0 ** -16
    v = prepare(mesh, shade.Options(mode="flat", size=(40, 30), flat_at="vertex"))
    assert not np.array_equal(v.face_rgb, f.face_rgb)
    # other modes do not look at it
    for mode in ("gouraud", "phong"):
        assert np.array_equal(shade.render(mesh, mode=mode, size=(40, 30), flat_at="vertex").color,
                              shade.render(mesh, mode=mode, size=(40, 30)).color)


def test_vertex_colours_the_provoking_vertex_colour_is_used():
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.4, 1.0]])
    mesh = triangle(vertex_kd=C)
    assert np.allclose(only_colour(draw(mesh, flat_at="vertex", material=shade.Material(ka=MAT.ka, ks=MAT.ks,
                                                                                         ns=MAT.ns))),
                       lit(V[2], NV[2], C[2]), atol=1e-6, rtol=0)
    assert np.allclose(only_colour(draw(mesh, flat_at="centroid", material=shade.Material(ka=MAT.ka, ks=MAT.ks,
                                                                                           ns=MAT.ns))),
                       lit(V.mean(axis=0), (0, 0, 1), C.mean(axis=0)), atol=1e-6, rtol=0)
    # --kd replaces the file's colours: the face's material kd, at the vertex all the same
    assert np.allclose(only_colour(draw(mesh, flat_at="vertex")), lit(V[2], NV[2], MAT.kd), atol=1e-6, rtol=0)


def test_textured_the_texture_at_the_provoking_vertex_uv():
    T = np.zeros((2, 2, 3))
    T[0, 0], T[0, 1], T[1, 0], T[1, 1] = (0.9, 0.5, 0.3), (0.2, 0.2, 0.2), (0.4, 0.4, 0.4), (0.6, 0.7, 0.8)
    uv = np.array([[0.75, 0.25], [0.25, 0.25], [0.25, 0.75]])  # texel centres: v2 at the top-left texel T[0, 0]
    mat = shade.Material(ka=MAT.ka, kd=MAT.kd, ks=MAT.ks, ns=MAT.ns, texture=T)
    first, spec = lit(V[2], NV[2], MAT.kd, split=True)
    got = only_colour(draw(triangle(uv=uv), flat_at="vertex", material=mat))
    assert np.allclose(got, np.minimum(1, T[0, 0] * first + spec), atol=1e-6, rtol=0)
    first, spec = lit(V.mean(axis=0), (0, 0, 1), MAT.kd, split=True)  # the centroid's uv: (5/12, 5/12)
    x, y = 5 / 12 * 2 - 0.5, (1 - 5 / 12) * 2 - 0.5  # bilinear between the texel centres
    Tc = (1 - x) * (1 - y) * T[0, 0] + x * (1 - y) * T[0, 1] + (1 - x) * y * T[1, 0] + x * y * T[1, 1]
    got = only_colour(draw(triangle(uv=uv), flat_at="centroid", material=mat))
    assert np.allclose(got, np.minimum(1, Tc * first + spec), atol=1e-6, rtol=0)


def test_a_bad_choice_is_one_line():
    message = "unknown flat lighting point 'corner'; choose one of centroid, vertex"
    for make in (lambda: shade.Options(flat_at="corner"), lambda: shade.render("cube", flat_at="corner"),
                 lambda: shade.Renderer((8, 8)).render("cube", flat_at="corner"),
                 lambda: trace_triangle(((0, 0), (4, 0), (0, 4)), intensities=(0, 0, 0), mode="flat",
                                        flat_at="corner")):
        with pytest.raises(shade.ShadeError) as e:
            make()
        assert str(e.value) == message
    r = run("render", "cube", "--mode", "flat", "--flat-at", "corner")
    assert (r.exit_code, r.stdout) == (2, "")
    assert r.stderr == ("Error: Invalid value for '--flat-at': 'corner' is not one of 'centroid', 'vertex'. "
                        "(see 'cli render --help')\n")


def test_the_flag_renders_and_is_recorded_and_read_back(tmp_path):
    obj = write_obj(tmp_path / "t.obj", V, [[0, 1, 2]])
    out = tmp_path / "a.png"
    r = run("render", obj, "--mode", "flat", "--flat-at", "vertex", "--size", "48x48", "--eye", "0,0,5",
            "--target", "0,0,0", "--light", "dir:-1,1,-2:1,0.9,0.8", "--ka", "0.3", "--kd", "0.6,0.5,0.4",
            "--ks", "0.4", "--ns", "8", "-o", out)
    assert r.exit_code == 0, r.output
    meta = read(out)["options"]
    assert meta["flat_at"] == "vertex"
    want = shade.render(str(obj), mode="flat", flat_at="vertex", size=SIZE, camera=shade.Camera(
        eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0)), lights=[LIGHT], material=MAT, ambient=Ia)
    import imageio.v3 as iio

    assert np.array_equal(iio.imread(out), want.to_uint8())
    assert shade.Options.from_record(meta).flat_at == "vertex"
    # --from keeps it; shade info names it; a record without it (older shade) is the centroid
    r = run("render", "--from", out, "-o", tmp_path / "b.png")
    assert r.exit_code == 0, r.output
    assert np.array_equal(iio.imread(tmp_path / "b.png"), iio.imread(out))
    info = run("info", out)
    assert info.exit_code == 0 and "--flat-at vertex" in info.stdout
    assert shade.Options.from_record({k: v for k, v in meta.items() if k != "flat_at"}).flat_at == "centroid"
    # the key of batch's resume tells the two apart
    assert shade.Options(flat_at="vertex").key(["flat"]) != shade.Options().key(["flat"])


def test_a_scene_file_sets_it(tmp_path):
    (tmp_path / "s.toml").write_text('mode = "flat"\nflat_at = "vertex"\nsize = [24, 18]\n'
                                     '[[meshes]]\nshape = "sphere:1"\n')
    s = load_scene(tmp_path / "s.toml")
    assert s.render_options().flat_at == "vertex"
    r = run("render", "--scene", tmp_path / "s.toml", "-o", tmp_path / "a.png")
    assert r.exit_code == 0, r.output
    assert read(tmp_path / "a.png")["options"]["flat_at"] == "vertex"
    (tmp_path / "bad.toml").write_text('flat_at = "corner"\n[[meshes]]\nshape = "sphere:1"\n')
    r = run("render", "--scene", tmp_path / "bad.toml", "-o", tmp_path / "b.png")
    assert (r.exit_code, r.stderr) == (1, f"Error: scene {tmp_path / 'bad.toml'}: flat_at (--flat-at): 'corner' is "
                                          "not one of 'centroid', 'vertex'.\n")


def test_compare_shows_flat_at_the_vertex_beside_flat_at_the_centroid():
    g = compare("sphere:1", modes=("flat", "phong"), levels=(1,), size=(48, 36))
    assert [c.label for c in g.cells] == ["flat · 80 tris", "flat (vertex) · 80 tris", "phong · 80 tris"]
    assert [(c.mode, c.flat_at) for c in g.cells] == [("flat", "centroid"), ("flat", "vertex"), ("phong", "centroid")]
    assert [c.rect[0] for c in g.cells] == [4, 56, 108]  # side by side, in that order
    cam = g.view.camera()
    for c in g.cells:
        want = shade.render(g.meshes[0], mode=c.mode, flat_at=c.flat_at, size=(48, 36), camera=cam).to_uint8()
        x, y, w, h = c.rect
        assert np.array_equal(c.image, want) and np.array_equal(g.picture[y:y + h, x:x + w], want)
    assert not np.array_equal(g.cells[0].image, g.cells[1].image)
    assert [c.label for c in compare("sphere:1", modes=("gouraud",), levels=(1,), size=(48, 36)).cells] == \
        ["gouraud · 80 tris"]  # no flat, no extra column
    r = run("compare", "sphere:1", "--flat-at", "vertex")  # it draws both: no such option there
    assert r.exit_code == 2 and "No such option '--flat-at'" in r.stderr


def test_trace_agrees_with_the_option():
    # a --xy triangle: flat's intensity is I2 at the vertex, the mean at the centroid
    xy = ((1.2, 0.7), (7.6, 3.1), (2.9, 6.4))
    t = trace_triangle(xy, intensities=(0.2, 0.9, 0.5), mode="flat", flat_at="vertex")
    assert np.array_equal(t.face_rgb, [0.5] * 3) and np.array_equal(t.rgb(), np.full((len(t.pixels), 3), 0.5,
                                                                                       np.float32))
    assert np.allclose(trace_triangle(xy, intensities=(0.2, 0.9, 0.5), mode="flat").face_rgb, 0.5 + 0.1 / 3,
                       atol=1e-15)
    r = run("trace", "--xy", "1.2,0.7,7.6,3.1,2.9,6.4", "--I", "0.2,0.9,0.5", "--mode", "flat", "--flat-at",
            "vertex", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["face_rgb"] == [0.5] * 3
    # with normals: N2 lit alone equals a Gouraud trace's intensity at vertex 2 (the same lighting)
    N = ((0, 0, 1), (0.6, 0, 0.8), (0, 0.6, 0.8))
    flat = trace_triangle(xy, normals=N, mode="flat", flat_at="vertex")
    gouraud = trace_triangle(xy, normals=N, mode="gouraud")
    assert np.array_equal(flat.face_rgb, gouraud.screen[2, 4:7])
    # a face of a mesh: the renderer's own colour for it
    f = prepare("sphere:1", shade.Options(mode="flat", size=(64, 48), flat_at="vertex"))
    t = trace("sphere:1", 7, mode="flat", size=(64, 48), flat_at="vertex")
    assert np.array_equal(t.face_rgb, f.face_rgb[7])


GL_FLAT = r"""
import json, os, sys, ctypes
os.environ["PYOPENGL_PLATFORM"], os.environ["EGL_PLATFORM"] = "egl", "surfaceless"
try:
    from OpenGL import EGL, GL, GLU
except Exception as exc:
    print(json.dumps({"skip": f"PyOpenGL with EGL: {exc}"})); sys.exit()
import numpy as np
a = json.loads(sys.argv[1])
W, H = a["size"]
d = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
if not d or not EGL.eglInitialize(d, None, None):
    print(json.dumps({"skip": "no EGL display"})); sys.exit()
cfg, n = EGL.EGLConfig(), EGL.EGLint()
want = (EGL.EGLint * 13)(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT, EGL.EGL_RED_SIZE, 8, EGL.EGL_GREEN_SIZE, 8,
                         EGL.EGL_BLUE_SIZE, 8, EGL.EGL_DEPTH_SIZE, 24, EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT,
                         EGL.EGL_NONE)
if not EGL.eglChooseConfig(d, want, ctypes.pointer(cfg), 1, ctypes.pointer(n)) or n.value < 1:
    print(json.dumps({"skip": "no EGL pbuffer config with OpenGL"})); sys.exit()
surf = EGL.eglCreatePbufferSurface(d, cfg, (EGL.EGLint * 5)(EGL.EGL_WIDTH, W, EGL.EGL_HEIGHT, H, EGL.EGL_NONE))
EGL.eglBindAPI(EGL.EGL_OPENGL_API)
ctx = EGL.eglCreateContext(d, cfg, EGL.EGL_NO_CONTEXT, None)
if not ctx or not EGL.eglMakeCurrent(d, surf, surf, ctx):
    print(json.dumps({"skip": "no OpenGL context"})); sys.exit()
GL.glViewport(0, 0, W, H)
GL.glClearColor(0, 0, 0, 1)
GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
GL.glMatrixMode(GL.GL_PROJECTION)
GLU.gluPerspective(a["fov"], W / H, a["near"], a["far"])
GL.glMatrixMode(GL.GL_MODELVIEW)
GLU.gluLookAt(*a["eye"], *a["target"], 0, 1, 0)
GL.glEnable(GL.GL_LIGHTING); GL.glEnable(GL.GL_LIGHT0); GL.glEnable(GL.GL_NORMALIZE)
GL.glShadeModel(GL.GL_FLAT)
GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, [*a["Ia"], 1.0])
GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, GL.GL_TRUE)
GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION, [*a["L"], 0.0])  # toward the light, world space (after gluLookAt)
GL.glLightfv(GL.GL_LIGHT0, GL.GL_AMBIENT, [0, 0, 0, 1])
GL.glLightfv(GL.GL_LIGHT0, GL.GL_DIFFUSE, [*a["Il"], 1.0])
GL.glLightfv(GL.GL_LIGHT0, GL.GL_SPECULAR, [*a["Il"], 1.0])
GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_AMBIENT, [*a["ka"], 1.0])
GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_DIFFUSE, [*a["kd"], 1.0])
GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_SPECULAR, [*a["ks"], 1.0])
GL.glMaterialf(GL.GL_FRONT_AND_BACK, GL.GL_SHININESS, a["ns"])
GL.glBegin(GL.GL_TRIANGLES)
for i in a["face"]:
    GL.glNormal3dv(a["N"][i]); GL.glVertex3dv(a["V"][i])
GL.glEnd()
GL.glFinish()
px = np.frombuffer(GL.glReadPixels(0, 0, W, H, GL.GL_RGB, GL.GL_UNSIGNED_BYTE), np.uint8).reshape(H, W, 3)[::-1]
print(json.dumps({"rgb": px.tolist(), "renderer": GL.glGetString(GL.GL_RENDERER).decode()}))
"""


@pytest.mark.parametrize("face", [(0, 1, 2), (1, 2, 0), (2, 0, 1)])
def test_vertex_is_what_opengl_gl_flat_draws(face):
    """Mesa's fixed-function GL_FLAT (glShadeModel, GL_TRIANGLES: the last vertex provokes) draws the
    triangle in shade's colour at the vertex, within one 8-bit level (GL lights in float32 in eye
    space); skipped without PyOpenGL, EGL or an OpenGL context."""
    import subprocess
    import sys

    pytest.importorskip("OpenGL")
    args = dict(size=SIZE, fov=CAM.fov, near=CAM.near, far=CAM.far, eye=CAM.eye, target=CAM.target,
                Ia=[Ia] * 3, L=list(-np.array(LIGHT.direction)), Il=LIGHT.Il, ka=MAT.ka, kd=MAT.kd, ks=MAT.ks,
                ns=MAT.ns, V=V.tolist(), N=NV.tolist(), face=face)
    out = subprocess.run([sys.executable, "-c", GL_FLAT, json.dumps(args)], capture_output=True, text=True,
                         timeout=120)
    if out.returncode != 0 or not out.stdout.strip():
        pytest.skip(f"the OpenGL reference did not run: {out.stderr.strip().splitlines()[-1:]}")
    got = json.loads(out.stdout)
    if "skip" in got:
        pytest.skip(got["skip"])
    gl = np.array(got["rgb"], np.int64)
    img = draw(triangle((face,)), flat_at="vertex", specular="blinn")  # fixed function's specular: N.H
    both = img.mask & (gl.sum(axis=-1) > 0)
    assert both.sum() > 0.95 * img.mask.sum()
    ours = img.to_uint8().astype(np.int64)
    assert np.abs(gl[both] - ours[both]).max() <= 1, got["renderer"]
    centroid = draw(triangle((face,)), flat_at="centroid", specular="blinn").to_uint8().astype(np.int64)
    assert np.abs(gl[both] - centroid[both]).max() > 8  # what GL_FLAT draws is not the centroid's colour
