"""`shade info`: the render parameters a shade PNG carries, and the command that re-renders it.

A PNG is untrusted input: its options are checked by render's own option types (records.typed,
which `shade render --from` uses too), and everything printed from it has its control characters
escaped (`shown`) or is quoted for the shell (`quote`).
"""
from __future__ import annotations

import click

from .params import printable as shown
from .records import cli_value, changed, command_line, quote, typed, warn_ignored
from .render import render


@click.command(short_help="The parameters stored in a PNG made by shade render, and how to re-render it.")
@click.argument("png", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the stored parameters as JSON.")
def info(png, as_json):
    """Print the mesh, options and shade version a PNG written by `shade render` carries (in its
    'shade' text chunk), and the command that makes it again; `shade render --from PNG` does so.
    Only the render parameters are shown (never an output path or a limit), checked as
    `--from` checks them, with control characters escaped."""
    import json

    from shade.metadata import recorded

    meta, ignored = recorded(png)
    options = typed(render, meta["options"], png)
    warn_ignored(png, ignored)
    if as_json:
        click.echo(json.dumps(meta, indent=1, sort_keys=True))
        return
    source = shown(meta["mesh"]) if meta.get("mesh") else "the scene " + shown(meta["scene"])
    click.echo(f"{shown(png)}: shade {shown(meta['shade'])} render of {source}")
    if meta.get("mesh_path") not in (None, meta.get("mesh")):
        click.echo(f"  mesh file: {shown(meta['mesh_path'])}")
    diff = changed(render, options)
    click.echo("  options that differ from the defaults:" if diff else "  every option at its default")
    for flag, param, value in diff:
        shown_value = "on" if param.is_flag else "  ".join(cli_value(param.name, v) for v in value) \
            if param.multiple else cli_value(param.name, value)
        click.echo(f"    {flag} {shown(shown_value)}")
    click.echo(f"to render it again: {command_line(render, meta, options)}")
    again = quote("--from=" + png) if png.startswith("-") else "--from " + quote(png)
    click.echo(f"              or: shade render {again}")
