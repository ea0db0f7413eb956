"""The optimised pipeline (parallel setup, binning, triangle fast path, fused clear/resolve)
gives exactly the bytes of the straightforward reference path (shade/kernels/reference.py), but
for Phong's colours, which the renderer lights in float32 vector code after the depth test
(kernels/lighting.py light_row) and the reference path in float64 per fragment: they agree to
PHONG_ATOL (see same_colour). Flat's faces and Gouraud's vertices are lit by the same float32 code
(light_points) for both: against the float64 model (shade_points) they agree to PHONG_ATOL too."""
import dataclasses

import numpy as np
import pytest

import shade
from shade.camera import Camera, resolve
from shade.kernels.raster import NORMAL
from shade.kernels.reference import assemble, reference_draw
from shade.kernels import launch
from shade.kernels.lighting import shade_points
from shade.lighting import Lighting, Lights, Material, attach, default_lights, material_tables, pack_lights
from shade.render import scene_scale
from shade.vertex import MODES, NORMAL_MAP, clip_coordinates, vertex_stage
from conftest import MESHES


def columns(mesh, mode, varying):
    """(kd, uv): the columns of the interpolated kd and uv in the vertex stage's attributes for
    the mode, -1 where there are none (written out here, not taken from the renderer)."""
    textured = mesh.uv is not None
    if mode == "gouraud":
        return -1, 6 if textured else -1  # r g b, specular r g b, u v
    if mode == "phong":  # N, P, kd, u v
        return 6 if varying else -1, (9 if varying else 6) if textured else -1
    return -1, -1


def reference_render(mesh, mode, size, camera, interp="perspective", cull=0, two_sided=False, lights=None,
                     blinn=False, infinite=False, material=Material()):
    W, H = size
    view = resolve(camera, mesh.bounds, W, H)
    materials = material_tables(mesh, material)
    table = pack_lights(default_lights(view) if lights is None else attach(lights, view))
    lighting = Lighting(materials, Lights(table, Ia=np.full(3, 0.2), eye=view.eye, Vd=-view.forward, blinn=blinn,
                                          infinite=infinite, two_sided=two_sided, scale=scene_scale(mesh, view)))
    C = clip_coordinates(mesh.vertices, view.clip_from_world)
    attr, face_rgb, layout = vertex_stage(mesh, mode, lighting)
    assert (layout.kd, layout.uv) == columns(mesh, mode, materials.varying)
    sx, sy, sz, sq, sa, off, idx, pface, r0, r1, _ = assemble(C, mesh.faces, attr, interp == "perspective",
                                                              cull, W, H)
    color = np.zeros((H, W, 3), np.float32)
    depth = np.full((H, W), np.inf)
    face = np.full((H, W), -1, np.int32)
    frags = np.zeros((H, W), np.int32)
    reference_draw(MODES.index(mode), layout)(
        off, idx, pface, r0, r1, sx, sy, sz, sq, sa, face_rgb, *lighting, color, depth, face, frags)
    normal = None
    if mode != "flat":  # the normal map: Nv interpolated and renormalised (render(aux=("normals",)))
        sx, sy, sz, sq, sa, off, idx, pface, r0, r1, _ = assemble(
            C, mesh.faces, np.ascontiguousarray(mesh.vertex_normals), interp == "perspective", cull, W, H)
        normal = np.zeros((H, W, 3), np.float32)
        reference_draw(NORMAL, NORMAL_MAP)(off, idx, pface, r0, r1, sx, sy, sz, sq, sa, face_rgb, *lighting, normal,
                               np.full((H, W), np.inf), np.full((H, W), -1, np.int32), np.zeros((H, W), np.int32))
    return color, depth.astype(np.float32), face, frags, normal


SCENES = {
    "knot": ("knot.obj", Camera(), "perspective", 0, False),
    "torus screen": ("torus.obj", Camera(azimuth=10, elevation=60), "screen", 0, False),
    "inside the sphere": ("sphere_fine.obj", Camera(eye=(0.1, 0.2, 0.3), target=(0, 0, -1), near=0.05), "perspective", 0, True),
    "near plane through the knot": ("knot.obj", Camera(eye=(3, 0, 0.45), target=(0, 0, 0), near=0.3, fov=90), "perspective", 0, False),
    "cull back": ("torus.obj", Camera(eye=(0, 0, 3)), "perspective", 1, False),
}


PHONG_ATOL = 2.0 ** -16
"""How far Phong's deferred float32 colour may lie from the reference path's float64 one. float32
carries 24 bits; the model's worst amplifier is the specular power, whose relative error is ns times
that of V.R (ns = 32 here: 5 bits), and the pass rounds a few dozen times: about 2^-17 at worst
(measured: 5.8e-6). 2^-16 is 1/256 of an 8-bit step, so at most the rare value within 2^-16 of a
rounding boundary moves by one level in an 8-bit image."""


def same_colour(mode, color, reference):
    """The renderer's colour is the reference path's: byte for byte, Phong within PHONG_ATOL, and
    Phong's 8-bit image the reference's but for at most 1 pixel in 1000, by one level."""
    if mode != "phong":
        assert color.tobytes() == reference.tobytes()
        return
    assert np.abs(color.astype(np.float64) - reference).max() <= PHONG_ATOL
    q = np.floor(255 * color.astype(np.float64) + 0.5) - np.floor(255 * reference.astype(np.float64) + 0.5)
    assert np.abs(q).max() <= 1 and np.count_nonzero(q) <= color.size // 1000


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("scene", SCENES)
def test_optimised_output_equals_the_reference_path(scene, mode):
    name, camera, interp, cull, two_sided = SCENES[scene]
    mesh = shade.load_mesh(MESHES / name)
    size = (173, 131)  # not a multiple of the band height
    img = shade.render(mesh, mode=mode, size=size, camera=camera, interp=interp,
                       cull=("none", "back", "front")[cull], two_sided=two_sided)
    color, depth, face, frags, _ = reference_render(mesh, mode, size, camera, interp, cull, two_sided)
    assert img.mask.sum() > 1000
    same_colour(mode, img.color, color)
    assert img.depth.tobytes() == depth.tobytes()
    assert img.face.tobytes() == face.tobytes()
    assert img.fragments.tobytes() == frags.tobytes()
    if scene.startswith("near plane"):
        assert img.stats["clipped"] > 0


def coloured(mesh):
    """The mesh with vertex colours (kd varying over every face), made from the positions."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    return dataclasses.replace(mesh, vertex_kd=np.ascontiguousarray(0.2 + 0.7 * (mesh.vertices - lo) / (hi - lo)))


LAYOUTS = {  # every attribute layout: untextured, textured, varying kd, both; with and without clipping
    "plain": (lambda: shade.load_mesh(MESHES / "torus.obj"), Camera(azimuth=50, elevation=40)),
    "textured": (lambda: shade.load_mesh(MESHES / "checker_cube.obj"), Camera()),
    "textured, near plane through it": (lambda: shade.load_mesh(MESHES / "checker_cube.obj"),
                                        Camera(eye=(1.5, 0.6, 0.8), target=(0, 0, 0), near=1.2, fov=90)),
    "vertex colours": (lambda: coloured(shade.load_mesh(MESHES / "knot.obj")), Camera(azimuth=-20)),
    "textured, vertex colours": (lambda: coloured(shade.load_mesh(MESHES / "checker_cube.obj")),
                                 Camera(azimuth=120, elevation=-30)),
}


@pytest.mark.parametrize("interp", ["perspective", "screen"])
@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_attribute_layout_equals_the_reference_path(layout, mode, interp):
    make, camera = LAYOUTS[layout]
    mesh = make()
    assert (mesh.uv is not None) == ("textured" in layout)
    assert (mesh.vertex_kd is not None) == ("colours" in layout)
    size = (97, 75)
    img = shade.render(mesh, mode=mode, size=size, camera=camera, interp=interp, aux=("normals",), threads=2)
    color, depth, face, frags, normal = reference_render(mesh, mode, size, camera, interp)
    assert img.mask.sum() > 500
    same_colour(mode, img.color, color)
    assert img.depth.tobytes() == depth.tobytes()
    assert img.face.tobytes() == face.tobytes()
    assert img.fragments.tobytes() == frags.tobytes()
    if normal is not None:
        assert img.normal.tobytes() == normal.tobytes()
    if "near plane" in layout:
        assert img.stats["clipped"] > 0
    if mode != "flat" and ("textured" in layout or "colours" in layout):
        assert len(np.unique(img.color[img.mask], axis=0)) > 100  # the texture or the colours show


LIGHTS = [shade.PointLight(position=(2, 2, 3), Il=(1, 0.8, 0.6), atten=(1, 0.1, 0.01)),
          shade.SpotLight(position=(0, 3, 2), direction=(0, -1, -0.5), cutoff=40, exponent=4),
          shade.SpotLight(position=(2, 0, 3), direction=(-0.5, 0, -1), cutoff=25, exponent=2.5),
          shade.DirectionalLight(direction=(1, -1, -1), Il=(0.3, 0.3, 0.5)), shade.Headlight(Il=(0.2, 0.2, 0.2))]
VARIANTS = {  # what Phong's deferred pass branches on: light kinds, exponents, viewer, specular, sides
    "every light kind": dict(lights=LIGHTS),
    "blinn, two-sided": dict(lights=LIGHTS, blinn=True, two_sided=True),
    "distant viewer, ns 7.5": dict(infinite=True, material=Material(ns=7.5)),
    "ns 0, no specular": dict(material=Material(ns=0, ks=(0, 0, 0))),
    "ns 1024": dict(material=Material(ns=1024)),
}


@pytest.mark.parametrize("variant", VARIANTS)
def test_deferred_phong_equals_the_reference_path_for_every_light_and_option(variant):
    kw = VARIANTS[variant]
    mesh = shade.load_mesh(MESHES / "room.obj")  # several materials, so the pass gathers them per pixel
    camera = Camera(azimuth=40, elevation=30)
    size = (120, 90)
    opts = dict(lights=kw.get("lights"), specular="blinn" if kw.get("blinn") else "phong",
                viewer="infinite" if kw.get("infinite") else "local", two_sided=kw.get("two_sided", False),
                material=kw.get("material"))
    img = shade.render(mesh, mode="phong", size=size, camera=camera, **opts)
    color, depth, face, frags, _ = reference_render(mesh, "phong", size, camera, **kw)
    assert img.mask.sum() > 2000 and len(np.unique(img.color[img.mask], axis=0)) > 500
    same_colour("phong", img.color, color)
    assert img.face.tobytes() == face.tobytes()  # the same surviving fragment at every pixel


def test_deferred_phong_holds_a_scene_of_any_scale():
    """Phong's float32 pass keeps positions as (P - eye) / the scene's size, so a scene 1e30 or
    1e-30 across (whose squared distances overflow or underflow float32) is lit as at size 1, a
    point light's attenuation included."""
    base = shade.load_mesh(MESHES / "room.obj")
    images = []
    for scale in (1.0, 1e-30, 1e30):
        mesh = dataclasses.replace(base, vertices=base.vertices * scale)
        light = shade.PointLight(position=(2 * scale, 2 * scale, 3 * scale), atten=(1, 0.1 / scale, 0.02 / scale ** 2))
        images.append(shade.render(mesh, mode="phong", size=(96, 72), lights=[light], camera=Camera(azimuth=40)))
    assert images[0].mask.sum() > 2000 and images[0].color.max() > 0.3  # lit, attenuated
    for image in images[1:]:
        assert image.face.tobytes() == images[0].face.tobytes()
        assert np.abs(image.color.astype(np.float64) - images[0].color).max() <= PHONG_ATOL


@pytest.mark.parametrize("mode", ["flat", "gouraud"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_flat_and_gouraud_intensities_are_the_float64_models_for_every_light_and_option(variant, mode):
    """The vertex stage lights flat's faces (at their centroids, with Nf) and Gouraud's vertices in
    float32 vector code (kernels/lighting.light_points, Phong's deferred pass): within PHONG_ATOL of
    the float64 model (shade_points: illuminate) at every face and vertex, for every light kind and
    option, several materials and vertex colours."""
    kw = VARIANTS[variant]
    mesh = coloured(shade.load_mesh(MESHES / "room.obj"))  # several materials, kd varying per vertex
    size = (120, 90)
    view = resolve(Camera(azimuth=40, elevation=30), mesh.bounds, *size)
    materials = material_tables(mesh, kw.get("material", Material()))
    table = pack_lights(default_lights(view) if kw.get("lights") is None else attach(kw["lights"], view))
    lighting = Lighting(materials, Lights(table, Ia=np.full(3, 0.2), eye=view.eye, Vd=-view.forward,
                                          blinn=kw.get("blinn", False), infinite=kw.get("infinite", False),
                                          two_sided=kw.get("two_sided", False), scale=scene_scale(mesh, view)))
    attr, face_rgb, _ = vertex_stage(mesh, mode, lighting, workers=2)
    if mode == "flat":
        P, N, kd, m, got = mesh.vertices[mesh.faces].mean(axis=1), mesh.face_normals, materials.fkd, materials.fmat, face_rgb
    else:
        P, N, kd, m, got = mesh.vertices, mesh.vertex_normals, materials.vkd, materials.vmat, attr
    want = np.empty((len(P), 3))
    launch(shade_points, 1, np.ascontiguousarray(P), np.ascontiguousarray(N), np.ascontiguousarray(kd), m, *lighting,
           want)
    assert len(np.unique(np.round(want, 3), axis=0)) > 10 and want.max() > 0.3  # lit, varied
    assert np.abs(got - want).max() <= PHONG_ATOL
