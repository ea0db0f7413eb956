"""shade.glut: GLUT's window calls, headless, and its solids tessellated as freeglut does.

glutCreateWindow makes a shade.gl Context of the window's size (glutInitWindowSize's, 300 x 300 by
default, or `shade run --size`'s). glutMainLoop calls the reshape callback with the window's size
(without one: glViewport over the window), calls display once, and writes the colour buffer to
the output (`shade run -o`, else `<program>.png`); then it ends the program (under `shade run`) or
returns. Input callbacks (keyboard, mouse, motion, idle, timer ...) are accepted and never called.
glutSolidSphere, Cube, Torus, Cone and Teapot emit freeglut's triangles (shade/gl/solids.py);
glutWire* and the bitmap and stroke fonts are skipped with one warning.
"""
from __future__ import annotations

import ctypes  # noqa: F401  (exported, as PyOpenGL's GLUT does)
import os
import sys

from .gl import _ctx, _refuse, glViewport
from .gl.context import Context, current
from .gl.names import GLUT as _GLUT, GLUT_FUNCTIONS as _FUNCTIONS

globals().update(_GLUT)

for _font in ("GLUT_STROKE_ROMAN", "GLUT_STROKE_MONO_ROMAN", "GLUT_BITMAP_9_BY_15", "GLUT_BITMAP_8_BY_13",
              "GLUT_BITMAP_TIMES_ROMAN_10", "GLUT_BITMAP_TIMES_ROMAN_24", "GLUT_BITMAP_HELVETICA_10",
              "GLUT_BITMAP_HELVETICA_12", "GLUT_BITMAP_HELVETICA_18"):
    globals()[_font] = _font  # (pointers in C GLUT: here a name)


class Run:
    """How the program is being run: set by `shade run` (shade/gl/run.py), defaults otherwise."""

    size = None        # (W, H) overriding glutInitWindowSize
    mode = None        # overriding every glShadeModel: 'flat', 'gouraud' or 'phong'
    output = None      # the PNG glutMainLoop writes
    threads = None
    written = None     # the path glutMainLoop wrote
    exit_loop = False  # glutMainLoop ends the program (shade run) instead of returning


class MainLoopDone(BaseException):
    """Raised by glutMainLoop under `shade run` once the frame is written: the program ends there, as
    a GLUT program's glutMainLoop never returns (BaseException: a program's `except Exception` does not
    catch it)."""


_window = {"size": (300, 300), "display": None, "reshape": None, "title": ""}


def glutInit(*args):
    return list(args[0]) if args and isinstance(args[0], (list, tuple)) else list(sys.argv)


def glutInitDisplayMode(mode):
    pass


def glutInitWindowSize(width, height):
    _window["size"] = (int(width), int(height))


def glutInitWindowPosition(x, y):
    pass


def glutInitContextVersion(major, minor):
    pass


def glutInitContextProfile(profile):
    pass


def glutCreateWindow(title=b""):
    W, H = Run.size or _window["size"]
    _window["title"] = title
    Context(W, H, mode=Run.mode, threads=Run.threads)
    return 1


def glutDisplayFunc(func):
    _window["display"] = func


def glutReshapeFunc(func):
    _window["reshape"] = func


def _accepted(name):
    def setter(*args):
        pass
    setter.__name__ = name
    setter.__doc__ = f"{name}: accepted; shade draws one frame and never calls it."
    return setter


for _name in ("glutKeyboardFunc", "glutKeyboardUpFunc", "glutSpecialFunc", "glutSpecialUpFunc", "glutMouseFunc",
              "glutMotionFunc", "glutPassiveMotionFunc", "glutIdleFunc", "glutTimerFunc", "glutVisibilityFunc",
              "glutEntryFunc", "glutMouseWheelFunc", "glutCloseFunc", "glutWMCloseFunc", "glutMenuStatusFunc",
              "glutSetWindowTitle", "glutSetIconTitle", "glutPositionWindow", "glutReshapeWindow", "glutFullScreen",
              "glutSetCursor", "glutSetOption", "glutPostRedisplay", "glutSetWindow", "glutShowWindow",
              "glutHideWindow", "glutIgnoreKeyRepeat", "glutCreateMenu", "glutAddMenuEntry", "glutAttachMenu",
              "glutAddSubMenu", "glutDestroyMenu", "glutDestroyWindow"):
    globals()[_name] = _accepted(_name)


def glutSwapBuffers():
    _ctx().flush()


def glutGet(what):
    ctx = _ctx()
    values = {_GLUT["GLUT_WINDOW_WIDTH"]: ctx.width, _GLUT["GLUT_WINDOW_HEIGHT"]: ctx.height,
              _GLUT["GLUT_SCREEN_WIDTH"]: ctx.width, _GLUT["GLUT_SCREEN_HEIGHT"]: ctx.height,
              _GLUT["GLUT_ELAPSED_TIME"]: 0, _GLUT["GLUT_WINDOW_X"]: 0, _GLUT["GLUT_WINDOW_Y"]: 0}
    return values.get(what, 0)


def glutGetWindow():
    return 1


def glutGetModifiers():
    return 0


def output_path() -> str:
    """Where glutMainLoop writes: `shade run -o`'s path, else `<program stem>.png` in the working folder."""
    if Run.output:
        return Run.output
    stem = os.path.splitext(os.path.basename(sys.argv[0] if sys.argv and sys.argv[0] else "gl"))[0] or "gl"
    return stem + ".png"


def glutMainLoop():
    """One frame: reshape (or the viewport over the window), display, the colour buffer written."""
    ctx = current()
    if _window["reshape"] is not None:
        _window["reshape"](ctx.width, ctx.height)
    else:
        glViewport(0, 0, ctx.width, ctx.height)
    if _window["display"] is not None:
        _window["display"]()
    Run.written = ctx.save(output_path())
    if Run.exit_loop:
        raise MainLoopDone()


def glutLeaveMainLoop():
    pass


def glutMainLoopEvent():
    pass


def _solid(name, make):
    def solid(*args):
        from . import glu
        from .gl import solids
        glu.emit(getattr(solids, make)(*args))
    solid.__name__ = name
    solid.__doc__ = f"{name}: freeglut's tessellation (shade/gl/solids.py {make})."
    return solid


glutSolidSphere = _solid("glutSolidSphere", "sphere")
glutSolidCube = _solid("glutSolidCube", "cube")
glutSolidTorus = _solid("glutSolidTorus", "torus")
glutSolidCone = _solid("glutSolidCone", "cone")
glutSolidTeapot = _solid("glutSolidTeapot", "teapot")


def _skipped(name, what):
    def skip(*args):
        _ctx().warn(f"{what} are skipped: shade draws surfaces, no lines or text ({name})")
    skip.__name__ = name
    return skip


for _name in _FUNCTIONS:
    if _name.startswith("glutWire"):
        globals()[_name] = _skipped(_name, "glutWire* solids")
    elif _name.startswith(("glutBitmap", "glutStroke")):
        globals()[_name] = _skipped(_name, "GLUT's fonts")
for _name in _FUNCTIONS:
    if _name not in globals():
        globals()[_name] = _refuse(_name)

__all__ = sorted(n for n in globals() if n.startswith(("glut", "GLUT_")))
__all__ += ["sys", "os", "ctypes"]  # PyOpenGL's GLUT has no __all__: `from OpenGL.GLUT import *` gives these too,
# and programs call glutInit(sys.argv) without importing sys
