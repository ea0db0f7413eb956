"""A headless OpenGL 1.x context: the state machine, and its framebuffer drawn by shade's kernels.

The state is OpenGL's, with its defaults: the matrix stacks, the current normal (0, 0, 1) and
colour (1, 1, 1, 1), eight lights (LIGHT0 white diffuse and specular, the others black), the
materials (ambient 0.2, diffuse 0.8, specular 0, emission 0, shininess 0, front and back), the
light model (ambient 0.2, infinite viewer, one-sided), GL_LESS, CCW front faces, GL_SMOOTH.

Drawing is batched: each primitive goes through the fixed-function vertex stage (fixed.py) when it
ends, with the state of that moment, and its triangles wait in a queue with their clip
coordinates and colours (or Phong's eye-space normals and positions). The queue is drawn, by
shade's set-up and scan-line kernels, into the frame's colour and depth buffers when something
needs the pixels (glReadPixels, glFinish, glutSwapBuffers, image()) or when a state the kernels
take for a whole draw changes (the shading method, the depth test, the viewport, Phong's lights).
"""
from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass, field

import numpy as np

from ..errors import ShadeError
from .assemble import PRIMITIVES, SURFACES, triangles
from .fixed import TRACK, eye_normals, facing, light_table, lights_bundle, material_bundle
from .names import GL

E = GL  # the enums by name
MAX_LIGHTS, MAX_STACK, MAX_VIEWPORT = 8, 32, 16384  # Mesa's GL_MAX_LIGHTS, stack depths, GL_MAX_VIEWPORT_DIMS
PHONG_WIN = GL["GL_PHONG_WIN"]
SHADE_MODELS = {GL["GL_FLAT"]: "flat", GL["GL_SMOOTH"]: "gouraud", PHONG_WIN: "phong"}
CAPS = {GL[n] for n in ("GL_LIGHTING", "GL_NORMALIZE", "GL_RESCALE_NORMAL", "GL_DEPTH_TEST", "GL_CULL_FACE",
                         "GL_COLOR_MATERIAL")} | {GL["GL_LIGHT0"] + i for i in range(MAX_LIGHTS)}
IGNORED_CAPS = {GL[n]: n for n in (
    "GL_DITHER", "GL_MULTISAMPLE", "GL_POINT_SMOOTH", "GL_LINE_SMOOTH", "GL_POLYGON_SMOOTH", "GL_AUTO_NORMAL",
    "GL_MAP2_VERTEX_3", "GL_MAP1_VERTEX_3", "GL_FOG", "GL_BLEND", "GL_TEXTURE_2D", "GL_TEXTURE_1D", "GL_ALPHA_TEST",
    "GL_SCISSOR_TEST", "GL_STENCIL_TEST", "GL_POLYGON_OFFSET_FILL", "GL_LINE_STIPPLE", "GL_POLYGON_STIPPLE",
    "GL_TEXTURE_GEN_S", "GL_TEXTURE_GEN_T", "GL_COLOR_LOGIC_OP", "GL_CLIP_PLANE0")}
"""Capabilities a program may switch that shade does not model: accepted, with a warning when
switched on (the picture then differs from OpenGL's where the program relies on them)."""
HARMLESS_CAPS = {GL[n] for n in ("GL_DITHER", "GL_MULTISAMPLE", "GL_AUTO_NORMAL", "GL_MAP2_VERTEX_3",
                                 "GL_MAP1_VERTEX_3", "GL_POINT_SMOOTH", "GL_LINE_SMOOTH")}
"""Of those, the ones that change nothing shade draws (no warning)."""


class GLError(Exception):
    """A GL error: recorded for glGetError (the command has no effect), never raised to a program."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


class NotImplementedGL(ShadeError):
    """A GL function outside shade.gl's subset."""


@dataclass
class Light:
    """One of GL_LIGHT0..7, its position and spot direction in eye space (transformed by the
    modelview of the glLight call)."""

    ambient: tuple = (0.0, 0.0, 0.0, 1.0)
    diffuse: tuple = (0.0, 0.0, 0.0, 1.0)
    specular: tuple = (0.0, 0.0, 0.0, 1.0)
    position: tuple = (0.0, 0.0, 1.0, 0.0)
    spot_direction: tuple = (0.0, 0.0, -1.0)
    exponent: float = 0.0
    cutoff: float = 180.0
    attenuation: tuple = (1.0, 0.0, 0.0)
    enabled: bool = False


@dataclass
class Material:
    """One face's material (GL_FRONT or GL_BACK)."""

    ambient: tuple = (0.2, 0.2, 0.2, 1.0)
    diffuse: tuple = (0.8, 0.8, 0.8, 1.0)
    specular: tuple = (0.0, 0.0, 0.0, 1.0)
    emission: tuple = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0

    def row(self, track: int) -> tuple:
        return (self.ambient, self.diffuse, self.specular, self.emission, self.shininess, track)


@dataclass
class ClientArray:
    """A glVertexPointer / glNormalPointer / glColorPointer: the array (already as float64 rows)."""

    data: np.ndarray | None = None
    enabled: bool = False


@dataclass
class Queue:
    """Triangles waiting to be drawn with one kernel: their vertices' clip coordinates and the
    attributes the kernel interpolates, the triangles, flat's face colours, Phong's face materials."""

    key: tuple | None = None
    clip: list = field(default_factory=list)
    attr: list = field(default_factory=list)
    faces: list = field(default_factory=list)   # (k, 3) vertex ids, counted from the queue's first vertex
    vertices: int = 0
    face_rgb: list = field(default_factory=list)
    fmat: list = field(default_factory=list)
    rows: list = field(default_factory=list)   # Phong: the material rows
    row_ids: dict = field(default_factory=dict)
    lights: object = None                      # Phong: the Lights its draw takes
    count: int = 0


class Context:
    """A headless GL context of width x height pixels (RGBA 8-bit colour, 24-bit depth, as a
    GLUT window's), current once made (shade.gl's functions draw into the current one)."""

    def __init__(self, width: int = 300, height: int = 300, mode: str | None = None, threads: int | None = None,
                 stderr=None):
        from ..options import check_size
        self.width, self.height = check_size((width, height), 64_000_000)
        if mode not in (None, "flat", "gouraud", "phong"):
            raise ShadeError(f"mode must be flat, gouraud or phong, got {mode!r}")
        self.mode = mode  # overrides every glShadeModel (shade run --mode)
        self.threads = threads
        self.stderr = stderr if stderr is not None else sys.stderr
        W, H = self.width, self.height
        self.color = np.zeros((H, W, 3), np.float32)
        self.depth = np.ones((H, W), np.float32)
        self._face, self._frags, self._mask = (np.empty((H, W), np.int32), np.empty((H, W), np.int32),
                                               np.zeros((H, W), np.bool_))
        self.error = 0
        self.warned = set()
        self.inside = False
        self.prim_mode = 0
        self.prim = []
        self.matver = 0
        # the current normal, colour and material version, the attributes each glVertex takes: a
        # tuple of floats (nx ny nz r g b a version), so a vertex is (x y z w) + attr, 12 floats that
        # the garbage collector does not track; NaN (and version -1) while a display list is
        # compiled: the caller's, when the list runs
        self.put_attr((0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0))
        self.enabled = set()
        self.matrix_mode = GL["GL_MODELVIEW"]
        self.stacks = {GL["GL_MODELVIEW"]: [np.eye(4)], GL["GL_PROJECTION"]: [np.eye(4)], GL["GL_TEXTURE"]: [np.eye(4)]}
        self.viewport = (0, 0, W, H)
        self.shade_model = GL["GL_SMOOTH"]
        self.cull = GL["GL_BACK"]
        self.front = GL["GL_CCW"]
        self.depth_func = GL["GL_LESS"]
        self.depth_mask = True
        self.clear_colour = (0.0, 0.0, 0.0, 0.0)
        self.clear_depth = 1.0
        self.clear_values = (self.clear_colour, self.clear_depth)  # of the noted glClear (pending)
        self.lights = [Light() for _ in range(MAX_LIGHTS)]
        self.lights[0].diffuse = self.lights[0].specular = (1.0, 1.0, 1.0, 1.0)
        self.model_ambient = (0.2, 0.2, 0.2, 1.0)
        self.local_viewer = False
        self.two_side = False
        self.materials = {GL["GL_FRONT"]: Material(), GL["GL_BACK"]: Material()}
        self.cm_face, self.cm_mode = GL["GL_FRONT_AND_BACK"], GL["GL_AMBIENT_AND_DIFFUSE"]
        self.snapshots = {}  # matver: (front row, back row), taken when a vertex uses it
        self.lights_version = 0
        self.lists = {}
        self.compiling = None  # (list id, mode, ops) between glNewList and glEndList
        self.arrays = {GL["GL_VERTEX_ARRAY"]: ClientArray(), GL["GL_NORMAL_ARRAY"]: ClientArray(),
                       GL["GL_COLOR_ARRAY"]: ClientArray()}
        self.queue = Queue()
        self.pending = 0  # glClear's buffer bits not yet applied: the next full-window draw clears as it draws
        self.stats = dict(triangles=0, draws=0)
        make_current(self)

    # -- errors and warnings --------------------------------------------------------------------
    def record(self, code: int) -> None:
        """GL's error flag: the first error is kept until glGetError reads it."""
        if self.error == 0:
            self.error = code

    def warn(self, what: str) -> None:
        """One line on stderr, once per kind of thing shade skips."""
        if what not in self.warned:
            self.warned.add(what)
            print(f"shade.gl: {what}", file=self.stderr)

    # -- matrices -----------------------------------------------------------------------------
    @property
    def top(self) -> np.ndarray:
        return self.stacks[self.matrix_mode][-1]

    def mult(self, M: np.ndarray) -> None:
        stack = self.stacks[self.matrix_mode]
        stack[-1] = stack[-1] @ M

    # -- the current vertex state ---------------------------------------------------------------
    @property
    def normal(self):
        """The current normal (a tuple), None while a display list's own is not given yet."""
        a = self.attr
        return None if a[0] != a[0] else a[0:3]

    @normal.setter
    def normal(self, n) -> None:
        self.set_normal(n)

    @property
    def colour(self):
        """The current colour (r, g, b, a), None while a display list's own is not given yet."""
        a = self.attr
        return None if a[3] != a[3] else a[3:7]

    @colour.setter
    def colour(self, c) -> None:
        self.set_colour(c)

    def put_attr(self, attr) -> None:
        """The current attributes, and their tail (colour and version) that glNormal3f keeps."""
        self.attr, self.tail = attr, attr[3:]

    def set_normal(self, n) -> None:
        self.put_attr(((math.nan,) * 3 if n is None else tuple(float(v) for v in n)) + self.attr[3:])

    def set_colour(self, c) -> None:
        a = self.attr
        self.put_attr(a[:3] + ((math.nan,) * 4 if c is None else tuple(float(v) for v in c)) + a[7:])

    def set_matver(self, v) -> None:
        self.matver = v
        self.put_attr(self.attr[:7] + (-1.0 if v is None else float(v),))

    def material_changed(self) -> None:
        """A new material version, its rows taken now (the vertices given from here on use it)."""
        if self.matver is None:  # compiling a display list: its vertices take the caller's material
            return
        self.snapshots[self.matver + 1] = self.material_rows()
        self.set_matver(self.matver + 1)

    def snapshot(self, ver: int) -> tuple:
        """The material rows (front, back) that vertices of material version `ver` are lit with."""
        snap = self.snapshots.get(ver)
        if snap is None:
            snap = self.snapshots[ver] = self.material_rows()
        return snap

    def material_rows(self) -> tuple:
        cm = GL["GL_COLOR_MATERIAL"] in self.enabled
        track = TRACK[self.cm_mode] if cm else 0
        front = track if self.cm_face in (GL["GL_FRONT"], GL["GL_FRONT_AND_BACK"]) else 0
        back = track if self.cm_face in (GL["GL_BACK"], GL["GL_FRONT_AND_BACK"]) else 0
        return self.materials[GL["GL_FRONT"]].row(front), self.materials[GL["GL_BACK"]].row(back)

    # -- primitives -----------------------------------------------------------------------------
    def begin(self, mode: int) -> None:
        if self.inside:
            raise GLError(E["GL_INVALID_OPERATION"])
        if mode not in PRIMITIVES:
            raise GLError(E["GL_INVALID_ENUM"])
        self.inside, self.prim_mode, self.prim = True, mode, []
        self.snapshots = {self.matver: self.snapshots.get(self.matver) or self.material_rows()}

    def end(self) -> None:
        if not self.inside:
            raise GLError(E["GL_INVALID_OPERATION"])
        self.inside = False
        prim, self.prim = self.prim, []
        if not prim:
            return
        # (n, 12): x y z w, nx ny nz, r g b a, material version; prim alternates position and
        # attributes (shade.gl's glVertex3f). fromiter: 2.5 x np.array's speed
        n = len(prim) // 2
        A = np.empty((n, 12))
        A[:, :4] = np.fromiter(itertools.chain.from_iterable(prim[0::2]), np.float64, count=4 * n).reshape(n, 4)
        A[:, 4:] = np.fromiter(itertools.chain.from_iterable(prim[1::2]), np.float64, count=8 * n).reshape(n, 8)
        if self.compiling is not None:
            self.compiling[2].append(("prim", self.prim_mode, A))
            return
        vers = A[:, 11]
        M = vers.astype(np.int64) if (vers != vers[0]).any() else None
        self.draw(self.prim_mode, A[:, :4], A[:, 4:7], A[:, 7:11], M, int(vers[0]))

    def draw(self, mode: int, P: np.ndarray, N: np.ndarray, C: np.ndarray, M=None, ver=None, index=None) -> None:
        """A primitive's vertices (object coordinates P (n, 4), normals N, colours C (n, 4)) and
        their material versions (M per vertex, or one `ver` for all; None: the current material)
        through the fixed-function vertex stage into the queue; `index` (glDrawElements): the
        primitive's vertices as indices into these, which are then lit once each, however many
        triangles share them."""
        if mode not in SURFACES:
            self.warn("points and lines are skipped: shade draws surfaces (GL_POINTS, GL_LINES, GL_LINE_LOOP, "
                      "GL_LINE_STRIP, glutWire*)")
            return
        tri, prov = triangles(mode, len(P) if index is None else len(index))
        if len(tri) == 0:
            return
        if index is not None:
            tri, prov = index[tri], index[prov]
        MV, PR = self.stacks[GL["GL_MODELVIEW"]][-1], self.stacks[GL["GL_PROJECTION"]][-1]
        N, C = np.ascontiguousarray(N), np.ascontiguousarray(C)
        Pe = np.einsum("ij,kj->ik", P, MV)  # (einsum: numpy's @ calls BLAS, whose threads a busy
        clip = np.einsum("ij,kj->ik", Pe, PR)  # machine makes 10 x slower on small matrices)
        method = self.mode or SHADE_MODELS[self.shade_model]
        lit = GL["GL_LIGHTING"] in self.enabled
        cull = GL["GL_CULL_FACE"] in self.enabled
        back = False
        if cull or (lit and self.two_side):  # (only then does a triangle's facing matter)
            ccw = facing(clip, tri)
            front = ccw if self.front == GL["GL_CCW"] else ~ccw
            if cull:
                if self.cull == GL["GL_FRONT_AND_BACK"]:
                    return
                keep = ~front if self.cull == GL["GL_FRONT"] else front
                tri, prov, front = tri[keep], prov[keep], front[keep]
                if len(tri) == 0:
                    return
            back = lit and self.two_side and not front.all()  # some triangles take the back material and -N
        # material rows: one per (version, side) used, indices per vertex
        if M is None:
            M = np.zeros(len(P), np.int64)
            versions = [self.matver if ver is None else ver]
        else:
            versions, M = np.unique(M, return_inverse=True)
            versions = [int(v) for v in versions]
        rows = [self.snapshot(v)[0] for v in versions] + [self.snapshot(v)[1] for v in versions]
        k = len(versions)
        if lit:
            Ne = eye_normals(N, MV, GL["GL_NORMALIZE"] in self.enabled, GL["GL_RESCALE_NORMAL"] in self.enabled)
        n = len(P)
        if back:  # the back faces' corners: a second copy of the vertices, -N and the back material
            tri = np.where(front[:, None], tri, tri + n)
            prov = np.where(front, prov, prov + n)
            clip, Pe, C = np.concatenate([clip, clip]), np.concatenate([Pe, Pe]), np.concatenate([C, C])
            Ne, M = np.concatenate([Ne, -Ne]), np.concatenate([M, M + k])
        if method == "phong" and lit:
            self.queue_phong(tri, prov, clip, Pe, Ne, C, M, rows)
            return
        if method == "flat":  # the provoking vertex's colour, each face's
            if lit:
                rgb = self.light_vertices(Pe[prov], Ne[prov], C[prov], M[prov], rows)
            else:
                rgb = np.clip(C[prov, :3], 0.0, 1.0)
            self.enqueue(("flat",), clip, np.zeros((len(clip), 0)), tri, rgb)
            return
        used = np.zeros(len(clip), np.bool_)  # light only the vertices a triangle uses
        used[tri.ravel()] = True
        colour = np.zeros((len(clip), 3))
        if lit:
            colour[used] = self.light_vertices(Pe[used], Ne[used], C[used], M[used], rows)
        else:
            colour[used] = np.clip(C[used, :3], 0.0, 1.0)
        self.enqueue(("gouraud",), clip, colour, tri, None)

    def light_vertices(self, Pe, Ne, C, M, rows) -> np.ndarray:
        """Each vertex lit in eye space by the enabled lights (fixed.py), clamped to [0, 1]."""
        from ..kernels import cores, launch
        from ..kernels.lighting import shade_points

        w = Pe[:, 3:4]
        P3 = np.divide(Pe[:, :3], w, out=Pe[:, :3].copy(), where=w != 0)
        out = np.empty((len(Pe), 3))
        launch(shade_points, (self.threads or cores()) if len(Pe) > 20000 else 1, np.ascontiguousarray(P3),
               np.ascontiguousarray(Ne), np.ascontiguousarray(C[:, :3]), np.ascontiguousarray(M),
               material_bundle(rows), self.lights_now(), out)
        return out

    def lights_now(self, scale: float = 1.0):
        return lights_bundle(light_table(self.lights), self.model_ambient, self.local_viewer, scale)

    def queue_phong(self, tri, prov, clip, Pe, Ne, C, M, rows) -> None:
        """Phong: per vertex the eye-space normal (the back faces' copies flipped, two-sided),
        position and colour; per face the material of its provoking vertex."""
        w = Pe[:, 3:4]
        P3 = np.divide(Pe[:, :3], w, out=Pe[:, :3].copy(), where=w != 0)
        attr = np.hstack([Ne, P3, C[:, :3]])
        self.enqueue(("phong", self.lights_version), clip, attr, tri, None, M[prov], rows)
        if self.queue.lights is None:  # the lights of the moment, for the whole queue (its key holds their version)
            self.queue.lights = (light_table(self.lights), self.model_ambient, self.local_viewer)

    def enqueue(self, key, clip, attr, tri, face_rgb, side=None, rows=None) -> None:
        """Vertices (clip coordinates, attributes) and their triangles into the queue of kernel
        `key`, drawing the queue first when the key changes."""
        key = key + (self.depth_key(), self.viewport)
        q = self.queue
        if q.key != key:
            self.draw_queue()
            q = self.queue
            q.key = key
        q.clip.append(clip)
        q.attr.append(attr)
        q.faces.append(tri + q.vertices)
        q.vertices += len(clip)
        if face_rgb is not None:
            q.face_rgb.append(face_rgb)
        if side is not None:  # Phong: the rows of this draw into the queue's table
            ids = np.empty(len(rows), np.int64)
            for j, r in enumerate(rows):
                rk = (r[:4], r[4], r[5])
                if rk not in q.row_ids:
                    q.row_ids[rk] = len(q.rows)
                    q.rows.append(r)
                ids[j] = q.row_ids[rk]
            q.fmat.append(ids[side])
        q.count += len(tri)

    def depth_key(self) -> tuple:
        if GL["GL_DEPTH_TEST"] not in self.enabled:
            return (7, False)  # no test, no depth writes
        return (self.depth_func - GL["GL_NEVER"], self.depth_mask)

    def flush(self) -> None:
        """Everything asked for done: the queue drawn, a noted glClear applied (glFinish, glFlush,
        glReadPixels, glutSwapBuffers)."""
        self.draw_queue()
        self.apply_clear()

    def draw_queue(self) -> None:
        """Draw the queued triangles into the framebuffer (one set-up and one draw of the kernels)."""
        q = self.queue
        self.queue = Queue()
        if q.count == 0:
            return
        from ..clip import setup
        from ..kernels.raster import FLAT, GOURAUD, PHONG
        from ..lighting import Lighting
        from ..raster import draw
        from ..vertex import Layout

        method, zkey, viewport = q.key[0], q.key[-2], q.key[-1]
        clip = np.ascontiguousarray(np.concatenate(q.clip))
        attr = np.ascontiguousarray(np.concatenate(q.attr))
        faces = np.ascontiguousarray(np.concatenate(q.faces), np.int64)
        n = len(faces)
        if method == "phong":
            mat = material_bundle(q.rows, n)._replace(fmat=np.ascontiguousarray(np.concatenate(q.fmat)))
            P = attr[:, 3:6]
            scale = float(np.sqrt((P * P).sum(axis=1)).max()) if len(P) else 1.0
            table, ambient, local = q.lights
            lighting = Lighting(mat, lights_bundle(table, ambient, local,
                                                   scale if math.isfinite(scale) and scale > 0 else 1.0))
            kernel, layout, face_rgb = PHONG, Layout.of("phong", False, True), np.zeros((0, 3))
        else:
            lighting = Lighting(material_bundle([Material().row(0)]), self.lights_now())  # (read by neither kernel)
            if method == "flat":
                kernel, layout, face_rgb = FLAT, Layout.of("flat"), np.ascontiguousarray(np.concatenate(q.face_rgb))
            else:
                kernel, layout, face_rgb = GOURAUD, Layout.of("gouraud"), np.zeros((0, 3))
        x, y, w, h = viewport
        W, H = self.width, self.height
        x0, x1, y0, y1 = max(x, 0), min(x + w, W), max(y, 0), min(y + h, H)  # the viewport within the window
        if x0 >= x1 or y0 >= y1:
            return
        full = (x0, x1, y0, y1) == (0, W, 0, H)
        if (x0, x1, y0, y1) != (x, x + w, y, y + h):
            # the part of the viewport inside the window, as a viewport of its own: the window x of
            # NDC x is x + (x_ndc + 1) w / 2; in the part's NDC that is x_ndc w / (x1 - x0) + (2 x + w -
            # 2 x0) / (x1 - x0) - 1, a linear map of the clip coordinates (and likewise y, from the
            # bottom). Pixels outside the window are dropped anyway, so the picture is GL's, and no
            # buffer is larger than the window, whatever glViewport asked.
            sx, sy = w / (x1 - x0), h / (y1 - y0)
            tx, ty = (2 * x + w - 2 * x0) / (x1 - x0) - 1, (2 * y + h - 2 * y0) / (y1 - y0) - 1
            clip = clip.copy()
            clip[:, 0] = clip[:, 0] * sx + clip[:, 3] * tx
            clip[:, 1] = clip[:, 1] * sy + clip[:, 3] * ty
        both = GL["GL_COLOR_BUFFER_BIT"] | GL["GL_DEPTH_BUFFER_BIT"]
        fresh = full and self.pending & both == both  # the kernel clears both as it draws: no pass of its own
        if not fresh:
            self.apply_clear()
        if full:
            bufs = (self.color, self.depth, self._face, self._frags, self._mask)
        else:  # the rectangle, drawn over what the window holds there
            win = (slice(H - y1, H - y0), slice(x0, x1))
            h1, w1 = y1 - y0, x1 - x0
            bufs = (np.ascontiguousarray(self.color[win]), np.ascontiguousarray(self.depth[win]),
                    np.empty((h1, w1), np.int32), np.empty((h1, w1), np.int32), np.zeros((h1, w1), np.bool_))
        from ..kernels import cores
        threads = self.threads or cores()
        s = setup(clip, faces, attr, True, 0, bufs[1].shape[1], bufs[1].shape[0], threads)
        background, zclear = (self.clear_values[0][:3], self.clear_values[1]) if fresh else ((0.0, 0.0, 0.0), 1.0)
        draw(kernel, layout, threads, s, faces, face_rgb, lighting, background, *bufs, load=not fresh, zfunc=zkey[0],
             zwrite=zkey[1], zclear=zclear)
        self.pending = 0
        if not full:
            self.color[win] = bufs[0]
            self.depth[win] = bufs[1]
            self._mask[win] |= bufs[4]
        self.stats["triangles"] += n
        self.stats["draws"] += 1

    def clear(self, mask: int) -> None:
        """glClear: noted, and done by the next draw over the whole window as it draws (or here,
        before anything else reads or draws part of the buffers: apply_clear)."""
        self.draw_queue()
        if self.pending and self.clear_values != (self.clear_colour, self.clear_depth):
            self.apply_clear()  # an earlier clear with other values
        self.clear_values = (self.clear_colour, self.clear_depth)
        self.pending |= mask & (GL["GL_COLOR_BUFFER_BIT"] | (GL["GL_DEPTH_BUFFER_BIT"] if self.depth_mask else 0))
        # (glDepthMask(GL_FALSE) keeps the depth buffer from clears too)

    def apply_clear(self) -> None:
        """The noted glClear, done now."""
        if self.pending & GL["GL_COLOR_BUFFER_BIT"]:
            self.color[:] = np.asarray(self.clear_values[0][:3], np.float32)
            self._mask[:] = False  # (what is drawn since: alpha 1; elsewhere the clear alpha)
        if self.pending & GL["GL_DEPTH_BUFFER_BIT"]:
            self.depth[:] = np.float32(self.clear_values[1])
        self.pending = 0

    # -- pixels ---------------------------------------------------------------------------------
    def image(self) -> np.ndarray:
        """The colour buffer as 8-bit RGB, top row first (what a window shows)."""
        self.flush()
        return np.rint(np.clip(self.color, 0.0, 1.0) * 255.0).astype(np.uint8)

    def _repr_png_(self) -> bytes:
        """Jupyter shows a context as its picture."""
        import io

        import imageio.v3 as iio
        buf = io.BytesIO()
        iio.imwrite(buf, self.image(), extension=".png")
        return buf.getvalue()

    def __repr__(self) -> str:
        return (f"shade.gl.Context({self.width}x{self.height}, {self.stats['triangles']} triangles in "
                f"{self.stats['draws']} draws)")

    def save(self, path) -> str:
        """Write the colour buffer as a PNG (to a temporary file renamed into place)."""
        from ..writers import write_picture
        return write_picture(path, self.image(), "a GL colour buffer")


_CURRENT: list = [None]


FOLLOWERS = []
"""Functions told of each new current context (shade.gl keeps it in a global of its own, which its
glVertex3f reads faster than this list)."""


def make_current(ctx) -> None:
    _CURRENT[0] = ctx
    for follow in FOLLOWERS:
        follow(ctx)


def current() -> Context:
    """The current context (made on first use: 300 x 300, GLUT's default window)."""
    ctx = _CURRENT[0]
    if ctx is None:
        ctx = Context()
    return ctx
