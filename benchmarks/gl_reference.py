"""Optional OpenGL reference renderer: the same Phong frame as shade, drawn by Mesa's llvmpipe.

Used by benchmarks to compare shade's speed with software OpenGL, headless, without a GPU or
a display (EGL, no X server). It is no dependency of shade and is never part of the tests.

Needs (Debian 12):
    apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libgl1
        libegl1 + libegl-mesa0: EGL through glvnd; libgl1-mesa-dri: swrast_dri.so (llvmpipe);
        libgl1: glcontext loads the GL entry points from libGL.so.1.
    pip install moderngl glcontext          (tested: moderngl 5.13.0, glcontext 3.1.0, Mesa 22.3.6)

Threads: llvmpipe reads LP_NUM_THREADS once per process, when the first GL context is
created; changing it later has no effect. So this module makes ONE context per process, sets
LP_NUM_THREADS just before creating it (from `threads`, else from the environment, else 2),
and refuses a later request for another count. `GLRenderer.threads` reports the rasteriser
threads that llvmpipe really started (its `llvmpipe-N` threads). llvmpipe's vertex stage
(transform, clip, setup) runs on the calling thread; only rasterisation and fragment shading
are spread over the LP_NUM_THREADS threads.

The frame: clear colour and depth, one indexed draw of the mesh, glFinish. Colour buffer RGBA8
(default, `color="rgba8"`) or RGBA32F (`color="rgba32f"`), depth renderbuffer
GL_DEPTH_COMPONENT24, depth test LESS, no culling, black background. Lighting is per pixel in
world space, shade's model with one directional light of colour Il (default white):
    N = normalize(interpolated vertex normal), V = normalize(eye - P), R = 2 (N.L) N - L,
    I = clamp(ka Ia + Il (kd max(N.L, 0) + ks max(V.R, 0)^ns  [specular only where N.L > 0]), 0, 1)
Positions, normals and matrices go to GL as float32 (shade computes in float64).
"""
from __future__ import annotations

import glob
import os
import statistics
import time
from pathlib import Path

import numpy as np

_VERTEX = """
#version 330
uniform mat4 clip_from_world;
in vec3 in_pos;
in vec3 in_normal;
out vec3 P;
smooth out vec3 Nv;
void main() {
    P = in_pos; Nv = in_normal;
    gl_Position = clip_from_world * vec4(in_pos, 1.0);
}
"""

_FRAGMENT = """
#version 330
uniform vec3 eye, L, ka, kd, ks, Ia, Il;
uniform float ns;
in vec3 P;
smooth in vec3 Nv;
out vec4 colour;
void main() {
    vec3 I = ka * Ia;
    float len = length(Nv);
    if (len > 0.0) {                      // a zero normal gives ambient only, as in shade
        vec3 N = Nv / len;
        float NL = dot(N, L);
        if (NL > 0.0) {
            vec3 V = normalize(eye - P);
            vec3 R = 2.0 * NL * N - L;
            float spec = ns > 0.0 ? pow(max(dot(V, R), 0.0), ns) : 1.0;   // x^0 = 1
            I += Il * (kd * NL + ks * spec);
        }
    }
    colour = vec4(clamp(I, 0.0, 1.0), 1.0);
}
"""

_shared = {}  # the one context of this process: {"ctx": ..., "threads": int} or {"error": str}


def _context(threads=None):
    """The process's GL context, created on first use with LP_NUM_THREADS set just before."""
    want = int(threads if threads is not None else os.environ.get("LP_NUM_THREADS", 2))
    if not _shared:
        try:
            import moderngl
            os.environ["LP_NUM_THREADS"] = str(want)
            _shared["ctx"] = moderngl.create_context(standalone=True, backend="egl", require=330)
            _shared["threads"] = want
        except Exception as exc:  # missing module, libraries or driver: say which
            _shared["error"] = f"{type(exc).__name__}: {exc}".strip()
    if "error" in _shared:
        raise RuntimeError(f"no OpenGL context: {_shared['error']}")
    if threads is not None and want != _shared["threads"]:
        raise RuntimeError(f"llvmpipe already runs with LP_NUM_THREADS={_shared['threads']}; "
                           f"it is read once per process, so start a new process for {want}")
    return _shared["ctx"]


def available(threads=None) -> tuple[bool, str]:
    """(True, GL_RENDERER) when a headless EGL context on llvmpipe works, else (False, reason).

    Creates the process's one context if there is none yet, so `threads` fixes LP_NUM_THREADS."""
    try:
        renderer = _context(threads).info["GL_RENDERER"]
    except Exception as exc:
        return False, str(exc)
    if "llvmpipe" not in renderer:
        return False, f"renderer is {renderer!r}, not Mesa llvmpipe"
    return True, renderer


def _llvmpipe_threads() -> int:
    """How many llvmpipe-N rasteriser threads this process runs (Linux /proc)."""
    names = [Path(p).read_text() for p in glob.glob("/proc/self/task/*/comm")]
    return sum(n.startswith("llvmpipe") for n in names)


class GLRenderer:
    """An offscreen width x height framebuffer on the process's llvmpipe context."""

    def __init__(self, width: int, height: int, color: str = "rgba8", threads=None):
        formats = {"rgba8": "f1", "rgba32f": "f4"}
        if color not in formats:
            raise ValueError(f"color must be one of {', '.join(formats)}, got {color!r}")
        self.ctx = ctx = _context(threads)
        self.width, self.height, self.dtype = int(width), int(height), formats[color]
        self.threads = _llvmpipe_threads()
        self.fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer((self.width, self.height), 4, dtype=self.dtype)],
            depth_attachment=ctx.depth_renderbuffer((self.width, self.height)))
        self.program = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT)
        self._mesh = None  # (vertices, faces, normals, vao, buffers): uploaded once per mesh

    def _upload(self, vertices, faces, vertex_normals):
        m = self._mesh or (None,) * 3
        if m[0] is vertices and m[1] is faces and m[2] is vertex_normals:
            return m[3]
        for obj in m[3:]:
            obj.release()
        data = np.hstack([np.asarray(vertices, "f4").reshape(-1, 3),
                          np.asarray(vertex_normals, "f4").reshape(-1, 3)])
        vbo = self.ctx.buffer(np.ascontiguousarray(data).tobytes())
        ibo = self.ctx.buffer(np.ascontiguousarray(faces, dtype="u4").tobytes())
        vao = self.ctx.vertex_array(self.program, [(vbo, "3f 3f", "in_pos", "in_normal")],
                                    index_buffer=ibo, index_element_size=4)
        self._mesh = (vertices, faces, vertex_normals, vao, vbo, ibo)
        return vao

    def _setup(self, vertices, faces, vertex_normals, clip_from_world, eye, light_L,
               ka, kd, ks, ns, Ia, Il=(1.0, 1.0, 1.0)):
        """Upload the mesh (if new) and the uniforms; return the function that draws one frame."""
        import moderngl
        vao = self._upload(vertices, faces, vertex_normals)
        M = np.asarray(clip_from_world, dtype=np.float64).reshape(4, 4)
        self.program["clip_from_world"].write(M.T.astype("f4").tobytes())  # GL is column-major
        L = np.asarray(light_L, dtype=np.float64)
        for name, value in (("eye", eye), ("L", L / np.linalg.norm(L)), ("ka", ka), ("kd", kd),
                            ("ks", ks), ("Ia", Ia), ("Il", Il)):
            self.program[name].value = tuple(float(x) for x in np.broadcast_to(value, 3))
        self.program["ns"].value = float(ns)
        ctx, fbo = self.ctx, self.fbo

        def frame():  # one complete frame, finished
            fbo.use()
            ctx.enable_only(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
            vao.render(moderngl.TRIANGLES)
            ctx.finish()
        return frame

    def _read(self) -> np.ndarray:
        """glReadPixels of the colour buffer into a new H x W x 4 numpy array (row 0 = bottom)."""
        raw = self.fbo.read(components=4, dtype=self.dtype)
        return np.frombuffer(raw, dtype=np.uint8 if self.dtype == "f1" else np.float32).reshape(
            self.height, self.width, 4)

    def _median_ms(self, frame, runs: int) -> float:
        for _ in range(2):  # warm-up: shader compilation in llvmpipe, first-touch of buffers
            frame()
        times = []
        for _ in range(max(1, int(runs))):
            t = time.perf_counter()
            frame()
            times.append(time.perf_counter() - t)
        return 1000.0 * statistics.median(times)

    def frame_ms(self, vertices, faces, vertex_normals, clip_from_world, eye, light_L,
                 ka, kd, ks, ns, Ia, runs: int = 7, Il=(1.0, 1.0, 1.0)) -> float:
        """Median wall time (ms) of clear + draw + glFinish over `runs` frames, after 2 warm-ups.

        vertices (n,3), faces (m,3), vertex_normals (n,3); clip_from_world 4x4 (OpenGL
        conventions); eye (3,); light_L unit vector toward the light; ka, kd, ks, Ia, Il RGB;
        ns the exponent. The mesh is uploaded once per mesh (untimed) and kept for the next call."""
        frame = self._setup(vertices, faces, vertex_normals, clip_from_world, eye, light_L,
                            ka, kd, ks, ns, Ia, Il)
        return self._median_ms(frame, runs)

    def frame_readback_ms(self, *args, runs: int = 7, **kw) -> float:
        """As frame_ms (same arguments), plus glReadPixels of the RGBA buffer into numpy each frame."""
        frame = self._setup(*args, **kw)
        return self._median_ms(lambda: (frame(), self._read()), runs)

    def render(self, *args, **kw) -> np.ndarray:
        """The same frame (frame_ms's arguments) as an H x W x 3 float32 image, row 0 at the top."""
        self._setup(*args, **kw)()
        rgba = self._read()[::-1, :, :3]
        if self.dtype == "f1":
            return rgba.astype(np.float32) / np.float32(255.0)
        return np.ascontiguousarray(rgba)

    def release(self) -> None:
        """Free this renderer's GL objects (the shared context stays for the process)."""
        for obj in (self._mesh or ())[3:]:
            obj.release()
        self._mesh = None
        self.program.release()
        self.fbo.release()


# ---- flat and Gouraud, for the per-mode ratio (benchmarks/bench_modes.py) ------------------------
# The same lighting model (one directional light) evaluated where shade evaluates it: Gouraud at
# each vertex (clamped there, then interpolated, as shade and OpenGL do), flat once per triangle at
# its centroid with the face normal. Flat draws an unindexed triangle soup whose three corners all
# carry the face's centroid and normal (`flat` varying), what a GL program does without a
# geometry shader.

_LIGHT_FUNCTION = """
uniform vec3 eye, L, ka, kd, ks, Ia, Il;
uniform float ns;
vec3 light(vec3 P, vec3 Nv) {
    vec3 I = ka * Ia;
    float len = length(Nv);
    if (len > 0.0) {
        vec3 N = Nv / len;
        float NL = dot(N, L);
        if (NL > 0.0) {
            vec3 V = normalize(eye - P);
            vec3 R = 2.0 * NL * N - L;
            float spec = ns > 0.0 ? pow(max(dot(V, R), 0.0), ns) : 1.0;
            I += Il * (kd * NL + ks * spec);
        }
    }
    return clamp(I, 0.0, 1.0);
}
"""

def _vertex_lit(qualifier: str, lit_at: str) -> tuple[str, str]:
    """The vertex and fragment shaders of a mode lit per vertex: Gouraud (qualifier "smooth", lit
    at in_pos) or flat ("flat", lit at in_centroid, the face's centroid given to each corner)."""
    centroid = "in vec3 in_centroid;\n" if lit_at == "in_centroid" else ""
    vertex = f"""
#version 330
uniform mat4 clip_from_world;
in vec3 in_pos;
{centroid}in vec3 in_normal;
{qualifier} out vec3 colour_v;
""" + _LIGHT_FUNCTION + f"""
void main() {{
    colour_v = light({lit_at}, in_normal);
    gl_Position = clip_from_world * vec4(in_pos, 1.0);
}}
"""
    fragment = f"""
#version 330
{qualifier} in vec3 colour_v;
out vec4 colour;
void main() {{ colour = vec4(colour_v, 1.0); }}
"""
    return vertex, fragment


class GLModeRenderer(GLRenderer):
    """GLRenderer that also draws flat and Gouraud frames (mode="flat" | "gouraud" | "phong")."""

    def __init__(self, width: int, height: int, mode: str = "phong", color: str = "rgba8", threads=None):
        if mode not in ("flat", "gouraud", "phong"):
            raise ValueError(f"mode must be flat, gouraud or phong, got {mode!r}")
        super().__init__(width, height, color=color, threads=threads)
        self.mode = mode
        if mode != "phong":
            self.program.release()
            vs, fs = _vertex_lit("flat", "in_centroid") if mode == "flat" else _vertex_lit("smooth", "in_pos")
            self.program = self.ctx.program(vertex_shader=vs, fragment_shader=fs)

    def _upload(self, vertices, faces, vertex_normals):
        if self.mode != "flat":
            return super()._upload(vertices, faces, vertex_normals)
        m = self._mesh or (None,) * 3
        if m[0] is vertices and m[1] is faces:
            return m[3]
        for obj in m[3:]:
            obj.release()
        V, F = np.asarray(vertices, np.float64), np.asarray(faces, np.int64)
        tri = V[F]  # (m, 3, 3)
        centroid = tri.mean(axis=1)
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n = np.linalg.norm(cross, axis=1, keepdims=True)
        Nf = np.divide(cross, n, out=np.zeros_like(cross), where=n > 0)
        data = np.concatenate([tri, np.repeat(centroid[:, None], 3, 1), np.repeat(Nf[:, None], 3, 1)], axis=2)
        vbo = self.ctx.buffer(np.ascontiguousarray(data.reshape(-1, 9), "f4").tobytes())
        vao = self.ctx.vertex_array(self.program, [(vbo, "3f 3f 3f", "in_pos", "in_centroid", "in_normal")])
        self._mesh = (vertices, faces, vertex_normals, vao, vbo)
        return vao


# ---- a whole process: an OBJ to a PNG through moderngl, for bench_modes' process row -----------

def render_file_main(argv=None) -> None:
    """python benchmarks/gl_reference.py MESH WxH OUT.png: what a small moderngl program does to
    render a mesh file: import moderngl and trimesh, trimesh.load the file, frame it as shade's
    default camera does (azimuth 30, elevation 20, fov 35), one Phong frame on llvmpipe (2
    threads unless LP_NUM_THREADS says otherwise), glReadPixels, PNG through Pillow."""
    import sys

    import trimesh
    from PIL import Image

    mesh_path, size, out = (argv or sys.argv[1:])[:3]
    W, H = (int(x) for x in size.split("x"))
    m = trimesh.load(mesh_path, force="mesh")
    V, F = np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64)
    # vertex normals by numpy (trimesh's own need scipy, which shade does not install, else take 30 s)
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    unit = cross / np.maximum(np.linalg.norm(cross, axis=1, keepdims=True), 1e-300)
    N = np.stack([np.bincount(F.ravel(), np.repeat(unit[:, k], 3), minlength=len(V)) for k in range(3)], 1)
    N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)
    lo, hi = V.min(axis=0), V.max(axis=0)
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    az, el, fov = np.radians(30.0), np.radians(20.0), np.radians(35.0)
    d = np.array([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)])
    eye = c + d * 1.1 * r / np.sin(fov / 2)
    f = (c - eye) / np.linalg.norm(c - eye)
    s = np.cross(f, [0.0, 1.0, 0.0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = s, u, -f
    view[:3, 3] = -view[:3, :3] @ eye
    dc = (c - eye) @ f
    near = max(0.9 * (dc - r), 1e-3 * r)
    far = max(1.1 * (dc + r), 2 * near)
    t = 1 / np.tan(fov / 2)
    proj = np.array([[t * H / W, 0, 0, 0], [0, t, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])
    L = view[:3, :3].T @ (np.array([-1.0, 1.0, 1.0]) / np.sqrt(3))  # toward the light, from eye space
    gl = GLRenderer(W, H, threads=int(os.environ.get("LP_NUM_THREADS", 2)))
    rgb = gl.render(V, F, N, proj @ view, eye, L, (0.8,) * 3, (0.8,) * 3, (0.5,) * 3, 32.0, (0.2,) * 3)
    Image.fromarray(np.floor(rgb * 255 + 0.5).astype(np.uint8)).save(out, format="PNG", compress_level=1)


if __name__ == "__main__":
    render_file_main()
