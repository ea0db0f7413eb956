"""Overlays (shade/views/overlay.py): the edges overlay paints exactly the pixels edge_pixels
marks, the normals overlay paints along the projected normals, neither touches the buffers."""
import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

import shade
from shade.views.overlay import (EDGE_RGB, FACE_NORMAL_RGB, VERTEX_NORMAL_RGB, _draw_segments, edge_pixels,
                                 normal_segments, overlay)
from shade_cli.main import cli
from conftest import MESHES

TORUS = str(MESHES / "torus.obj")


@pytest.fixture(scope="module")
def sphere():
    mesh = shade.load_mesh("sphere:1")
    return mesh, shade.render(mesh, mode="gouraud", size=(96, 72), camera=shade.Camera(elevation=40))


def _buffers(image):
    return [b.copy() for b in (image.color, image.depth, image.mask, image.face, image.fragments)]


def test_edges_change_exactly_the_marked_pixels(sphere):
    mesh, image = sphere
    before = _buffers(image)
    out = overlay(image, mesh, "edges")
    marked = edge_pixels(image.face)
    assert 0 < marked.sum() < image.mask.sum()
    assert (out.color[marked] == np.float32(EDGE_RGB)).all()
    assert np.array_equal(out.color[~marked].view(np.uint32), image.color[~marked].view(np.uint32))
    for a, b in zip(before, _buffers(image)):  # the input image is left alone
        assert np.array_equal(a, b)
    for a, b in zip(before[1:], _buffers(out)[1:]):  # depth, mask, face, fragments unchanged
        assert np.array_equal(a, b)


def test_edge_pixels_by_hand():
    # two triangles (0 and 1) and background (-1) on a 6 x 5 grid
    face = np.array([[-1, 0, 0, 0, 0, -1],
                     [-1, 0, 0, 0, 1, -1],
                     [-1, 0, 0, 1, 1, -1],
                     [-1, 0, 1, 1, 1, -1],
                     [-1, -1, -1, -1, -1, -1]], np.int32)
    # covered pixels whose id differs from the left or upper one, or whose right or lower one is
    # empty; the image border is no edge (row 0)
    want = np.array([[0, 1, 0, 0, 1, 0],
                     [0, 1, 0, 0, 1, 0],
                     [0, 1, 0, 1, 1, 0],
                     [0, 1, 1, 1, 1, 0],
                     [0, 0, 0, 0, 0, 0]], bool)
    assert np.array_equal(edge_pixels(face), want)
    assert not edge_pixels(np.full((4, 5), -1, np.int32)).any()
    assert not edge_pixels(np.full((4, 5), 7, np.int32)).any()


def test_edges_of_a_square_seen_head_on():
    quad = trimesh.Trimesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [[0, 1, 2], [0, 2, 3]], process=False)
    mesh = shade.load_mesh(quad)
    image = shade.render(mesh, mode="flat", size=(40, 30), camera=shade.Camera(eye=(0, 0, 5), target=(0, 0, 0)))
    S, face = image.mask, image.face
    rows, cols = np.flatnonzero(S.any(axis=1)), np.flatnonzero(S.any(axis=0))
    assert S[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1].all() and S.sum() == len(rows) * len(cols)
    assert 0 < rows[0] and rows[-1] < 29 and 0 < cols[0] and cols[-1] < 39  # clear of the image border
    outline = S.copy()
    outline[rows[1]:rows[-1], cols[1]:cols[-1]] = False
    # the diagonal from screen bottom-left to top-right: face 1 (upper left) meets face 0 (lower right);
    # it is marked once, on face 0's side: face-0 pixels whose left or upper neighbour is face 1
    one = face == 1
    diagonal = np.zeros_like(S)
    diagonal[:, 1:] |= (face[:, 1:] == 0) & one[:, :-1]
    diagonal[1:, :] |= (face[1:, :] == 0) & one[:-1, :]
    assert diagonal.sum() >= len(rows) - 2
    assert np.array_equal(edge_pixels(face), outline | diagonal)
    # every diagonal pixel centre lies within a pixel of the projected diagonal
    y, x = np.nonzero(diagonal & ~outline)
    (x0, y0), (x1, y1) = _screen(image.view, [[-1, -1, 0], [1, 1, 0]])
    dist = np.abs((x1 - x0) * (y + 0.5 - y0) - (y1 - y0) * (x + 0.5 - x0)) / np.hypot(x1 - x0, y1 - y0)
    assert dist.max() <= 1.0


def _screen(view, P):
    c = np.c_[np.asarray(P, float), np.ones(len(P))] @ view.clip_from_world.T
    return np.c_[(c[:, 0] / c[:, 3] + 1) * 0.5 * view.width, (1 - c[:, 1] / c[:, 3]) * 0.5 * view.height]


def _distance(points, seg):
    """Distance of each point (k, 2) to the nearest of the segments (n, 2, 2)."""
    A, B = seg[None, :, 0], seg[None, :, 1]
    D = B - A
    t = np.clip(np.einsum("knj,knj->kn", points[:, None] - A, np.broadcast_to(D, (len(points),) + D.shape[1:]))
                / np.maximum((D * D).sum(-1), 1e-30), 0, 1)
    return np.linalg.norm(points[:, None] - (A + t[..., None] * D), axis=-1).min(axis=1)


def test_normals_follow_the_segments(sphere):
    mesh, image = sphere
    before = _buffers(image)
    out = overlay(image, mesh, ["normals"])
    vertex, facen = normal_segments(mesh, image.face, image.view)
    assert len(vertex) > 0 and len(facen) > 0
    changed = (out.color != image.color).any(axis=2)
    is_v = (out.color == np.float32(VERTEX_NORMAL_RGB)).all(axis=2) & changed
    is_f = (out.color == np.float32(FACE_NORMAL_RGB)).all(axis=2) & changed
    assert (is_v | is_f)[changed].all()
    for kind, seg in ((is_v, vertex), (is_f, facen)):
        y, x = np.nonzero(kind)
        assert len(x) > 0 and _distance(np.c_[x + 0.5, y + 0.5], seg).max() <= 1.5
    H, W = image.face.shape
    for seg, colours in ((vertex, [VERTEX_NORMAL_RGB]), (facen, [FACE_NORMAL_RGB, VERTEX_NORMAL_RGB])):
        start = seg[:, 0]
        inside = (start[:, 0] >= 0) & (start[:, 0] < W) & (start[:, 1] >= 0) & (start[:, 1] < H)
        assert inside.sum() > 0
        px = np.floor(start[inside]).astype(int)
        first = out.color[px[:, 1], px[:, 0]]  # the pixel that holds the segment's start
        assert np.any([(first == np.float32(c)).all(axis=1) for c in colours], axis=0).all()
    for a, b in zip(before[1:], _buffers(out)[1:]):
        assert np.array_equal(a, b)


def test_a_segment_far_off_screen_is_clipped():
    color = np.zeros((20, 30, 3), np.float32)
    _draw_segments(color, np.array([[[5.5, 5.5], [5.5 + 3e12, 5.5 + 1e12]], [[-1e13, 50.0], [1e13, 50.0]]]), (1, 1, 1))
    y, x = np.nonzero(color[..., 0])
    assert (y[x == 5] == 5).all() and x.max() == 29  # from the start pixel to the image's right edge
    assert np.abs((y + 0.5 - 5.5) - (x + 0.5 - 5.5) / 3).max() <= 1.0


@pytest.mark.parametrize("kinds", [["edges"], ["edges", "normals"]])
def test_cli_writes_the_overlaid_png(tmp_path, kinds):
    import imageio.v3 as iio

    out = tmp_path / "o.png"
    args = [a for k in kinds for a in ("--overlay", k)]
    r = CliRunner().invoke(cli, ["render", TORUS, "--mode", "flat", "--size", "64x48", "-o", str(out), *args])
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{out}\n"
    mesh = shade.load_mesh(TORUS)
    want = overlay(shade.render(mesh, mode="flat", size=(64, 48)), mesh, kinds).to_uint8()
    assert np.array_equal(iio.imread(out), want)
    assert not np.array_equal(want, shade.render(mesh, mode="flat", size=(64, 48)).to_uint8())


def test_unknown_overlay(sphere):
    mesh, image = sphere
    with pytest.raises(shade.ShadeError, match="unknown overlay 'wires'; choose from edges, normals"):
        overlay(image, mesh, ["wires"])


def test_normal_segments_point_outward_with_the_stated_length():
    """Independent of normal_segments: on the unit sphere seen from +z, every vertex normal drawn
    starts at a projected vertex and ends farther from the projected centre; its length on screen
    is what a 4%-of-the-diagonal radial segment projects to."""
    from shade.views.overlay import NORMAL_LENGTH, normal_segments

    camera = shade.Camera(eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), near=1.0, far=10.0)
    mesh = shade.load_mesh("sphere:2", normals="file")  # radial normals
    image = shade.render(mesh, size=(200, 200), camera=camera)
    vertex, face = normal_segments(mesh, image.face, image.view)
    assert len(vertex) > 50 and len(face) > 100
    r0 = np.hypot(vertex[:, 0, 0] - 100, vertex[:, 0, 1] - 100)
    r1 = np.hypot(vertex[:, 1, 0] - 100, vertex[:, 1, 1] - 100)
    assert (r1 >= r0 - 1e-9).all() and (r1 - r0).max() > 1.0
    L = NORMAL_LENGTH * 2 * np.sqrt(3)  # the box of the unit sphere has diagonal 2 sqrt(3)
    f = 100 / np.tan(np.radians(35) / 2)  # pixels per unit at unit depth
    rim = r0.argmax()  # near the silhouette a radial normal is almost parallel to the screen
    assert r1[rim] - r0[rim] == pytest.approx(f * L / 5.0, rel=0.15)
