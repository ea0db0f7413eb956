"""`shade run`: an OpenGL 1.x lecture program (PyOpenGL + GLUT), unmodified, drawn by shade."""
from __future__ import annotations

import click

from .params import Size


@click.command(context_settings={"ignore_unknown_options": True})
@click.argument("program", type=click.Path(dir_okay=False))
@click.argument("args", nargs=-1, type=click.UNPROCESSED)
@click.option("-o", "--output", metavar="PNG", help="The PNG to write.  [default: PROGRAM's stem + .png, here]")
@click.option("--size", type=Size(), help="The window, WxH, instead of glutInitWindowSize's.")
@click.option("--mode", type=click.Choice(["flat", "gouraud", "phong"]),
              help="Every glShadeModel becomes GL_FLAT, GL_SMOOTH or per-pixel Phong (GL_PHONG_WIN).")
@click.option("--threads", type=click.IntRange(1, 256), help="Render threads.  [default: every core]")
def run(program, args, output, size, mode, threads):
    """Run a PyOpenGL + GLUT fixed-function PROGRAM unmodified and write its frame as a PNG.

    shade stands in for OpenGL.GL, OpenGL.GLU and OpenGL.GLUT: glBegin/glEnd, glNormal, glColor,
    vertex arrays, display lists, the matrix stacks, glLight, glMaterial, GL_NORMALIZE, GLU
    quadrics and GLUT solids behave as OpenGL 1.x defines them. glutMainLoop calls reshape and
    display once, writes the colour buffer and ends the program; input callbacks are never
    called. glShadeModel(GL_PHONG_WIN) (or --mode phong) lights every pixel with GL's equation.
    Other ARGS go to the program's sys.argv (after --: all of them). A GL function shade lacks
    stops with its name and line.
    The program is Python code run with your rights, as `python PROGRAM` would run it.

    \b
    Example:
      shade run lecture.py --mode phong -o lecture-phong.png
    """
    from shade.gl.run import ProgramFailed, run as run_program

    _compile_note(mode)
    try:
        path = run_program(program, args, output, size, mode, threads)
    except ProgramFailed as failed:
        click.echo(failed.text, err=True)
        raise SystemExit(1) from None
    click.echo(path)


def _compile_note(mode) -> None:
    """One line on a terminal's stderr when the kernels a GL program may draw with (the flat and
    Gouraud kernels, Phong's with interpolated colours; --mode: that one) are not compiled yet."""
    import sys

    if not sys.stderr.isatty():
        return
    from shade.warmup import cold_kernels

    cold = [m for m in ("flat", "gouraud", "phong") if mode in (None, m) and cold_kernels((m,), varying=m == "phong", gl=True)]
    if cold:
        names = cold[0] if len(cold) == 1 else f"{', '.join(cold[:-1])} and {cold[-1]}"
        click.echo(f"the first draw with the {names} kernels compiles them, once: about 10 s each "
                   "('shade warmup' compiles them all)", err=True)
