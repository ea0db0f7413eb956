"""`shade info`: the render parameters a shade PNG carries, and the command that re-renders it."""
from __future__ import annotations

import shlex

import click


def _num(x) -> str:
    """The shortest text that reads back as the same float (so the re-render is the same)."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _cli_value(name: str, value) -> str:
    """A recorded option value as it is typed on the command line."""
    if name == "size":
        return f"{value[0]}x{value[1]}"
    c = lambda v: ",".join(_num(x) for x in v)  # noqa: E731
    if name == "lights":  # one spec; see params.LightSpec
        kind, vec, Il = value[0], value[1], value[2]
        if kind == "headlight":
            return f"headlight:{c(Il)}"
        if kind == "spot":
            return f"spot:{c(vec)}:{c(value[3])}:{_num(value[4])}:{_num(value[5])}:{c(Il)}"
        return f"{kind}:{c(vec)}:{c(Il)}"
    if isinstance(value, (list, tuple)):
        return c(value)
    return _num(value) if isinstance(value, float) else str(value)


def changed(meta: dict) -> list:
    """(flag, option, value) of every recorded option that differs from its default."""
    from .main import render

    defaults = render.make_context("render", ["mesh"]).params  # every option at its default, converted
    out = []
    for name, value in sorted(meta["options"].items()):
        param = next((p for p in render.params if p.name == name), None)
        if param is None or value is None or value is False or value == [] or _same(value, defaults.get(name)):
            continue
        out.append((max(param.opts, key=len), param, value))
    return out


def command_line(meta: dict) -> str:
    """`shade render MESH --option value ...` with every recorded option that differs from its default."""
    words = ["shade", "render"] + (["--scene", meta["scene"]] if meta.get("scene") else [meta["mesh"]])
    for flag, param, value in changed(meta):
        if param.is_flag:
            words.append(flag)
        elif param.multiple:
            for v in value:
                words += [flag, _cli_value(param.name, v)]
        else:
            words += [flag, _cli_value(param.name, value)]
    return shlex.join(words)


def _same(a, b) -> bool:
    norm = lambda v: [_flat(x) for x in v] if isinstance(v, (list, tuple)) else v  # noqa: E731
    return norm(a) == norm(b)


def _flat(v):
    return list(v) if isinstance(v, (list, tuple)) else v


@click.command(short_help="The parameters stored in a PNG made by shade render, and how to re-render it.")
@click.argument("png", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the stored parameters as JSON.")
def info(png, as_json):
    """Print the mesh, options and shade version a PNG written by `shade render` carries (in its
    'shade' text chunk), and the command that makes it again; `shade render --from PNG` does so."""
    import json

    from shade.errors import ShadeError
    from shade.framebuffer import read_metadata

    meta = read_metadata(png)
    if not meta or meta.get("command") != "render":
        raise ShadeError(f"{png} carries no shade render parameters (was it written by shade render?)")
    if as_json:
        click.echo(json.dumps(meta, indent=1, sort_keys=True))
        return
    click.echo(f"{png}: shade {meta.get('shade', '?')} render of {meta.get('mesh') or 'the scene ' + meta['scene']}")
    if meta.get("mesh_path") not in (None, meta.get("mesh")):
        click.echo(f"  mesh file: {meta['mesh_path']}")
    diff = changed(meta)
    click.echo("  options that differ from the defaults:" if diff else "  every option at its default")
    for flag, param, value in diff:
        shown = "on" if param.is_flag else "  ".join(_cli_value(param.name, v) for v in value) if param.multiple \
            else _cli_value(param.name, value)
        click.echo(f"    {flag} {shown}")
    click.echo(f"to render it again: {command_line(meta)}")
    click.echo(f"              or: shade render --from {shlex.quote(png)}")
