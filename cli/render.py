"""`shade render`: one mesh (or scene) to an image, and its --from and --scene inputs."""
from __future__ import annotations

import os

import click

from .app import check_outputs, version
from .options import MODES, build_options, camera_options, compile_note, lighting_options, overlay_option, surface_options
from .params import AuxList, Size, printable
from shade.options import BIT_DEPTHS, GAMMA, MAX_FACES, MAX_SSAA
from . import records


@click.command(epilog="""\b
Examples:
  shade render meshes/knot.obj                         # Phong, 800x600, knot_phong.png
  shade render sphere:2 --mode gouraud --overlay edges # a built-in icosphere, its triangles outlined
  shade render bunny.obj --mode gouraud -o g.png --size 1024x1024
  shade render sphere.obj --light point:3,3,3 --light dir:0,-1,0:0.3 --ks 0 --ns 8
  shade render mesh.ply --eye 0,0,5 --target 0,0,0 --fov 40 -o linear.npy
""")
@click.argument("mesh", metavar="MESH", required=False)
@click.option("--from", "from_png", type=click.Path(exists=True, dir_okay=False), is_eager=True,
              callback=lambda ctx, param, value: _from_png(ctx, value),
              help="Re-render a PNG shade made: its mesh and render parameters (stored in the PNG) are the "
                   "defaults; options given here override them. Outputs, --max-pixels and --threads come only "
                   "from this command line. See 'shade info'.")
@click.option("--scene", type=click.Path(dir_okay=False), is_eager=True,
              callback=lambda ctx, param, value: _scene(ctx, value),
              help="A scene file (TOML) instead of MESH: meshes with transforms and materials, camera, lights "
                   "and any of these options by name; options given here override the file's.")
@click.option("--max-faces", type=click.IntRange(1), default=MAX_FACES, show_default=True,
              help="Refuse a mesh or a --scene with more faces (a built-in shape before it is made, a file once "
                   "read, before rendering; a scene's meshes in all, a file counting once per [[meshes]] that "
                   "lists it). About 280 bytes a face while rendering: the default is about 1.6 GB.")
@click.option("--mode", type=click.Choice(MODES, case_sensitive=False), default="phong", show_default=True,
              help="Surface-rendering method.")
@click.option("--size", type=Size(), default="800x600", show_default=True, help="Image size in pixels.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Output file: .png (8- or 16-bit RGB, RGBA with --transparent), .jpg, .webp, .exr (float, "
                   "pip install 'shade[exr]'), or .npy "
                   "(float32 linear image + <stem>_mask.npy). [default: <mesh stem>_<mode>.png]")
@click.option("--ssaa", type=click.IntRange(1, MAX_SSAA), default=1, show_default=True,
              help="Anti-aliasing: N x N samples per pixel (at the centres of N x N sub-pixels, the same "
                   "for every mode), averaged with a box filter.")
@click.option("--transparent/--no-transparent", default=False,
              help="RGBA with alpha = coverage (the fraction of covered samples with --ssaa) and straight, "
                   "not premultiplied, colour; the background does not show. .png or .webp.")
@click.option("--bit-depth", type=click.Choice([str(b) for b in BIT_DEPTHS]), default="8", show_default=True,
              help="Bits per channel of a .png: floor(255 C + 0.5) or floor(65535 C + 0.5).")
@click.option("--gamma", type=click.Choice(GAMMA), default="linear", show_default=True,
              help="Encoding of .png/.jpg/.webp: the linear intensities as they are, or sRGB-encoded for "
                   "display (IEC 61966-2-1). .npy is always linear.")
@click.option("--depth", "depth_out", type=click.Path(dir_okay=False),
              help="Also write the depth buffer: .npy (float32 window depth in [0, 1], inf where empty) or "
                   ".png (16-bit grey: the covered depths' range stretched to 0..65534, near dark; "
                   "empty 65535).")
@click.option("--aux", type=AuxList(), default="",
              help="Also write buffers beside the output, comma-separated: normals (<stem>_normals.png, the "
                   "unit normal N as (N + 1)/2, or .npy float32 when -o is .npy) and faceid "
                   "(<stem>_faceid.npy, int32, -1 where empty).")
@overlay_option
@surface_options
@camera_options
@lighting_options
@click.option("--png-compression", type=click.IntRange(0, 9), default=1, show_default=True,
              help="zlib level for .png: 0 fastest and largest, 9 smallest and slowest.")
@click.option("-v", "--verbose", is_flag=True, help="Report counts (faces drawn, clipped, culled...) on stderr.")
def render(mesh, from_png, scene, mode, size, output, ssaa, transparent, bit_depth, gamma, depth_out, aux, overlay,
           png_compression, verbose, **opts):
    """Render MESH to an image. MESH is any file trimesh reads (OBJ, PLY, STL, OFF, GLB/glTF ...)
    or a built-in shape: sphere[:K] (icosphere, K subdivisions), torus[:NU,NV], cube.

    Prints the path of each file written on stdout.
    """
    import shade
    from shade.errors import ShadeError
    from shade.writers import FORMATS, check_output as check_format, companions
    from shade.loaders import stem
    from shade.options import OUTPUT_KEYS

    ctx = click.get_current_context()
    typed = click.core.ParameterSource.COMMANDLINE
    if mesh is not None and scene is not None and ctx.get_parameter_source("mesh") == typed:
        if ctx.get_parameter_source("scene") == typed:
            raise click.UsageError("give MESH or --scene, not both")
        scene = None  # a MESH typed here replaces the scene a --from PNG names
    if scene is not None:
        mesh = None
    elif mesh is None:
        raise click.UsageError("Missing argument 'MESH' (a mesh file or a built-in shape such as sphere:3)")
    if output is None:
        output = f"{stem(mesh or scene)}_{mode}.png"
    ext = os.path.splitext(output)[1].lower()
    if ext not in FORMATS:  # checked here too, so that a bad name fails before the render
        raise click.BadParameter(f"{output!r} must end in {', '.join(FORMATS)}", param_hint="'-o' / '--output'")
    try:
        check_format(output, ext, int(bit_depth), gamma, transparent)
    except ShadeError as exc:
        raise click.UsageError(str(exc)) from None
    if depth_out is not None and os.path.splitext(depth_out)[1].lower() not in (".npy", ".png"):
        raise click.BadParameter(f"{depth_out!r} must end in .npy or .png", param_hint="'--depth'")
    inputs = [("the input mesh", mesh), ("the scene file", scene), ("the --from image", from_png)]
    if scene is not None:
        inputs += [("a mesh of the scene", m["file"]) for m in ctx.meta["scene"].meshes if m["file"]]
    outputs = [("output", output, "-o")] + [(f"the {k} file", p, "-o") for k, p in companions(output, aux).items()]
    check_outputs(inputs, outputs + ([("--depth", depth_out, "--depth")] if depth_out is not None else []))
    if ctx.get_parameter_source("eye") == typed and ctx.get_parameter_source("fit") == click.core.ParameterSource.DEFAULT_MAP:
        opts["fit"] = None  # an eye typed here replaces the stored auto-framing
    options = build_options(opts, mode=mode, size=size, ssaa=ssaa, aux=("normals",) if "normals" in aux else ())
    if "from_size" in ctx.meta and ctx.get_parameter_source("size") != typed:
        raise ShadeError(ctx.meta["from_size"])  # a 4x4 PNG must not ask for a 4000x4000 render
    output_settings = dict(transparent=transparent, bit_depth=bit_depth, gamma=gamma, overlay=overlay,
                           png_compression=png_compression)
    assert tuple(output_settings) == OUTPUT_KEYS
    # the record: the render options (never threads, max_pixels or an output path), then how the picture is written
    metadata = dict(shade=version(), command="render", mesh=mesh,
                    mesh_path=mesh and (os.path.abspath(mesh) if os.path.exists(mesh) else mesh),
                    scene=scene and os.path.abspath(scene), options={**options.record(), **output_settings})
    max_faces = opts.pop("max_faces")  # never from a --from PNG (metadata.PARAMETERS) or a scene (OPTION_KEYS)
    if scene is not None:
        loaded = ctx.meta["scene"].mesh(options.normals, max_faces)
    else:  # counted before any face is copied: a shape from its spec, a file as trimesh read it
        loaded = shade.load_mesh(mesh, normals=options.normals, max_faces=max_faces)
    compile_note((mode,), loaded, options)
    image = shade.render(loaded, options, normals=None)  # the mesh has its normals already
    report(mesh or scene, loaded, image, options.two_sided, verbose)
    if overlay:
        from shade.views.overlay import overlay as draw_overlay

        image = draw_overlay(image, loaded, overlay)
    written = image.save(output, png_compression=png_compression, bit_depth=int(bit_depth), gamma=gamma,
                         transparent=transparent, metadata=metadata)
    if depth_out is not None:
        written.append(image.save_depth(depth_out))
    written += image.save_aux(output, aux)
    for path in written:
        click.echo(path)


NOT_RECORDED = ("mesh", "from_png", "scene", "output", "depth_out", "aux", "verbose",  # outputs: not parameters
                "threads", "max_pixels", "max_faces")  # a machine's and a user's settings, never taken from a file


def _from_png(ctx, path):
    """--from: the mesh (or scene) and the render parameters a shade PNG carries become this
    command's defaults, checked as if typed. Outputs, limits and threads never come from the file."""
    if path is None:
        return None
    from shade.errors import ShadeError
    from shade.metadata import image_size, recorded

    where = f"--from {path}"
    try:
        meta, ignored = recorded(path)
    except ShadeError as exc:
        raise ShadeError(f"--from {exc}") from None
    options = records.typed(ctx.command, meta["options"], where)
    records.warn_ignored(where, ignored)
    own = tuple(image_size(path))  # a record describes its own picture: render() refuses one that does not
    if "size" in options and tuple(options["size"]) != own:
        ctx.meta["from_size"] = (f"{where}: its record asks for {options['size'][0]}x{options['size'][1]} but the "
                                 f"image is {own[0]}x{own[1]}, so the record is not this picture's; give --size to "
                                 "render it anyway")
    path_ok = meta["mesh_path"] is not None and os.path.isfile(meta["mesh_path"])
    source = {"scene": meta["scene"]} if meta["scene"] else {"mesh": meta["mesh_path"] if path_ok else meta["mesh"]}
    ctx.default_map = {**(ctx.default_map or {}), **options, **source}
    return path


def _scene(ctx, path):
    """--scene: the file's options become this command's defaults; its meshes are kept for render."""
    if path is None:
        return None
    from shade.scene import CAMERA_KEYS, load_scene

    def label(name, flag):  # the key as the file spells it, and the option it stands for
        key = "[camera] " + name if name in CAMERA_KEYS else "[[lights]]" if name == "lights" else name
        return f"{key} ({flag})"

    scene = load_scene(path)
    options = records.typed(ctx.command, scene.options, f"scene {path}", label)  # checked by render's own option types
    ctx.meta["scene"] = scene
    ctx.default_map = {**options, **(ctx.default_map or {})}  # a PNG's options (--from) win over the file
    return path


def report(path, mesh, image, two_sided, verbose):
    """Counts on stderr with -v; warnings (shade.diagnose: an empty image, mixed or inward winding,
    back faces) always."""
    from shade.diagnose import warnings

    d, s = mesh.diagnostics, image.stats
    if verbose:
        for note in mesh.notes:
            click.echo(printable(f"note: {path}: {note} (rendered without it)"), err=True)
        click.echo(f"{len(mesh.vertices)} vertices, {s['faces']} faces: {d['zero_area_faces']} of zero area, "
                   f"{d['duplicate_faces']} duplicates; edges: {d['boundary_edges']} boundary, "
                   f"{d['non_manifold_edges']} non-manifold, {d['inconsistent_edges']} with mixed winding", err=True)
        click.echo(f"{s['faces']} faces: {s['drawn']} drawn, {s['clipped']} clipped, {s['outside']} outside, "
                   f"{s['culled']} culled, {s['degenerate']} degenerate, {s['empty']} between pixel centres; "
                   f"{s['fragments']} fragments, {s['pixels']} pixels covered", err=True)
    for line in warnings(mesh, image, two_sided, source=path):
        click.echo(printable(f"warning: {line}"), err=True)
