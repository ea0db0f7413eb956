"""`shade turntable`: the camera orbits the mesh; an animated GIF or an MP4."""
from __future__ import annotations

import click

from .options import build_options, camera_options, compile_note, lighting_options, modes_option, surface_options
from .app import check_output
from .params import Number, Size
from shade.options import MAX_SSAA


@click.command(short_help="The camera orbits the mesh: an animated .gif or .mp4, modes side by side.", epilog="""\b
Examples:
  shade turntable meshes/knot.obj -o spin.gif                    # 72 frames of Phong, 320x240
  shade turntable sphere:1 --modes flat,gouraud,phong --frames 36 -o methods.gif
  shade turntable bunny.obj --frames 120 --fps 30 -o bunny.mp4     # needs pip install 'shade[video]'
""")
@click.argument("mesh", metavar="MESH")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Output .gif (looping) or .mp4. [default: <mesh stem>_turntable.gif]")
@click.option("--frames", type=click.IntRange(1, 10_000), default=72, show_default=True,
              help="Frames per turn (360/frames degrees apart).")
@click.option("--fps", type=Number(0, 120, low_open=True), default=24.0, show_default=True, help="Frames per second.")
@modes_option("--modes", "--mode", help="Modes side by side in each frame, each labelled when there are several.")
@click.option("--size", type=Size(), default="320x240", show_default=True, help="Size of each mode's picture.")
@click.option("--ssaa", type=click.IntRange(1, MAX_SSAA), default=1, show_default=True, help="N x N samples per pixel.")
@surface_options
@camera_options
@lighting_options
def turntable(mesh, output, frames, fps, modes, size, ssaa, **opts):
    """Orbit the camera once around MESH (about the up axis, starting at --azimuth, or at --eye)
    and write the frames as an animation. A progress bar goes to stderr; the path to stdout."""
    import sys

    from shade import turntable as tt
    from shade.loaders import stem

    if output is None:
        output = f"{stem(mesh)}_turntable.gif"
    if not output.lower().endswith(tt.FORMATS):
        raise click.BadParameter(f"{output!r} must end in .gif or .mp4", param_hint="'-o' / '--output'")
    check_output(mesh, output)
    options = build_options(opts, size=size, ssaa=ssaa)
    tt.orbit(options.camera, 1)  # refuse what cannot orbit before the progress bar starts
    compile_note(modes)
    with click.progressbar(length=frames, label=f"rendering {frames} frames", file=sys.stderr,
                           show_eta=True, show_pos=True) as bar:
        made = tt.frames(mesh, frames, modes, size, progress=lambda k: bar.update(1), options=options)
        path = tt.save(output, made, fps)
    click.echo(path)
