"""`shade trace`: the scan conversion of one polygon, step by step, in the lecture's notation.

The numbers come from the renderer's own kernel: kernels/raster.py compiles each mode's draw
kernel a second time with trace=True, which writes down what it computes while it draws one face
-- its edge table, each scan-line's span (active edges e4, e5 at x4, x5 with the attributes
there) and every fragment (t = xc - x4, the interpolated attributes, for Phong N/|N|, and the
colour it stores). A face of a mesh is traced after the usual stages 1-4 (render.prepare), so
its pixels are exactly those of `shade render` wherever the face is visible.

A triangle given directly in screen coordinates (trace_triangle) is traced in the lecture's
setting: screen-space interpolation (q = 1/w = 1), an eye frame with x right, y up, z toward the
viewer, the distant viewer V = (0, 0, 1), and by default one directional light toward
normalize(-1, 1, 1). Its vertices carry intensities I (Gouraud; flat uses their mean) or normals
N (Phong; Gouraud lights them at the vertices, flat at normalize(N0 + N1 + N2)); flat_at='vertex'
takes the provoking vertex's instead (the last: I2, or N2 lit at vertex 2), as OpenGL's GL_FLAT.
"""
from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ShadeError

MAX_FRAGMENTS = 1_000_000


@dataclass(eq=False)
class Trace:
    """One polygon's scan conversion. Rows as the trace kernel wrote them (see _log_edge,
    _log_span, _log_pixel in kernels/raster.py): edges [e, r0, r1, top, bottom, x, dx, z, dz,
    q, dq, a'(K), da'(K)], spans [y, e4, e5, x4, x5, i0, i1, z4, dz/dx, q4, dq/dx, I4'(K),
    I5'(K)], pixels [y, i, t, z, q, a(K), N/|N| (3), r, g, b]. a' = a q is what is interpolated
    (a itself in screen mode, where q = 1)."""

    mode: str
    interp: str
    size: tuple
    face: int | None
    vertex_ids: np.ndarray   # the polygon's vertices, ids into the set-up screen vertices
    screen: np.ndarray       # (n, 4 + K): x, y, z, q, a' of those vertices
    face_rgb: np.ndarray     # flat: the face's colour
    edges: np.ndarray
    spans: np.ndarray
    pixels: np.ndarray
    title: str = ""
    attrs: tuple = field(default=())

    @property
    def K(self) -> int:
        return len(self.attrs)

    def rgb(self) -> np.ndarray:
        """(n, 3) float32 colour of every traced pixel, as stored in the colour buffer."""
        return self.pixels[:, -3:].astype(np.float32)

    def xy(self) -> np.ndarray:
        """(n, 2) int pixel (column x, row y) of every traced pixel."""
        return self.pixels[:, [1, 0]].astype(np.int64)

    # --- the lecture's view of the rows -------------------------------------------------
    def _grey(self) -> bool:
        """Gouraud attributes and all colours equal in r, g, b: show one intensity I."""
        cols = [self.pixels[:, -3:]]
        if self.mode == "gouraud":
            cols.append(self.screen[:, 4:7])
        return all(np.array_equal(c[:, 0], c[:, 1]) and np.array_equal(c[:, 0], c[:, 2]) for c in cols)

    def as_dict(self) -> dict:
        """Everything, as plain numbers (JSON floats keep every bit: repr round-trips). Keys ending
        in _w hold a/w, what the kernel interpolates, next to q = 1/w; the plain keys hold the
        attribute itself, a = (a/w) / q. In screen mode q = 1 and the two agree."""
        K, names = self.K, self.attrs

        def attrs(row, start, q=1.0):
            return {n: float(row[start + c] / q) for c, n in enumerate(names)}

        edges = [dict(edge=int(r[0]), top=int(r[3]), bottom=int(r[4]), first_line=int(r[1]), last_line=int(r[2]) - 1,
                      x=float(r[5]), dx_dy=float(r[6]), z=float(r[7]), dz_dy=float(r[8]), q=float(r[9]),
                      dq_dy=float(r[10]), a_w=attrs(r, 11), da_w_dy=attrs(r, 11 + K))
                 for r in self.edges]
        pix_by_line: dict[int, list] = {}
        for r in self.pixels:
            p = dict(x=int(r[1]), xp=float(r[1]) + 0.5, t=float(r[2]), z=float(r[3]), q=float(r[4]),
                     a=attrs(r, 5), rgb=[float(v) for v in r[-3:]])
            if self.mode == "phong":
                p["N_unit"] = [float(v) for v in r[5 + K:8 + K]]
            pix_by_line.setdefault(int(r[0]), []).append(p)
        lines = []
        for r in self.spans:
            y = int(r[0])
            lines.append(dict(y=y, yc=y + 0.5, e4=int(r[1]), e5=int(r[2]), x4=float(r[3]), x5=float(r[4]),
                              first_pixel=int(r[5]), last_pixel=int(r[6]) - 1, z4=float(r[7]), dz_dx=float(r[8]),
                              q4=float(r[9]), q5=float(_q5(r)), dq_dx=float(r[10]), a4_w=attrs(r, 11),
                              a5_w=attrs(r, 11 + K), a4=attrs(r, 11, r[9]), a5=attrs(r, 11 + K, _q5(r)),
                              pixels=pix_by_line.get(y, [])))
        verts = [dict(vertex=int(v), x=float(s[0]), y=float(s[1]), z=float(s[2]), q=float(s[3]), a_w=attrs(s, 4),
                      a=attrs(s, 4, s[3]))
                 for v, s in zip(self.vertex_ids, self.screen)]
        out = dict(title=self.title, mode=self.mode, interp=self.interp, size=list(self.size), face=self.face,
                   attributes=list(names), vertices=verts, edges=edges, scanlines=lines)
        if self.mode == "flat":
            out["face_rgb"] = [float(v) for v in self.face_rgb]
        return out

    def to_json(self) -> str:
        return json.dumps(self.as_dict(), indent=1)

    def to_csv(self) -> str:
        """One row per pixel: its scan-line's span (x4, x5, q = 1/w and a/w at both ends) and the
        pixel's values (t = xp - x4, z, q, the attributes a, for Phong N/|N|, the colour), full precision."""
        K, names = self.K, self.attrs
        head = ["y", "x", "xp", "x4", "x5", "t", "z", "q4", "q5", "qp"]
        head += [f"{n}4_w" for n in names] + [f"{n}5_w" for n in names] + [f"{n}p" for n in names]
        if self.mode == "phong":
            head += ["Nx_unit", "Ny_unit", "Nz_unit"]
        head += ["R", "G", "B"]
        span_of = {int(r[0]): r for r in self.spans}
        out = io.StringIO()
        out.write(",".join(head) + "\n")
        for r in self.pixels:
            s = span_of[int(r[0])]
            vals = [int(r[0]), int(r[1]), r[1] + 0.5, s[3], s[4], r[2], r[3], s[9], _q5(s), r[4]]
            vals += list(s[11:11 + 2 * K]) + list(r[5:5 + K])
            if self.mode == "phong":
                vals += list(r[5 + K:8 + K])
            vals += list(r[-3:])
            out.write(",".join(str(v) if isinstance(v, int) else repr(float(v)) for v in vals) + "\n")
        return out.getvalue()

    def table(self) -> str:
        """The lecture's table: vertices, edge table, then per scan-line the span and its pixels.
        Perspective mode also shows 1/w and a/w, the quantities that are interpolated."""
        K, grey, persp = self.K, self._grey(), self.interp == "perspective"
        g = lambda v: f"{v:.6g}"  # noqa: E731
        tri = lambda v: ",".join(f"{c:.4f}" for c in v)  # noqa: E731

        def attr(vals):
            if self.mode == "gouraud":
                return g(vals[0]) if grey else tri(vals[:3])
            return tri(vals[:3]) if self.mode == "phong" else ""

        an = {"flat": "", "gouraud": "I" if grey else "I(r,g,b)", "phong": "N"}[self.mode]
        lines = [self.title, ""]
        lines.append("polygon vertices (screen x right, y down; pixel centres at half-integers)")
        head = f"  {'v':>6} {'x':>10} {'y':>10} {'z':>10}" + (f" {'1/w':>10}" if persp else "")
        lines.append(head + (f"  {an}/w ; {an}" if K and persp else f"  {an}" if K else ""))
        for v, s in zip(self.vertex_ids, self.screen):
            row = f"  {v:>6} {g(s[0]):>10} {g(s[1]):>10} {g(s[2]):>10}" + (f" {g(s[3]):>10}" if persp else "")
            if K:
                row += f"  {attr(s[4:])} ; {attr(s[4:] / s[3])}" if persp else f"  {attr(s[4:])}"
            lines.append(row)
        if self.mode == "flat":
            lines.append(f"  flat: one intensity for the whole polygon, I = {attr_rgb(self.face_rgb, grey)}")
        lines.append("")
        wn = f"{an}/w" if persp else an
        lines.append("edge table, sorted by first scan-line: its scan-lines, x at the first scan-line centre, dx/dy"
                     + (", 1/w and its step per line" if persp else "")
                     + (f", {wn} and its step per line" if K else ""))
        head = f"  {'edge':>4} {'top->bottom':>13} {'lines':>11} {'x':>10} {'dx/dy':>10}"
        lines.append(head + (f" {'1/w':>10} {'d/dy':>10}" if persp else "") + (f"  {wn} ; d/dy" if K else ""))
        for r in self.edges:
            row = (f"  {int(r[0]):>4} {f'{int(r[3])}->{int(r[4])}':>13} {f'{int(r[1])}..{int(r[2]) - 1}':>11} "
                   f"{g(r[5]):>10} {g(r[6]):>10}")
            row += f" {g(r[9]):>10} {g(r[10]):>10}" if persp else ""
            lines.append(row + (f"  {attr(r[11:11 + K])} ; {attr(r[11 + K:11 + 2 * K])}" if K else ""))
        lines.append("")
        pend: dict[int, list] = {}
        for r in self.pixels:
            pend.setdefault(int(r[0]), []).append(r)
        a = {"flat": "", "gouraud": "I", "phong": "N"}[self.mode]
        if not K:
            how = "; every pixel gets the polygon's one intensity"
        elif persp:
            how = (f" with 1/w4, 1/w5 and {a}4/w4, {a}5/w5 there; at each pixel centre xp, t = xp - x4, "
                   f"1/wp = 1/w4 + t (1/w5 - 1/w4)/(x5 - x4), {a}p/wp likewise, and {a}p = ({a}p/wp) / (1/wp)")
        else:
            how = (f" with {a}4, {a}5 there; at each pixel centre xp, t = xp - x4 and "
                   f"{a}p = {a}4 + t ({a}5 - {a}4)/(x5 - x4) = ((x5 - xp) {a}4 + (xp - x4) {a}5)/(x5 - x4)")
        lines.append("scan-lines: the span from x4 (edge e4) to x5 (edge e5)" + how
                     + ("; Np is renormalised and lit" if self.mode == "phong" else ""))
        for s in self.spans:
            y = int(s[0])
            i0, i1 = int(s[5]), int(s[6])
            row = (f"  y {y} (yc {y + 0.5}): edges e4={int(s[1])} e5={int(s[2])}  x4 {g(s[3])}  x5 {g(s[4])}  "
                   + (f"pixels {i0}..{i1 - 1}" if i1 > i0 else "no pixel centre in [x4, x5)"))
            if K and persp:
                q5 = _q5(s)
                row += (f"  1/w4 {g(s[9])}  1/w5 {g(q5)}  {a}4/w4 {attr(s[11:11 + K])}  {a}5/w5 "
                        f"{attr(s[11 + K:11 + 2 * K])}  ({a}4 {attr(s[11:11 + K] / s[9])}  {a}5 "
                        f"{attr(s[11 + K:11 + 2 * K] / q5)})")
            elif K:
                row += f"  {a}4 {attr(s[11:11 + K])}  {a}5 {attr(s[11 + K:11 + 2 * K])}"
            lines.append(row)
            for r in pend.get(y, []):
                px = f"      x {int(r[1])} (xp {r[1] + 0.5}): t {g(r[2])}  z {g(r[3])}" + (
                    f"  1/wp {g(r[4])}" if persp and K else "")
                if self.mode == "gouraud":
                    px += f"  Ip {attr(r[5:5 + K])}"
                elif self.mode == "phong":
                    px += f"  Np {tri(r[5:8])}  Np/|Np| {tri(r[5 + K:8 + K])}  I {attr_rgb(r[-3:], grey)}"
                else:
                    px += f"  I {attr_rgb(r[-3:], grey)}"
                lines.append(px)
        lines.append("")
        lines.append(f"{len(self.pixels)} pixels on {sum(int(s[6]) > int(s[5]) for s in self.spans)} scan-lines")
        return "\n".join(lines)

    def picture(self, zoom: int | None = None) -> np.ndarray:
        """A zoomed pixel grid (uint8 RGB): covered pixels in their colour, pixel centres as dots,
        the polygon's edges (yellow), each scan-line's span ends x4 (red) and x5 (blue), and the
        pixel columns and rows numbered in a margin of one cell at the top and the left."""
        from PIL import Image as PILImage, ImageDraw

        from ..labels import font as label_font

        W, H = self.size
        sx, sy = self.screen[:, 0], self.screen[:, 1]
        x0 = max(0, int(math.floor(sx.min())) - 1)
        x1 = min(W, int(math.ceil(sx.max())) + 1)
        y0 = max(0, int(math.floor(sy.min())) - 1)
        y1 = min(H, int(math.ceil(sy.max())) + 1)
        nx, ny = max(1, x1 - x0), max(1, y1 - y0)
        Z = zoom or int(max(4, min(48, 1200 // max(nx, ny))))
        M = Z  # the margin for the numbers
        img = PILImage.new("RGB", (M + nx * Z + 1, M + ny * Z + 1), (40, 40, 46))
        pen = ImageDraw.Draw(img)

        def p(x, y):  # image coordinates (pixel units, y down) to picture coordinates
            return (M + (x - x0) * Z, M + (y - y0) * Z)

        rgb8 = np.clip(np.floor(self.rgb().astype(np.float64) * 255 + 0.5), 0, 255).astype(int)
        for (x, y), c in zip(self.xy(), rgb8):
            pen.rectangle([*p(x, y), *p(x + 1, y + 1)], fill=tuple(int(v) for v in c))
        for i in range(nx + 1):
            pen.line([p(x0 + i, y0), p(x0 + i, y1 if ny else y0 + 1)], fill=(70, 70, 78))
        for j in range(ny + 1):
            pen.line([p(x0, y0 + j), p(x1 if nx else x0 + 1, y0 + j)], fill=(70, 70, 78))
        font = label_font(max(6, Z // 3))
        step = max(1, math.ceil(12 / Z))  # numbers at least 12 px apart
        for i in range(0, nx, step):
            pen.text((M + (i + 0.5) * Z, M / 2), str(x0 + i), fill=(200, 200, 210), font=font, anchor="mm")
        for j in range(0, ny, step):
            pen.text((M / 2, M + (j + 0.5) * Z), str(y0 + j), fill=(200, 200, 210), font=font, anchor="mm")
        covered = {(int(x), int(y)) for x, y in self.xy()}
        d = max(1, Z // 12)
        for j in range(ny):
            for i in range(nx):
                cx, cy = p(x0 + i + 0.5, y0 + j + 0.5)
                ink = (0, 0, 0) if (i + x0, j + y0) in covered else (150, 150, 160)
                pen.ellipse([cx - d, cy - d, cx + d, cy + d], fill=ink)
        n = len(sx)
        for k in range(n):
            pen.line([p(sx[k], sy[k]), p(sx[(k + 1) % n], sy[(k + 1) % n])], fill=(255, 200, 0),
                     width=max(1, Z // 16))
        h = max(2, Z // 4) / Z
        for s in self.spans:
            yc = s[0] + 0.5
            for xe, ink in ((s[3], (230, 40, 40)), (s[4], (60, 120, 255))):
                pen.line([p(xe, yc - h), p(xe, yc + h)], fill=ink, width=max(1, Z // 12))
        return np.asarray(img)

    def save_png(self, path, zoom: int | None = None) -> str:
        from ..writers import write_picture

        return write_picture(path, self.picture(zoom), "the trace")


def attr_rgb(c, grey) -> str:
    """A colour: one number when r = g = b."""
    return f"{c[0]:.6g}" if grey else ",".join(f"{v:.4f}" for v in c)


def _q5(s) -> float:
    """q at x5 of a span row: q4 + (x5 - x4) dq/dx (display only; the kernel never needs it)."""
    return s[9] + (s[4] - s[3]) * s[10]


def _run(mode_name, interp, size, face, s, faces, face_rgb, lighting, layout, title, label=None) -> Trace:
    """Run the trace kernel of the mode and attribute layout over face `face` of the set-up `s`
    alone, one worker."""
    from ..kernels.clip import CLIPPED, CULLED, DEGENERATE, DRAWN, EMPTY, MAXV, OUTSIDE
    from ..kernels.raster import BAND, Bins, Buffers, TraceLog, draw_kernel, scratch
    from ..raster import shader_of
    from ..options import MODES

    W, H = size
    status = int(s.status[face])
    why = {OUTSIDE: "lies outside the view", CULLED: "was culled (see --cull)",
           DEGENERATE: "has zero area on screen", EMPTY: "covers no scan-line centre (it lies between two)"}
    label = label or f"face {face}"
    if status not in (DRAWN, CLIPPED):
        hint = "choose another face or move the camera" if label.startswith("face") else "move its vertices"
        raise ShadeError(f"{label} {why[status]}; nothing to trace: {hint}")
    cp = s.clip_of[face]
    ids = faces[face] if cp < 0 else s.poly_idx[s.poly_off[cp]:s.poly_off[cp + 1]]
    r0, r1 = int(s.r0[face]), int(s.r1[face])
    xs = np.clip(s.sx[ids], 0, W)
    room = (r1 - r0) * (min(W, math.ceil(xs.max()) + 1) - max(0, math.floor(xs.min())) + 1)
    if room > MAX_FRAGMENTS:
        raise ShadeError(f"{label} covers up to {room} pixels; a trace is for reading: choose a smaller "
                         f"--size (at most {MAX_FRAGMENTS} pixels per face)")
    K = s.sa.shape[1]
    nbands = (H + BAND - 1) // BAND
    count = np.zeros(nbands, np.int64)
    count[r0 // BAND:(r1 - 1) // BAND + 1] = 1
    off = np.concatenate(([0], np.cumsum(count)))
    items = np.full(int(count.sum()), face, np.int64)
    out = Buffers(np.zeros(3, np.float32), np.empty((H, W, 3), np.float32), np.empty((H, W), np.float32),
                  np.empty((H, W), np.int32), np.empty((H, W), np.int32), np.empty((H, W), np.bool_),
                  np.zeros((1, 4), np.int64))
    log = TraceLog(np.zeros((MAXV, 11 + 2 * K)), np.zeros((max(1, r1 - r0) * 4, 11 + 2 * K)),
                   np.zeros((max(1, room), 5 + K + 6)), np.zeros(3, np.int64))
    draw_kernel(MODES.index(mode_name), layout, trace=True)(0, 1, faces, s, Bins(off, items), face_rgb, *lighting, out,
                                                             log, layout, shader_of(MODES.index(mode_name), lighting),
                                                             scratch(K, W, mode_name == "phong"))
    log_e, log_s, log_p, nlog = log
    screen = np.column_stack([s.sx[ids], s.sy[ids], s.sz[ids], s.sq[ids], s.sa[ids]])
    return Trace(mode=mode_name, interp=interp, size=(W, H), face=face, vertex_ids=np.asarray(ids), screen=screen,
                 face_rgb=face_rgb[face] if mode_name == "flat" else np.zeros(3), edges=log_e[:nlog[0]].copy(),
                 spans=log_s[:nlog[1]].copy(), pixels=log_p[:nlog[2]].copy(), title=title,
                 attrs=layout.names)


def trace(mesh, face: int, mode: str = "gouraud", size=(800, 600), options=None, **render_kwargs) -> Trace:
    """Trace face `face` of `mesh` as shade.render(mesh, options, mode=mode, size=size,
    **render_kwargs) draws it."""
    from ..options import Options
    from ..render import prepare

    o = Options.of(options, mode=mode, size=size, **render_kwargs)
    f = prepare(mesh, o, threads=o.threads or 1)
    nf = len(f.mesh.faces)
    if not (isinstance(face, (int, np.integer)) and 0 <= face < nf):
        raise ShadeError(f"face must be a face index from 0 to {nf - 1} ({f.mesh.name} has {nf} faces), "
                         f"got {face!r}")
    interp = o.interp
    title = (f"trace of face {face} of {f.mesh.name} ({nf} faces): {mode}, {interp} interpolation, "
             f"{f.view.width}x{f.view.height} image")
    cp = f.setup.clip_of[face]
    if cp >= 0:
        n = int(f.setup.poly_off[cp + 1] - f.setup.poly_off[cp])
        title += (f"\nclipped (near/far plane or guard band) into a {n}-gon, whose vertices the clipper numbers "
                  f"from {len(f.mesh.vertices)} on (the inside corners copied, plus the cut points)")
    return _run(mode, interp, (f.view.width, f.view.height), int(face), f.setup, f.mesh.faces, f.face_rgb,
                f.lighting, f.layout, title)


def trace_triangle(xy, intensities=None, normals=None, z=None, mode: str | None = None, size=None,
                   lights=None, material=None, ambient=None, specular: str = "phong", two_sided: bool = False,
                   flat_at: str = "centroid") -> Trace:
    """Trace a triangle given in screen coordinates xy = ((x0, y0), (x1, y1), (x2, y2)) (pixels,
    y down) with vertex intensities I (three numbers in [0, 1]) or normals N (three x,y,z
    vectors, eye frame: x right, y up, z toward the viewer). Screen-space interpolation; see the
    module docstring for the lighting (and for flat_at, 'centroid' or 'vertex'). mode defaults to
    gouraud with intensities, phong with normals."""
    from ..clip import SHIFT, Setup
    from ..kernels import launch
    from ..kernels.clip import setup_faces
    from ..kernels.raster import BAND
    from ..kernels.lighting import shade_points
    from ..lighting import DEFAULT_MATERIAL, DirectionalLight, Lighting, Lights, Material, pack_lights, plain_materials, rgb
    from ..options import AMBIENT as Ia_DEFAULT, FLAT_AT, MODES, SPECULAR, choice
    from ..vertex import Layout

    P2 = _array(xy, (3, 2), "xy: three screen points x,y")
    if (intensities is None) == (normals is None):
        raise ShadeError("give the triangle's vertex intensities or its vertex normals (one of the two)")
    mode = mode or ("gouraud" if normals is None else "phong")
    if mode not in MODES:
        raise ShadeError(f"unknown mode {mode!r}; choose one of {', '.join(MODES)}")
    at_vertex = choice(flat_at, FLAT_AT, "flat lighting point") == 1
    if normals is None and mode == "phong":
        raise ShadeError("phong interpolates normals: give the vertex normals, not intensities")
    sz = np.full(3, 0.5) if z is None else _array(z, (3,), "z: three depths")
    if size is None:
        size = (max(1, math.ceil(P2[:, 0].max()) + 1), max(1, math.ceil(P2[:, 1].max()) + 1))
    W, H = (int(v) for v in size)
    if W <= 0 or H <= 0 or W * H > 16_000_000:
        raise ShadeError(f"the image ({W}x{H}, from --size or else the triangle's extent) must be positive and "
                         "at most 16M pixels; a trace is for a triangle a few pixels across")
    mat = (material or Material()).checked().over(DEFAULT_MATERIAL)
    kd = np.array([mat.kd])
    lighting = Lighting(
        plain_materials(ka=np.array([mat.ka]), ks=np.array([mat.ks]), ns=np.array([mat.ns]), fmat=np.zeros(1, np.int64),
                  fkd=kd, vmat=np.zeros(3, np.int64), vkd=np.repeat(kd, 3, axis=0), varying=False, tex=np.ones(3),
                  tinfo=np.array([[0, 1, 1]], np.int64)),
        Lights(table=pack_lights(lights or [DirectionalLight(direction=(1.0, -1.0, -1.0))]),
               Ia=np.array(rgb(Ia_DEFAULT if ambient is None else ambient, "ambient Ia")), eye=np.array([0.0, 0.0, 1.0]),
               Vd=np.array([0.0, 0.0, 1.0]), blinn=SPECULAR.index(specular) == 1, infinite=True,
               two_sided=bool(two_sided)))
    P = np.column_stack([P2[:, 0], -P2[:, 1], np.zeros(3)])  # eye frame (y up); the distant viewer ignores it
    if normals is not None:
        N = _array(normals, (3, 3), "normals: three vectors x,y,z")
        length = np.linalg.norm(N, axis=1)
        if not (length > 0).all():
            raise ShadeError("normals must not be 0,0,0")
        N = N / length[:, None]
        if mode == "phong":
            attr = np.ascontiguousarray(np.hstack([N, P]))
        else:
            centre = N.sum(axis=0)
            pts = P if mode == "gouraud" else P[2:] if at_vertex else P.mean(axis=0, keepdims=True)
            nrm = N if mode == "gouraud" else N[2:] if at_vertex else (centre / np.linalg.norm(centre))[None]
            lit = np.empty((len(pts), 3))
            launch(shade_points, 1, np.ascontiguousarray(pts), np.ascontiguousarray(nrm),
                   lighting.materials.vkd[:len(pts)], lighting.materials.vmat[:len(pts)], *lighting, lit)
            attr = lit if mode == "gouraud" else np.empty((3, 0))
            face_rgb = lit[:1] if mode == "flat" else np.empty((0, 3))
    else:
        I = _array(intensities, (3,), "intensities: three numbers")
        if I.min() < 0 or I.max() > 1:
            raise ShadeError("intensities must lie in [0, 1] (the vertex stage clamps them), got "
                         f"{','.join(f'{v:g}' for v in I)}")
        attr = np.repeat(I[:, None], 3, axis=1) if mode == "gouraud" else np.empty((3, 0))
        face_rgb = np.full((1, 3), I[2] if at_vertex else I.mean()) if mode == "flat" else np.empty((0, 3))
    if mode == "phong":
        face_rgb = np.empty((0, 3))
    faces = np.array([[0, 1, 2]], np.int64)
    status, r0, r1 = np.empty(1, np.int8), np.empty(1, np.int64), np.empty(1, np.int64)
    sx, sy = np.ascontiguousarray(P2[:, 0]), np.ascontiguousarray(P2[:, 1])
    launch(setup_faces, 1, faces, np.zeros(3, np.uint8), sx, sy, 0, W, H, SHIFT, status, r0, r1, np.empty(1, np.int64),
           np.zeros((1, (H + BAND - 1) // BAND), np.int64), np.zeros((1, 6), np.int64))  # the renderer's set-up
    s = Setup(sx, sy, sz, np.ones(3), np.ascontiguousarray(attr, dtype=np.float64), status, r0, r1,
              np.full(1, -1, np.int64), np.zeros(1, np.int64), np.empty(0, np.int64))
    what = "intensities" if normals is None else "normals"
    title = f"trace of a screen-space triangle with vertex {what}: {mode}, screen interpolation, {W}x{H} image"
    return _run(mode, "screen", (W, H), 0, s, faces, face_rgb, lighting, Layout.of(mode), title,
                label="the triangle")


def _array(value, shape, what) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64).reshape(shape)
    except (TypeError, ValueError):
        raise ShadeError(f"{what}, got {value!r}") from None
    if not np.isfinite(a).all():
        raise ShadeError(f"{what}, all finite, got {value!r}")
    return a
