"""The reference side of `shade run`: an unmodified PyOpenGL + GLUT program drawn by Mesa's real
fixed-function pipeline (llvmpipe), headless, into a PNG.

    python benchmarks/gl_fixed.py PROGRAM.py [ARGS...] -o out.png [--size WxH]
    python benchmarks/gl_fixed.py --check          # prints GL_RENDERER, exit 0 if llvmpipe works

The program runs as `__main__` (runpy) with sys.argv = [PROGRAM, *ARGS]. Its `from OpenGL.GL
import *` and `from OpenGL.GLU import *` are PyOpenGL's own, on an EGL context
(PYOPENGL_PLATFORM=egl, EGL_PLATFORM=surfaceless, set here before OpenGL is imported). The real
OpenGL.GLUT needs an X display, so a stand-in module takes its place in sys.modules:

  glutInit, glutInitDisplayMode, glutInitWindowSize, glutInitWindowPosition: recorded.
  glutCreateWindow: an EGL pbuffer of the window size (glutInitWindowSize's, freeglut's 300x300
      if never called; `--size` overrides both), 8-bit RGBA, 24-bit depth (always, whatever the
      display mode asks), 8-bit stencil if GLUT_STENCIL; a compatibility-profile context.
  glutDisplayFunc, glutReshapeFunc: recorded. Input, idle, timer, menu, visibility callbacks:
      accepted, never called.
  glutSwapBuffers: glFlush (a pbuffer has one colour buffer). glutPostRedisplay: nothing.
  glutGet: window size and position, GLUT_ELAPSED_TIME = 0 (the first frame, time 0, so the
      picture is the same every run), the buffer sizes, GLUT_INIT_*; -1 for what it does not know.
  glutMainLoop: reshape(w, h) if set, else glViewport(0, 0, w, h); display(); glFinish;
      glReadPixels RGB unsigned bytes (pack alignment 1), rows flipped to top first, PNG written;
      then the program stops (glutMainLoop does not return, as in GLUT). glutLeaveMainLoop
      before the frame: the program stops with no picture.
  glutSolid*/glutWire* (Sphere, Cube, Torus, Cone, Cylinder, Teapot, the platonic solids): the
      real freeglut 3.4's (libglut.so.3, ctypes) drawing into our EGL context. freeglut's
      glutInit wants an X display, so it is not called; instead its `fgState.Initialised` flag is
      set and `fgStructure.CurrentWindow` points at a zeroed window record (no OpenGL 2.0 attribute
      locations, no normal visualisation), which is all these functions read. freeglut draws them
      with glVertexPointer/glNormalPointer/glDrawElements (its OpenGL 1.1 path) and leaves
      GL_VERTEX_ARRAY and GL_NORMAL_ARRAY disabled, as it does under a real window.
  Anything else glut*: NotImplementedError naming it.

`run_on_mesa(program, out_png, size=None, args=())` runs the program in a child process (one GL
context per process) and returns the picture as an (H, W, 3) uint8 array; `run_here` does it in
this process. `run_on_shade` is the same through `shade run`, `compare` the figures
tests/test_gl_mesa.py and benchmarks/gl_agree_fixed.py use.

Needs: pip install PyOpenGL; Debian 12: libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 (EGL and
llvmpipe through glvnd), libglu1-mesa (GLU), libglut3.12 (freeglut, for the glutSolid* shapes
only). Tested: PyOpenGL 4.0.0, Mesa 22.3.6 (llvmpipe, LLVM 15), freeglut 3.4.0.
"""
from __future__ import annotations

import argparse
import ctypes
import ctypes.util
import os
import runpy
import subprocess
import sys
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_WINDOW_SIZE = (300, 300)  # freeglut's, when glutInitWindowSize is never called


def _set_env() -> None:
    """EGL on Mesa without a display; must happen before `import OpenGL`."""
    if "OpenGL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != "egl":
        raise RuntimeError("OpenGL was imported before gl_fixed could select the EGL platform")
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    os.environ["EGL_PLATFORM"] = "surfaceless"


# --------------------------------------------------------------------------------------------
# EGL


class EGLContext:
    """One pbuffer surface and a compatibility-profile OpenGL context, made current."""

    def __init__(self, width: int, height: int, stencil: bool = False):
        _set_env()
        from OpenGL import EGL

        self.EGL = EGL
        self.width, self.height = int(width), int(height)
        if hasattr(EGL, "eglGetPlatformDisplayEXT"):
            dpy = EGL.eglGetPlatformDisplayEXT(0x31DD, EGL.EGL_DEFAULT_DISPLAY, None)  # SURFACELESS_MESA
        else:
            dpy = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not EGL.eglInitialize(dpy, ctypes.pointer(major), ctypes.pointer(minor)):
            raise RuntimeError("eglInitialize failed")
        want = [EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT,
                EGL.EGL_RED_SIZE, 8, EGL.EGL_GREEN_SIZE, 8, EGL.EGL_BLUE_SIZE, 8, EGL.EGL_ALPHA_SIZE, 8,
                EGL.EGL_DEPTH_SIZE, 24, EGL.EGL_STENCIL_SIZE, 8 if stencil else 0,
                EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT, EGL.EGL_NONE]
        attrs = (EGL.EGLint * len(want))(*want)
        cfg, n = EGL.EGLConfig(), EGL.EGLint()
        if not EGL.eglChooseConfig(dpy, attrs, ctypes.pointer(cfg), 1, ctypes.pointer(n)) or n.value < 1:
            raise RuntimeError("no EGL config with RGBA8, depth 24 and a pbuffer")
        self.depth_bits = self._attr(dpy, cfg, EGL.EGL_DEPTH_SIZE)
        self.alpha_bits = self._attr(dpy, cfg, EGL.EGL_ALPHA_SIZE)
        self.stencil_bits = self._attr(dpy, cfg, EGL.EGL_STENCIL_SIZE)
        size = (EGL.EGLint * 5)(EGL.EGL_WIDTH, self.width, EGL.EGL_HEIGHT, self.height, EGL.EGL_NONE)
        surf = EGL.eglCreatePbufferSurface(dpy, cfg, size)
        if not surf:
            raise RuntimeError("eglCreatePbufferSurface failed")
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            raise RuntimeError("eglBindAPI(EGL_OPENGL_API) failed")
        ctx = EGL.eglCreateContext(dpy, cfg, EGL.EGL_NO_CONTEXT, None)
        if not ctx:
            raise RuntimeError("eglCreateContext failed")
        if not EGL.eglMakeCurrent(dpy, surf, surf, ctx):
            raise RuntimeError("eglMakeCurrent failed")
        self.display, self.surface, self.context = dpy, surf, ctx

    def _attr(self, dpy, cfg, name) -> int:
        v = self.EGL.EGLint()
        self.EGL.eglGetConfigAttrib(dpy, cfg, name, ctypes.pointer(v))
        return int(v.value)

    def read_rgb(self) -> np.ndarray:
        """The colour buffer as (H, W, 3) uint8, top row first."""
        from OpenGL import GL

        GL.glFinish()
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        if not isinstance(data, (bytes, bytearray)):
            data = np.asarray(data, dtype=np.uint8).tobytes()
        a = np.frombuffer(data, np.uint8).reshape(self.height, self.width, 3)
        return np.ascontiguousarray(a[::-1])

    def release(self) -> None:
        EGL = self.EGL
        EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)
        EGL.eglDestroyContext(self.display, self.context)
        EGL.eglDestroySurface(self.display, self.surface)
        EGL.eglTerminate(self.display)


# --------------------------------------------------------------------------------------------
# freeglut's shapes, without glutInit


class _Freeglut:
    """The real libglut's glutSolid*/glutWire*, drawing into whatever context is current.

    freeglut's glutInit opens an X display (and exits the process when there is none), so it is
    never called. The shape functions only check `fgState.Initialised` (a GLboolean at byte 28:
    after the two SFG_XYUse {int, int, GLboolean} records and the unsigned DisplayMode) and read
    `fgStructure.CurrentWindow` (after the Windows, Menus and WindowsToDestroy lists, byte 48) for
    its attribute locations and VisualizeNormals. Both are exported data symbols of libglut.so.3;
    the layout is checked with glutGetWindow, which returns CurrentWindow->ID (byte 16, after
    the window's list node).
    """

    INITIALISED_AT = 28
    CURRENT_WINDOW_AT = 48
    WINDOW_ID_AT = 16
    WINDOW_ID = 4242

    def __init__(self):
        name = None
        for cand in ("libglut.so.3.12", "libglut.so.3", ctypes.util.find_library("glut")):
            if not cand:
                continue
            try:
                self.lib = ctypes.CDLL(cand)
                name = cand
                break
            except OSError:
                continue
        if name is None:
            raise OSError("freeglut (libglut.so.3) not found")
        self.name = name
        lib = self.lib
        state = ctypes.addressof(ctypes.c_ubyte.in_dll(lib, "fgState"))
        structure = ctypes.addressof(ctypes.c_ubyte.in_dll(lib, "fgStructure"))
        self._initialised = ctypes.c_ubyte.from_address(state + self.INITIALISED_AT)
        self._current = ctypes.c_void_p.from_address(structure + self.CURRENT_WINDOW_AT)
        if self._initialised.value != 0 or self._current.value:
            raise RuntimeError("freeglut already initialised: the layout assumptions do not hold")
        self._window = ctypes.create_string_buffer(16384)  # far larger than an SFG_Window
        ctypes.c_int.from_address(ctypes.addressof(self._window) + self.WINDOW_ID_AT).value = self.WINDOW_ID
        self._initialised.value = 1
        self._current.value = ctypes.addressof(self._window)
        lib.glutGetWindow.restype = ctypes.c_int
        lib.glutGetWindow.argtypes = []
        got = lib.glutGetWindow()
        if got != self.WINDOW_ID:
            self.detach()
            raise RuntimeError(f"freeglut's layout is not the one assumed (glutGetWindow gave {got})")
        d, i = ctypes.c_double, ctypes.c_int
        self.signatures = {
            "glutSolidSphere": [d, i, i], "glutWireSphere": [d, i, i],
            "glutSolidCube": [d], "glutWireCube": [d],
            "glutSolidTorus": [d, d, i, i], "glutWireTorus": [d, d, i, i],
            "glutSolidCone": [d, d, i, i], "glutWireCone": [d, d, i, i],
            "glutSolidCylinder": [d, d, i, i], "glutWireCylinder": [d, d, i, i],
            "glutSolidTeapot": [d], "glutWireTeapot": [d],
            "glutSolidTeacup": [d], "glutWireTeacup": [d],
            "glutSolidTeaspoon": [d], "glutWireTeaspoon": [d],
            "glutSolidTetrahedron": [], "glutWireTetrahedron": [],
            "glutSolidOctahedron": [], "glutWireOctahedron": [],
            "glutSolidDodecahedron": [], "glutWireDodecahedron": [],
            "glutSolidIcosahedron": [], "glutWireIcosahedron": [],
            "glutSolidRhombicDodecahedron": [], "glutWireRhombicDodecahedron": [],
        }

    def function(self, name: str):
        fn = getattr(self.lib, name)
        fn.argtypes = self.signatures[name]
        fn.restype = None

        def call(*args):
            if len(args) != len(fn.argtypes):
                raise TypeError(f"{name} takes {len(fn.argtypes)} arguments ({len(args)} given)")
            fn(*args)

        call.__name__ = name
        call.__doc__ = f"freeglut's {name} ({self.name}), drawn into the EGL context"
        return call

    def detach(self) -> None:
        """Undo the pokes, so nothing in freeglut believes it owns a window at exit."""
        self._current.value = None
        self._initialised.value = 0


# --------------------------------------------------------------------------------------------
# The stand-in OpenGL.GLUT


class _Stop(BaseException):
    """glutMainLoop's end: unwinds the program (it never returns from glutMainLoop in GLUT)."""


class GlutStandIn:
    def __init__(self, out_png: str | os.PathLike | None, size: tuple[int, int] | None = None):
        self.out_png = out_png
        self.size_override = size
        self.window_size = None
        self.window_position = (0, 0)
        self.display_mode = 0
        self.display = None
        self.reshape = None
        self.context: EGLContext | None = None
        self.freeglut: _Freeglut | None = None
        self.freeglut_error: str | None = None
        self.image: np.ndarray | None = None
        self.left = False
        self.module = self._build()

    # ---- the module ---------------------------------------------------------------------
    def _build(self) -> types.ModuleType:
        from OpenGL.raw.GLUT import constants as C

        m = types.ModuleType("OpenGL.GLUT", "gl_fixed's headless stand-in for PyOpenGL's GLUT")
        names = []
        for n in dir(C):
            if n.startswith("GLUT_"):
                setattr(m, n, int(getattr(C, n)))
                names.append(n)
        for n in ("GLUT_BITMAP_9_BY_15", "GLUT_BITMAP_8_BY_13", "GLUT_BITMAP_TIMES_ROMAN_10",
                  "GLUT_BITMAP_TIMES_ROMAN_24", "GLUT_BITMAP_HELVETICA_10", "GLUT_BITMAP_HELVETICA_12",
                  "GLUT_BITMAP_HELVETICA_18", "GLUT_STROKE_ROMAN", "GLUT_STROKE_MONO_ROMAN"):
            if not hasattr(m, n):
                setattr(m, n, n)  # font handles; the text functions are not provided
                names.append(n)
        self.C = m
        funcs = {
            "glutInit": self.glutInit,
            "glutInitDisplayMode": self.glutInitDisplayMode,
            "glutInitWindowSize": self.glutInitWindowSize,
            "glutInitWindowPosition": self.glutInitWindowPosition,
            "glutCreateWindow": self.glutCreateWindow,
            "glutDisplayFunc": self.glutDisplayFunc,
            "glutReshapeFunc": self.glutReshapeFunc,
            "glutSwapBuffers": self.glutSwapBuffers,
            "glutPostRedisplay": _nothing,
            "glutGet": self.glutGet,
            "glutMainLoop": self.glutMainLoop,
            "glutMainLoopEvent": _nothing,
            "glutLeaveMainLoop": self.glutLeaveMainLoop,
            "glutGetWindow": lambda: 1 if self.context else 0,
            "glutSetWindow": _nothing,
            "glutGetModifiers": lambda: 0,
            "glutCreateMenu": lambda *a: 1,
            "glutAddMenuEntry": _nothing, "glutAddSubMenu": _nothing, "glutAttachMenu": _nothing,
            "glutSetWindowTitle": _nothing, "glutSetIconTitle": _nothing,
            "glutPositionWindow": _nothing, "glutFullScreen": _nothing, "glutSetCursor": _nothing,
            "glutIgnoreKeyRepeat": _nothing, "glutSetKeyRepeat": _nothing,
            "glutSetOption": _nothing, "glutInitContextVersion": _nothing,
            "glutInitContextProfile": _nothing, "glutInitContextFlags": _nothing,
            "glutDestroyWindow": _nothing, "glutShowWindow": _nothing, "glutHideWindow": _nothing,
            "glutReshapeWindow": self.glutReshapeWindow,
            "glutTimerFunc": _nothing,
        }
        for cb in ("Keyboard", "KeyboardUp", "Special", "SpecialUp", "Mouse", "MouseWheel", "Motion",
                   "PassiveMotion", "Idle", "Visibility", "Entry", "WindowStatus", "Close", "WMClose",
                   "MenuStatus", "MenuState", "Joystick", "Position", "OverlayDisplay"):
            funcs[f"glut{cb}Func"] = _nothing
        for name in _freeglut_shape_names():
            funcs[name] = self._shape(name)
        for n, f in funcs.items():
            setattr(m, n, f)
            names.append(n)
        # PyOpenGL's GLUT has no __all__, so `from OpenGL.GLUT import *` also hands out the
        # modules it imported; programs that call glutInit(sys.argv) without `import sys` rely on it.
        m.sys, m.os, m.ctypes = sys, os, ctypes
        m.__all__ = names + ["sys", "os", "ctypes"]

        def __getattr__(name):
            if name.startswith("glut"):
                def missing(*a, **k):
                    raise NotImplementedError(f"{name} is not in gl_fixed's GLUT stand-in")
                return missing
            raise AttributeError(name)

        m.__getattr__ = __getattr__
        return m

    def install(self) -> None:
        import OpenGL

        sys.modules["OpenGL.GLUT"] = self.module
        OpenGL.GLUT = self.module

    # ---- GLUT ----------------------------------------------------------------------------
    def glutInit(self, *argv):
        if len(argv) == 1 and isinstance(argv[0], (list, tuple)):
            return list(argv[0])
        return list(argv)

    def glutInitDisplayMode(self, mode):
        self.display_mode = int(mode)

    def glutInitWindowSize(self, w, h):
        self.window_size = (int(w), int(h))

    def glutInitWindowPosition(self, x, y):
        self.window_position = (int(x), int(y))

    def glutReshapeWindow(self, w, h):
        if self.size_override is None and self.context is not None and (int(w), int(h)) != self.size():
            raise NotImplementedError("glutReshapeWindow to another size after glutCreateWindow")

    def size(self) -> tuple[int, int]:
        return self.size_override or self.window_size or DEFAULT_WINDOW_SIZE

    def glutCreateWindow(self, title=b""):
        if self.context is not None:
            raise NotImplementedError("gl_fixed's GLUT stand-in has one window")
        w, h = self.size()
        self.context = EGLContext(w, h, stencil=bool(self.display_mode & self.C.GLUT_STENCIL))
        return 1

    def glutDisplayFunc(self, f):
        self.display = f

    def glutReshapeFunc(self, f):
        self.reshape = f

    def glutSwapBuffers(self):
        from OpenGL import GL

        GL.glFlush()

    def glutGet(self, what):
        C, what = self.C, int(what)
        w, h = self.size()
        ctx = self.context
        table = {
            C.GLUT_WINDOW_WIDTH: w if ctx else 0, C.GLUT_WINDOW_HEIGHT: h if ctx else 0,
            C.GLUT_WINDOW_X: self.window_position[0], C.GLUT_WINDOW_Y: self.window_position[1],
            C.GLUT_INIT_WINDOW_WIDTH: (self.window_size or DEFAULT_WINDOW_SIZE)[0],
            C.GLUT_INIT_WINDOW_HEIGHT: (self.window_size or DEFAULT_WINDOW_SIZE)[1],
            C.GLUT_INIT_WINDOW_X: self.window_position[0], C.GLUT_INIT_WINDOW_Y: self.window_position[1],
            C.GLUT_INIT_DISPLAY_MODE: self.display_mode,
            C.GLUT_ELAPSED_TIME: 0,
            C.GLUT_SCREEN_WIDTH: 1920, C.GLUT_SCREEN_HEIGHT: 1080,
            C.GLUT_WINDOW_RGBA: 1, C.GLUT_WINDOW_DOUBLEBUFFER: int(bool(self.display_mode & C.GLUT_DOUBLE)),
            C.GLUT_WINDOW_RED_SIZE: 8, C.GLUT_WINDOW_GREEN_SIZE: 8, C.GLUT_WINDOW_BLUE_SIZE: 8,
            C.GLUT_WINDOW_ALPHA_SIZE: ctx.alpha_bits if ctx else 0,
            C.GLUT_WINDOW_DEPTH_SIZE: ctx.depth_bits if ctx else 0,
            C.GLUT_WINDOW_STENCIL_SIZE: ctx.stencil_bits if ctx else 0,
            C.GLUT_WINDOW_BUFFER_SIZE: 32,
            C.GLUT_WINDOW_NUM_SAMPLES: 0, C.GLUT_WINDOW_STEREO: 0,
            C.GLUT_DISPLAY_MODE_POSSIBLE: 1,
            C.GLUT_WINDOW_COLORMAP_SIZE: 0, C.GLUT_WINDOW_NUM_CHILDREN: 0, C.GLUT_WINDOW_PARENT: 0,
        }
        return table.get(what, -1)

    def glutLeaveMainLoop(self):
        self.left = True
        raise _Stop()

    def glutMainLoop(self):
        from OpenGL import GL

        if self.context is None:
            raise RuntimeError("glutMainLoop without glutCreateWindow")
        if self.display is None:
            raise RuntimeError("glutMainLoop without glutDisplayFunc (freeglut exits: no display callback)")
        w, h = self.size()
        if self.reshape is not None:
            self.reshape(w, h)
        else:
            GL.glViewport(0, 0, w, h)
        self.display()
        self.image = self.context.read_rgb()
        if self.out_png is not None:
            write_png(self.out_png, self.image)
        raise _Stop()

    def _shape(self, name):
        def draw(*args):
            if self.freeglut is None and self.freeglut_error is None:
                try:
                    self.freeglut = _Freeglut()
                except (OSError, RuntimeError, ValueError) as e:
                    self.freeglut_error = str(e)
            if self.freeglut is None:
                raise NotImplementedError(f"{name}: freeglut unavailable headless ({self.freeglut_error})")
            self.freeglut.function(name)(*args)

        draw.__name__ = name
        return draw

    def close(self):
        if self.freeglut is not None:
            self.freeglut.detach()


def _nothing(*args, **kwargs):
    return None


def _freeglut_shape_names():
    return [f"glut{kind}{shape}" for shape in ("Sphere", "Cube", "Torus", "Cone", "Cylinder", "Teapot",
                                              "Teacup", "Teaspoon", "Tetrahedron", "Octahedron",
                                              "Dodecahedron", "Icosahedron", "RhombicDodecahedron")
            for kind in ("Solid", "Wire")]


# --------------------------------------------------------------------------------------------
# Running a program


def write_png(path, rgb: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), "RGB").save(str(path))


def read_png(path) -> np.ndarray:
    from PIL import Image

    with Image.open(str(path)) as im:
        return np.asarray(im.convert("RGB"), dtype=np.uint8).copy()


def run_here(program, out_png, size=None, args=()) -> np.ndarray:
    """Runs `program` in this process (which must not have imported OpenGL on another platform,
    and can do this once): returns the picture, and writes it to out_png unless None."""
    _set_env()
    import OpenGL  # noqa: F401  (platform chosen now, from the environment)

    glut = GlutStandIn(out_png, size)
    glut.install()
    program = str(program)
    saved_argv, saved_path = sys.argv[:], sys.path[:]
    sys.argv = [program, *map(str, args)]
    sys.path.insert(0, str(Path(program).resolve().parent))
    try:
        runpy.run_path(program, run_name="__main__")
    except _Stop:
        pass
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
        glut.close()
    if glut.image is None:
        if glut.left:
            raise RuntimeError(f"{program}: glutLeaveMainLoop before the first frame, no picture")
        raise RuntimeError(f"{program} ended without calling glutMainLoop")
    return glut.image


def run_on_mesa(program, out_png, size=None, args=(), timeout=300) -> np.ndarray:
    """Runs `program` on Mesa llvmpipe in a child process; writes out_png and returns it as
    an (H, W, 3) uint8 array. `size` (w, h) overrides glutInitWindowSize."""
    cmd = [sys.executable, str(HERE / "gl_fixed.py"), str(program), *map(str, args), "-o", str(out_png)]
    if size is not None:
        cmd += ["--size", f"{int(size[0])}x{int(size[1])}"]
    env = dict(os.environ, PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"gl_fixed on {program} exited {r.returncode}:\n{r.stderr[-4000:]}")
    return read_png(out_png)


def check() -> str:
    """GL_RENDERER of a 1x1 context here (raises if there is none)."""
    _set_env()
    ctx = EGLContext(1, 1)
    from OpenGL import GL

    renderer = GL.glGetString(GL.GL_RENDERER).decode()
    version = GL.glGetString(GL.GL_VERSION).decode()
    ctx.release()
    return f"{renderer} | {version}"


def mesa_available(timeout=120) -> tuple[bool, str]:
    """Whether PyOpenGL and an EGL llvmpipe context work (asked of a child process)."""
    import importlib.util

    if importlib.util.find_spec("OpenGL") is None:
        return False, "PyOpenGL is not installed"
    env = dict(os.environ, PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless")
    try:
        r = subprocess.run([sys.executable, str(HERE / "gl_fixed.py"), "--check"], capture_output=True,
                           text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return False, "the EGL check timed out"
    if r.returncode != 0:
        return False, (r.stderr.strip().splitlines() or ["EGL context failed"])[-1]
    if "llvmpipe" not in r.stdout:
        return False, f"not llvmpipe: {r.stdout.strip()}"
    return True, r.stdout.strip()


# --------------------------------------------------------------------------------------------
# shade's side: `shade run` in a child process

SHADE_MAIN = "import sys; from shade_cli.main import main; sys.argv[0] = 'shade'; main()"


def shade_command() -> list[str]:
    """`shade` for this interpreter (its console script need not be on PATH)."""
    return [sys.executable, "-c", SHADE_MAIN]


def shade_run_available(timeout=300) -> tuple[bool, str]:
    """Whether `shade run --help` succeeds here."""
    try:
        r = subprocess.run([*shade_command(), "run", "--help"], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, "`shade run --help` timed out"
    if r.returncode != 0:
        return False, "`shade run --help` failed: " + ((r.stderr or r.stdout).strip().splitlines() or ["?"])[-1]
    return True, ""


def run_on_shade(program, out_png, size=None, args=(), extra=(), timeout=900) -> np.ndarray:
    """`shade run PROGRAM [ARGS] -o OUT [--size WxH] [EXTRA]` in a child process; the picture."""
    cmd = [*shade_command(), "run", str(program), *map(str, args), "-o", str(out_png)]
    if size is not None:
        cmd += ["--size", f"{int(size[0])}x{int(size[1])}"]
    cmd += list(map(str, extra))
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"shade run {program} exited {r.returncode}:\n{r.stderr[-4000:]}")
    return read_png(out_png)


# --------------------------------------------------------------------------------------------
# Comparing two pictures


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """Peak signal-to-noise ratio of two 8-bit pictures, in dB (inf when equal)."""
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return float("inf") if mse == 0 else 10.0 * np.log10(255.0 ** 2 / mse)


def compare(a: np.ndarray, b: np.ndarray) -> dict:
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    return {"psnr": psnr(a, b), "max_abs": int(d.max()), "share_differing": float((d.max(axis=2) > 0).mean()),
            "share_over_8": float((d.max(axis=2) > 8).mean())}


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size wants WxH, got {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"--size wants positive WxH, got {text!r}")
    return w, h


USAGE = """usage: gl_fixed.py PROGRAM.py [ARGS...] [-o OUT.png] [--size WxH]
       gl_fixed.py --check

Runs a PyOpenGL + GLUT program on Mesa llvmpipe (headless EGL) and writes its first frame.
  -o, --output OUT.png   the PNG (default: <program stem>.png in the current directory)
  --size WxH             the window size, overriding glutInitWindowSize
-o and --size may stand before or after the program; every other argument, and everything
after `--`, goes to the program's sys.argv."""


def parse_args(argv) -> tuple[str, list[str], str | None, tuple[int, int] | None]:
    program, prog_args, out, size = None, [], None, None
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--":
            prog_args += argv[i + 1:]
            break
        key, eq, value = a.partition("=")
        if key in ("-o", "--output", "--size"):
            if not eq:
                if i + 1 >= len(argv):
                    raise SystemExit(f"gl_fixed.py: {a} needs a value\n{USAGE}")
                value = argv[i + 1]
                i += 1
            if key == "--size":
                try:
                    size = _parse_size(value)
                except argparse.ArgumentTypeError as e:
                    raise SystemExit(f"gl_fixed.py: {e}") from None
            else:
                out = value
        elif a in ("-h", "--help") and program is None:
            print(USAGE)
            raise SystemExit(0)
        elif program is None:
            program = a
        else:
            prog_args.append(a)
        i += 1
    if program is None:
        raise SystemExit(f"gl_fixed.py: no program given\n{USAGE}")
    return program, prog_args, out, size


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv == ["--check"]:
        print(check())
        return 0
    program, prog_args, out, size = parse_args(argv)
    out = out or Path(program).with_suffix(".png").name
    image = run_here(program, out, size=size, args=prog_args)
    print(f"{out}: {image.shape[1]}x{image.shape[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
