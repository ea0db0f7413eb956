"""`shade run`: an unmodified PyOpenGL + GLUT program, with shade standing in for OpenGL.GL,
OpenGL.GLU and OpenGL.GLUT (PyOpenGL need not be installed).

The program runs as `python PROGRAM ARGS...` would run it (its own __main__, sys.argv, its folder
on sys.path), with the three modules replaced for its run. glutMainLoop draws one frame, writes it
and ends the program (shade/glut.py). A program is code: `shade run` runs it as Python would, with
your rights; only the output's path is shade's to choose (-o, else `<program stem>.png` here).
"""
from __future__ import annotations

import os
import runpy
import sys
import traceback
import types

from ..errors import ShadeError


class ProgramFailed(Exception):
    """The program raised: its own traceback (from its frames on), for the user to read."""

    def __init__(self, text: str):
        super().__init__(text)
        self.text = text


def _modules():
    from .. import gl, glu, glut
    package = types.ModuleType("OpenGL")
    package.__path__ = []  # a package: `import OpenGL.GL` looks in sys.modules
    package.GL, package.GLU, package.GLUT = gl, glu, glut
    package.ERROR_CHECKING = package.ERROR_LOGGING = package.ERROR_ON_COPY = True
    package.FULL_LOGGING = package.CONTEXT_CHECKING = package.STORE_POINTERS = False
    package.__version__ = "shade"
    return {"OpenGL": package, "OpenGL.GL": gl, "OpenGL.GLU": glu, "OpenGL.GLUT": glut}


def run(program: str, args=(), output: str | None = None, size=None, mode: str | None = None,
        threads: int | None = None) -> str:
    """Run `program` (a path to a .py file) with `args` on shade's GL; return the PNG written."""
    from .. import glut
    from . import context
    from .context import NotImplementedGL

    if not os.path.isfile(program):
        raise ShadeError(f"no such program: {program}")
    if output is not None and not output.lower().endswith(".png"):
        raise ShadeError(f"-o {output}: a GL program's frame is written as PNG; give a path ending in .png")
    glut.Run.size, glut.Run.mode, glut.Run.threads = size, mode, threads
    glut.Run.output = output or os.path.splitext(os.path.basename(program))[0] + ".png"
    glut.Run.written, glut.Run.exit_loop = None, True
    glut._window.update(size=(300, 300), display=None, reshape=None)
    context.make_current(None)
    saved_modules = {name: sys.modules.get(name) for name in _modules()}
    saved_argv, saved_path = sys.argv, list(sys.path)
    sys.modules.update(_modules())
    for name in list(sys.modules):  # PyOpenGL's own submodules, if it is installed, stay out of the way
        if name.startswith("OpenGL.") and name not in saved_modules:
            sys.modules.pop(name)
    sys.argv = [program, *args]
    sys.path.insert(0, os.path.dirname(os.path.abspath(program)))
    try:
        runpy.run_path(program, run_name="__main__")
    except glut.MainLoopDone:
        pass
    except NotImplementedGL as exc:
        raise ShadeError(f"{_where(program, exc)}: {exc}") from None
    except SystemExit as exc:
        if exc.code not in (None, 0):
            raise ProgramFailed(f"{program} exited with status {exc.code}") from None
    except Exception as exc:
        raise ProgramFailed(_own_traceback(program, exc)) from None
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
        for name, module in saved_modules.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module
    if glut.Run.written is None:
        ctx = context._CURRENT[0]
        if ctx is None:
            raise ShadeError(f"{program} drew nothing: it made no window (glutCreateWindow) and called no "
                             "glutMainLoop")
        glut.Run.written = ctx.save(glut.Run.output)  # a program that ends without glutMainLoop: its last frame
    return glut.Run.written


def _frames(program, tb):
    path = os.path.abspath(program)
    return [f for f in traceback.extract_tb(tb) if os.path.abspath(f.filename) == path]


def _where(program, exc) -> str:
    """program:line of the program's last frame in the traceback (its call that failed)."""
    frames = _frames(program, exc.__traceback__)
    return f"{program}:{frames[-1].lineno}" if frames else program


def _own_traceback(program, exc) -> str:
    """The traceback from the program's first frame on (runpy's and shade's frames above it left out)."""
    tb = exc.__traceback__
    path = os.path.abspath(program)
    while tb is not None and os.path.abspath(tb.tb_frame.f_code.co_filename) != path:
        tb = tb.tb_next
    return "".join(traceback.format_exception(type(exc), exc, tb or exc.__traceback__)).rstrip()
